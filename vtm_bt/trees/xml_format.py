"""BehaviorTree.CPP v4 XML tree files (as Groot draws them) -> :class:`~vtm_bt.trees.spec.TreeSpec`.

Why not ``py_trees.parsers.behaviour_tree_xml``: that parser builds only ``PortsMixin`` leaves,
reads with ElementTree (no line numbers), knows py_trees' own tag names rather than BT.CPP's
(no ReactiveSequence, RetryUntilSuccessful, ForceSuccess, Timeout msec...) and raises plain
exceptions without the file, the line or a suggestion. It is used for what fits: attribute
strings are converted with its ``convert_str_to_type`` (see ``params.from_text``) and
``PortsMixin`` leaves are wired with py_trees' ``setup_ports`` (see ``loader``).

Mapping of BT.CPP nodes (BT.CPP v4 semantics -> py_trees):

- ``Sequence`` / ``Fallback`` resume a RUNNING child on the next tick -> memory=True;
  ``ReactiveSequence`` / ``ReactiveFallback`` re-tick from the first child -> memory=False.
  (``SequenceWithMemory``, which also keeps its place after a failure, has no py_trees twin and
  is refused.)
- ``Parallel success_count failure_count``: py_trees' Parallel fails as soon as one child fails,
  so only failure_count 1 is accepted; success_count -1 or the number of children ->
  success_on_all (synchronised, as BT.CPP does not re-tick finished children), 1 -> success_on_one.
- ``Inverter``; ``RetryUntilSuccessful num_attempts`` -> retry; ``Repeat num_cycles`` -> repeat;
  ``Timeout msec`` -> timeout in seconds; ``ForceSuccess`` -> failure_is_success;
  ``ForceFailure`` -> success_is_failure; ``RunOnce then_skip="false"`` -> oneshot on_completion
  (py_trees has no SKIPPED status, so then_skip="true" is refused).
- ``SubTree ID`` inlines another ``BehaviorTree`` of the same file (cycles are errors naming the
  chain); port remapping on SubTree is refused.
- Leaves are ``<LeafName param="value"/>`` or ``<Action|Condition ID="LeafName" .../>``; their
  attributes are parameters (strings converted to the annotated types when built).
- ``<TreeNodesModel>`` (Groot's palette) is ignored. vtm-bt extension: ``<root embodiment="nao">``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from xml.parsers import expat

from vtm_bt.errors import InputError, did_you_mean
from vtm_bt.trees.spec import LEAF, NodeSpec, TreeSpec

#: BT.CPP control tag -> (kind, fixed options, {attribute: option}).
CONTROLS: dict[str, tuple[str, dict[str, object], dict[str, str]]] = {
    "Sequence": ("sequence", {"memory": True}, {}),
    "ReactiveSequence": ("sequence", {"memory": False}, {}),
    "Fallback": ("selector", {"memory": True}, {}),
    "ReactiveFallback": ("selector", {"memory": False}, {}),
    "Parallel": ("parallel", {}, {"success_count": "success_count",
                                  "failure_count": "failure_count"}),
    "Inverter": ("inverter", {}, {}),
    "RetryUntilSuccessful": ("retry", {}, {"num_attempts": "times"}),
    "Repeat": ("repeat", {}, {"num_cycles": "times"}),
    "Timeout": ("timeout", {}, {"msec": "seconds"}),
    "ForceSuccess": ("failure_is_success", {}, {}),
    "ForceFailure": ("success_is_failure", {}, {}),
    "RunOnce": ("oneshot", {"policy": "on_completion"}, {"then_skip": "then_skip"}),
}
COMPOSITE_KINDS = ("sequence", "selector", "parallel")
GENERIC_LEAVES = ("Action", "Condition")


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
    if elem.tag == "SubTree":
        return _subtree(elem, trees, source, chain)
    if elem.tag not in CONTROLS:
        return _leaf(elem, source)
    kind, options, attributes = CONTROLS[elem.tag]
    options = dict(options)
    for attr, text in elem.attrib.items():
        if attr == "name":
            continue
        if attr not in attributes:
            allowed = ("name", *attributes)
            raise InputError(source, where, f"an attribute of <{elem.tag}> among "
                             f"{', '.join(allowed)}, got '{attr}'"
                             + did_you_mean(attr, allowed))
        options[attributes[attr]] = _number(elem, attr, text, source)
    if kind in COMPOSITE_KINDS:
        if not elem.children:
            raise InputError(source, where, f"at least one child node in <{elem.tag}>")
    elif len(elem.children) != 1:
        raise InputError(source, where,
                         f"exactly one child node in <{elem.tag}>, got {len(elem.children)}")
    children = tuple(_convert(c, trees, source, chain) for c in elem.children)
    options = _bt_cpp_options(elem, kind, options, len(children), source)
    return NodeSpec(kind=kind, source=source, where=where, name=elem.attrib.get("name", elem.tag),
                    options=options, children=children)


def _number(elem: XmlNode, attr: str, text: str, source: str) -> object:
    if attr == "then_skip":
        return text
    try:
        return int(text)
    except ValueError as error:
        raise InputError(source, f"line {elem.line}", f"an integer for '{attr}' of "
                         f"<{elem.tag}>, got {text!r}") from error


def _bt_cpp_options(elem: XmlNode, kind: str, options: dict[str, object], n_children: int,
                    source: str) -> dict[str, object]:
    """Turn BT.CPP attributes into the YAML options of the same node (see module docstring)."""
    where = f"line {elem.line}"
    required = {"retry": "num_attempts", "repeat": "num_cycles", "timeout": "msec"}
    if kind in required and required[kind] not in elem.attrib:
        raise InputError(source, where, f"a {required[kind]} attribute on <{elem.tag}>")
    if kind == "timeout":
        options["seconds"] = float(options["seconds"]) / 1000.0  # type: ignore[arg-type]
    if kind == "oneshot" and options.pop("then_skip", "true") != "false":
        raise InputError(source, where, 'then_skip="false" on <RunOnce> (py_trees has no '
                         "SKIPPED status to return after the first run)")
    if kind == "parallel":
        failures = options.pop("failure_count", 1)
        successes = options.pop("success_count", -1)
        if failures != 1:
            raise InputError(source, where, 'failure_count="1" on <Parallel> (py_trees\' '
                             f"Parallel fails as soon as one child fails), got {failures}")
        if successes in (-1, n_children):
            options.update(policy="success_on_all", synchronise=True)
        elif successes == 1:
            options["policy"] = "success_on_one"
        else:
            raise InputError(source, where, f'success_count "-1", "1" or "{n_children}" (the '
                             f"number of children) on <Parallel>, got {successes}")
    elif kind in ("sequence", "selector"):
        options.setdefault("memory", False)
    return options


def _subtree(elem: XmlNode, trees: dict[str, XmlNode], source: str,
             chain: tuple[str, ...]) -> NodeSpec:
    where = f"line {elem.line}"
    tree_id = elem.attrib.get("ID")
    if tree_id is None:
        raise InputError(source, where, "an ID attribute on <SubTree>")
    extra = [a for a in elem.attrib if a not in ("ID", "name")]
    if extra:
        raise InputError(source, where, "only ID and name on <SubTree> (port remapping is "
                         f"not supported), got '{extra[0]}'")
    if tree_id not in trees:
        raise InputError(source, where, "a BehaviorTree ID for <SubTree>, got "
                         f"'{tree_id}'" + did_you_mean(tree_id, list(trees)))
    if tree_id in chain:
        raise InputError(source, where, "subtrees without a cycle, got "
                         + " -> ".join((*chain, tree_id)))
    inlined = _convert(trees[tree_id].children[0], trees, source, (*chain, tree_id))
    return replace(inlined, name=elem.attrib["name"]) if "name" in elem.attrib else inlined


def _leaf(elem: XmlNode, source: str) -> NodeSpec:
    where = f"line {elem.line}"
    attrib = dict(elem.attrib)
    leaf = elem.tag
    if leaf in GENERIC_LEAVES:
        if "ID" not in attrib:
            raise InputError(source, where, f"an ID attribute naming the leaf on <{leaf}>")
        leaf = attrib.pop("ID")
    if elem.children:
        raise InputError(source, where, f"no child nodes in leaf <{elem.tag}> (or a control "
                         f"node among {', '.join(CONTROLS)})" + did_you_mean(leaf, CONTROLS))
    name = attrib.pop("name", None)
    return NodeSpec(kind=LEAF, source=source, where=where, name=name, leaf=leaf, params=attrib,
                    params_are_text=True)
