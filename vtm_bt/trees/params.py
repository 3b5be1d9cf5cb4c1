"""Leaf and node parameters: which ones a factory accepts, and values checked against their types.

The loader checks every parameter a tree file gives a leaf *before* constructing it, so a typo
or a wrong type is reported with the file and line instead of a traceback from ``__init__``.
What a leaf accepts is read from ``inspect.signature`` (of the class ``__init__``, walking the
MRO through ``**kwargs`` forwarding, or of a ``functools.partial``); types come from
``typing.get_type_hints`` so string annotations (``from __future__ import annotations``) work.

Attribute strings from XML files are first converted with py_trees'
``ports_utils.convert_str_to_type`` (bool words, numbers, ``;``/``,`` separated lists, enums,
Optional) - the same conversion py_trees' own XML parser and typed ports use - and then checked
like YAML values.
"""

from __future__ import annotations

import enum
import functools
import importlib
import inspect
import types
import typing
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import py_trees
from py_trees.ports_utils import convert_str_to_type

from vtm_bt.errors import did_you_mean

#: Constructor parameters the loader itself fills in; a tree file cannot set them.
RESERVED = frozenset({"self", "name", "behaviour_class_name"})


class TypeMismatch(ValueError):
    """A value does not fit an annotation; the message says what was expected."""


@dataclass(frozen=True)
class Accepted:
    """What a leaf factory accepts.

    Attributes:
        hints: parameter name -> type annotation (``Any`` where there is none).
        required: parameters without a default (``name`` excluded).
        open_kwargs: True when the factory swallows any keyword (``**kwargs`` all the way down).
    """

    hints: dict[str, Any]
    required: frozenset[str]
    open_kwargs: bool


def behaviour_class(factory: Callable[..., Any]) -> type | None:
    """Return the class a factory builds (a class, or a partial of one), else None."""
    while isinstance(factory, functools.partial):
        factory = factory.func
    return factory if inspect.isclass(factory) else None


def _hints_of(func: Callable[..., Any]) -> dict[str, Any]:
    try:
        return typing.get_type_hints(func)
    except Exception:  # unresolvable forward references: check nothing rather than guess
        return {}


def accepted_parameters(factory: Callable[..., Any]) -> Accepted:
    """Read the keyword parameters, their types and the required ones from a leaf factory.

    Args:
        factory: a Behaviour subclass or a ``functools.partial`` of one (or any callable).

    Returns:
        The accepted parameters; partial keywords count as given (not required).
    """
    bound: dict[str, Any] = {}
    inner = factory
    while isinstance(inner, functools.partial):
        bound = {**inner.keywords, **bound}
        inner = inner.func
    funcs = [klass.__init__ for klass in inner.__mro__] if inspect.isclass(inner) else [inner]
    hints: dict[str, Any] = {}
    required: set[str] = set()
    open_kwargs = True
    for func in funcs:
        if func is object.__init__:
            break
        try:
            signature = inspect.signature(func)
        except (TypeError, ValueError):
            break
        func_hints = _hints_of(func)
        has_var_kw = False
        for pname, param in signature.parameters.items():
            if param.kind is param.VAR_KEYWORD:
                has_var_kw = True
            elif param.kind is not param.VAR_POSITIONAL and pname not in RESERVED | hints.keys():
                hints[pname] = func_hints.get(pname, Any)
                if param.default is param.empty and pname not in bound:
                    required.add(pname)
        if not has_var_kw:
            open_kwargs = False
            break
    return Accepted(hints=hints, required=frozenset(required), open_kwargs=open_kwargs)


def describe(hint: Any) -> str:
    """Return a type annotation in words: ``float``, ``list of float``, ``int or None``."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is Any:
        return "any value"
    if hint is type(None):
        return "None"
    if origin in (typing.Union, types.UnionType):
        return " or ".join(describe(a) for a in args)
    if origin is typing.Literal:
        return "one of " + ", ".join(repr(a) for a in args)
    if origin in (list, tuple, Sequence, set, frozenset):
        if origin is tuple and args and args[-1] is not Ellipsis:
            return f"a list of {len(args)} (" + ", ".join(describe(a) for a in args) + ")"
        return f"a list of {describe(args[0]) if args else 'values'}"
    if origin in (dict, Mapping):
        return "a mapping"
    if inspect.isclass(hint) and issubclass(hint, enum.Enum):
        return "one of " + ", ".join(repr(m.name.lower()) for m in hint)
    return getattr(hint, "__name__", str(hint))


def coerce(value: Any, hint: Any) -> Any:
    """Check a value (as YAML gives it) against a type annotation and return it in that type.

    float accepts int (returned as float); bool does not accept int, nor int bool; lists become
    tuples for tuple annotations; enum members are given by name; Path accepts str.

    Raises:
        TypeMismatch: the value does not fit; the message names what was expected.
    """
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    expected = describe(hint)
    if hint is Any or hint is object:
        return value
    if origin in (typing.Union, types.UnionType):
        for arg in args:
            try:
                return coerce(value, arg)
            except TypeMismatch:
                continue
        raise TypeMismatch(expected)
    if origin is typing.Literal:
        if value in args:
            return value
        raise TypeMismatch(expected)
    if origin in (list, tuple, Sequence, set, frozenset) or hint in (list, tuple):
        if not isinstance(value, list | tuple):
            raise TypeMismatch(expected)
        fixed = origin is tuple and args and args[-1] is not Ellipsis
        if fixed and len(args) != len(value):
            raise TypeMismatch(expected)
        try:
            if fixed:
                return tuple(coerce(v, a) for v, a in zip(value, args, strict=True))
            items = [coerce(v, args[0]) for v in value] if args else list(value)
        except TypeMismatch as error:
            raise TypeMismatch(expected) from error
        return tuple(items) if (origin or hint) is tuple else items
    if origin in (dict, Mapping) or hint is dict:
        if not isinstance(value, Mapping):
            raise TypeMismatch(expected)
        return dict(value)
    if hint is type(None):
        if value is None:
            return None
        raise TypeMismatch(expected)
    if hint is bool:
        if isinstance(value, bool):
            return value
        raise TypeMismatch(expected)
    if hint in (int, float):
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise TypeMismatch(expected)
        if hint is int and isinstance(value, float):
            raise TypeMismatch(expected)
        return hint(value)
    if inspect.isclass(hint) and issubclass(hint, enum.Enum):
        if isinstance(value, hint):
            return value
        members = {m.name.lower(): m for m in hint}
        if isinstance(value, str) and value.lower() in members:
            return members[value.lower()]
        raise TypeMismatch(expected)
    if hint is Path and isinstance(value, str):
        return Path(value)
    if inspect.isclass(hint) and isinstance(value, hint):
        return value
    if not inspect.isclass(hint):  # a typing construct this checker does not know: trust it
        return value
    raise TypeMismatch(expected)


def from_text(text: str, hint: Any) -> Any:
    """Convert an XML attribute string to an annotated type, then check it with :func:`coerce`.

    Raises:
        TypeMismatch: the text does not convert.
    """
    if hint is Any or hint is str:
        return text
    try:
        _, converted = convert_str_to_type(text, hint)
    except (ValueError, TypeError):
        converted = text
    return coerce(converted, hint)


def type_name(value: Any) -> str:
    """Return the file-level type of a value: str, int, float, bool, list, mapping, null."""
    if value is None:
        return "null"
    if isinstance(value, Mapping):
        return "mapping"
    return type(value).__name__


def import_behaviour(dotted: str) -> type[py_trees.behaviour.Behaviour]:
    """Import ``package.module.Class`` and check that it is a py_trees Behaviour subclass.

    Raises:
        TypeMismatch: the path is malformed, cannot be imported, or is not a Behaviour.
    """
    module_name, _, class_name = dotted.rpartition(".")
    if not module_name:
        raise TypeMismatch(f"a dotted path 'package.module.Class' for 'class', got {dotted!r}")
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise TypeMismatch(
            f"an importable module for 'class', cannot import '{module_name}' ({error})"
        ) from error
    if not hasattr(module, class_name):
        public = [n for n in dir(module) if not n.startswith("_")]
        raise TypeMismatch(
            f"a class for 'class', module '{module_name}' has no '{class_name}'"
            + did_you_mean(class_name, public)
        )
    found = getattr(module, class_name)
    if not (inspect.isclass(found) and issubclass(found, py_trees.behaviour.Behaviour)):
        raise TypeMismatch(f"a py_trees Behaviour subclass for 'class', got '{dotted}'")
    return found
