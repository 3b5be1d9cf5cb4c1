"""Which classes a tree file may build: tree files are data, never code.

A leaf is looked up by its name in the embodiment's registry (``vtm_bt.embodiment.profiles``),
then among the leaves that installed plugins declare in the entry-point group
``vtm_bt.leaves`` (``Name = "package.module:Class"`` in the plugin's ``pyproject.toml``). A
``class:`` (XML: ``_class``) picks a class by its dotted path, and only among the registered
ones: the classes the given registries bind (any embodiment's), py_trees' stock test behaviours
(:data:`STOCK`: ``py_trees.behaviours.StatusQueue`` ...) and the plugins' entry points. Any other
path is refused before anything is imported - the dotted path is compared with the registered
ones as text - so that a tree file cannot import a module: once any importable module could be
named, ``Explore: {class: this.Nope}`` ran ``this`` (the Zen of Python), and any module's import
side effects with it. A plugin's module is imported when a tree names its leaf, never before.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from importlib import metadata
from typing import Any

import py_trees

from vtm_bt.errors import InputError, did_you_mean
from vtm_bt.trees import params

GROUP = "vtm_bt.leaves"
"""The entry-point group in which installed packages declare leaves."""

STOCK: tuple[type[py_trees.behaviour.Behaviour], ...] = (
    py_trees.behaviours.Success, py_trees.behaviours.Failure, py_trees.behaviours.Running,
    py_trees.behaviours.Dummy, py_trees.behaviours.StatusQueue,
    py_trees.behaviours.SuccessEveryN, py_trees.behaviours.Periodic,
    py_trees.behaviours.TickCounter)
"""py_trees' behaviours that only script statuses (test doubles), registered by vtm-bt."""

HOW_TO_REGISTER = (f"bind it in an embodiment (vtm_bt/embodiment/profiles.py) or declare it in "
                   f"the entry-point group '{GROUP}' of an installed package "
                   "(docs/extending.md)")


def dotted_path(cls: type) -> str:
    """``package.module.Class`` of a class."""
    return f"{cls.__module__}.{cls.__qualname__}"


def plugins() -> dict[str, metadata.EntryPoint]:
    """The leaves installed packages declare: leaf name -> entry point (nothing imported)."""
    return {ep.name: ep for ep in metadata.entry_points(group=GROUP)}


class Leaves:
    """The leaves one tree may use.

    Args:
        registries: embodiment name -> its registry (leaf name -> factory).
        embodiment: the embodiment whose registry binds leaf names.
    """

    def __init__(self, registries: Mapping[str, Mapping[str, Any]], embodiment: str) -> None:
        self.names: Mapping[str, Any] = registries[embodiment]
        self.plugins = plugins()
        bound = (params.behaviour_class(f) for r in registries.values() for f in r.values())
        self.classes: dict[str, Any] = {
            **{dotted_path(cls): cls for cls in STOCK},
            **{dotted_path(cls): cls for cls in bound if cls is not None},
            **{f"{ep.module}.{ep.attr}": ep for ep in self.plugins.values()}}

    def known(self) -> list[str]:
        """Every leaf name a tree may use, sorted."""
        return sorted({*self.names, *self.plugins})

    def by_name(self, name: str, source: str, where: str) -> Any:
        """The factory bound to a leaf name (the embodiment's first), or None.

        Raises:
            InputError: a plugin's leaf that does not load.
        """
        if name in self.names:
            return self.names[name]
        return self._load(self.plugins[name], source, where) if name in self.plugins else None

    def by_class(self, dotted: str, source: str, where: str, option: str) -> Any:
        """The registered class at a dotted path, imported only if a plugin's.

        Raises:
            InputError: an unregistered path (nothing imported), or a plugin that does not
                load; at ``where``, naming ``option`` (``class`` or ``_class``).
        """
        found = self.classes.get(dotted)
        if found is None:
            raise InputError(source, where, f"a registered leaf class for '{option}' (one of "
                             f"the embodiments' leaves, py_trees' stock behaviours or a "
                             f"plugin's), got '{dotted}'" + did_you_mean(dotted, self.classes)
                             + f"; to use another class, {HOW_TO_REGISTER}")
        if isinstance(found, metadata.EntryPoint):
            return self._load(found, source, where)
        return found

    @staticmethod
    def _load(entry: metadata.EntryPoint, source: str, where: str) -> Any:
        try:
            loaded = entry.load()
        except Exception as error:  # a broken plugin: say which, with its own words
            raise InputError(source, where, f"plugin leaf '{entry.name}' ({entry.value}, "
                             f"group '{GROUP}') to load, it failed: {error}") from error
        if not (inspect.isclass(loaded) and issubclass(loaded, py_trees.behaviour.Behaviour)):
            raise InputError(source, where, f"plugin leaf '{entry.name}' ({entry.value}) to "
                             "be a py_trees Behaviour subclass")
        return loaded
