"""The intermediate description of a tree that both file formats are read into.

YAML (``yaml_format``) and BehaviorTree.CPP XML (``xml_format``) files become the same
:class:`TreeSpec` of :class:`NodeSpec` nodes; ``loader`` turns one into py_trees behaviours. Each
node remembers the file and the place (``"line 12"``, or a key path for dict input) it came from,
so that errors found while building still name the file and the line.

Node kinds and their options (the YAML names; docs/trees.md):

- composites ``sequence``, ``selector`` {memory: bool = false}; ``parallel`` {policy:
  success_on_all | success_on_one | success_on_selected = success_on_all, selected: [child
  names], synchronise: bool}. ``memory: false`` is reactive (every tick starts again from the
  first child) for both sequence and selector.
- decorators (one child) ``inverter``, ``retry`` {times}, ``timeout`` {seconds}, ``repeat``
  {times; -1 forever}, ``oneshot`` {policy: on_successful_completion (default) | on_completion},
  ``failure_is_success``, ``success_is_failure``.
- ``subtree`` {file}: replaced by the other file's root before building.
- ``leaf``: a name bound by the embodiment's registry, with its parameters.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

PolicyName = Literal["success_on_all", "success_on_one", "success_on_selected"]
OneShotPolicyName = Literal["on_successful_completion", "on_completion"]


@dataclass(frozen=True)
class Kind:
    """What a composite or decorator kind takes.

    Attributes:
        options: option name -> type annotation (checked with ``params.coerce``).
        required: options that must be given.
        defaults: values of options left out.
        children: "many" (composites) or "one" (decorators).
    """

    options: dict[str, Any]
    required: frozenset[str] = frozenset()
    defaults: dict[str, Any] = field(default_factory=dict)
    children: Literal["many", "one"] = "one"


COMPOSITES: dict[str, Kind] = {
    "sequence": Kind({"memory": bool}, defaults={"memory": False}, children="many"),
    "selector": Kind({"memory": bool}, defaults={"memory": False}, children="many"),
    "parallel": Kind(
        {"policy": PolicyName, "selected": list[str], "synchronise": bool},
        defaults={"policy": "success_on_all"},
        children="many",
    ),
}

DECORATORS: dict[str, Kind] = {
    "inverter": Kind({}),
    "retry": Kind({"times": int}, required=frozenset({"times"})),
    "timeout": Kind({"seconds": float}, required=frozenset({"seconds"})),
    "repeat": Kind({"times": int}, required=frozenset({"times"})),
    "oneshot": Kind({"policy": OneShotPolicyName}, defaults={"policy": "on_successful_completion"}),
    "failure_is_success": Kind({}),
    "success_is_failure": Kind({}),
}

SUBTREE = "subtree"
LEAF = "leaf"

#: Every kind a YAML node key may name besides a leaf.
BUILTIN_KINDS: tuple[str, ...] = (*COMPOSITES, *DECORATORS, SUBTREE)


@dataclass(frozen=True)
class NodeSpec:
    """One node of a tree file, format-independent and not yet built.

    Attributes:
        kind: a key of COMPOSITES or DECORATORS, ``"subtree"`` or ``"leaf"``.
        source: the file (or ``<dict>``) the node is written in.
        where: its place there: ``"line 12"`` or a key path.
        name: the ``name:`` given, else None (the builder picks a default).
        options: composite/decorator options, checked and complete (defaults filled in);
            for a subtree ``{"file": path}``.
        children: child nodes (one for a decorator).
        leaf: the leaf name (kind ``"leaf"``).
        params: leaf parameters as written (``class`` included).
        params_are_text: True for XML attributes (strings to convert to the annotated type).
        param_where: parameter name -> its place (falls back to ``where``).
    """

    kind: str
    source: str
    where: str
    name: str | None = None
    options: dict[str, Any] = field(default_factory=dict)
    children: tuple[NodeSpec, ...] = ()
    leaf: str | None = None
    params: dict[str, Any] = field(default_factory=dict)
    params_are_text: bool = False
    param_where: dict[str, str] = field(default_factory=dict)

    def place_of(self, param: str) -> str:
        """Return the place of one parameter (its own line when known)."""
        return self.param_where.get(param, self.where)


@dataclass(frozen=True)
class TreeSpec:
    """A whole tree file.

    Attributes:
        name: the tree's name.
        embodiment: the file's default embodiment, or None.
        blackboard: initial blackboard values, ``"/ns/key" -> value``.
        root: the root node.
        source: the file (or ``<dict>``).
    """

    name: str
    embodiment: str | None
    blackboard: dict[str, Any]
    root: NodeSpec
    source: str
