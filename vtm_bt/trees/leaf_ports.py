"""Ports of vtm-bt's own leaves: the parameters a tree may wire to the blackboard with ``{key}``.

A leaf class declares them once, in its class attribute ``PORTS`` (parameter -> port), and both
dialects read that declaration: ``<StepForward step="{step_size}"/>`` and ``StepForward: {step:
"{step_size}"}`` wire the same port. A port given a constant is an ordinary parameter: the
loader passes it to the constructor, exactly as it passes any other parameter, and nothing else
happens. Two kinds:

- :class:`InputPort`, a constructor parameter. Wired to ``{key}``, the leaf is built with the
  parameter's default, and the entry is read **when the leaf starts** - at py_trees'
  ``initialise()``, which runs on the first tick of every run of the leaf (every tick for a leaf
  that finishes within its tick, such as a clear ObstacleAvoid) - checked against the
  parameter's annotation (its type and ``Annotated`` constraints, ``params``) and applied, so the
  value holds for the whole run: a step or a turn does not change size half-way, nor an evasion
  its range. BT.CPP leaves conventionally read their inputs in ``onStart``, for the same
  reason. An entry that holds nothing, or a value the parameter refuses, stops the tick with a
  RuntimeError naming the leaf, the port and the entry.
- :class:`EntryPort`, one of the leaf's own blackboard entries (its ``KEYS``): wired to
  ``{key}``, the leaf reads or writes that entry instead, through py_trees' key remapping on the
  leaf's own client, so the leaf's code is unchanged. It takes only a ``{key}``.

``{key}`` names are looked up in the leaf's scope (``nodes.ports.Scope``), so a leaf in a SubTree
reads the SubTree's entries.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import py_trees
from py_trees.common import Access

from vtm_bt.trees import params
from vtm_bt.trees.nodes.ports import Scope, convert


@dataclass(frozen=True)
class InputPort:
    """A constructor parameter a tree may give as ``{key}``, read when the leaf starts.

    Attributes:
        apply: the leaf method that takes a value of the parameter (the one the constructor
            uses for it too), or None: the value is set as the attribute of the parameter's
            name.
    """

    apply: str | None = None


@dataclass(frozen=True)
class EntryPort:
    """A blackboard entry of the leaf (``key``, one of its ``KEYS``) that a tree may move to
    another with ``{key}``."""

    key: str


LeafPort = InputPort | EntryPort


def ports_of(cls: type | None) -> Mapping[str, LeafPort]:
    """The ports a leaf class declares (none for other classes)."""
    return getattr(cls, "PORTS", {}) if cls is not None else {}


class _Inputs:
    """The wired input ports of one leaf: read and applied before its own ``initialise``."""

    def __init__(self, leaf: py_trees.behaviour.Behaviour, wired: Mapping[str, str],
                 hints: Mapping[str, Any], scope: Scope) -> None:
        self.leaf = leaf
        self.wired = dict(wired)
        self.hints = hints
        self.scope = scope
        self.client = scope.client(leaf, f"{leaf.name} ports")
        for param, name in wired.items():
            self.client.register_key(param, Access.READ, remap_to=scope.key(name))
        self.inner = leaf.initialise

    def read(self, param: str) -> Any:
        """The value of one port now, checked.

        Raises:
            RuntimeError: the entry holds nothing, or a value the parameter refuses.
        """
        where = self.scope.key(self.wired[param])
        if not self.client.exists(param):
            raise RuntimeError(f"{self.leaf.name}: port '{param}' reads {where}, which holds "
                               "no value")
        held = self.client.get(param)
        try:
            return convert(held, self.hints[param])
        except (params.TypeMismatch, params.OutOfRange) as error:
            raise RuntimeError(f"{self.leaf.name}: port '{param}' needs {error}, {where} holds "
                               f"{held!r}") from error

    def initialise(self) -> None:
        for param in self.wired:
            port = ports_of(type(self.leaf))[param]
            assert isinstance(port, InputPort)
            value = self.read(param)
            if port.apply is None:
                setattr(self.leaf, param, value)
            else:
                getattr(self.leaf, port.apply)(value)
        self.inner()


def wire(leaf: py_trees.behaviour.Behaviour, wired: Mapping[str, str], hints: Mapping[str, Any],
         scope: Scope) -> None:
    """Wire a built leaf's ports to the entries the tree names.

    Args:
        leaf: the leaf, built with its wired input ports left at their defaults.
        wired: port -> the blackboard name given as ``{key}``.
        hints: parameter -> its annotation (``params.accepted_parameters``).
        scope: the leaf's blackboard scope.
    """
    declared = ports_of(type(leaf))
    inputs = {p: name for p, name in wired.items() if isinstance(declared[p], InputPort)}
    for param, name in wired.items():
        port = declared[param]
        if isinstance(port, EntryPort):
            client = leaf.bb  # type: ignore[attr-defined]
            access = next(a for a in (Access.EXCLUSIVE_WRITE, Access.WRITE, Access.READ)
                          if client.is_registered(port.key, a))
            client.unregister_key(port.key, clear=False)
            client.register_key(port.key, access, remap_to=scope.key(name))
    if inputs:
        leaf.initialise = _Inputs(leaf, inputs, hints, scope).initialise  # type: ignore[method-assign]
