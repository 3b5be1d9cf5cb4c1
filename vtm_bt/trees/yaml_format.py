"""YAML tree files (docs/trees.md) -> :class:`~vtm_bt.trees.spec.TreeSpec`.

The text is read by :func:`vtm_bt.yaml_source.load`, so every mapping, key and list item keeps its
line (and repeated keys, anchors and aliases are refused there). The same reader accepts a plain
dict (the test harness' input), where places are key paths such as ``root.selector.children[1]``
instead of lines.

Every node's mapping may also hold BT.CPP's pre/post-condition scripts under their XML names
(``_skipIf: "door_open"``, ``_onSuccess: "tries += 1"``; see ``vtm_bt.trees.nodes.conditions``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from vtm_bt import yaml_source
from vtm_bt.errors import InputError, did_you_mean
from vtm_bt.trees import params
from vtm_bt.trees.nodes.conditions import CONDITIONS
from vtm_bt.trees.params import OutOfRange
from vtm_bt.trees.spec import (
    BUILTIN_KINDS,
    KINDS,
    LEAF,
    SUBTREE,
    Kind,
    NodeSpec,
    TreeSpec,
    count_words,
    fill_defaults,
    unsupported,
)

TOP_KEYS = ("name", "embodiment", "blackboard", "root")
NODE_HINT = "a node: a one-key mapping such as 'sequence: {children: [...]}' or 'LeafName: {...}'"


def parse_yaml_text(text: str, source: str, default_name: str = "tree") -> TreeSpec:
    """Read a YAML tree file's text.

    Args:
        text: the file's contents.
        source: the file name used in errors.
        default_name: the tree's name when the file has no ``name:``.

    Raises:
        InputError: bad YAML or a bad tree (see :func:`parse_document`).
    """
    doc = yaml_source.load(text, source)
    if doc is None:
        raise InputError(source, None, "a tree: a mapping with a 'root:' node")
    return parse_document(doc, source, default_name)


def _place(container: Any, key: Any, path: str) -> str:
    """Return ``"line N"`` for an item of a located container, else the key path."""
    line = yaml_source.line_of(container, key)
    return f"line {line}" if line is not None else path


def _own_place(value: Any, path: str) -> str:
    """Return ``"line N"`` where a located mapping or list starts, else the key path."""
    line = yaml_source.own_line(value)
    return f"line {line}" if line is not None else path


def parse_document(doc: Any, source: str, default_name: str = "tree") -> TreeSpec:
    """Read a tree document (a mapping with ``root:``) into a TreeSpec.

    Args:
        doc: the document, as read from YAML (with lines) or given as a plain dict.
        source: the file name (or ``<dict>``) used in errors.
        default_name: the tree's name when the document has no ``name:``.

    Raises:
        InputError: naming the file, the line (or key path) and what was expected.
    """
    if not isinstance(doc, Mapping):
        raise InputError(source, _own_place(doc, ""), "a tree: a mapping with a 'root:' node")
    for key in doc:
        if key not in TOP_KEYS:
            raise InputError(
                source, _place(doc, key, str(key)),
                f"a top-level key among {', '.join(TOP_KEYS)}, got '{key}'"
                + did_you_mean(str(key), TOP_KEYS),
            )
    if "root" not in doc:
        raise InputError(source, _own_place(doc, ""), "a 'root:' node")
    for key in ("name", "embodiment"):
        if key in doc and not isinstance(doc[key], str):
            raise InputError(source, _place(doc, key, key), f"a string for '{key}'")
    board = doc.get("blackboard") or {}
    if not isinstance(board, Mapping):
        raise InputError(source, _place(doc, "blackboard", "blackboard"),
                         "a mapping of '/ns/key': value for 'blackboard'")
    for key in board:
        if not (isinstance(key, str) and key.startswith("/")):
            raise InputError(source, _place(board, key, f"blackboard.{key}"),
                             f"an absolute blackboard key such as '/nav/path', got {key!r}")
    root = parse_node(doc["root"], source, _place(doc, "root", "root"), "root")
    return TreeSpec(
        name=doc.get("name", default_name),
        embodiment=doc.get("embodiment"),
        blackboard=dict(board),
        root=root,
        source=source,
        embodiment_where=_place(doc, "embodiment", "embodiment") if "embodiment" in doc else None,
    )


def parse_node(value: Any, source: str, where: str, path: str) -> NodeSpec:
    """Read one node (a one-key mapping) and its children.

    Args:
        value: the node as read.
        source: the file name used in errors.
        where: the node's place (used when the value carries no line).
        path: its key path, for dict input.

    Raises:
        InputError: not a one-key mapping, unknown options, bad option values, missing child.
    """
    if not isinstance(value, Mapping) or len(value) != 1:
        got = f"a mapping with {len(value)} keys" if isinstance(value, Mapping) else (
            params.type_name(value) + f" {value!r}")
        raise InputError(source, _own_place(value, where), f"{NODE_HINT}, got {got}")
    (key, body), = value.items()
    path = f"{path}.{key}"
    where = _place(value, key, path)
    if not isinstance(key, str):
        raise InputError(source, where, f"{NODE_HINT}, got key {key!r}")
    if key in KINDS:
        return _parse_parent(key, KINDS[key], body, source, where, path)
    if key == SUBTREE:
        return _parse_subtree(body, source, where, path)
    refused = unsupported(key)
    if refused:
        raise InputError(source, where, refused)
    return _parse_leaf(key, body, source, where, path)


def _body_mapping(kind: str, body: Any, source: str, where: str, expected: str) -> Mapping:
    if body is None:
        body = {}
    if not isinstance(body, Mapping):
        raise InputError(source, _own_place(body, where),
                         f"{expected} under '{kind}', got {params.type_name(body)}")
    return body


def _name(body: Mapping, source: str, path: str) -> str | None:
    name = body.get("name")
    if name is not None and not isinstance(name, str):
        raise InputError(source, _place(body, "name", f"{path}.name"),
                         f"a string for 'name', got {params.type_name(name)}")
    return name


def _check_conditions(body: Mapping, source: str, path: str) -> Mapping:
    """The node's mapping, its condition scripts checked to be text."""
    for key in CONDITIONS:
        if key in body and not isinstance(body[key], str):
            raise InputError(source, _place(body, key, f"{path}.{key}"), f"a script (a string) "
                             f"for '{key}', got {params.type_name(body[key])}")
    return body


def _parse_parent(key: str, kind: Kind, body: Any, source: str, where: str, path: str) -> NodeSpec:
    fewest, most = kind.children
    link = None if most == 0 else "child" if (fewest, most) == (1, 1) else "children"
    body = _body_mapping(key, body, source, where,
                         f"a mapping with '{link}:'" if link else "a mapping of options")
    given = kind.given("yaml")
    allowed = ("name", *([link] if link else []), *given)
    options: dict[str, Any] = {}
    places: dict[str, str] = {}
    for opt, val in body.items():
        place = _place(body, opt, f"{path}.{opt}")
        places[str(opt)] = place
        if opt in CONDITIONS:
            continue
        if opt not in allowed:
            raise InputError(source, place, f"an option of {key} among {', '.join(allowed)}, "
                             f"got '{opt}'" + did_you_mean(str(opt), (*allowed, *CONDITIONS)))
        if opt in given:
            options[opt] = check_option(key, opt, val, given[opt], source, place)
    fill_defaults(options, given, lambda opt: InputError(source, where, f"'{opt}:' for {key}"))
    children: tuple[NodeSpec, ...] = ()
    if link == "child":
        if "child" not in body:
            raise InputError(source, where, f"one 'child:' node under {key}")
        children = (parse_node(body["child"], source, _place(body, "child", where),
                               f"{path}.child"),)
    elif link == "children":
        items = body.get("children")
        if not (isinstance(items, list) and fewest <= len(items) <= (most or len(items))):
            place = _place(body, "children", f"{path}.children") if "children" in body else where
            got = f", got {len(items)}" if isinstance(items, list) and items else ""
            raise InputError(source, place, f"'children:' with a list of "
                             f"{count_words(kind.children, 'node')} under {key}{got}")
        children = tuple(
            parse_node(item, source, _place(items, i, where), f"{path}.children[{i}]")
            for i, item in enumerate(items)
        )
    return NodeSpec(kind=key, source=source, where=where, name=_name(body, source, path),
                    options=options, children=children, param_where=places,
                    ).with_conditions(_check_conditions(body, source, path))


def check_option(kind: str, opt: str, value: Any, spec: Any, source: str, place: str) -> Any:
    """Check one option value against its Opt; InputError (with nearest choice) if bad."""
    try:
        return spec.read(opt, value, text=False)
    except params.TypeMismatch as error:
        choices = getattr(spec.hint, "__args__", ()) if isinstance(value, str) else ()
        hint_text = did_you_mean(value, [c for c in choices if isinstance(c, str)])
        raise InputError(source, place, f"expected {error} for '{opt}' of {kind}, got "
                         f"{params.type_name(value)} {value!r}{hint_text}") from error
    except OutOfRange as error:
        raise InputError(source, place, f"'{opt}' of {kind} {error}, got {error.value!r}"
                         ) from error


def _parse_subtree(body: Any, source: str, where: str, path: str) -> NodeSpec:
    body = _body_mapping(SUBTREE, body, source, where, "a mapping with 'file:'")
    for opt in body:
        if opt not in ("file", "name", *CONDITIONS):
            raise InputError(source, _place(body, opt, f"{path}.{opt}"),
                             f"'file:' or 'name:' under subtree, got '{opt}'"
                             + did_you_mean(str(opt), ("file", "name", *CONDITIONS)))
    file = body.get("file")
    if not isinstance(file, str) or not file:
        raise InputError(source, _place(body, "file", where),
                         "'file:' with the path of another tree file under subtree")
    places = {str(k): _place(body, k, f"{path}.{k}") for k in body}
    return NodeSpec(kind=SUBTREE, source=source, where=where, name=_name(body, source, path),
                    options={"file": file}, param_where=places,
                    ).with_conditions(_check_conditions(body, source, path))


def _parse_leaf(key: str, body: Any, source: str, where: str, path: str) -> NodeSpec:
    if body is not None and not isinstance(body, Mapping):
        raise InputError(source, _own_place(body, where),
                         f"a mapping of parameters for leaf '{key}' (or a node kind of "
                         f"docs/trees.md), got {params.type_name(body)}"
                         + did_you_mean(key, BUILTIN_KINDS))
    body = body or {}
    values = {str(k): v for k, v in body.items() if k != "name" and k not in CONDITIONS}
    places = {str(k): _place(body, k, f"{path}.{k}") for k in body}
    return NodeSpec(kind=LEAF, source=source, where=where, name=_name(body, source, path),
                    leaf=key, params=values, param_where=places,
                    ).with_conditions(_check_conditions(body, source, path))
