"""Ports of the BT.CPP built-ins: BT.CPP's text conversions, blackboard scopes, and input ports.

**Blackboard names and scopes.** A BT.CPP blackboard name - a ``{key}`` in a port, a variable of
a script, the ``output_key`` of SetBlackboard, the ``key`` of UnsetBlackboard - is looked up in
the :class:`Scope` of the node, BT.CPP's blackboard of the (sub)tree the node is in, as BT.CPP's
``Blackboard::getEntry`` does. The main tree's scope is py_trees' root namespace: ``{target}``
and the script variable ``target`` are both ``/target``. Each ``<SubTree>`` instance has a scope
of its own, a py_trees namespace (``/subtrees/MoveRobot``): a name is found there unless the
SubTree remaps it (``target="{goal}"``: the parent's ``goal``; ``target="{=}"``: the parent's
``target``), or ``_autoremap`` sends every name not starting with ``_`` to the parent. A SubTree
port given a constant (``target="3"``) is an entry of the subtree's own scope. ``@target``
(BT.CPP's root blackboard) is ``/target`` from any scope, and a name that is already absolute
stays as it is: ``{/nav/steps}`` reads vtm-bt's own ``/nav/steps``, which, as every key the
leaves use, is global. A script cannot name it (a script name cannot contain ``/``), a port can.

The nodes see their scope through py_trees' own machinery: their blackboard client lives in
the scope's namespace, and a name the scope sends elsewhere is registered with py_trees' key
remapping (``register_key(name, remap_to=...)``), so py_trees' blackboard views show it.

**An entry exists** when it holds a value (``py_trees.blackboard.Blackboard.storage``); a key that
clients registered but nobody wrote does not.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Generic, Protocol, TypeVar, get_args, get_origin

import py_trees
from py_trees.common import Access

from vtm_bt.trees import params

T = TypeVar("T")

_NONE: Any = object()  # Port.value without a default

#: BT.CPP's spellings of the booleans (``convertFromString<bool>``).
BOOL_WORDS = {"1": True, "true": True, "True": True, "TRUE": True,
              "0": False, "false": False, "False": False, "FALSE": False}


SUBTREES = "/subtrees"
"""The py_trees namespace under which each SubTree instance's scope has its own."""


@dataclass(frozen=True)
class Scope:
    """The blackboard of one (sub)tree: BT.CPP's ``Blackboard`` of a SubTree instance.

    Attributes:
        namespace: the py_trees namespace of the scope's own entries (``/`` for the main tree).
        parent: the scope of the tree that holds the SubTree; None for the main tree.
        remap: name in this scope -> name in the parent's (a SubTree's ``{key}`` ports).
        constants: names that SubTree ports gave a constant (entries of this scope).
        autoremap: BT.CPP's ``_autoremap``: every other name not starting with ``_`` is the
            parent's.
    """

    namespace: str = "/"
    parent: Scope | None = None
    remap: Mapping[str, str] = field(default_factory=dict)
    constants: frozenset[str] = frozenset()
    autoremap: bool = False

    def key(self, name: str) -> str:
        """The py_trees key a BT.CPP name stands for in this scope (see the module docstring)."""
        if name.startswith("@"):
            return "/" + name[1:]
        if name.startswith("/"):
            return name
        if self.parent is not None and name not in self.constants:
            if name in self.remap:
                return self.parent.key(self.remap[name])
            if self.autoremap and not name.startswith("_"):
                return self.parent.key(name)
        return f"{self.namespace.rstrip('/')}/{name}"

    def client(self, node: py_trees.behaviour.Behaviour, name: str | None = None
               ) -> py_trees.blackboard.Client:
        """A blackboard client of ``node`` (so that the runner releases it) in this scope's
        namespace."""
        return node.attach_blackboard_client(name, namespace=self.namespace)

    def register(self, client: py_trees.blackboard.Client, name: str, access: Access) -> None:
        """Register a BT.CPP name on a client of this scope, remapped where the scope says."""
        if not client.is_registered(name, access):
            client.register_key(name, access, remap_to=self.key(name))


ROOT = Scope()
"""The main tree's scope."""


def reference(value: Any, port: str) -> str | None:
    """The name a ``{key}`` port value gives (``{=}``: the port's own name), else None."""
    if isinstance(value, str) and len(value) > 2 and value[0] == "{" and value[-1] == "}":
        inner = value[1:-1]
        return port if inner == "=" else inner
    return None


def split_queue(text: str) -> list[str]:
    """BT.CPP's ``splitString(text, ';')``: ``"a;b;"`` -> ``["a", "b"]``, ``""`` -> ``[]``."""
    parts, start = [], 0
    while start < len(text):
        end = text.find(";", start)
        end = len(text) if end < 0 else end
        parts.append(text[start:end])
        start = end + 1
    return parts


def from_text(text: str, hint: Any) -> Any:
    """Convert port text the way BT.CPP's ``convertFromString`` does, then check it.

    int: digits; float: a number; bool: 1/0/true/false/True/False/TRUE/FALSE; a list: items
    separated by ``;``; str and Literal words: as written.

    Raises:
        params.TypeMismatch: the text does not convert.
        params.OutOfRange: it converts, outside the hint's ``Annotated`` constraints.
    """
    base = params.plain(hint)
    origin = get_origin(base)
    try:
        if base is bool:
            value: Any = BOOL_WORDS[text]
        elif base is int:
            value = int(text)
        elif base is float:
            value = float(text)
        elif origin is list:
            (item,) = get_args(base)
            value = [from_text(part, item) for part in split_queue(text)]
        else:
            value = text
    except (KeyError, ValueError, params.TypeMismatch) as error:
        raise params.TypeMismatch(params.describe(hint)) from error
    return params.coerce(value, hint)


def convert(value: Any, hint: Any) -> Any:
    """A value read from the blackboard, as a port of type ``hint`` reads it: text (such as
    SetBlackboard stores) is converted as BT.CPP converts it, anything else is checked.

    Raises:
        params.TypeMismatch: it does not fit.
        params.OutOfRange: it fits the type, not the hint's constraints.
    """
    if isinstance(value, str) and params.plain(hint) is not str:
        return from_text(value, hint)
    return params.coerce(value, hint)


class BlackboardVariables:
    """A py_trees blackboard client seen as the scripts' ``Variables``: BT.CPP names, looked up
    in the client's scope (see the module docstring).

    Names are registered on the client (write access) the first time they are used, so py_trees'
    introspection and the runner's clean-up see them.
    """

    def __init__(self, client: py_trees.blackboard.Client, scope: Scope = ROOT) -> None:
        self.client = client
        self.scope = scope

    def _key(self, name: str) -> str:
        self.scope.register(self.client, name, Access.WRITE)
        return name

    def get(self, name: str) -> Any:
        """The entry's value; KeyError when it holds none."""
        key = self._key(name)
        if not self.client.exists(key):
            raise KeyError(name)
        return self.client.get(key)

    def set(self, name: str, value: Any) -> None:
        """Write the entry."""
        self.client.set(self._key(name), value, overwrite=True)

    def contains(self, name: str) -> bool:
        """Whether the entry holds a value."""
        return self.client.exists(self._key(name))

    def unset(self, name: str) -> None:
        """Remove the entry (nothing happens when there is none)."""
        self.client.unset(self._key(name))


class HasBoard(Protocol):
    """A node with a blackboard (``base.Boarded``)."""

    @property
    def board(self) -> BlackboardVariables: ...


class Port(Generic[T]):
    """An input port of a built-in: a constant (checked when the tree loads) or a blackboard
    entry (a ``{key}``), read and converted each time the node asks, as BT.CPP's ``getInput``.

    Args:
        name: the port's name, for messages.
        hint: the type its values have.
        constant: the value, when the port is not a ``{key}``.
        key: the blackboard name of a ``{key}`` port, looked up in the node's scope.
        check: what a value must also satisfy, or None.
    """

    def __init__(self, name: str, hint: Any, constant: T | None = None, key: str | None = None,
                 check: params.Check | None = None) -> None:
        self.name = name
        self.hint = hint
        self.constant = constant
        self.key = key
        self.check = check

    def __repr__(self) -> str:
        shown = f"{{{self.key}}}" if self.key else repr(self.constant)
        return f"Port({self.name}={shown})"

    def value(self, node: HasBoard, default: T = _NONE) -> T:
        """The port's value now: the constant, or the entry converted to the port's type.

        Args:
            node: the node, whose blackboard a ``{key}`` port reads.
            default: returned when the entry holds nothing; without it, that is an error.

        Raises:
            RuntimeError: the entry holds nothing (and there is no default) or a value of
                another type.
        """
        if self.key is None:
            return self.constant  # type: ignore[return-value]
        board = node.board
        where = board.scope.key(self.key)
        if not board.contains(self.key):
            if default is not _NONE:
                return default
            raise RuntimeError(f"{board.client.name}: port '{self.name}' reads {where}, "
                               "which holds no value")
        held = board.get(self.key)
        try:
            value = convert(held, self.hint)
        except params.TypeMismatch as error:
            raise RuntimeError(f"{board.client.name}: port '{self.name}' needs {error}, "
                               f"{where} holds {held!r}") from error
        if self.check is not None and not self.check.test(value):
            raise RuntimeError(f"{board.client.name}: port '{self.name}' needs "
                               f"{self.check.words}, {where} holds {held!r}")
        return value
