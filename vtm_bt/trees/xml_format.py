"""BehaviorTree.CPP v4 XML tree files (as Groot draws them) -> :class:`~vtm_bt.trees.spec.TreeSpec`.

Why not ``py_trees.parsers.behaviour_tree_xml``: that parser builds only ``PortsMixin`` leaves,
reads with ElementTree (no line numbers), knows py_trees' own tag names rather than BT.CPP's
(no ReactiveSequence, RetryUntilSuccessful, ForceSuccess, Timeout msec...) and raises plain
exceptions without the file, the line or a suggestion. It is used for what fits: leaf attribute
strings are converted with its ``convert_str_to_type`` (see ``params.from_text``) and
``PortsMixin`` leaves are wired with py_trees' ``setup_ports`` (see ``loader``).

Tags: every BT.CPP 4 built-in is a row of ``spec.KINDS`` (``spec.TAGS``: tag -> kind); its
attributes are BT.CPP's port names and are converted as BT.CPP converts port text
(``nodes.ports.from_text``); a ``{key}`` port reads the blackboard at every tick. ``<Action
ID="X">`` (also ``Condition``, ``Control``, ``Decorator``) is ``<X>``, as in BT.CPP. A tag that is
no built-in is a leaf: ``<LeafName param="value"/>``, its attributes parameters (converted to the
annotated types when built). ``WasEntryUpdated``, ``SkipUnlessUpdated`` and ``WaitValueUpdate``
are refused (``spec.UNSUPPORTED``).

Attributes, as BT.CPP's ``xml_parsing.cpp`` sorts them: ``name``; the pre/post conditions
(``_skipIf`` ...; ``nodes.conditions``), on any node, ``<SubTree>`` included; and names that
cannot be ports (not starting with a letter, or holding one of `` \t\n\r<>&"'/\\:*?|.``, such
as Groot's ``_uid``), which BT.CPP keeps aside and ignores, and so does vtm-bt - except one that
is a near miss of a condition name (``_skipif``), refused as the typo it surely is.

``<SubTree ID>`` inlines another ``BehaviorTree`` of the same file (cycles are errors naming the
chain); port remapping on SubTree is refused. ``<TreeNodesModel>`` (Groot's palette) is ignored.
vtm-bt extension: ``<root embodiment="nao">``.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass, field, replace
from typing import Any
from xml.parsers import expat

from vtm_bt.errors import InputError, did_you_mean
from vtm_bt.trees import params
from vtm_bt.trees.nodes.conditions import CONDITIONS
from vtm_bt.trees.spec import (
    ABSENT,
    KINDS,
    LEAF,
    REQUIRED,
    SUBTREE,
    TAGS,
    Arity,
    NodeSpec,
    Opt,
    OutOfRange,
    TreeSpec,
    count_words,
    unsupported,
)

#: BT.CPP's generic elements, ``<Action ID="Name" .../>`` for ``<Name .../>``.
GENERIC = ("Action", "Condition", "Control", "Decorator")
#: Characters BT.CPP forbids in port names (``findForbiddenChar``).
FORBIDDEN = frozenset(" \t\n\r<>&\"'/\\:*?|.")


@dataclass
class XmlNode:
    """An XML element with the line it starts on (ElementTree does not keep lines)."""

    tag: str
    attrib: dict[str, str]
    line: int
    children: list[XmlNode] = field(default_factory=list)


def read_elements(text: str, source: str) -> XmlNode:
    """Parse XML text into XmlNodes with line numbers.

    Raises:
        InputError: the text is not well-formed XML (with the line of the fault).
    """
    parser = expat.ParserCreate()
    stack: list[XmlNode] = [XmlNode("", {}, 0)]

    def start(tag: str, attrib: dict[str, str]) -> None:
        node = XmlNode(tag, attrib, parser.CurrentLineNumber)
        stack[-1].children.append(node)
        stack.append(node)

    def end(_tag: str) -> None:
        stack.pop()

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(text, True)
    except expat.ExpatError as error:
        raise InputError(source, f"line {error.lineno}",
                         f"well-formed XML ({expat.errors.messages[error.code]})") from error
    return stack[0].children[0]


def parse_xml_text(text: str, source: str) -> TreeSpec:
    """Read a BehaviorTree.CPP v4 XML file's text.

    Args:
        text: the file's contents.
        source: the file name used in errors.

    Raises:
        InputError: naming the file, the line and what was expected.
    """
    root = read_elements(text, source)
    if root.tag != "root":
        raise InputError(source, f"line {root.line}", f"a <root> element, got <{root.tag}>")
    version = root.attrib.get("BTCPP_format", "4")
    if version != "4":
        raise InputError(source, f"line {root.line}", f'BTCPP_format="4", got "{version}"')
    trees: dict[str, XmlNode] = {}
    for child in root.children:
        if child.tag == "TreeNodesModel":
            continue
        if child.tag != "BehaviorTree":
            raise InputError(source, f"line {child.line}",
                             f"<BehaviorTree ID=...> or <TreeNodesModel>, got <{child.tag}>")
        if "ID" not in child.attrib:
            raise InputError(source, f"line {child.line}", "an ID attribute on <BehaviorTree>")
        if len(child.children) != 1:
            raise InputError(source, f"line {child.line}", f"one root node in <BehaviorTree "
                             f"ID=\"{child.attrib['ID']}\">, got {len(child.children)}")
        trees[child.attrib["ID"]] = child
    if not trees:
        raise InputError(source, f"line {root.line}", "at least one <BehaviorTree ID=...>")
    main = root.attrib.get("main_tree_to_execute")
    if main is None:
        if len(trees) > 1:
            raise InputError(source, f"line {root.line}", "main_tree_to_execute naming one of "
                             + ", ".join(trees))
        main = next(iter(trees))
    if main not in trees:
        raise InputError(source, f"line {root.line}", "main_tree_to_execute naming a "
                         f"BehaviorTree ID, got '{main}'" + did_you_mean(main, list(trees)))
    spec = _convert(trees[main].children[0], trees, source, (main,))
    return TreeSpec(name=main, embodiment=root.attrib.get("embodiment"), blackboard={},
                    root=spec, source=source)


def _convert(elem: XmlNode, trees: dict[str, XmlNode], source: str,
             chain: tuple[str, ...]) -> NodeSpec:
    where = f"line {elem.line}"
    attrib = dict(elem.attrib)
    tag = elem.tag
    if tag in GENERIC:
        if "ID" not in attrib:
            raise InputError(source, where, f"an ID attribute naming the node on <{tag}>")
        tag = attrib.pop("ID")
    if tag == "SubTree":
        return _subtree(elem, attrib, trees, source, chain)
    refused = unsupported(tag)
    if refused:
        raise InputError(source, where, refused)
    conditions = _take_conditions(attrib, source, where)
    if tag not in TAGS:
        return _leaf(elem, tag, attrib, conditions, source)
    kind_name, fixed = TAGS[tag]
    kind = KINDS[kind_name]
    given = kind.given("xml", tag)
    options: dict[str, Any] = dict(fixed)
    for attr, text in attrib.items():
        if attr == "name":
            continue
        if attr not in given:
            allowed = ("name", *given)
            raise InputError(source, where, f"an attribute of <{tag}> among "
                             f"{', '.join(allowed)}, got '{attr}'"
                             + did_you_mean(attr, (*allowed, *CONDITIONS)))
        options[attr] = _option(tag, attr, text, given[attr], source, where)
    for opt, spec in given.items():
        if opt in options or spec.default is ABSENT:
            continue
        if spec.default is REQUIRED:
            raise InputError(source, where, f"a {opt} attribute on <{tag}>")
        options[opt] = spec.default
    _check_children(elem, tag, kind.children, source)
    children = tuple(_convert(c, trees, source, chain) for c in elem.children)
    return NodeSpec(kind=kind_name, source=source, where=where, name=attrib.get("name", tag),
                    options=options, children=children, tag=tag).with_conditions(conditions)


def _is_port_name(attr: str) -> bool:
    """BT.CPP's ``IsAllowedPortName`` (less its reserved names): a letter first, no forbidden
    character."""
    return attr[:1].isalpha() and not FORBIDDEN.intersection(attr)


def _take_conditions(attrib: dict[str, str], source: str, where: str) -> dict[str, str]:
    """Remove the condition scripts and the attributes BT.CPP ignores; return the scripts."""
    conditions = {}
    for attr in list(attrib):
        if attr in CONDITIONS:
            conditions[attr] = attrib.pop(attr)
        elif attr not in ("name", "ID") and not _is_port_name(attr):
            typo = did_you_mean(attr, CONDITIONS)
            if typo:
                raise InputError(source, where, f"a condition attribute among "
                                 f"{', '.join(CONDITIONS)}, got '{attr}'{typo}")
            del attrib[attr]
    return conditions


def _xml_words(hint: Any) -> str:
    """What an attribute of a type must hold, in XML's words."""
    words = {int: "an integer", float: "a number", bool: "true or false", str: "text"}
    if hint in words:
        return words[hint]
    if typing.get_origin(hint) is typing.Literal:
        return "one of " + ", ".join(typing.get_args(hint))
    if typing.get_origin(hint) is list:
        (item,) = typing.get_args(hint)
        plural = {int: "integers", float: "numbers", bool: "booleans", str: "texts"}
        return f"a ';'-separated list of {plural.get(item, params.describe(item))}"
    return params.describe(hint)


def _option(tag: str, attr: str, text: str, spec: Opt, source: str, where: str) -> Any:
    try:
        return spec.read(attr, text, text=True)
    except params.TypeMismatch as error:
        expected = str(error) if spec.role in ("output", "script") else _xml_words(spec.hint)
        raise InputError(source, where, f"{expected} for '{attr}' of <{tag}>, "
                         f"got {text!r}") from error
    except OutOfRange as error:
        raise InputError(source, where, f"'{attr}' of <{tag}> {error}, got {text!r}") from error


def _check_children(elem: XmlNode, tag: str, arity: Arity, source: str) -> None:
    fewest, most = arity
    count = len(elem.children)
    if not fewest <= count <= (count if most is None else most):
        raise InputError(source, f"line {elem.line}",
                         f"{count_words(arity, 'child node')} in <{tag}>, got {count}")


def _subtree(elem: XmlNode, attrib: dict[str, str], trees: dict[str, XmlNode], source: str,
             chain: tuple[str, ...]) -> NodeSpec:
    where = f"line {elem.line}"
    tree_id = attrib.get("ID")
    if tree_id is None:
        raise InputError(source, where, "an ID attribute on <SubTree>")
    extra = [a for a in attrib if a not in ("ID", "name", *CONDITIONS)
             and (_is_port_name(a) or a == "_autoremap")]
    if extra:
        raise InputError(source, where, "only ID, name and condition attributes on <SubTree> "
                         f"(port remapping is not supported), got '{extra[0]}'")
    conditions = _take_conditions(attrib, source, where)
    if tree_id not in trees:
        raise InputError(source, where, "a BehaviorTree ID for <SubTree>, got "
                         f"'{tree_id}'" + did_you_mean(tree_id, list(trees)))
    if tree_id in chain:
        raise InputError(source, where, "subtrees without a cycle, got "
                         + " -> ".join((*chain, tree_id)))
    inlined = _convert(trees[tree_id].children[0], trees, source, (*chain, tree_id))
    here = NodeSpec(kind=SUBTREE, source=source, where=where, tag="SubTree")
    inlined = replace(inlined, conditions=(
        *inlined.conditions, *here.with_conditions(conditions).conditions))
    return replace(inlined, name=attrib["name"]) if "name" in attrib else inlined


def _leaf(elem: XmlNode, leaf: str, attrib: dict[str, str], conditions: dict[str, str],
          source: str) -> NodeSpec:
    where = f"line {elem.line}"
    if elem.children:
        raise InputError(source, where, f"no child nodes in leaf <{leaf}> (or a BT.CPP "
                         "control node or decorator)" + did_you_mean(leaf, TAGS))
    name = attrib.pop("name", None)
    return NodeSpec(kind=LEAF, source=source, where=where, name=name, leaf=leaf, params=attrib,
                    params_are_text=True, tag=leaf).with_conditions(conditions)
