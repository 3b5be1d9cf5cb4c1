"""Tree files -> py_trees: the one entry point for YAML and BehaviorTree.CPP XML trees.

A file is read into the format-independent :class:`~vtm_bt.trees.spec.TreeSpec`
(``yaml_format`` or ``xml_format``), ``subtree: {file}`` nodes are replaced by the other file's
root (cycles are errors naming the chain), and the spec is built into py_trees composites,
decorators and leaves: every kind of ``spec.KINDS`` by its maker (``makers.MAKERS``: py_trees'
own nodes, or BehaviorTree.CPP's built-ins from ``vtm_bt.trees.nodes``), scripts parsed, and the
BT.CPP pre/post-condition scripts attached to the node that carries them. An XML ``<SubTree>``
stays a node (``nodes.decorators.SubTree``) whose tree is built in a blackboard scope of its
own (``nodes.ports.Scope``: a py_trees namespace under ``/subtrees``, the SubTree's ports as
py_trees key remappings). Leaves are looked up by name in the chosen embodiment's registry
(``registry``: a ``class:`` only among registered classes); their parameters are checked
against what the factory accepts (``params``) before anything is constructed, so every bad file
fails with one :class:`~vtm_bt.errors.InputError` naming the file, the line and what was
expected. A leaf's declared ports (``leaf_ports``) may be wired to the blackboard with
``{key}``.

Reused from py_trees 2.6: its composites, decorators and parallel policies; its blackboard
namespaces and key remapping; its typed ports - a leaf that is a ``PortsMixin`` gets
``setup_ports()`` with the ``{key}`` remappings and constants given as its port parameters,
exactly as py_trees' own XML parser wires them (note that ports store constants and output
defaults on the py_trees blackboard at that moment); and ``ports_utils.convert_str_to_type``
for XML attribute strings. Not reused: the ``py_trees.parsers`` XML parser itself (see
``xml_format`` for why).

Nothing else is written to the py_trees blackboard: the file's ``blackboard:`` values, the
constants that SubTree ports give their subtrees' entries, and (again) the typed ports'
constants come back in :attr:`LoadedTree.blackboard` for the caller to set (the runner's
Session does, after clearing the blackboard). Leaves receive
their per-run resources (``driver``, ``actuators``, ``indexed_map``) later through
``setup(**kwargs)``; so do the timing built-ins (Delay, Timeout, Sleep), which take their clock
from ``driver``.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any
from uuid import UUID

import py_trees
from py_trees.ports import CONST_PREFIX, DOT_REPLACEMENT, PortsMixin

from vtm_bt.errors import InputError, did_you_mean
from vtm_bt.trees import leaf_ports, params
from vtm_bt.trees.makers import MAKERS, attach_conditions, prepare
from vtm_bt.trees.nodes.base import Boarded
from vtm_bt.trees.nodes.conditions import CONDITIONS
from vtm_bt.trees.nodes.decorators import SubTree
from vtm_bt.trees.nodes.ports import ROOT, SUBTREES, Scope, reference
from vtm_bt.trees.registry import HOW_TO_REGISTER, Leaves
from vtm_bt.trees.spec import (
    BUILTIN_KINDS,
    KINDS,
    LEAF,
    SCOPED_SUBTREE,
    SUBTREE,
    TAGS,
    NodeSpec,
    Ref,
    TreeSpec,
)
from vtm_bt.trees.xml_format import parse_xml_text, read_elements
from vtm_bt.trees.yaml_format import parse_document, parse_yaml_text

LeafFactory = Callable[..., py_trees.behaviour.Behaviour]
"""A Behaviour subclass or ``functools.partial(cls, **defaults)``; called with name= and params."""

Registry = Mapping[str, LeafFactory]
"""Leaf name in the file -> factory; one registry per embodiment."""

#: A SubTree constant as BT.CPP stores it: an int, else a double, else the text.
_INT = re.compile(r"-?[0-9]+")
_DOUBLE = re.compile(r"[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?")
_LINE = re.compile(r"line ([0-9]+)")


@dataclass(frozen=True)
class Origin:
    """Where a built node is written, for traces (docs/reports.md, the header's nodes).

    Attributes:
        file: the tree file as it was named (an included file's path joined to its
            includer's folder); None for a tree built from a dict.
        line: the 1-based line of the node's element or key; None when only a key path is
            known.
        parameters: its parameters (leaves: as the factory received them, ports as written)
            or options (built-ins, defaults filled in; ``{key}`` ports as written), JSON-safe.
    """

    file: str | None
    line: int | None
    parameters: dict[str, Any]


@dataclass
class LoadedTree:
    """A tree built from a file, ready for ``py_trees.trees.BehaviourTree(root)``.

    Attributes:
        name: the tree's name (``name:``, the main BehaviorTree ID, or the file's stem).
        embodiment: the embodiment whose registry bound the leaves.
        root: the root behaviour.
        blackboard: initial blackboard values ``"/ns/key" -> value`` (subtrees' merged in;
            the including file wins; SubTree constants at their subtree's keys), not yet
            written to the blackboard.
        source: the file, or None when built from a dict.
        tree_id: the BehaviorTree ID that was built, for an XML file; None for YAML.
        origins: ``behaviour.id`` -> where that node is written, for every node built.
    """

    name: str
    embodiment: str
    root: py_trees.behaviour.Behaviour
    blackboard: dict[str, Any]
    source: Path | None
    tree_id: str | None = None
    origins: dict[UUID, Origin] = field(default_factory=dict)


def load_tree(path: str | Path, registries: Mapping[str, Registry],
              embodiment: str | None = None, tree_id: str | None = None) -> LoadedTree:
    """Load a YAML (``.yaml``/``.yml``) or BehaviorTree.CPP XML (``.xml``) tree file.

    Args:
        path: the tree file; other suffixes are sniffed (XML starts with ``<``).
        registries: embodiment name -> its leaf registry.
        embodiment: overrides the file's ``embodiment:`` (the ``--embodiment`` flag).
        tree_id: the BehaviorTree of an XML file to build (the ``--tree-id`` flag; default:
            ``main_tree_to_execute``, or the file's only tree).

    Returns:
        The built tree.

    Raises:
        InputError: a bad file, unknown embodiment, unknown leaf or parameter, wrong type,
            subtree cycle, ... naming the file, the line and what was expected.
    """
    path = Path(path)
    try:
        spec = read_spec(path, path, tree_id)
        return _build(spec, registries, embodiment, path.parent, (path.resolve(),), path)
    except RecursionError:  # a few thousand levels of nesting: no tree is that deep
        raise InputError(path, None, "a tree nested less deeply (nodes inside each other, "
                                     "hundreds of levels deep)") from None


def read_embodiment(path: str | Path) -> str | None:
    """The embodiment a tree file names (None when it names none), without building it (for
    XML, without choosing its tree: ``<root embodiment>``).

    Raises:
        InputError: as :func:`load_tree` for a file that cannot be read or parsed.
    """
    path = Path(path)
    text = _text(path, path)
    if _is_xml(path, text):
        return read_elements(text, str(path)).attrib.get("embodiment")
    return parse_yaml_text(text, str(path)).embodiment


def build_tree(doc: Mapping[str, Any], registries: Mapping[str, Registry],
               embodiment: str | None = None, source: str = "<dict>",
               base_dir: Path | None = None) -> LoadedTree:
    """Build a tree from a YAML-shaped dict (what a tree file holds), e.g. in tests.

    Args:
        doc: the tree document (``name``, ``embodiment``, ``blackboard``, ``root``).
        registries: embodiment name -> its leaf registry.
        embodiment: overrides the document's ``embodiment:``.
        source: the name used in errors (places are key paths such as ``root.sequence``).
        base_dir: directory that ``subtree: {file}`` paths are relative to (default: cwd).

    Raises:
        InputError: as :func:`load_tree`.
    """
    spec = parse_document(doc, source)
    return _build(spec, registries, embodiment, base_dir or Path.cwd(), (), None)


def _text(path: Path, shown: Path | str) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(shown, None, f"a readable tree file ({error})") from error


def _is_xml(path: Path, text: str) -> bool:
    suffix = path.suffix.lower()
    return suffix == ".xml" or (suffix not in (".yaml", ".yml") and text.lstrip()[:1] == "<")


def read_spec(path: Path, shown: Path | str, tree_id: str | None = None) -> TreeSpec:
    """A tree file read into its description, not built (``tree check`` and ``tree export``
    read it so too).

    Args:
        path: the file; ``shown``: its name in errors; ``tree_id``: the BehaviorTree of an
            XML file (refused for YAML, which holds one tree).

    Raises:
        InputError: an unreadable file, bad YAML or XML, an unknown tree id.
    """
    text = _text(path, shown)
    if _is_xml(path, text):
        return parse_xml_text(text, str(shown), file=path, tree_id=tree_id)
    if tree_id is not None:
        raise InputError("--tree-id", None, f"a BT.CPP XML file to pick a tree of, got the "
                         f"YAML file {shown} (one tree)")
    return parse_yaml_text(text, str(shown), default_name=path.stem)


def _build(spec: TreeSpec, registries: Mapping[str, Registry], embodiment: str | None,
           base_dir: Path, chain: tuple[Path, ...], source: Path | None) -> LoadedTree:
    chosen = choose_embodiment(spec, registries, embodiment)
    blackboard = dict(spec.blackboard)
    root_spec = inline_subtrees(spec.root, base_dir, chain, blackboard)
    builder = _Builder(Leaves(registries, chosen), chosen, blackboard, source is not None)
    return LoadedTree(name=spec.name, embodiment=chosen, root=builder.build(root_spec, ROOT),
                      blackboard=blackboard, source=source,
                      tree_id=spec.name if spec.xml else None, origins=builder.origins)


def choose_embodiment(spec: TreeSpec, registries: Mapping[str, Registry],
                      embodiment: str | None) -> str:
    """The embodiment a tree is built for: ``embodiment`` (``--embodiment``), else the file's,
    else the only registry's.

    Raises:
        InputError: none named and several known, or an unknown one (with a suggestion).
    """
    known = sorted(registries)
    chosen = embodiment or spec.embodiment
    if chosen is None:
        if len(known) == 1:
            return known[0]
        named = '<root embodiment="...">' if spec.xml else "'embodiment:'"
        raise InputError(spec.source, None, f"an embodiment ({named} in the file, or "
                         f"--embodiment), one of {', '.join(known)}")
    if chosen not in registries:
        origin, where = ("--embodiment", None) if embodiment else (spec.source,
                                                                   spec.embodiment_where)
        raise InputError(origin, where, f"an embodiment among {', '.join(known)}, got "
                         f"'{chosen}'" + did_you_mean(chosen, known))
    return chosen


def inline_subtrees(node: NodeSpec, base_dir: Path, chain: tuple[Path, ...],
                    blackboard: dict[str, Any]) -> NodeSpec:
    """Replace every YAML subtree node by the referenced file's root, recursively; the
    included files' ``blackboard:`` values join ``blackboard`` (the including file's win).

    Args:
        base_dir: the folder subtree ``file:`` paths are relative to; ``chain``: the files
            being included (resolved), to refuse a cycle.
    """
    if node.kind != SUBTREE:
        children = tuple(inline_subtrees(c, base_dir, chain, blackboard) for c in node.children)
        return replace(node, children=children) if children else node
    shown = base_dir / node.options["file"]
    target = shown.resolve()
    if target in chain:
        names = " -> ".join(p.name for p in (*chain, target))
        raise InputError(node.source, node.where, f"subtrees without a cycle, got {names}")
    if not target.is_file():
        raise InputError(node.source, node.where,
                         f"an existing tree file for subtree, '{node.options['file']}' not found")
    sub = read_spec(target, shown)
    for key, value in sub.blackboard.items():
        blackboard.setdefault(key, value)
    root = inline_subtrees(sub.root, target.parent, (*chain, target), blackboard)
    root = replace(root, conditions=(*root.conditions, *node.conditions))
    return replace(root, name=node.name) if node.name else root


def json_safe(value: Any) -> Any:
    """A parameter as JSON holds it: ``{key}`` references as written, tuples as lists, and
    anything else JSON lacks as its text."""
    if isinstance(value, Ref):
        return f"{{{value.key}}}"
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, Mapping):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return str(value)


def _constant(text: str) -> int | float | str:
    """A SubTree port's constant as BT.CPP stores it in the subtree's blackboard."""
    if _INT.fullmatch(text):
        return int(text)
    return float(text) if _DOUBLE.fullmatch(text) else text


class _Builder:
    """Builds py_trees behaviours from NodeSpecs with one embodiment's leaves.

    Args:
        leaves: the leaves the tree may use.
        embodiment: their embodiment's name.
        blackboard: the tree's initial values, to which SubTree constants are added.
        from_file: the nodes come from files (else from a dict: their origins name no file).

    Attributes:
        origins: ``behaviour.id`` -> Origin of every node built so far.
    """

    def __init__(self, leaves: Leaves, embodiment: str, blackboard: dict[str, Any],
                 from_file: bool = True) -> None:
        self.leaves = leaves
        self.embodiment = embodiment
        self.blackboard = blackboard
        self.from_file = from_file
        self.namespaces: set[str] = set()
        self.origins: dict[UUID, Origin] = {}

    def build(self, node: NodeSpec, scope: Scope) -> py_trees.behaviour.Behaviour:
        """One node and its children, in a blackboard scope."""
        parameters = node.options
        if node.kind == LEAF:
            built, parameters = self._leaf(node, scope)
        elif node.kind == SCOPED_SUBTREE:
            built = self._subtree(node, scope)
        else:
            children = [self.build(c, scope) for c in node.children]
            name = node.name or KINDS[node.kind].default_name
            built = MAKERS[node.kind](node, name, children, prepare(node))
        if isinstance(built, Boarded) and scope is not ROOT:
            built.scope = scope
        line = _LINE.match(node.where)
        self.origins[built.id] = Origin(node.source if self.from_file else None,
                                        int(line.group(1)) if line else None,
                                        json_safe(parameters))
        return attach_conditions(node, built, scope)

    def _subtree(self, node: NodeSpec, scope: Scope) -> SubTree:
        """A SubTree node over its tree, built in a scope of its own (BT.CPP's
        ``recursivelyCreateSubtree``)."""
        tree_id, ports = node.options["id"], node.options["ports"]
        name = node.name or tree_id
        segment = re.sub(r"[^A-Za-z0-9_-]", "_", node.name or f"{tree_id}_{len(self.namespaces)}")
        parent = scope.namespace if scope is not ROOT else SUBTREES
        namespace = f"{parent}/{segment}"
        if namespace in self.namespaces:
            raise InputError(node.source, node.where, "a SubTree name unique among the "
                             f"SubTrees of its tree (BT.CPP: a duplicate SubTree path), got a "
                             f"second '{name}'")
        self.namespaces.add(namespace)
        remap = {port: ref for port, text in ports.items()
                 if (ref := reference(text, port)) is not None}
        constants = {port: _constant(text) for port, text in ports.items() if port not in remap}
        inner = Scope(namespace, scope, remap, frozenset(constants), node.options["autoremap"])
        for port, value in constants.items():
            self.blackboard[inner.key(port)] = value
        return SubTree(name, self.build(node.children[0], inner), tree_id, dict(ports),
                       node.options["autoremap"], namespace)

    def _factory(self, node: NodeSpec) -> LeafFactory:
        assert node.leaf is not None
        option = node.class_param
        if option in node.params:
            return self.leaves.by_class(str(node.params[option]), node.source,
                                        node.place_of(option), option)
        found = self.leaves.by_name(node.leaf, node.source, node.where)
        if found is not None:
            return found
        builtin = list(TAGS) if node.tag else list(BUILTIN_KINDS)
        known = self.leaves.known()
        hint = did_you_mean(node.leaf, [*known, *builtin]) or (
            f" (the leaves: {', '.join(known)}; to add one, {HOW_TO_REGISTER})")
        if node.leaf[:1].islower() and not node.tag:
            raise InputError(node.source, node.where, f"a node kind of docs/trees.md "
                             f"({', '.join(BUILTIN_KINDS[:4])}, ...), got unknown "
                             f"'{node.leaf}'{hint}")
        if node.tag:
            raise InputError(node.source, node.where, "a BT.CPP 4 built-in or a leaf of "
                             f"embodiment '{self.embodiment}', got unknown <{node.leaf}>{hint}")
        raise InputError(node.source, node.where, f"a leaf of embodiment '{self.embodiment}' "
                         f"(or 'class:'), got unknown leaf '{node.leaf}'{hint}")

    def _leaf(self, node: NodeSpec,
              scope: Scope) -> tuple[py_trees.behaviour.Behaviour, dict[str, Any]]:
        """The leaf, and its parameters as its factory received them (ports as written)."""
        assert node.leaf is not None
        factory = self._factory(node)
        accepted = params.accepted_parameters(factory)
        cls = params.behaviour_class(factory)
        ports: dict[str, Any] = {}
        if cls is not None and issubclass(cls, PortsMixin):
            ports = {**cls.input_ports(), **cls.output_ports()}
        own = leaf_ports.ports_of(cls)
        kwargs: dict[str, Any] = {}
        remaps: dict[str, str] = {}
        wired: dict[str, str] = {}
        for key, value in node.params.items():
            name = reference(value, key)
            if key == node.class_param:
                continue
            if key in ports:
                remaps[key] = self._port(node, key, value, ports[key].data_type, scope)
            elif key in own and name is not None:
                wired[key] = name
            elif isinstance(own.get(key), leaf_ports.EntryPort):
                raise InputError(node.source, node.place_of(key), f"a {{key}} naming the entry "
                                 f"for port '{key}' of {node.owner}, got {value!r}")
            elif name is not None:
                listed = ", ".join(own) or "none"
                raise InputError(node.source, node.place_of(key), f"a value for '{key}' of "
                                 f"{node.owner} ({{key}} references are only for ports; its "
                                 f"ports: {listed}), got {value!r}")
            elif key in accepted.hints:
                kwargs[key] = self._value(node, key, value, accepted.hints[key])
            elif accepted.open_kwargs:
                kwargs[key] = value
            else:
                known = sorted({*accepted.hints, *ports, *own})
                listed = ", ".join(known) if known else "no parameters"
                raise InputError(node.source, node.place_of(key), f"a parameter of "
                                 f"{node.owner} ({listed}), got '{key}'"
                                 + did_you_mean(key, [*known, *CONDITIONS]))
        missing = sorted(accepted.required - set(kwargs))
        if missing:
            hint = params.describe(accepted.hints[missing[0]])
            raise InputError(node.source, node.where,
                             f"parameter '{missing[0]}' ({hint}) for {node.owner}")
        if ports and accepted.open_kwargs:
            kwargs["behaviour_class_name"] = node.leaf
        try:
            behaviour = factory(name=node.name or node.leaf, **kwargs)
        except (ValueError, TypeError) as error:
            raise InputError(node.source, node.where,
                             f"parameters {node.owner} accepts ({error})") from error
        if not isinstance(behaviour, py_trees.behaviour.Behaviour):
            raise InputError(node.source, node.where, f"{node.owner} to make a py_trees "
                             f"Behaviour, its factory made {type(behaviour).__name__}")
        if ports:
            self._setup_ports(behaviour, remaps, scope)
        if wired:
            leaf_ports.wire(behaviour, wired, accepted.hints, scope)
        given = {key: kwargs.get(key, value) for key, value in node.params.items()
                 if key != node.class_param}
        return behaviour, given

    def _setup_ports(self, leaf: Any, remaps: dict[str, str], scope: Scope) -> None:
        """py_trees' ``setup_ports``; the constants it stores on the blackboard are kept in the
        tree's initial values too, so that a runner that clears the blackboard restores them."""
        leaf.setup_ports(port_remappings=remaps, subtree_namespace=scope.namespace)
        client = leaf.blackboard_client
        for port, remap in remaps.items():
            if CONST_PREFIX in remap:
                key = client.remappings[client.absolute_name(port)]
                self.blackboard[key] = py_trees.blackboard.Blackboard.get(key)

    def _value(self, node: NodeSpec, key: str, value: Any, hint: Any) -> Any:
        try:
            if node.params_are_text and isinstance(value, str):
                return params.from_text(value, hint)
            return params.coerce(value, hint)
        except params.TypeMismatch as error:
            raise InputError(node.source, node.place_of(key), f"expected {error} for '{key}', "
                             f"got {params.type_name(value)} {value!r} ({node.owner})"
                             ) from error
        except params.OutOfRange as error:
            raise InputError(node.source, node.place_of(key), f"expected {error} for '{key}', "
                             f"got {error.value!r} ({node.owner})") from error

    def _port(self, node: NodeSpec, key: str, value: Any, hint: Any, scope: Scope) -> str:
        """Return the blackboard key a py_trees port is wired to: ``{key}`` (resolved in the
        node's scope), or a checked constant."""
        name = reference(value, key)
        if name is not None:
            return scope.key(name)
        checked = self._value(node, key, value, hint)
        items = checked if isinstance(checked, list | tuple) else [checked]
        if any(isinstance(i, list | tuple | Mapping) for i in items):
            raise InputError(node.source, node.place_of(key), f"a '{{/blackboard/key}}' or a "
                             f"scalar or flat list for port '{key}' of {node.owner}")
        text = ";".join(str(i) for i in items)
        return f"/{CONST_PREFIX}{text.replace('.', DOT_REPLACEMENT)}"
