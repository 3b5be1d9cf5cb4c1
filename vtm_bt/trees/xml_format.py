"""BehaviorTree.CPP v4 XML tree files (as Groot draws them) -> :class:`~vtm_bt.trees.spec.TreeSpec`.

Why not ``py_trees.parsers.behaviour_tree_xml``: that parser builds only ``PortsMixin`` leaves,
reads with ElementTree (no line numbers), knows py_trees' own tag names rather than BT.CPP's
(no ReactiveSequence, RetryUntilSuccessful, ForceSuccess, Timeout msec...) and raises plain
exceptions without the file, the line or a suggestion. It is used for what fits: leaf attribute
strings are converted with its ``convert_str_to_type`` (see ``params.from_text``) and
``PortsMixin`` leaves are wired with py_trees' ``setup_ports`` (see ``loader``).

**The document**, as BT.CPP 4.10's ``XMLParser`` reads it: ``<root>`` holds ``<include
path="..."/>`` (another XML file, its path relative to the including file; includes may nest, a
cycle is refused naming the chain; ``ros_pkg`` is refused), any number of ``<BehaviorTree
ID="...">`` (a lone one may go without ID) and a ``<TreeNodesModel>`` (Groot's palette: ignored,
but for its ``<SubTree>`` models, whose ports give a SubTree its default remappings). The tree
built is the one ``tree_id`` names (the ``--tree-id`` option), else ``main_tree_to_execute``,
else the file's only BehaviorTree. A missing ``BTCPP_format`` is warned about, as BT.CPP does;
BT.CPP 4 does not check the value, and neither does vtm-bt, but a file that says it is format
3 is warned about too: BT.CPP 3's SubTree ports meant something else. vtm-bt extensions, which
BT.CPP ignores: ``<root embodiment="nao">`` and ``<Blackboard><Entry key="/ns/key"
value="..."/></Blackboard>`` (the YAML dialect's ``blackboard:``, each value YAML flow text).

**Tags**: every BT.CPP 4 built-in is a row of ``spec.KINDS`` (``spec.TAGS``: tag -> kind); its
attributes are BT.CPP's port names and are converted as BT.CPP converts port text
(``nodes.ports.from_text``); a ``{key}`` port reads the blackboard at every tick. ``<Action
ID="X">`` (also ``Condition``, ``Control``, ``Decorator``) is ``<X>``, as in BT.CPP. A tag that is
no built-in is a leaf: ``<LeafName param="value"/>``, its attributes parameters (converted to the
annotated types when built); ``_class="pkg.mod.Class"`` picks a registered class (BT.CPP would
refuse ``class=`` as a port the leaf does not declare). ``WasEntryUpdated``,
``SkipUnlessUpdated`` and ``WaitValueUpdate`` are refused (``spec.UNSUPPORTED``), and so are
BT.CPP 3's names (``SequenceStar``...), naming BT.CPP 4's.

**Attributes**, as BT.CPP's ``xml_parsing.cpp`` sorts them: ``name``; the pre/post conditions
(``_skipIf`` ...; ``nodes.conditions``), on any node, ``<SubTree>`` included; and names that
cannot be ports (not starting with a letter, or holding one of `` \\t\\n\\r<>&"'/\\\\:*?|.``, such
as Groot's ``_uid``), which BT.CPP keeps aside and ignores, and so does vtm-bt - except one that
is a near miss of a condition name (``_skipif``), refused as the typo it surely is.

**``<SubTree ID="X">``** is a node of its own (``nodes.decorators.SubTree``) over tree X, whose
blackboard is a scope of its own (``nodes.ports.Scope``): its port attributes remap (``target=
"{goal}"``, ``target="{=}"``) or set (``target="3"``) the subtree's entries, ``_autoremap="true"``
shares every entry whose name does not start with ``_``. Each SubTree element reads its tree
afresh; a SubTree that reaches its own tree again is a cycle, refused naming the chain.
"""

from __future__ import annotations

import typing
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.parsers import expat

from vtm_bt import yaml_source
from vtm_bt.errors import InputError, did_you_mean
from vtm_bt.trees import params
from vtm_bt.trees.nodes.conditions import CONDITIONS
from vtm_bt.trees.nodes.ports import BOOL_WORDS
from vtm_bt.trees.params import OutOfRange
from vtm_bt.trees.spec import (
    KINDS,
    LEAF,
    SCOPED_SUBTREE,
    TAGS,
    Arity,
    NodeSpec,
    Opt,
    TreeSpec,
    count_words,
    fill_defaults,
    unsupported,
)

#: BT.CPP's generic elements, ``<Action ID="Name" .../>`` for ``<Name .../>``.
GENERIC = ("Action", "Condition", "Control", "Decorator")
#: Characters BT.CPP forbids in port names (``findForbiddenChar``).
FORBIDDEN = frozenset(" \t\n\r<>&\"'/\\:*?|.")
#: The attribute that names the YAML kind a BT.CPP built-in stands in for (``export``).
KIND_MARK = "_kind"
#: The elements <root> may hold.
ROOT_CHILDREN = ("BehaviorTree", "include", "TreeNodesModel", "Blackboard")


class FormatWarning(UserWarning):
    """A BT.CPP XML file that loads, about which BT.CPP also warns (or should)."""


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


@dataclass
class _Tree:
    """A ``<BehaviorTree>`` of the document (or of a file it includes)."""

    element: XmlNode
    source: str


@dataclass
class _Document:
    """What the file and its includes define: trees by ID, SubTree models, blackboard values."""

    trees: dict[str, _Tree] = field(default_factory=dict)
    models: dict[str, dict[str, str | None]] = field(default_factory=dict)
    blackboard: dict[str, Any] = field(default_factory=dict)

    def read(self, root: XmlNode, source: str, file: Path | None, base_dir: Path,
             chain: tuple[Path, ...]) -> list[str]:
        """Take in one file's <root> (its includes first, as BT.CPP); return its tree IDs."""
        where = f"line {root.line}"
        if root.tag != "root":
            raise InputError(source, f"line {root.line}", f"a <root> element, got <{root.tag}>")
        version = root.attrib.get("BTCPP_format")
        if version is None:
            warnings.warn(f"{source}:{where}: <root> has no BTCPP_format attribute; read as "
                          'BT.CPP 4 reads it, as format 4 (write BTCPP_format="4")',
                          FormatWarning, stacklevel=2)
        elif version != "4":
            warnings.warn(f'{source}:{where}: BTCPP_format="{version}", read as format 4, as '
                          "BT.CPP 4 reads it (a BT.CPP 3 SubTree's attributes remapped "
                          "entries; in format 4 only a {key} does: convert the file with "
                          "BT.CPP's convert_v3_to_v4.py)", FormatWarning, stacklevel=2)
        chain = (*chain, file) if file is not None else chain
        for child in root.children:
            if child.tag not in ROOT_CHILDREN:
                raise InputError(source, f"line {child.line}", "an element of <root> among "
                                 f"{', '.join(f'<{t}>' for t in ROOT_CHILDREN)}, got "
                                 f"<{child.tag}>" + did_you_mean(child.tag, ROOT_CHILDREN))
            if child.tag == "include":
                self._include(child, source, base_dir, chain)
        trees = [child for child in root.children if child.tag == "BehaviorTree"]
        ids = [self._tree(child, source, lone=len(trees) == 1) for child in trees]
        for child in root.children:
            if child.tag == "TreeNodesModel":
                self._models(child, source)
            elif child.tag == "Blackboard":
                self._blackboard(child, source)
        return ids

    def _include(self, elem: XmlNode, source: str, base_dir: Path,
                 chain: tuple[Path, ...]) -> None:
        where = f"line {elem.line}"
        if "ros_pkg" in elem.attrib:
            raise InputError(source, where, "an <include> without ros_pkg (vtm-bt knows no ROS "
                             "packages: give the path relative to this file)")
        if "path" not in elem.attrib:
            raise InputError(source, where, "a path attribute on <include>")
        shown = base_dir / elem.attrib["path"]
        target = shown.resolve()
        if target in chain:
            names = " -> ".join(p.name for p in (*chain, target))
            raise InputError(source, where, f"includes without a cycle, got {names}")
        try:
            text = target.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as error:
            raise InputError(source, where, "a readable XML file for <include path="
                             f"\"{elem.attrib['path']}\"> ({error})") from error
        self.read(read_elements(text, str(shown)), str(shown), target, target.parent, chain)

    def _tree(self, elem: XmlNode, source: str, lone: bool) -> str:
        where = f"line {elem.line}"
        tree_id = elem.attrib.get("ID")
        if tree_id is None:
            if not lone:
                raise InputError(source, where, "an ID attribute on <BehaviorTree> (a file "
                                 "with several trees names each)")
            tree_id = f"BehaviorTree_{len(self.trees)}"  # BT.CPP's name for it
        if tree_id in TAGS:
            raise InputError(source, where, f"a BehaviorTree ID that is not a BT.CPP built-in, "
                             f"got '{tree_id}'")
        if tree_id in self.trees:
            first = self.trees[tree_id]
            raise InputError(source, where, f"one <BehaviorTree ID=\"{tree_id}\">, got a "
                             f"second (the first: {first.source}:line {first.element.line})")
        if len(elem.children) != 1:
            raise InputError(source, where, f"one root node in <BehaviorTree ID=\"{tree_id}\">, "
                             f"got {len(elem.children)}")
        self.trees[tree_id] = _Tree(elem, source)
        return tree_id

    def _models(self, elem: XmlNode, source: str) -> None:
        for model in elem.children:
            if model.tag != "SubTree":
                continue
            if "ID" not in model.attrib:
                raise InputError(source, f"line {model.line}", "an ID attribute on the "
                                 "<SubTree> model in <TreeNodesModel>")
            ports = self.models.setdefault(model.attrib["ID"], {})
            for port in model.children:
                if port.tag in ("input_port", "output_port", "inout_port"):
                    if "name" not in port.attrib:
                        raise InputError(source, f"line {port.line}",
                                         f"a name attribute on <{port.tag}>")
                    ports[port.attrib["name"]] = port.attrib.get("default")

    def _blackboard(self, elem: XmlNode, source: str) -> None:
        for entry in elem.children:
            where = f"line {entry.line}"
            key, text = entry.attrib.get("key", ""), entry.attrib.get("value")
            if entry.tag != "Entry" or not key.startswith("/") or text is None:
                raise InputError(source, where, '<Entry key="/ns/key" value="..."/> in '
                                 "<Blackboard> (an absolute key, a YAML value)")
            self.blackboard[key] = yaml_source.load(text, f"{source}:{where}")


def parse_xml_text(text: str, source: str, file: Path | None = None,
                   tree_id: str | None = None) -> TreeSpec:
    """Read a BehaviorTree.CPP v4 XML file's text.

    Args:
        text: the file's contents.
        source: the file name used in errors.
        file: the file itself, when there is one: includes are relative to it (else to the
            working directory, as BT.CPP's ``loadFromText``).
        tree_id: the BehaviorTree to build (default: the file's main tree).

    Raises:
        InputError: naming the file, the line and what was expected.
    """
    root = read_elements(text, source)
    document = _Document()
    base_dir = file.resolve().parent if file is not None else Path.cwd()
    own = document.read(root, source, file.resolve() if file else None, base_dir, ())
    if not document.trees:
        raise InputError(source, f"line {root.line}", "at least one <BehaviorTree ID=...>")
    main = _main_tree(root, own, document, source, tree_id)
    converter = _Converter(document)
    tree = document.trees[main]
    spec = converter.convert(tree.element.children[0], tree.source, (main,))
    name = main if "ID" in tree.element.attrib else Path(source).stem
    embodiment = root.attrib.get("embodiment")
    return TreeSpec(name=name, embodiment=embodiment, blackboard=document.blackboard, root=spec,
                    source=source, embodiment_where=f"line {root.line}" if embodiment else None,
                    xml=True)


def _main_tree(root: XmlNode, own: list[str], document: _Document, source: str,
               tree_id: str | None) -> str:
    """BT.CPP's choice (``createTreeFromFile``): the tree asked for, ``main_tree_to_execute``,
    or the file's only tree."""
    known = list(document.trees)
    if tree_id is not None:
        if tree_id not in document.trees:
            raise InputError("--tree-id", None, f"a BehaviorTree ID of {source} among "
                             f"{', '.join(known)}, got '{tree_id}'"
                             + did_you_mean(tree_id, known))
        return tree_id
    main = root.attrib.get("main_tree_to_execute")
    if main is None:
        if len(own) != 1:
            raise InputError(source, f"line {root.line}", "main_tree_to_execute on <root> "
                             f"naming one of {', '.join(known)} (or --tree-id)")
        return own[0]
    if main not in document.trees:
        raise InputError(source, f"line {root.line}", "main_tree_to_execute naming a "
                         f"BehaviorTree ID, got '{main}'" + did_you_mean(main, known))
    return main


class _Converter:
    """Turns the elements of one document's trees into NodeSpecs."""

    def __init__(self, document: _Document) -> None:
        self.document = document

    def convert(self, elem: XmlNode, source: str, chain: tuple[str, ...]) -> NodeSpec:
        """One element and its children; ``chain``: the tree IDs SubTrees led through."""
        where = f"line {elem.line}"
        attrib = dict(elem.attrib)
        tag = elem.tag
        if tag in GENERIC:
            if "ID" not in attrib:
                raise InputError(source, where, f"an ID attribute naming the node on <{tag}>")
            tag = attrib.pop("ID")
        if tag == "SubTree":
            return self._subtree(elem, attrib, source, chain)
        refused = unsupported(tag)
        if refused:
            raise InputError(source, where, refused)
        if tag not in TAGS:
            return self._leaf(elem, tag, attrib, source)
        if "_class" in attrib:
            raise InputError(source, where, f"'_class' only on leaves, got it on built-in <{tag}>")
        kind_name, fixed = TAGS[tag]
        if KIND_MARK in attrib:  # a YAML kind BT.CPP lacks, <tag> standing in for it
            kind_name, fixed, attrib = _marked(tag, attrib, source, where)
        conditions = _take_conditions(attrib, source, where)
        kind = KINDS[kind_name]
        given = kind.given("xml", None if KIND_MARK in elem.attrib else tag)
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
        fill_defaults(options, given,
                      lambda opt: InputError(source, where, f"a {opt} attribute on <{tag}>"))
        _check_children(elem, tag, kind.children, source)
        children = tuple(self.convert(c, source, chain) for c in elem.children)
        return NodeSpec(kind=kind_name, source=source, where=where, name=attrib.get("name", tag),
                        options=options, children=children, tag=tag).with_conditions(conditions)

    def _subtree(self, elem: XmlNode, attrib: dict[str, str], source: str,
                 chain: tuple[str, ...]) -> NodeSpec:
        where = f"line {elem.line}"
        tree_id = attrib.pop("ID", None)
        if tree_id is None:
            raise InputError(source, where, "an ID attribute on <SubTree>")
        if elem.children:
            raise InputError(source, where, f"no child nodes in <SubTree ID=\"{tree_id}\">")
        autoremap = attrib.pop("_autoremap", "false")
        if autoremap not in BOOL_WORDS:
            raise InputError(source, where, f"true or false for '_autoremap' of <SubTree>, got "
                             f"{autoremap!r}")
        name = attrib.pop("name", None)
        conditions = _take_conditions(attrib, source, where)
        if tree_id not in self.document.trees:
            raise InputError(source, where, "a BehaviorTree ID for <SubTree>, got "
                             f"'{tree_id}'" + did_you_mean(tree_id, list(self.document.trees)))
        if tree_id in chain:
            raise InputError(source, where, "subtrees without a cycle, got "
                             + " -> ".join((*chain, tree_id)))
        ports = dict(attrib)
        if not BOOL_WORDS[autoremap]:
            for port, default in self.document.models.get(tree_id, {}).items():
                if port in ports:
                    continue
                if default is None:
                    raise InputError(source, where, f"a remapping of port '{port}' on <SubTree "
                                     f"ID=\"{tree_id}\"> (its <TreeNodesModel> gives it no "
                                     "default)")
                ports[port] = default
        tree = self.document.trees[tree_id]
        root = self.convert(tree.element.children[0], tree.source, (*chain, tree_id))
        options = {"id": tree_id, "ports": ports, "autoremap": BOOL_WORDS[autoremap]}
        return NodeSpec(kind=SCOPED_SUBTREE, source=source, where=where, name=name,
                        options=options, children=(root,), tag="SubTree",
                        ).with_conditions(conditions)

    def _leaf(self, elem: XmlNode, leaf: str, attrib: dict[str, str], source: str) -> NodeSpec:
        where = f"line {elem.line}"
        if elem.children:
            raise InputError(source, where, f"no child nodes in leaf <{leaf}> (or a BT.CPP "
                             "control node or decorator)" + did_you_mean(leaf, TAGS))
        if "class" in attrib:
            raise InputError(source, where, f"'_class' to pick the class of leaf <{leaf}>, got "
                             "'class' (BT.CPP refuses it as a port the leaf does not declare)")
        dotted = attrib.pop("_class", None)
        conditions = _take_conditions(attrib, source, where)
        name = attrib.pop("name", None)
        values = {**attrib, **({"_class": dotted} if dotted is not None else {})}
        return NodeSpec(kind=LEAF, source=source, where=where, name=name, leaf=leaf,
                        params=values, params_are_text=True, tag=leaf).with_conditions(conditions)


def _marked(tag: str, attrib: dict[str, str], source: str,
            where: str) -> tuple[str, dict[str, Any], dict[str, str]]:
    """A ``_kind="K"`` element (``export``): kind K, its options from the ``_<option>``
    attributes; the BT.CPP ports of the stand-in ``tag`` are BT.CPP's, and dropped."""
    kind_name = attrib.pop(KIND_MARK)
    marked = [name for name, kind in KINDS.items() if not kind.tags]
    if kind_name not in marked:
        raise InputError(source, where, f"a kind BT.CPP lacks for '{KIND_MARK}' of <{tag}>, "
                         f"one of {', '.join(marked)}, got '{kind_name}'"
                         + did_you_mean(kind_name, marked))
    options = KINDS[kind_name].options
    kept = {attr: text for attr, text in attrib.items()
            if attr in ("name", *CONDITIONS) or not _is_port_name(attr)}
    return kind_name, {}, {attr.removeprefix("_") if attr.removeprefix("_") in options else attr:
                           text for attr, text in kept.items()}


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
