"""Tree files written in either dialect (``vtm-bt tree export``), and back without loss.

**XML** is written as BehaviorTree.CPP 4.10's ``WriteTreeToXML`` writes a tree: compact tags
(``<Fallback>``, ``<LookAround yaws="-60;0;60"/>``), ``name`` only where it is not the tag,
options at their defaults left out, the main ``<BehaviorTree>`` first and one more per
``<SubTree ID>``, and a ``<TreeNodesModel>`` of the leaves used (:mod:`~vtm_bt.trees.palette`),
so that BT.CPP and Groot2 load the file without vtm-bt's leaves registered. A YAML ``subtree:
{file}`` is an include, so its tree is written in its place (an XML ``<SubTree>`` would give it
a blackboard of its own). What BT.CPP lacks is spelt so that BT.CPP ignores it:

- the embodiment as ``<root embodiment="nao">`` (BT.CPP ignores <root>'s other attributes);
- the YAML ``blackboard:`` as ``<Blackboard><Entry key="/ns/key" value="..."/></Blackboard>``
  under <root>, each value in YAML flow text (``0.25``, ``[1, 2]``, ``'12'``); BT.CPP reads
  nothing of <root> but ``<include>``, ``<BehaviorTree>`` and ``<TreeNodesModel>``;
- the YAML dialect's py_trees kinds that have no BT.CPP tag (:data:`STAND_INS`) as the BT.CPP
  built-in nearest them, which BT.CPP runs, marked ``_kind="selector"``, their options as
  ``_memory="true"``: BT.CPP ignores attributes that start with ``_`` (no port name can). So
  the reading rule (``xml_format``) is: an element with ``_kind="K"`` is the ``spec.KINDS``
  kind K (one without BT.CPP tags); its options are its attributes ``_<option>``, BT.CPP text
  converted as XML option text is, defaults filled in as for any kind; its tag and its BT.CPP
  ports are for BT.CPP, and vtm-bt ignores them;
- a leaf's ``class:`` as ``_class`` (as ``xml_format`` reads it).

**YAML** is written in the shipped trees' layout: XML leaf attributes become values of the
types of the leaf's parameters (``turn="20"``: ``turn: 20.0``), ``<Timeout msec>`` a
``timeout`` in seconds. What one dialect cannot say is an error naming the node: in YAML, an
XML ``<SubTree>`` (a blackboard scope; YAML's subtree is an include), a ``{key}`` msec; in XML,
a ``timeout`` of a fraction of a millisecond, a mapping or nested list as a leaf parameter, a
tree name that is no BT.CPP ID; in either, conditions on an included subtree and on its root
both (one node carries one set).
"""

from __future__ import annotations

import enum
import os
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import yaml
from py_trees.ports import PortsMixin

from vtm_bt.errors import InputError
from vtm_bt.trees import loader, params
from vtm_bt.trees.loader import LeafFactory, Registry
from vtm_bt.trees.nodes.ports import reference
from vtm_bt.trees.palette import (
    PLUGIN_TAGS,
    NodeModel,
    builtin_model,
    models_element,
    node_model,
    to_text,
    xml_text,
)
from vtm_bt.trees.registry import Leaves
from vtm_bt.trees.spec import (
    KINDS,
    LEAF,
    SCOPED_SUBTREE,
    SUBTREE,
    TAGS,
    NodeSpec,
    Ref,
    TreeSpec,
)
from vtm_bt.trees.xml_format import FORBIDDEN

#: py_trees kind -> (the BT.CPP built-in standing in for it, its BT.CPP ports) from its options.
STAND_INS: dict[str, Callable[[Mapping[str, Any]], tuple[str, dict[str, Any]]]] = {
    "selector": lambda o: ("Fallback" if o["memory"] else "ReactiveFallback", {}),
    "parallel": lambda o: ("Parallel", {"success_count": {
        "success_on_all": -1, "success_on_one": 1}.get(o["policy"], len(o.get("selected", ())))}),
    "inverter": lambda o: ("Inverter", {}),
    "retry": lambda o: ("RetryUntilSuccessful", {"num_attempts": o["times"]}),
    "repeat": lambda o: ("Repeat", {"num_cycles": o["times"]}),
    "oneshot": lambda o: ("RunOnce", {"then_skip": False}),
    "failure_is_success": lambda o: ("ForceSuccess", {}),
    "success_is_failure": lambda o: ("ForceFailure", {}),
}
KIND_ATTRIBUTE = "_kind"
"""The XML attribute that names the py_trees kind a stand-in is."""
XML_CLASS, YAML_CLASS = "_class", "class"
"""The parameter that picks a leaf's class, in each dialect."""


def export_tree(path: str | Path, registries: Mapping[str, Registry],
                embodiment: str | None = None, tree_id: str | None = None, *, xml: bool,
                out_dir: Path) -> str:
    """A tree file in XML or YAML, checked first (it must load).

    Args:
        path: the tree file (YAML or XML).
        registries: embodiment name -> its leaf registry.
        embodiment: overrides the file's embodiment (``--embodiment``).
        tree_id: the BehaviorTree of an XML file to export (``--tree-id``).
        xml: write XML (else YAML).
        out_dir: the folder the output goes to (YAML subtree paths are written from there).

    Returns:
        The text of the exported file.

    Raises:
        InputError: the tree does not load, or the other dialect cannot say part of it.
    """
    path = Path(path)
    chosen = loader.load_tree(path, registries, embodiment, tree_id=tree_id).embodiment
    spec = loader.read_spec(path, path, tree_id)
    leaves = Leaves(registries, chosen)
    if xml:
        return XmlWriter(leaves).document(spec, path.parent, chosen)
    return YamlWriter(leaves, path.parent, out_dir).document(spec, chosen)


def _text(value: Any) -> str:
    """An option's value as XML attribute text (a :class:`Ref` as its ``{key}``)."""
    return "{" + value.key + "}" if isinstance(value, Ref) else to_text(value)


def _non_default(node: NodeSpec) -> dict[str, Any]:
    """The node's options that differ from their defaults."""
    kind = KINDS[node.kind]
    return {name: value for name, value in node.options.items()
            if value != kind.options[name].default}


def _conditions(node: NodeSpec) -> dict[str, str]:
    """The node's condition scripts as attributes (or YAML keys), when they are one set.

    Raises:
        InputError: conditions of an included subtree and of its root, which one node cannot
            both carry.
    """
    if len(node.conditions) > 1:
        raise InputError(node.source, node.where, "conditions on a subtree or on its tree's "
                         "root node, not on both: written out, one node carries one set")
    return {script.option: script.source for layer in node.conditions for script in layer}


def leaf_factory(node: NodeSpec, leaves: Leaves) -> LeafFactory:
    """The factory a leaf node builds with: its class parameter's, else its binding."""
    assert node.leaf is not None
    option = node.class_param
    if option in node.params:
        return leaves.by_class(str(node.params[option]), node.source, node.place_of(option),
                               option)
    return leaves.by_name(node.leaf, node.source, node.where)


def check_tree_id(tree_id: str, source: str, taken: Mapping[str, Any]) -> None:
    """Refuse a tree name BT.CPP does not take as a BehaviorTree ID (``validateModelName``)."""
    bad = sorted(FORBIDDEN.intersection(tree_id)) or [c for c in tree_id if ord(c) < 32]
    if not tree_id or bad or tree_id in ("Root", "root") or tree_id in taken:
        why = f"without {' '.join(map(repr, bad))}" if bad else "not 'Root' or a node's name"
        raise InputError(source, None, f"a tree name BT.CPP takes as a BehaviorTree ID "
                         f"({why}), got {tree_id!r}: rename the tree ('name:')")


class XmlWriter:
    """Writes a tree (with its included subtree files and its SubTrees) as one BT.CPP XML
    document.

    Args:
        leaves: the leaves the tree may use (for the models of those it uses).
    """

    def __init__(self, leaves: Leaves) -> None:
        self.leaves = leaves
        self.trees: dict[str, ET.Element] = {}
        self.blackboard: dict[str, Any] = {}
        self.models: dict[str, NodeModel] = {}

    def document(self, spec: TreeSpec, base_dir: Path, embodiment: str) -> str:
        """The XML text of ``spec``, read from a file in ``base_dir``."""
        self.blackboard = dict(spec.blackboard)
        root = loader.inline_subtrees(spec.root, base_dir, (), self.blackboard)
        self.tree(spec.name, spec.source, root)
        root = ET.Element("root", BTCPP_format="4", main_tree_to_execute=spec.name,
                          embodiment=embodiment)
        root.extend(self.trees.values())
        if self.blackboard:
            board = ET.SubElement(root, "Blackboard")
            for key, value in self.blackboard.items():
                flow = yaml.safe_dump(_plain(value), default_flow_style=True,
                                      width=float("inf"))
                ET.SubElement(board, "Entry", key=key,
                              value=flow.removesuffix("\n...\n").strip())
        root.append(models_element(list(self.models.values())))
        return xml_text(root)

    def tree(self, tree_id: str, source: str, node: NodeSpec) -> None:
        """Add the ``<BehaviorTree>`` ``tree_id`` with ``node`` as its root."""
        check_tree_id(tree_id, source, {**TAGS, **dict.fromkeys(self.leaves.known())})
        element = ET.Element("BehaviorTree", ID=tree_id)
        self.trees[tree_id] = element
        self.node(node, element)

    def node(self, node: NodeSpec, parent: ET.Element) -> None:
        """Add one node (and its children) under ``parent``."""
        name = node.name
        if node.kind == LEAF:
            tag, attributes = self._leaf(node)
        elif node.kind == SCOPED_SUBTREE:
            tag, attributes = "SubTree", self._subtree(node)
        else:
            tag, attributes = self._parent(node)
            name = name or KINDS[node.kind].default_name
        named = {"name": name} if name and name != tag else {}
        element = ET.SubElement(parent, tag, {**named, **attributes, **_conditions(node)})
        for child in node.children if node.kind != SCOPED_SUBTREE else ():
            self.node(child, element)

    def _leaf(self, node: NodeSpec) -> tuple[str, dict[str, str]]:
        assert node.leaf is not None
        self.models[node.leaf] = node_model(node.leaf, leaf_factory(node, self.leaves))
        attributes = {}
        for key, value in node.params.items():
            try:
                text = value if node.params_are_text else to_text(value)
            except TypeError as error:
                raise InputError(node.source, node.place_of(key), f"a value BT.CPP can write "
                                 f"as text for '{key}' of leaf '{node.leaf}' ({error})") from None
            attributes[XML_CLASS if key == YAML_CLASS and not node.tag else key] = text
        return node.leaf, attributes

    def _subtree(self, node: NodeSpec) -> dict[str, str]:
        tree_id = node.options["id"]
        if tree_id not in self.trees:
            self.tree(tree_id, node.source, node.children[0])
        autoremap = {"_autoremap": "true"} if node.options["autoremap"] else {}
        return {"ID": tree_id, **node.options["ports"], **autoremap}

    def _parent(self, node: NodeSpec) -> tuple[str, dict[str, str]]:
        kind, options = KINDS[node.kind], _non_default(node)
        for tag in set(kind.tags).intersection(PLUGIN_TAGS):  # BT.CPP lacks these
            self.models[tag] = builtin_model(tag)
        if node.kind in STAND_INS:
            tag, ports = STAND_INS[node.kind](node.options)
            marked = {KIND_ATTRIBUTE: node.kind, **{f"_{k}": v for k, v in options.items()}}
            return tag, {k: _text(v) for k, v in {**ports, **marked}.items()}
        tag = next(tag for tag, fixed in kind.tags.items()
                   if all(node.options.get(k) == v for k, v in fixed.items()))
        if "seconds" in options:  # the YAML timeout: BT.CPP's msec
            msec = options.pop("seconds") * 1000
            if msec != round(msec):
                raise InputError(node.source, node.place_of("seconds"), "a timeout of whole "
                                 f"milliseconds for BT.CPP's msec, got {msec / 1000} s")
            options["msec"] = round(msec)
        return tag, {k: _text(v) for k, v in options.items() if k not in kind.tags[tag]}


def _plain(value: Any) -> Any:
    """A value as PyYAML writes it: plain lists and dicts (the YAML reader's keep their lines),
    paths and enum members as text, a :class:`Ref` as its ``{key}``."""
    if isinstance(value, list | tuple):
        return [_plain(item) for item in value]
    if isinstance(value, Mapping):
        return {key: _plain(item) for key, item in value.items()}
    return _text(value) if isinstance(value, Path | enum.Enum | Ref) else value


def parameter_hints(factory: LeafFactory) -> dict[str, Any]:
    """A leaf's parameters and typed py_trees ports -> their types."""
    hints = dict(params.accepted_parameters(factory).hints)
    cls = params.behaviour_class(factory)
    if cls is not None and issubclass(cls, PortsMixin):
        ports = {**cls.input_ports(), **cls.output_ports()}
        hints.update({name: info.data_type for name, info in ports.items()})
    return hints


class YamlWriter:
    """Writes a TreeSpec as a YAML tree file.

    Args:
        leaves: the leaves the tree may use (to type the text attributes of XML leaves).
        base_dir: the folder the tree was read from (its ``subtree: {file}`` paths).
        out_dir: the folder the YAML file goes to (subtree paths are rewritten for it).
    """

    def __init__(self, leaves: Leaves, base_dir: Path, out_dir: Path) -> None:
        self.leaves = leaves
        self.base_dir = base_dir
        self.out_dir = out_dir

    def document(self, spec: TreeSpec, embodiment: str) -> str:
        """The YAML text of ``spec``."""
        doc: dict[str, Any] = {"name": spec.name, "embodiment": embodiment}
        if spec.blackboard:
            doc["blackboard"] = _plain(spec.blackboard)
        doc["root"] = self.node(spec.root)
        return yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, allow_unicode=True,
                              width=100)

    def node(self, node: NodeSpec) -> dict[str, Any]:
        """One node as a one-key mapping."""
        if node.kind == SCOPED_SUBTREE:
            raise InputError(node.source, node.where, "a node YAML can write, got <SubTree "
                             f"ID=\"{node.options['id']}\">: a blackboard scope of its own, "
                             "which YAML's subtree (an include) has not")
        if node.kind == LEAF:
            assert node.leaf is not None
            key, default_name, body = node.leaf, node.leaf, self._params(node)
        elif node.kind == SUBTREE:
            target = os.path.relpath(self.base_dir / node.options["file"], self.out_dir)
            key, default_name, body = SUBTREE, None, {"file": Path(target).as_posix()}
        else:
            key, default_name = node.kind, KINDS[node.kind].default_name
            body = self._options(node)
            if KINDS[node.kind].children == (1, 1):
                body["child"] = self.node(node.children[0])
            elif node.children:
                body["children"] = [self.node(child) for child in node.children]
        named = {"name": node.name} if node.name and node.name != default_name else {}
        return {key: {**named, **body, **_conditions(node)}}

    def _options(self, node: NodeSpec) -> dict[str, Any]:
        options = _non_default(node)
        if node.kind == "timeout" and "msec" in options:
            msec = options.pop("msec")
            if isinstance(msec, Ref):
                raise InputError(node.source, node.place_of("msec"), "a constant msec for "
                                 "a YAML timeout (its seconds cannot be a {key})")
            options["seconds"] = msec / 1000
        return {name: _plain(value) for name, value in options.items()}

    def _params(self, node: NodeSpec) -> dict[str, Any]:
        if not node.params_are_text:
            return {name: _plain(value) for name, value in node.params.items()}
        hints = parameter_hints(leaf_factory(node, self.leaves))
        return {YAML_CLASS if name == XML_CLASS else name:
                _plain(params.from_text(text, hints[name]))
                if name in hints and reference(text, name) is None else text
                for name, text in node.params.items()}
