"""Tree files -> py_trees: the one entry point for YAML and BehaviorTree.CPP XML trees.

A file is read into the format-independent :class:`~vtm_bt.trees.spec.TreeSpec`
(``yaml_format`` or ``xml_format``), ``subtree: {file}`` nodes are replaced by the other file's
root (cycles are errors naming the chain), and the spec is built into py_trees composites,
decorators and leaves: every kind of ``spec.KINDS`` by its maker (``makers.MAKERS``: py_trees'
own nodes, or BehaviorTree.CPP's built-ins from ``vtm_bt.trees.nodes``), scripts parsed, and the
BT.CPP pre/post-condition scripts attached to the node that carries them. Leaves are looked up
by name in the chosen embodiment's registry; their parameters are checked against what the
factory accepts (``params``) before anything is constructed, so every bad file fails with one
:class:`~vtm_bt.errors.InputError` naming the file, the line and what was expected.

Reused from py_trees 2.6: its composites, decorators and parallel policies; its typed ports -
a leaf that is a ``PortsMixin`` gets ``setup_ports()`` with the ``{key}`` remappings and
constants given as its port parameters, exactly as py_trees' own XML parser wires them (note
that ports store constants and output defaults on the py_trees blackboard at that moment);
and ``ports_utils.convert_str_to_type`` for XML attribute strings. Not reused: the
``py_trees.parsers`` XML parser itself (see ``xml_format`` for why).

Nothing else is written to the py_trees blackboard: the file's ``blackboard:`` values come back in
:attr:`LoadedTree.blackboard` for the caller to set. Leaves receive their per-run resources
(``driver``, ``actuators``, ``indexed_map``) later through ``setup(**kwargs)``; so do the timing
built-ins (Delay, Timeout, Sleep), which take their clock from ``driver``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import py_trees
from py_trees.ports import CONST_PREFIX, DOT_REPLACEMENT, PortsMixin

from vtm_bt.errors import InputError, did_you_mean
from vtm_bt.trees import params
from vtm_bt.trees.makers import MAKERS, attach_conditions, prepare
from vtm_bt.trees.nodes.conditions import CONDITIONS
from vtm_bt.trees.spec import BUILTIN_KINDS, KINDS, LEAF, SUBTREE, TAGS, NodeSpec, TreeSpec
from vtm_bt.trees.xml_format import parse_xml_text
from vtm_bt.trees.yaml_format import parse_document, parse_yaml_text

LeafFactory = Callable[..., py_trees.behaviour.Behaviour]
"""A Behaviour subclass or ``functools.partial(cls, **defaults)``; called with name= and params."""

Registry = Mapping[str, LeafFactory]
"""Leaf name in the file -> factory; one registry per embodiment."""

@dataclass
class LoadedTree:
    """A tree built from a file, ready for ``py_trees.trees.BehaviourTree(root)``.

    Attributes:
        name: the tree's name (``name:``, the main BehaviorTree ID, or the file's stem).
        embodiment: the embodiment whose registry bound the leaves.
        root: the root behaviour.
        blackboard: initial blackboard values ``"/ns/key" -> value`` (subtrees' merged in;
            the including file wins), not yet written to the blackboard.
        source: the file, or None when built from a dict.
    """

    name: str
    embodiment: str
    root: py_trees.behaviour.Behaviour
    blackboard: dict[str, Any]
    source: Path | None


def load_tree(path: str | Path, registries: Mapping[str, Registry],
              embodiment: str | None = None) -> LoadedTree:
    """Load a YAML (``.yaml``/``.yml``) or BehaviorTree.CPP XML (``.xml``) tree file.

    Args:
        path: the tree file; other suffixes are sniffed (XML starts with ``<``).
        registries: embodiment name -> its leaf registry.
        embodiment: overrides the file's ``embodiment:`` (the ``--embodiment`` flag).

    Returns:
        The built tree.

    Raises:
        InputError: a bad file, unknown embodiment, unknown leaf or parameter, wrong type,
            subtree cycle, ... naming the file, the line and what was expected.
    """
    path = Path(path)
    spec = _read(path, path)
    return _build(spec, registries, embodiment, path.parent, (path.resolve(),), path)


def read_embodiment(path: str | Path) -> str | None:
    """The ``embodiment:`` a tree file names (None when it names none), without building it.

    Raises:
        InputError: as :func:`load_tree` for a file that cannot be read or parsed.
    """
    return _read(Path(path), Path(path)).embodiment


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


def _read(path: Path, shown: Path | str) -> TreeSpec:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(shown, None, f"a readable tree file ({error})") from error
    suffix = path.suffix.lower()
    is_xml = suffix == ".xml" or (suffix not in (".yaml", ".yml") and text.lstrip()[:1] == "<")
    if is_xml:
        return parse_xml_text(text, str(shown))
    return parse_yaml_text(text, str(shown), default_name=path.stem)


def _build(spec: TreeSpec, registries: Mapping[str, Registry], embodiment: str | None,
           base_dir: Path, chain: tuple[Path, ...], source: Path | None) -> LoadedTree:
    chosen = _choose_embodiment(spec, registries, embodiment)
    blackboard = dict(spec.blackboard)
    root_spec = _inline_subtrees(spec.root, base_dir, chain, blackboard)
    builder = _Builder(registries[chosen], chosen)
    return LoadedTree(name=spec.name, embodiment=chosen, root=builder.build(root_spec),
                      blackboard=blackboard, source=source)


def _choose_embodiment(spec: TreeSpec, registries: Mapping[str, Registry],
                       embodiment: str | None) -> str:
    known = sorted(registries)
    chosen = embodiment or spec.embodiment
    origin = "--embodiment" if embodiment else spec.source
    if chosen is None:
        if len(known) == 1:
            return known[0]
        raise InputError(spec.source, None, "an embodiment ('embodiment:' in the file or "
                         f"--embodiment), one of {', '.join(known)}")
    if chosen not in registries:
        raise InputError(origin, None, f"an embodiment among {', '.join(known)}, got "
                         f"'{chosen}'" + did_you_mean(chosen, known))
    return chosen


def _inline_subtrees(node: NodeSpec, base_dir: Path, chain: tuple[Path, ...],
                     blackboard: dict[str, Any]) -> NodeSpec:
    """Replace every subtree node by the referenced file's root, recursively."""
    if node.kind != SUBTREE:
        children = tuple(_inline_subtrees(c, base_dir, chain, blackboard) for c in node.children)
        return replace(node, children=children) if children else node
    shown = base_dir / node.options["file"]
    target = shown.resolve()
    if target in chain:
        names = " -> ".join(p.name for p in (*chain, target))
        raise InputError(node.source, node.where, f"subtrees without a cycle, got {names}")
    if not target.is_file():
        raise InputError(node.source, node.where,
                         f"an existing tree file for subtree, '{node.options['file']}' not found")
    sub = _read(target, shown)
    for key, value in sub.blackboard.items():
        blackboard.setdefault(key, value)
    root = _inline_subtrees(sub.root, target.parent, (*chain, target), blackboard)
    root = replace(root, conditions=(*root.conditions, *node.conditions))
    return replace(root, name=node.name) if node.name else root


class _Builder:
    """Builds py_trees behaviours from NodeSpecs with one embodiment's registry."""

    def __init__(self, registry: Registry, embodiment: str) -> None:
        self.registry = registry
        self.embodiment = embodiment

    def build(self, node: NodeSpec) -> py_trees.behaviour.Behaviour:
        if node.kind == LEAF:
            return attach_conditions(node, self._leaf(node))
        children = [self.build(c) for c in node.children]
        name = node.name or KINDS[node.kind].default_name
        built = MAKERS[node.kind](node, name, children, prepare(node))
        return attach_conditions(node, built)

    def _factory(self, node: NodeSpec) -> LeafFactory:
        assert node.leaf is not None
        dotted = node.params.get("class")
        if dotted is not None:
            try:
                return params.import_behaviour(str(dotted))
            except params.TypeMismatch as error:
                raise InputError(node.source, node.place_of("class"), str(error)) from error
        if node.leaf in self.registry:
            return self.registry[node.leaf]
        builtin = list(TAGS) if node.params_are_text else list(BUILTIN_KINDS)
        hint = did_you_mean(node.leaf, [*self.registry, *builtin])
        if node.leaf[:1].islower() and not node.params_are_text:
            raise InputError(node.source, node.where, f"a node kind of docs/trees.md "
                             f"({', '.join(BUILTIN_KINDS[:4])}, ...), got unknown "
                             f"'{node.leaf}'{hint}")
        raise InputError(node.source, node.where, f"a leaf of embodiment '{self.embodiment}' "
                         f"(or 'class:'), got unknown leaf '{node.leaf}'{hint}")

    def _leaf(self, node: NodeSpec) -> py_trees.behaviour.Behaviour:
        assert node.leaf is not None
        factory = self._factory(node)
        accepted = params.accepted_parameters(factory)
        cls = params.behaviour_class(factory)
        ports: dict[str, Any] = {}
        if cls is not None and issubclass(cls, PortsMixin):
            ports = {**cls.input_ports(), **cls.output_ports()}
        kwargs: dict[str, Any] = {}
        remaps: dict[str, str] = {}
        for key, value in node.params.items():
            if key == "class":
                continue
            if key in ports:
                remaps[key] = self._port(node, key, value, ports[key].data_type)
            elif _is_key_reference(value):
                raise InputError(node.source, node.place_of(key), f"a value for '{key}' of leaf "
                                 f"'{node.leaf}' ({{key}} references are only for typed ports), "
                                 f"got {value!r}")
            elif key in accepted.hints:
                kwargs[key] = self._value(node, key, value, accepted.hints[key])
            elif accepted.open_kwargs:
                kwargs[key] = value
            else:
                known = sorted({*accepted.hints, *ports})
                listed = ", ".join(known) if known else "no parameters"
                raise InputError(node.source, node.place_of(key), f"a parameter of leaf "
                                 f"'{node.leaf}' ({listed}), got '{key}'"
                                 + did_you_mean(key, [*known, *CONDITIONS]))
        missing = sorted(accepted.required - set(kwargs))
        if missing:
            hint = params.describe(accepted.hints[missing[0]])
            raise InputError(node.source, node.where,
                             f"parameter '{missing[0]}' ({hint}) for leaf '{node.leaf}'")
        if ports and accepted.open_kwargs:
            kwargs["behaviour_class_name"] = node.leaf
        try:
            behaviour = factory(name=node.name or node.leaf, **kwargs)
        except (ValueError, TypeError) as error:
            raise InputError(node.source, node.where,
                             f"parameters leaf '{node.leaf}' accepts ({error})") from error
        if not isinstance(behaviour, py_trees.behaviour.Behaviour):
            raise InputError(node.source, node.where, f"leaf '{node.leaf}' to make a py_trees "
                             f"Behaviour, its factory made {type(behaviour).__name__}")
        if ports:
            behaviour.setup_ports(port_remappings=remaps, subtree_namespace="/")  # type: ignore[attr-defined]
        return behaviour

    def _value(self, node: NodeSpec, key: str, value: Any, hint: Any) -> Any:
        try:
            if node.params_are_text and isinstance(value, str):
                return params.from_text(value, hint)
            return params.coerce(value, hint)
        except params.TypeMismatch as error:
            raise InputError(node.source, node.place_of(key), f"expected {error} for '{key}', "
                             f"got {params.type_name(value)} {value!r} (leaf '{node.leaf}')"
                             ) from error

    def _port(self, node: NodeSpec, key: str, value: Any, hint: Any) -> str:
        """Return the blackboard key a port is wired to: ``{key}``, or a checked constant."""
        if _is_key_reference(value):
            return value[1:-1]
        checked = self._value(node, key, value, hint)
        items = checked if isinstance(checked, list | tuple) else [checked]
        if any(isinstance(i, list | tuple | Mapping) for i in items):
            raise InputError(node.source, node.place_of(key), f"a '{{/blackboard/key}}' or a "
                             f"scalar or flat list for port '{key}' of leaf '{node.leaf}'")
        text = ";".join(str(i) for i in items)
        return f"/{CONST_PREFIX}{text.replace('.', DOT_REPLACEMENT)}"


def _is_key_reference(value: Any) -> bool:
    """True for a BehaviorTree.CPP blackboard reference such as ``{/nav/path}``."""
    return isinstance(value, str) and len(value) > 2 and value[0] == "{" and value[-1] == "}"
