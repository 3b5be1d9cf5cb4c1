"""Groot2's palette of an embodiment's leaves: a BehaviorTree.CPP ``<TreeNodesModel>``.

Written as BT.CPP 4.10 writes one (``writeTreeNodesModelXML`` and ``addNodeModelToXML`` in its
``src/xml_parsing.cpp``): ``<root BTCPP_format="4"><TreeNodesModel>``, a ``<Action ID="Leaf">``
per leaf sorted by ID, each port ``<input_port name= type= default=>description</input_port>``
(or ``output_port``), and the leaf's own description as ``<MetadataFields><Metadata
description="..."/></MetadataFields>``. BT.CPP's built-ins are left out, as BT.CPP leaves them
out: it knows them. The built-ins of vtm-bt that BT.CPP's factory lacks (:data:`PLUGIN_TAGS`,
Nav2's control nodes) are in, as ``<Control>`` or ``<Decorator>`` models with their ports.

A leaf's ports are what a tree file may give it: BT.CPP takes every attribute of a node for a
port and refuses one its model lacks, so every constructor parameter (``params``) is an input
port; a leaf's own blackboard entries that it declares as ports (``leaf_ports.EntryPort``) are
input or output ports as the leaf reads or writes them, their default the entry (``{/nav/...}``);
a typed py_trees leaf (``PortsMixin``) adds its declared input and output ports. Types are
BT.CPP's names of the C++ types it converts (``double``, ``int``, ``bool``, ``std::string``,
``std::vector<double>``...; none where no C++ type fits); defaults are the embodiment's (the
keywords its ``functools.partial`` binds) or else the signature's, as BT.CPP text (``true``,
``-60;-30;0``); descriptions come from the class docstring's ``Args:`` section.
"""

from __future__ import annotations

import enum
import inspect
import re
import types
import typing
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from py_trees.common import Access
from py_trees.ports import PortsMixin

from vtm_bt.trees import leaf_ports, params
from vtm_bt.trees.loader import LeafFactory
from vtm_bt.trees.registry import GROUP, Leaves
from vtm_bt.trees.spec import ABSENT, KINDS, REQUIRED, TAGS

PLUGIN_TAGS = ("PipelineSequence", "RecoveryNode", "RoundRobin", "RateController")
"""vtm-bt's built-ins that BT.CPP registers none of (Nav2's, plugins of nav2_behavior_tree)."""

CPP_TYPES: dict[Any, str] = {int: "int", float: "double", bool: "bool", str: "std::string",
                             Path: "std::string"}
"""Python hints -> the C++ type names BT.CPP writes (``BT::demangle``)."""


@dataclass(frozen=True)
class PortModel:
    """One port of a node model.

    Attributes:
        direction: ``input_port`` or ``output_port``.
        name: the attribute that sets it.
        type: the C++ type name, or None.
        default: the default as BT.CPP text, or None.
        description: what it is, or "".
    """

    direction: Literal["input_port", "output_port"]
    name: str
    type: str | None
    default: str | None
    description: str


@dataclass(frozen=True)
class NodeModel:
    """A BT.CPP node model: its type (``Action``, ``Control``, ``Decorator``), ID, ports and
    description."""

    type: str
    id: str
    ports: tuple[PortModel, ...]
    description: str


def to_text(value: Any) -> str:
    """A value as BT.CPP's ``toStr`` writes it: ``true``/``false``, numbers, lists joined by
    ``;``, enum members by their lower-case name.

    Raises:
        TypeError: a mapping, or a list of lists (BT.CPP has no text for them).
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, enum.Enum):
        return value.name.lower()
    if isinstance(value, list | tuple):
        if any(isinstance(item, list | tuple | Mapping) for item in value):
            raise TypeError(f"no BT.CPP text for a nested list {value!r}")
        return ";".join(to_text(item) for item in value)
    if isinstance(value, Mapping):
        raise TypeError(f"no BT.CPP text for a mapping {value!r}")
    return str(value)


def cpp_type(hint: Any) -> str | None:
    """The C++ type name BT.CPP would write for a port of this Python type, or None."""
    hint = params.plain(hint)
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        named = {cpp_type(arg) for arg in args if arg is not type(None)}
        return named.pop() if len(named) == 1 else None
    if origin is Literal or (inspect.isclass(hint) and issubclass(hint, enum.Enum)):
        return "std::string"
    if origin in (list, tuple) and args:
        items = {cpp_type(arg) for arg in args if arg is not Ellipsis}
        item = items.pop() if len(items) == 1 else None
        return f"std::vector<{item}>" if item in ("int", "double", "bool", "std::string") \
            else None
    return CPP_TYPES.get(hint)


def _docstring(cls: type | None) -> tuple[str, dict[str, str]]:
    """A class docstring's first paragraph and its ``Args:`` entries (``name: text``, also
    ``a, b: text``), each on one line."""
    doc = inspect.getdoc(cls) if cls is not None else None
    if not doc:
        return "", {}
    summary = " ".join(doc.split("\n\n", 1)[0].split())
    entries: dict[str, list[str]] = {}
    names: list[str] = []
    section = re.search(r"^Args:\n((?:[ \t]+.*\n?|\n)*)", doc, re.MULTILINE)
    for line in (section.group(1) if section else "").splitlines():
        entry = re.match(r"^ {4}([\w, ]+?)(?: \([^)]*\))?: *(.*)$", line)
        if entry:
            names = [n.strip() for n in entry.group(1).split(",")]
            for name in names:
                entries[name] = [entry.group(2)]
        elif line.strip():
            for name in names:
                entries[name].append(line.strip())
    return summary, {name: " ".join(words) for name, words in entries.items()}


def _default(factory: LeafFactory, name: str) -> str | None:
    """A parameter's default as BT.CPP text (the partial's keyword, else the signature's)."""
    try:
        parameter = inspect.signature(factory).parameters.get(name)
    except (TypeError, ValueError):
        return None
    if parameter is None or parameter.default in (parameter.empty, None):
        return None
    try:
        return to_text(parameter.default)
    except TypeError:
        return None


def node_model(leaf: str, factory: LeafFactory) -> NodeModel:
    """The model of one leaf bound to ``factory`` (its class or ``functools.partial``)."""
    cls = params.behaviour_class(factory)
    summary, described = _docstring(cls)
    ports = [PortModel("input_port", name, cpp_type(hint), _default(factory, name),
                       described.get(name, ""))
             for name, hint in params.accepted_parameters(factory).hints.items()]
    for name, port in leaf_ports.ports_of(cls).items():
        if isinstance(port, leaf_ports.EntryPort):
            writes = getattr(cls, "KEYS", {}).get(port.key, Access.READ) != Access.READ
            ports.append(PortModel("output_port" if writes else "input_port", name, None,
                                   "{" + port.key + "}", described.get(name, "")))
    if cls is not None and issubclass(cls, PortsMixin):
        for direction, declared in (("input_port", cls.input_ports()),
                                    ("output_port", cls.output_ports())):
            ports.extend(PortModel(direction, name, cpp_type(info.data_type),  # type: ignore[arg-type]
                                   to_text(info.default_value) if info.has_default else None,
                                   info.description)
                         for name, info in declared.items())
    return NodeModel("Action", leaf, tuple(ports), summary)


def builtin_model(tag: str) -> NodeModel:
    """The model of a built-in of :data:`PLUGIN_TAGS`: its ports as ``spec.KINDS`` has them."""
    kind_name, _ = TAGS[tag]
    kind = KINDS[kind_name]
    ports = tuple(PortModel("output_port" if opt.role == "output" else "input_port", name,
                            cpp_type(opt.hint),
                            None if opt.default in (REQUIRED, ABSENT) else to_text(opt.default),
                            "")
                  for name, opt in kind.given("xml", tag).items())
    return NodeModel("Decorator" if kind.children == (1, 1) else "Control", tag, ports,
                     f"{tag}, as Nav2's nav2_behavior_tree has it (vtm_bt.trees.nodes.nav2)")


def models_element(models: list[NodeModel]) -> ET.Element:
    """A ``<TreeNodesModel>`` element of the models, sorted by ID as BT.CPP sorts them."""
    root = ET.Element("TreeNodesModel")
    for model in sorted(models, key=lambda m: m.id):
        element = ET.SubElement(root, model.type, ID=model.id)
        for port in model.ports:
            attributes = {"name": port.name, "type": port.type, "default": port.default}
            item = ET.SubElement(element, port.direction,
                                 {k: v for k, v in attributes.items() if v is not None})
            item.text = port.description or None
        if model.description:
            fields = ET.SubElement(element, "MetadataFields")
            ET.SubElement(fields, "Metadata", description=model.description)
    return root


def xml_text(root: ET.Element) -> str:
    """An XML document as text, indented by four spaces as BT.CPP's printer indents."""
    ET.indent(root, space="    ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") \
        + "\n"


def palette_xml(leaves: Leaves) -> str:
    """The palette of every leaf a tree may name (an embodiment's and the plugins'), as a
    BT.CPP XML document.

    Raises:
        InputError: a plugin's leaf that does not load.
    """
    root = ET.Element("root", BTCPP_format="4")
    root.append(models_element([*(node_model(leaf, leaves.by_name(leaf, GROUP, ""))
                                  for leaf in leaves.known()),
                                *map(builtin_model, PLUGIN_TAGS)]))
    return xml_text(root)
