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

**Constraints** are annotations: ``step: Annotated[float, above(0)]`` is a float that must be
finite and above 0. :func:`coerce` checks them (raising :class:`OutOfRange`), so a leaf declares
what it accepts once, in its signature, and the same check refuses a bad value written in a tree
file (at load, with the file and line) and one read from the blackboard by a ``{key}`` port (at
the tick). Every numeric check (:func:`above`, :func:`at_least`, :func:`between`) also refuses
NaN and the infinities; :data:`FINITE` alone only those, :data:`NONZERO` those and 0;
:data:`NON_EMPTY` an empty list.
"""

from __future__ import annotations

import enum
import functools
import inspect
import math
import types
import typing
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

from py_trees.ports_utils import convert_str_to_type

#: Constructor parameters the loader itself fills in; a tree file cannot set them.
RESERVED = frozenset({"self", "name", "behaviour_class_name"})


class TypeMismatch(ValueError):
    """A value does not fit an annotation; the message says what was expected."""


class OutOfRange(ValueError):
    """A value of the right type outside what the option accepts; the message says what does.

    Attributes:
        value: the value, in the option's type.
    """

    def __init__(self, words: str, value: Any) -> None:
        super().__init__(words)
        self.value = value


@dataclass(frozen=True)
class Check:
    """A constraint on a value (``Annotated`` metadata, or an option's): ``test`` says whether
    a value passes, ``words`` what passes ("above 0")."""

    test: Callable[[Any], bool]
    words: str

    def __call__(self, value: Any) -> Any:
        """Return ``value`` when it passes.

        Raises:
            OutOfRange: it does not.
        """
        if not self.test(value):
            raise OutOfRange(self.words, value)
        return value


def _finite(value: Any) -> bool:
    return not isinstance(value, float) or math.isfinite(value)


def above(low: float) -> Check:
    """A finite number above ``low``."""
    return Check(lambda v: _finite(v) and v > low, f"a finite number above {low:g}")


def at_least(low: float, words: str = "") -> Check:
    """A finite number at least ``low`` (``words`` replace the default description)."""
    return Check(lambda v: _finite(v) and v >= low, words or f"a finite number at least {low:g}")


def between(low: float, high: float, low_open: bool = False) -> Check:
    """A finite number from ``low`` (excluded with ``low_open``) to ``high`` (included)."""
    return Check(lambda v: _finite(v) and (v > low if low_open else v >= low) and v <= high,
                 f"a finite number {'above' if low_open else 'from'} {low:g} "
                 f"{'and at most' if low_open else 'to'} {high:g}")


FINITE = Check(_finite, "a finite number (not nan or inf)")
NONZERO = Check(lambda v: _finite(v) and v != 0, "a finite number other than 0")
NON_EMPTY = Check(lambda v: len(v) > 0, "a non-empty list")


def checks_of(hint: Any) -> tuple[Any, tuple[Check, ...]]:
    """An annotation without its constraints, and the constraints: ``Annotated[float, c]`` ->
    ``(float, (c,))``; any other hint -> ``(hint, ())``."""
    if typing.get_origin(hint) is Annotated:
        base, *extras = typing.get_args(hint)
        return base, tuple(e for e in extras if isinstance(e, Check))
    return hint, ()


def plain(hint: Any) -> Any:
    """An annotation without the constraints anywhere inside it (for py_trees' conversion)."""
    hint = checks_of(hint)[0]
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        return functools.reduce(lambda a, b: a | b, (plain(a) for a in args))
    if origin is list and args:
        return list[plain(args[0])]  # type: ignore[misc]
    return hint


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
        return typing.get_type_hints(func, include_extras=True)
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
    hint = checks_of(hint)[0]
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
    tuples for tuple annotations; enum members are given by name; Path accepts str. The
    constraints of an ``Annotated`` hint are checked after the type.

    Raises:
        TypeMismatch: the value does not fit; the message names what was expected.
        OutOfRange: it fits the type but not a constraint.
    """
    hint, checks = checks_of(hint)
    checked = _coerce(value, hint)
    for check in checks:
        check(checked)
    return checked


def _coerce(value: Any, hint: Any) -> Any:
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
        OutOfRange: it converts, outside the hint's constraints.
    """
    if plain(hint) is Any or plain(hint) is str:
        return coerce(text, hint)
    try:
        _, converted = convert_str_to_type(text, plain(hint))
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
