"""YAML text -> plain Python values whose mappings and lists remember their lines.

Both YAML readers of vtm-bt (world files, tree files) start here, so they report places the
same way. :func:`load` composes the text with PyYAML's safe loader and turns it into
:class:`LocatedDict` / :class:`LocatedList` containers (a ``dict`` and a ``list`` that know their
own line and the line of each key or item) holding str, int, float, bool and None scalars.
Plain scalars are read by YAML 1.2's core schema, not PyYAML's YAML 1.1: ``010`` is ten (not
eight), ``1e-3`` a number, and ``yes``, ``on``, ``1:30``, ``1_000`` and dates stay text (a
number or a yes/no field then says it got text). Lines are 1-based.

What the reader refuses, each as one :class:`~vtm_bt.errors.InputError` naming the line:

* a YAML syntax error ("valid YAML (...)");
* anchors (``&name``) and aliases (``*name``): a tiny file of nested aliases ("billion laughs")
  would otherwise expand into an enormous document; refused while composing, before any
  expansion;
* merge keys (``<<``), useful only with aliases;
* a key repeated in one mapping (PyYAML would silently keep the last one), as
  :class:`RepeatedKeyError`, which also carries the key path for callers that show it;
* a mapping or a list used as a key.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from vtm_bt.errors import InputError

NO_ALIASES = "anchors (&name) and aliases (*name) are not allowed in vtm-bt files"


class LocatedDict(dict):
    """A mapping read from YAML that remembers its own line and the line of each key.

    Attributes:
        line: the line the mapping starts on (its first key for a block mapping, the ``{``
            of a flow mapping).
        key_lines: key -> the line of that key.
        value_lines: key -> the line its value starts on (the key's line but for a block
            mapping or list, or a value written on the line after its key).
    """

    def __init__(self, *args: Any, line: int = 0, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.line = line
        self.key_lines: dict[Any, int] = {}
        self.value_lines: dict[Any, int] = {}

    def line_of(self, key: Any) -> int | None:
        """The line of ``key``, or None when it is not a key read from YAML."""
        return self.key_lines.get(key)


class LocatedList(list):
    """A list read from YAML that remembers its own line and the line of each item.

    Attributes:
        line: the line the list starts on (its first ``-`` or its ``[``).
        item_lines: the line each item starts on, index by index.
    """

    def __init__(self, *args: Any, line: int = 0) -> None:
        super().__init__(*args)
        self.line = line
        self.item_lines: list[int] = []

    def line_of(self, index: int) -> int | None:
        """The line of item ``index``, or None when there is no such item read from YAML."""
        if isinstance(index, int) and -len(self.item_lines) <= index < len(self.item_lines):
            return self.item_lines[index]
        return None


#: Either located container (usable with ``isinstance``).
Located = LocatedDict | LocatedList


def own_line(value: Any) -> int | None:
    """The line a located mapping or list starts on; None for anything else (scalars)."""
    return value.line if isinstance(value, Located) else None


def line_of(container: Any, key: Any) -> int | None:
    """The line of a key (or of an item, by index) of a located mapping (or list); None when
    ``container`` is not located or ``key`` not read from YAML."""
    return container.line_of(key) if isinstance(container, Located) else None


def value_line(container: Any, key: Any) -> int | None:
    """The line ``container[key]`` starts on (for a list the item's line, for a mapping the
    value's, which is not always its key's); None when ``container`` is not located."""
    if isinstance(container, LocatedDict):
        return container.value_lines.get(key)
    return line_of(container, key)


class RepeatedKeyError(InputError):
    """A key given twice in one mapping.

    Attributes:
        key: the repeated key.
        line: the line of the repetition.
        first_line: the line of its first occurrence.
        path: the key path of the repetition, such as ``landmarks[1].name``.
    """

    def __init__(self, source: str | Path, key: Any, line: int, first_line: int,
                 path: str) -> None:
        super().__init__(source, f"line {line}",
                         f"each key once, '{key}' is repeated (first on line {first_line})")
        self.key, self.line, self.first_line, self.path = key, line, first_line, path


def load(text: str, source: str | Path) -> Any:
    """Read YAML text into located containers and plain scalars.

    Args:
        text: the YAML text (one document).
        source: the file it came from, named in errors.

    Returns:
        The document: a :class:`LocatedDict`, a :class:`LocatedList` or a scalar; None for an
        empty document.

    Raises:
        InputError: on a syntax error, an anchor, alias or merge key, a repeated key (as
            :class:`RepeatedKeyError`), a mapping or list as a key, or a scalar that does not
            fit its explicit tag (``!!int abc``); each naming the line where it can.
    """
    loader = None
    try:
        loader = _Loader(text, source)
        node = loader.get_single_node()
        return None if node is None else _Builder(loader, source).value(node, "")
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        where = f"line {mark.line + 1}" if mark is not None else None
        raise InputError(source, where, f"valid YAML ({_described(error)})") from None
    except yaml.reader.ReaderError as error:  # a character YAML does not allow, or bad bytes
        where = f"line {text.count(chr(10), 0, error.position) + 1}" \
            if isinstance(text, str) else None
        what = f"#x{error.character:04x}" if isinstance(error.character, int) \
            else repr(error.character)
        raise InputError(source, where, f"valid YAML (unacceptable character {what}: "
                                        f"{error.reason})") from None
    except yaml.YAMLError as error:
        raise InputError(source, None, f"valid YAML ({_one_line(error)})") from None
    except RecursionError:
        raise InputError(source, None, "YAML nested less deeply (mappings and lists inside "
                                       "each other, hundreds of levels deep)") from None
    finally:
        if loader is not None:
            loader.dispose()


def _described(error: yaml.MarkedYAMLError) -> str:
    """PyYAML's problem and context in one phrase, the context's line included."""
    context_line = f" from line {error.context_mark.line + 1}" if error.context_mark else ""
    if not error.problem:
        return error.context or _one_line(error)
    if not error.context:
        return error.problem
    if error.context.startswith("while "):  # "expected ..., while parsing a flow sequence"
        return f"{error.problem}, {error.context}{context_line}"
    return f"{error.context}{context_line}, {error.problem}"  # "expected one document ..."


def _one_line(error: Exception) -> str:
    return " ".join(str(error).split())


_CORE = "tag:yaml.org,2002:"
#: YAML 1.2's core schema for the plain scalars PyYAML would read as YAML 1.1 (where ``010`` is
#: eight, ``1:30`` ninety, ``yes`` true and ``1e-3`` a string); anything else stays a string.
_CORE_SCALARS = (
    ("null", re.compile(r"^(?:~|null|Null|NULL|)$"), "~nN"),
    ("bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), "tTfF"),
    ("int", re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$"), "-+0123456789"),
    ("float", re.compile(r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
                         r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"), "-+.0123456789"),
)


def _core_int(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> int:
    """A core-schema integer: decimal (leading zeros allowed: ``010`` is ten), ``0o`` octal,
    ``0x`` hexadecimal."""
    text = loader.construct_scalar(node)
    if text[:2] in ("0o", "0x"):
        return int(text[2:], 8 if text[1] == "o" else 16)
    return int(text)


def _core_float(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> float:
    """A core-schema float: ``1.5``, ``.5``, ``1e-3``, ``.inf``, ``-.inf``, ``.nan``."""
    text = loader.construct_scalar(node).lower()
    return float(text.replace(".inf", "inf").replace(".nan", "nan"))


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader reading plain scalars by YAML 1.2's core schema (``_CORE_SCALARS``),
    refusing anchors and aliases while it composes."""

    yaml_implicit_resolvers = {
        first: [(tag, regexp) for tag, regexp in resolvers
                if tag not in {_CORE + kind for kind in ("null", "bool", "int", "float",
                                                         "timestamp")}]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
    yaml_constructors = {**yaml.SafeLoader.yaml_constructors,
                         _CORE + "int": _core_int, _CORE + "float": _core_float}

    def __init__(self, text: str, source: str | Path) -> None:
        super().__init__(text)
        self.source = source

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node:
        event = self.peek_event()
        line = event.start_mark.line + 1
        if isinstance(event, yaml.AliasEvent):
            raise InputError(self.source, f"line {line}",
                             f"a value instead of an alias (*{event.anchor}); {NO_ALIASES}")
        if getattr(event, "anchor", None) is not None:
            raise InputError(self.source, f"line {line}",
                             f"a value without an anchor (&{event.anchor}); {NO_ALIASES}")
        return super().compose_node(parent, index)


for _kind, _regexp, _first in _CORE_SCALARS:
    _Loader.add_implicit_resolver(_CORE + _kind, _regexp,
                                  [*_first, ""] if _kind == "null" else list(_first))


class _Builder:
    """Turns composed nodes into located containers; scalars by the safe constructor."""

    def __init__(self, constructor: yaml.constructor.SafeConstructor,
                 source: str | Path) -> None:
        self.constructor = constructor
        self.source = source

    def value(self, node: yaml.Node, path: str) -> Any:
        line = node.start_mark.line + 1
        if isinstance(node, yaml.MappingNode):
            mapping = LocatedDict(line=line)
            for key_node, value_node in node.value:
                key_line = key_node.start_mark.line + 1
                if not isinstance(key_node, yaml.ScalarNode):
                    raise InputError(self.source, f"line {key_line}",
                                     "a plain key (text or a number), not a mapping or a list")
                if key_node.tag == "tag:yaml.org,2002:merge":
                    raise InputError(self.source, f"line {key_line}",
                                     "a plain key instead of the merge key <<; merge keys, "
                                     + NO_ALIASES)
                key = self.scalar(key_node)
                key_path = f"{path}.{key}" if path else str(key)
                if key in mapping:
                    raise RepeatedKeyError(self.source, key, key_line, mapping.key_lines[key],
                                           key_path)
                mapping.key_lines[key] = key_line
                mapping.value_lines[key] = value_node.start_mark.line + 1
                mapping[key] = self.value(value_node, key_path)
            return mapping
        if isinstance(node, yaml.SequenceNode):
            items = LocatedList(line=line)
            for i, item in enumerate(node.value):
                items.item_lines.append(item.start_mark.line + 1)
                items.append(self.value(item, f"{path}[{i}]"))
            return items
        return self.scalar(node)

    def scalar(self, node: yaml.Node) -> Any:
        try:
            return self.constructor.construct_object(node)
        except (ValueError, TypeError, AttributeError):  # e.g. int("abc") for "!!int abc"
            tag = node.tag.replace("tag:yaml.org,2002:", "!!")
            raise InputError(self.source, f"line {node.start_mark.line + 1}",
                             f"a value that fits its tag {tag} (got {node.value!r})") from None
