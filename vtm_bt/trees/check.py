"""``vtm-bt tree check``: every error of a tree file, not only the first.

The loader stops at the first error. Here the file is read (an error that leaves it unreadable
- bad YAML or XML, a node that is not one, an unknown top-level key, a bad option of a built-in:
the readers check these - is the only one), each subtree file inlined on its own (a missing or
unreadable one is one error, and its nodes are not checked), then every node is built on its
own: a leaf by itself, any other node over stand-in children (``always_success`` nodes of the
same names), so that one bad leaf hides no other error. When every node builds alone but the
whole tree does not (a duplicate SubTree name), the loader's error is the one reported.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping
from dataclasses import replace
from pathlib import Path

from vtm_bt.errors import InputError
from vtm_bt.trees import loader
from vtm_bt.trees.loader import Registry
from vtm_bt.trees.nodes.ports import ROOT
from vtm_bt.trees.registry import Leaves
from vtm_bt.trees.spec import KINDS, LEAF, SUBTREE, NodeSpec

STAND_IN = "always_success"
"""The kind that stands in for a node's children while the node itself is checked."""


def check_tree(path: str | Path, registries: Mapping[str, Registry],
               embodiment: str | None = None, tree_id: str | None = None
               ) -> tuple[list[InputError], int]:
    """Check a tree file as ``run`` would load it.

    Args:
        path: the tree file.
        registries: embodiment name -> its leaf registry.
        embodiment: overrides the file's embodiment (``--embodiment``).
        tree_id: the BehaviorTree of an XML file (``--tree-id``).

    Returns:
        The errors in file order (the file's own first, then each subtree file's), and the
        number of nodes of the built tree (0 when there are errors).
    """
    path = Path(path)
    try:
        loaded = loader.load_tree(path, registries, embodiment, tree_id=tree_id)
        return [], sum(1 for _ in loaded.root.iterate())
    except InputError as error:
        first = error
    try:
        spec = loader.read_spec(path, path, tree_id)
        chosen = loader.choose_embodiment(spec, registries, embodiment)
        leaves = Leaves(registries, chosen)
        errors = list(_node_errors(spec.root, path.parent, (path.resolve(),), leaves, chosen))
    except InputError as error:
        return [error], 0
    except RecursionError:  # nested thousands deep: the loader's one error says so
        return [first], 0
    files = list(dict.fromkeys([str(path), *(e.source for e in errors)]))
    return sorted(errors or [first], key=lambda e: (files.index(e.source), _line(e))), 0


def _line(error: InputError) -> int:
    """The line an error names (0 for the whole file or a place without a line)."""
    found = re.match(r"line (\d+)", str(error.where or ""))
    return int(found.group(1)) if found else 0


def _node_errors(node: NodeSpec, base_dir: Path, chain: tuple[Path, ...], leaves: Leaves,
                 embodiment: str) -> Iterator[InputError]:
    """The errors of one node and of the nodes under it, each built on its own."""
    if node.kind == SUBTREE:
        try:
            node = loader.inline_subtrees(node, base_dir, chain, {})
        except InputError as error:
            yield error
            return
    alone = node if node.kind == LEAF else replace(node, children=tuple(
        NodeSpec(kind=STAND_IN, source=c.source, where=c.where,
                 name=c.name or (KINDS[c.kind].default_name if c.kind in KINDS else c.leaf))
        for c in node.children))
    try:
        loader._Builder(leaves, embodiment, {}).build(alone, ROOT)
    except InputError as error:
        yield error
    for child in node.children:
        yield from _node_errors(child, base_dir, chain, leaves, embodiment)
