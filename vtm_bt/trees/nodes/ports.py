"""Ports of the BT.CPP built-ins: BT.CPP's text conversions, blackboard names, and input ports.

**Blackboard names.** A BT.CPP blackboard name - a ``{key}`` in a port, a variable of a script,
the ``output_key`` of SetBlackboard, the ``key`` of UnsetBlackboard - is the py_trees key
``/name``: BT.CPP's one root blackboard is py_trees' root namespace, so ``{target}`` and the
script variable ``target`` are both ``/target``, and ``@target`` (BT.CPP's explicit root
blackboard) is ``/target`` too (vtm-bt inlines subtrees, so there is only the root). A name that
is already absolute stays as it is: ``{/nav/steps}`` reads vtm-bt's own ``/nav/steps``; a script
cannot name it (a script name cannot contain ``/``), a port can.

**An entry exists** when it holds a value (``py_trees.blackboard.Blackboard.storage``); a key that
clients registered but nobody wrote does not.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Generic, Protocol, TypeVar, get_args, get_origin

import py_trees
from py_trees.common import Access

from vtm_bt.trees import params

T = TypeVar("T")

_NONE: Any = object()  # Port.value without a default

#: BT.CPP's spellings of the booleans (``convertFromString<bool>``).
BOOL_WORDS = {"1": True, "true": True, "True": True, "TRUE": True,
              "0": False, "false": False, "False": False, "FALSE": False}


def board_key(name: str) -> str:
    """The py_trees key of a BT.CPP blackboard name: ``x`` and ``@x`` -> ``/x``; ``/a/b`` stays."""
    name = name.removeprefix("@")
    return name if name.startswith("/") else f"/{name}"


def reference(value: Any, port: str) -> str | None:
    """The key a ``{key}`` port value names (``{=}``: the port's own name), else None."""
    if isinstance(value, str) and len(value) > 2 and value[0] == "{" and value[-1] == "}":
        inner = value[1:-1]
        return board_key(port if inner == "=" else inner)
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
    """
    origin = get_origin(hint)
    try:
        if hint is bool:
            value: Any = BOOL_WORDS[text]
        elif hint is int:
            value = int(text)
        elif hint is float:
            value = float(text)
        elif origin is list:
            (item,) = get_args(hint)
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
    """
    if isinstance(value, str) and hint is not str:
        return from_text(value, hint)
    return params.coerce(value, hint)


class BlackboardVariables:
    """A py_trees blackboard client seen as the scripts' ``Variables`` (see the module docstring).

    Keys are registered on the client (write access) the first time they are used, so py_trees'
    introspection and the runner's clean-up see them.
    """

    def __init__(self, client: py_trees.blackboard.Client) -> None:
        self.client = client

    def _key(self, name: str) -> str:
        key = board_key(name)
        if not self.client.is_registered(key, Access.WRITE):
            self.client.register_key(key, Access.WRITE)
        return key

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
        key: the py_trees key of a ``{key}`` port.
        check: what a value must also satisfy, as (predicate, words), or None.
    """

    def __init__(self, name: str, hint: Any, constant: T | None = None, key: str | None = None,
                 check: tuple[Callable[[Any], bool], str] | None = None) -> None:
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
        if not board.contains(self.key):
            if default is not _NONE:
                return default
            raise RuntimeError(f"{board.client.name}: port '{self.name}' reads {self.key}, "
                               "which holds no value")
        held = board.get(self.key)
        try:
            value = convert(held, self.hint)
        except params.TypeMismatch as error:
            raise RuntimeError(f"{board.client.name}: port '{self.name}' needs {error}, "
                               f"{self.key} holds {held!r}") from error
        if self.check is not None and not self.check[0](value):
            raise RuntimeError(f"{board.client.name}: port '{self.name}' needs {self.check[1]}, "
                               f"{self.key} holds {held!r}")
        return value
