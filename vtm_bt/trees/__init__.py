"""Tree files (YAML, BehaviorTree.CPP XML) -> py_trees behaviour trees; see ``loader``."""

from vtm_bt.trees.loader import LeafFactory, LoadedTree, Registry, build_tree, load_tree

__all__ = ["LeafFactory", "LoadedTree", "Registry", "build_tree", "load_tree"]
