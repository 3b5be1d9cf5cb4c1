"""Tree files are data, not code: a leaf class comes only from a registry (vtm_bt.trees.registry).

Once, ``class:`` imported any module a tree file named (``Explore: {class: this.Nope}`` printed
the Zen of Python). Now a class path must be one the embodiments bind, one of py_trees' stock
behaviours, or an installed plugin's entry point (group ``vtm_bt.leaves``), and any other is
refused before anything is imported.
"""

from __future__ import annotations

import sys
from importlib import metadata
from pathlib import Path

import py_trees
import pytest

from behaviours.motion import Explore
from vtm_bt.embodiment.profiles import REGISTRIES
from vtm_bt.errors import InputError
from vtm_bt.trees import build_tree, load_tree
from vtm_bt.trees import registry as leaf_registry

PLUGIN = '''
import py_trees

class Beep(py_trees.behaviours.Success):
    """A plugin's leaf."""

    def __init__(self, name: str = "Beep", pitch: float = 440.0) -> None:
        super().__init__(name)
        self.pitch = pitch

NOT_A_LEAF = 3
'''


def tree(leaf: dict) -> dict:
    return {"embodiment": "nao", "root": {"sequence": {"children": [{"Stop": {}}, leaf]}}}


@pytest.mark.parametrize("dotted", ["this.Nope", "os.system", "subprocess.Popen",
                                    "behaviours.motion.math"])
def test_an_unregistered_class_is_refused_before_anything_is_imported(tmp_path, dotted) -> None:
    module = dotted.rpartition(".")[0]
    sys.modules.pop("this", None)
    before = set(sys.modules)
    path = tmp_path / "evil.yaml"
    path.write_text(f"embodiment: nao\nroot:\n  Explore: {{class: {dotted}}}\n")
    with pytest.raises(InputError) as caught:
        load_tree(path, REGISTRIES)
    assert set(sys.modules) == before and "this" not in sys.modules, module
    message = str(caught.value)
    assert message.startswith(f"{path}:line 3: a registered leaf class for 'class' (one of the "
                              f"embodiments' leaves, py_trees' stock behaviours or a plugin's), "
                              f"got '{dotted}'"), message
    assert message.endswith("; to use another class, bind it in an embodiment "
                            "(vtm_bt/embodiment/profiles.py) or declare it in the entry-point "
                            "group 'vtm_bt.leaves' of an installed package (docs/extending.md)")


def test_the_xml_spelling_is_refused_the_same_way(tmp_path) -> None:
    sys.modules.pop("this", None)
    path = tmp_path / "evil.xml"
    path.write_text('<root BTCPP_format="4" embodiment="nao"><BehaviorTree ID="t">\n'
                    '<Explore _class="this.Nope"/></BehaviorTree></root>')
    with pytest.raises(InputError, match=r"evil\.xml:line 2: a registered leaf class for "
                                         r"'_class' .* got 'this\.Nope'"):
        load_tree(path, REGISTRIES)
    assert "this" not in sys.modules
    path.write_text('<root BTCPP_format="4" embodiment="nao"><BehaviorTree ID="t">\n'
                    '<Explore class="behaviours.motion.Explore"/></BehaviorTree></root>')
    with pytest.raises(InputError, match=r"line 2: '_class' to pick the class of leaf <Explore>, "
                                         r"got 'class' \(BT\.CPP refuses it as a port the leaf "
                                         r"does not declare\)"):
        load_tree(path, REGISTRIES)


def test_registered_classes_are_usable_by_path(tmp_path) -> None:
    nudge, = build_tree(tree({"Nudge": {"class": "behaviours.motion.Explore", "turn": 20}}),
                        REGISTRIES).root.children[1:]
    assert type(nudge) is Explore and nudge.name == "Nudge"  # the class's defaults, not a binding
    path = tmp_path / "stock.xml"
    path.write_text('<root BTCPP_format="4" embodiment="nao"><BehaviorTree ID="t"><Sequence>'
                    '<Guard _class="py_trees.behaviours.StatusQueue" queue="failure" '
                    'eventually="success"/></Sequence></BehaviorTree></root>')
    guard = load_tree(path, REGISTRIES).root.children[0]
    assert type(guard) is py_trees.behaviours.StatusQueue and guard.name == "Guard"


@pytest.fixture
def plugin(tmp_path, monkeypatch) -> str:
    """A package ``vtmbt_plugin_demo`` on the path, declaring two entry points (not imported)."""
    (tmp_path / "vtmbt_plugin_demo.py").write_text(PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "vtmbt_plugin_demo", raising=False)
    points = [metadata.EntryPoint(name, value, leaf_registry.GROUP) for name, value in (
        ("Beep", "vtmbt_plugin_demo:Beep"), ("Three", "vtmbt_plugin_demo:NOT_A_LEAF"),
        ("Broken", "vtmbt_no_such_module:Leaf"))]
    monkeypatch.setattr(leaf_registry.metadata, "entry_points",
                        lambda group: [p for p in points if p.group == group])
    return "vtmbt_plugin_demo"


def test_a_plugin_leaf_is_imported_only_when_a_tree_names_it(plugin) -> None:
    build_tree(tree({"Explore": {}}), REGISTRIES)
    assert plugin not in sys.modules
    beep = build_tree(tree({"Beep": {"pitch": 880}}), REGISTRIES).root.children[1]
    assert (type(beep).__name__, beep.pitch) == ("Beep", 880.0)
    by_path = build_tree(tree({"B": {"class": "vtmbt_plugin_demo.Beep"}}), REGISTRIES)
    assert type(by_path.root.children[1]) is type(beep)


def test_a_broken_plugin_is_an_input_error(plugin) -> None:
    with pytest.raises(InputError, match=r"root\.sequence\.children\[1\]\.Broken: plugin leaf "
                                         r"'Broken' \(vtmbt_no_such_module:Leaf, group "
                                         r"'vtm_bt\.leaves'\) to load, it failed: No module"):
        build_tree(tree({"Broken": {}}), REGISTRIES)
    with pytest.raises(InputError, match=r"plugin leaf 'Three' \(vtmbt_plugin_demo:NOT_A_LEAF\) "
                                         r"to be a py_trees Behaviour subclass"):
        build_tree(tree({"Three": {}}), REGISTRIES)


def test_an_embodiment_binding_wins_over_a_plugin_of_the_same_name(plugin, monkeypatch) -> None:
    points = [metadata.EntryPoint("Explore", "vtmbt_plugin_demo:Beep", leaf_registry.GROUP)]
    monkeypatch.setattr(leaf_registry.metadata, "entry_points", lambda group: points)
    assert type(build_tree(tree({"Explore": {}}), REGISTRIES).root.children[1]) is Explore


def test_an_unknown_leaf_lists_the_leaves_when_none_is_close(tmp_path) -> None:
    with pytest.raises(InputError) as caught:
        build_tree(tree({"Frobnicate": {}}), REGISTRIES)
    assert str(caught.value).endswith(
        "a leaf of embodiment 'nao' (or 'class:'), got unknown leaf 'Frobnicate' (the leaves: "
        "AtTarget, CorrectOrientation, Detect, EstimateLocation, Explore, FollowRoute, "
        "LookAround, ObstacleAvoid, StepForward, Stop; to add one, bind it in an embodiment "
        "(vtm_bt/embodiment/profiles.py) or declare it in the entry-point group "
        "'vtm_bt.leaves' of an installed package (docs/extending.md))")
    path: Path = tmp_path / "t.xml"
    path.write_text('<root BTCPP_format="4" embodiment="nao"><BehaviorTree ID="t">\n'
                    "<StepFoward/></BehaviorTree></root>")
    with pytest.raises(InputError, match=r"t\.xml:line 2: a BT\.CPP 4 built-in or a leaf of "
                                         r"embodiment 'nao', got unknown <StepFoward> \(did you "
                                         r"mean 'StepForward'\?\)$"):
        load_tree(path, REGISTRIES)
