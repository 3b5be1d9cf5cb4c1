"""The tree tools of the command line (docs/cli.md#tree): ``tree check``, ``tree show``,
``tree nodes``, ``tree export`` - no map and no world - and ``run --tick-while-running``."""

from __future__ import annotations

import io
import json
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import py_trees
import pytest

from vtm_bt.cli import main
from vtm_bt.embodiment.profiles import REGISTRIES
from vtm_bt.trees import params
from vtm_bt.trees.loader import load_tree
from vtm_bt.trees.nodes.ports import Port
from vtm_bt.trees.spec import KINDS, TAGS

SHIPPED = sorted((Path(__file__).resolve().parents[1] / "trees").glob("*.yaml"))

TINY_WORLD = """\
world: {name: tiny, size: [3, 2], wall_height: 2.0, seed: 3}
walls:
  - points: [[0, 0], [3, 0], [3, 2], [0, 2], [0, 0]]
    texture: {kind: plain, shade: 205}
landmarks:
  - {name: e1, segment: [[2.99, 0.6], [2.99, 1.4]], bottom: 0.2, top: 0.9,
     texture: {kind: procedural, seed: 64}}
start: [0.8, 1.0, 0]
paths:
  p:
    route: [[0.8, 1.0], [1.2, 1.0]]
    locations: [[0.8, 1.0, 0], [1.2, 1.0, 0]]
    target: {center: [1.2, 1.0], radius: 0.3}
"""
"""A world whose path the Pioneer teaches in a fraction of a second (two locations)."""


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The tiny world and its map, taught with the Pioneer."""
    folder = tmp_path_factory.mktemp("tiny")
    world = write(folder, "tiny.yaml", TINY_WORLD)
    assert main(["teach", str(world), "--embodiment", "pioneer", "-o",
                 str(folder / "tiny.vtm")]) == 0
    return world, folder / "tiny.vtm"


# -- run --tick-while-running ----------------------------------------------------------------

def run_report(tiny: tuple[Path, Path], tree: Path, *options: str) -> tuple[int, dict]:
    world, map_file = tiny
    report = tree.with_suffix(".json")
    code = main(["run", str(tree), "--world", str(world), "--map", str(map_file),
                 "--report", str(report), *options])
    return code, json.loads(report.read_text())


def test_tick_while_running_ends_a_tree_that_returns_failure(tiny, tmp_path, capsys) -> None:
    tree = write(tmp_path, "fails.yaml", "embodiment: pioneer\nroot:\n  sequence:\n"
                 "    memory: true\n    children: [StepForward: {}, always_failure: {}]\n")
    code, report = run_report(tiny, tree, "--tick-while-running")
    # ticks 1-2: the 5 cm step runs; tick 3: it succeeds, and AlwaysFailure fails
    assert (code, report["reached"], report["failure"]) == (1, False, "the tree returned FAILURE")
    assert (report["ticks"], report["steps"]) == (3, 1)
    assert "NOT REACHED (the tree returned FAILURE)" in capsys.readouterr().out


def test_tick_while_running_ends_a_tree_that_returns_success(tiny, tmp_path) -> None:
    tree = write(tmp_path, "steps.yaml", "embodiment: pioneer\nroot:\n  StepForward: {}\n")
    code, report = run_report(tiny, tree, "--tick-while-running")
    assert (code, report["failure"], report["steps"]) == (0, "the tree returned SUCCESS", 1)
    assert report["tree_status"] == "SUCCESS" and not report["reached"]
    # without it the tree is ticked again and again, until a budget is spent
    code, report = run_report(tiny, tree, "--max-steps", "3")
    assert (code, report["failure"], report["steps"]) == (1, "step budget spent (3 steps)", 3)


def test_tick_while_running_reaches_as_before(tiny, tmp_path) -> None:
    tree = write(tmp_path, "walk.yaml", "embodiment: pioneer\nroot:\n  sequence:\n"
                 "    memory: true\n    children: [StepForward: {step: 0.4}, Stop: {}]\n")
    code, report = run_report(tiny, tree, "--tick-while-running")
    assert (code, report["reached"], report["failure"], report["steps"]) == (0, True, None, 1)


# -- tree show -------------------------------------------------------------------------------

def test_show_draws_text_and_dot(tmp_path, capsys) -> None:
    text, dot = tmp_path / "tree.txt", tmp_path / "tree.dot"
    assert main(["tree", "show", "nao_navigate", "-o", str(text)]) == 0
    assert main(["tree", "show", "nao_navigate", "--embodiment", "pioneer", "-o", str(dot)]) == 0
    drawing = text.read_text(encoding="utf-8")
    assert drawing.splitlines()[0] == "[o] Navigate"
    assert "    {-} Visual step\n        --> LookAround\n" in drawing
    graph = dot.read_text()
    assert graph.startswith("digraph pastafarianism {") and '"Visual step" -> LookAround' in graph
    assert "drawn to" in capsys.readouterr().out


@pytest.mark.parametrize("suffix", [".svg", ".png"])
def test_show_draws_pictures_with_graphviz(tmp_path, capsys, suffix: str) -> None:
    out = tmp_path / f"tree{suffix}"
    code = main(["tree", "show", "nao_navigate", "-o", str(out)])
    if shutil.which("dot") is None:
        assert code == 2 and not out.exists()
        assert "Graphviz's 'dot' program" in capsys.readouterr().err
        pytest.skip("Graphviz's dot is not installed")
    assert code == 0 and out.stat().st_size > 0


def test_show_refuses_an_unknown_suffix(tmp_path, capsys) -> None:
    assert main(["tree", "show", "nao_navigate", "-o", str(tmp_path / "tree.pdf")]) == 2
    assert "a .txt, .dot, .svg, .png file for -o" in capsys.readouterr().err


# -- tree nodes ------------------------------------------------------------------------------

@pytest.mark.parametrize("embodiment", sorted(REGISTRIES))
def test_nodes_writes_every_leaf_with_its_ports(tmp_path, embodiment: str) -> None:
    out = tmp_path / "palette.xml"
    assert main(["tree", "nodes", "--embodiment", embodiment, "-o", str(out)]) == 0
    root = ET.parse(out).getroot()
    assert (root.tag, root.attrib) == ("root", {"BTCPP_format": "4"})
    (model,) = root
    assert model.tag == "TreeNodesModel"
    registry = REGISTRIES[embodiment]
    # every leaf, and the built-ins BT.CPP lacks (Nav2's), sorted by ID as BT.CPP sorts them
    assert [(m.tag, m.get("ID")) for m in model] == sorted(
        [*(("Action", leaf) for leaf in registry), ("Control", "PipelineSequence"),
         ("Decorator", "RateController"), ("Control", "RecoveryNode"),
         ("Control", "RoundRobin")], key=lambda item: item[1])
    recovery = model.find("Control[@ID='RecoveryNode']/input_port")
    assert recovery.attrib == {"name": "number_of_retries", "type": "int", "default": "1"}
    for element in model.iter("Action"):
        hints = params.accepted_parameters(registry[element.get("ID")]).hints
        ports = [p.get("name") for p in element.iter("input_port")]
        assert ports[:len(hints)] == list(hints), element.get("ID")  # then the entry ports
        assert element.find("MetadataFields/Metadata").get("description")
    # the entries a leaf declares as ports: written by EstimateLocation, read by AtTarget
    estimate = {"name": "estimate", "default": "{/localisation/estimate}"}
    assert model.find("Action[@ID='EstimateLocation']/output_port").attrib == estimate
    assert model.find("Action[@ID='AtTarget']/input_port[@name='estimate']").attrib == estimate
    look = {p.get("name"): p for p in model.find("Action[@ID='LookAround']")}
    assert look["yaws"].get("type") == "std::vector<double>"
    assert look["yaws"].get("default") == ("-60.0;-30.0;0.0;30.0;60.0" if embodiment == "nao"
                                          else "0.0")
    assert look["yaws"].text == "head yaw of each column of views, degrees (CCW positive)."
    detect = {p.get("name"): p for p in model.find("Action[@ID='Detect']")}
    assert detect["verify"].attrib == {"name": "verify", "type": "bool", "default": "true"}


def test_nodes_needs_a_known_embodiment(tmp_path, capsys) -> None:
    assert main(["tree", "nodes", "--embodiment", "robby", "-o", str(tmp_path / "p.xml")]) == 2
    assert "unknown embodiment 'robby'" in capsys.readouterr().err



# -- tree check ------------------------------------------------------------------------------

BAD_YAML = """\
embodiment: nao
root:
  sequence:
    children:
      - Detekt: {}
      - script: {code: "x := "}
      - ObstacleAvoid: {rang: 1}
      - subtree: {file: missing.yaml}
      - Explore: {turn: far}
      - subtree: {file: sub.yaml}
"""
BAD_SUB = "root:\n  sequence:\n    children: [StepForward: {stepp: 1}, Stop: {}]\n"
BAD_XML = """\
<root BTCPP_format="4" main_tree_to_execute="Main" embodiment="nao">
  <BehaviorTree ID="Main">
    <Sequence>
      <Detekt/>
      <SubTree ID="Sub"/>
      <Explore turn="far"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Sub">
    <Script code="x := "/>
  </BehaviorTree>
</root>
"""


def test_check_says_ok_with_the_number_of_nodes(capsys) -> None:
    assert main(["tree", "check", "nao_navigate"]) == 0
    assert capsys.readouterr().out == "ok: 12 nodes\n"
    assert main(["tree", "check", "navigate_with_retry", "--embodiment", "pioneer"]) == 0
    assert capsys.readouterr().out == "ok: 17 nodes\n"


def test_check_lists_every_error_in_file_order(tmp_path, capsys) -> None:
    tree = write(tmp_path, "bad.yaml", BAD_YAML)
    sub = write(tmp_path, "sub.yaml", BAD_SUB)
    assert main(["tree", "check", str(tree)]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.splitlines() == [
        f"{tree}:line 5: a leaf of embodiment 'nao' (or 'class:'), got unknown leaf 'Detekt' "
        "(did you mean 'Detect'?)",
        f"{tree}:line 6: a valid script for 'code' of script (expected an expression after "
        "':=' but the script ends at column 6 of 'x := ')",
        f"{tree}:line 7: a parameter of leaf 'ObstacleAvoid' (back_off, clearance, "
        "max_evasions, range, turn, wait), got 'rang' (did you mean 'range'?)",
        f"{tree}:line 8: an existing tree file for subtree, 'missing.yaml' not found",
        f"{tree}:line 9: expected float for 'turn', got str 'far' (leaf 'Explore')",
        f"{sub}:line 3: a parameter of leaf 'StepForward' (step), got 'stepp' (did you mean "
        "'step'?)"]


def test_check_lists_the_errors_of_an_xml_file_and_its_subtrees(tmp_path, capsys) -> None:
    tree = write(tmp_path, "bad.xml", BAD_XML)
    assert main(["tree", "check", str(tree)]) == 2
    assert [line.split(": ", 1)[0] for line in capsys.readouterr().err.splitlines()] == [
        f"{tree}:line 4", f"{tree}:line 6", f"{tree}:line 10"]
    assert main(["tree", "check", str(tree), "--tree-id", "Sub"]) == 2
    assert capsys.readouterr().err.startswith(f"{tree}:line 10: a valid script for 'code'")


def test_check_reports_what_only_the_whole_tree_shows(tmp_path, capsys) -> None:
    tree = write(tmp_path, "dup.xml", """\
<root BTCPP_format="4" embodiment="nao">
  <BehaviorTree ID="Main">
    <Sequence><SubTree ID="Sub" name="S"/><SubTree ID="Sub" name="S"/></Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Sub"><Stop/></BehaviorTree>
</root>
""")
    assert main(["tree", "check", str(tree), "--tree-id", "Main"]) == 2
    assert capsys.readouterr().err == (f"{tree}:line 3: a SubTree name unique among the "
                                       "SubTrees of its tree (BT.CPP: a duplicate SubTree "
                                       "path), got a second 'S'\n")


def test_check_stops_at_an_unreadable_file(capsys) -> None:
    bad = Path(__file__).parent / "data" / "trees" / "bad_syntax.yaml"
    assert main(["tree", "check", str(bad)]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith(f"{bad}:line ")


# -- tree export -----------------------------------------------------------------------------

def shape(node: py_trees.behaviour.Behaviour) -> tuple:
    """What a built node is: class, name, settings (and its ports' values), children."""
    skip = {"name", "qualified_name", "feedback_message", "blackboards", "children"}
    settings = {key: (value.name, value.key, value.constant) if isinstance(value, Port) else value
                for key, value in sorted(vars(node).items())
                if key not in skip and not key.startswith("_")
                and isinstance(value, bool | int | float | str | tuple | list | Port)}
    return (type(node).__name__, node.name, settings, tuple(shape(c) for c in node.children))


def same_tree(a: Path, b: Path) -> None:
    """Both files load to the same tree."""
    first, second = load_tree(a, REGISTRIES), load_tree(b, REGISTRIES)
    assert (first.name, first.embodiment, first.blackboard) == (
        second.name, second.embodiment, second.blackboard)
    assert shape(first.root) == shape(second.root), py_trees.display.ascii_tree(second.root)


def export(source: Path | str, target: Path, *options: str) -> Path:
    assert main(["tree", "export", str(source), "-o", str(target), *options]) == 0
    return target


@pytest.mark.parametrize("tree", SHIPPED, ids=lambda p: p.stem)
def test_export_round_trip_of_the_shipped_trees(tmp_path, tree: Path) -> None:
    xml = export(tree, tmp_path / "tree.xml")
    back = export(xml, tmp_path / "back.yaml")
    same_tree(tree, xml)
    same_tree(tree, back)
    # from the first YAML export on, the files no longer change (there "turn: 20" became
    # "turn: 20.0", the type of Explore's turn)
    again = export(export(back, tmp_path / "again.xml"), tmp_path / "again.yaml")
    assert again.read_text() == back.read_text()
    assert export(again, tmp_path / "third.xml").read_text() == \
        (tmp_path / "again.xml").read_text()


BUILTINS_YAML = """\
name: scripted
embodiment: nao
blackboard: {/demo/note: taught on Monday, /demo/count: 12, /demo/list: [1, 2.5, 'yes']}
root:
  sequence:
    name: Script
    memory: true
    children:
      - script: {code: "tries := 0; goal := 'door'"}
      - parallel:
          policy: success_on_selected
          selected: [Walk]
          synchronise: false
          children:
            - timeout: {name: Walk, seconds: 2.5, child: {StepForward: {step: 0.1}}}
            - Explore: {turn: 20, _skipIf: "tries > 3"}
      - repeat: {times: 2, child: {oneshot: {policy: on_completion, child: {Stop: {}}}}}
      - retry_until_successful:
          num_attempts: "{tries_left}"
          _onFailure: "tries += 1"
          child: {inverter: {child: {script_condition: {code: "goal == 'door'"}}}}
      - Stop: {class: behaviours.motion.Stop}
      - selector:
          memory: true
          children: [failure_is_success: {child: {always_failure: {}}}, always_success: {}]
"""


def test_export_round_trip_of_builtins_scripts_and_extensions(tmp_path) -> None:
    tree = write(tmp_path, "scripted.yaml", BUILTINS_YAML)
    xml = export(tree, tmp_path / "scripted.xml")
    text = xml.read_text()
    assert '<Blackboard>' in text and '<Entry key="/demo/count" value="12" />' in text
    assert '<Entry key="/demo/list" value="[1, 2.5, \'yes\']" />' in text
    assert '<Parallel success_count="1" _kind="parallel" _policy="success_on_selected" ' \
           '_selected="Walk" _synchronise="false">' in text
    assert '<Timeout name="Walk" msec="2500">' in text
    assert '<Stop _class="behaviours.motion.Stop" />' in text
    assert '<Explore turn="20" _skipIf="tries &gt; 3" />' in text
    back = export(xml, tmp_path / "back.yaml")
    same_tree(tree, xml)
    same_tree(tree, back)
    assert load_tree(back, REGISTRIES).blackboard == {
        "/demo/note": "taught on Monday", "/demo/count": 12, "/demo/list": [1, 2.5, "yes"]}


NAV2_YAML = """\
name: nav2-shaped
embodiment: nao
root:
  recovery_node:
    name: Recover
    number_of_retries: 2
    children:
      - pipeline_sequence:
          children:
            - rate_controller: {hz: 2.0, child: {LookAround: {}}}
            - StepForward: {}
      - round_robin: {wrap_around: true, children: [Explore: {}, Stop: {}]}
"""


def test_export_round_trip_of_nav2_nodes(tmp_path) -> None:
    tree = write(tmp_path, "nav2.yaml", NAV2_YAML)
    xml = export(tree, tmp_path / "nav2.xml")
    same_tree(tree, xml)
    same_tree(tree, export(xml, tmp_path / "back.yaml"))


@pytest.mark.parametrize(("text", "models"), [
    (BUILTINS_YAML, {"StepForward", "Explore", "Stop"}),
    (NAV2_YAML, {"LookAround", "StepForward", "Explore", "Stop", "PipelineSequence",
                 "RateController", "RecoveryNode", "RoundRobin"})], ids=["builtins", "nav2"])
def test_export_writes_only_what_btcpp_accepts(tmp_path, text: str, models: set[str]) -> None:
    """BT.CPP's rule (xml_parsing.cpp): an attribute that can be a port must be one of the
    node's model; vtm-bt's extensions start with ``_`` or sit on <root>."""
    xml = export(write(tmp_path, "tree.yaml", text), tmp_path / "tree.xml")
    root = ET.parse(xml).getroot()
    declared_models = {m.get("ID"): {p.get("name") for p in m if p.tag.endswith("_port")}
                       for m in root.find("TreeNodesModel")}
    builtin = {tag: set(KINDS[kind].given("xml", tag)) for tag, (kind, _) in TAGS.items()}
    for tree in root.iter("BehaviorTree"):
        for node in tree.iter():
            if node is tree:
                continue
            declared = declared_models.get(node.tag, builtin.get(node.tag, {"ID"}))
            ports = {a for a in node.attrib if a[:1].isalpha() and a != "name"}
            assert ports <= declared, (node.tag, ports - declared)
    assert set(declared_models) == models


def test_xml_round_trip_keeps_subtrees_ports_and_timeouts(tmp_path) -> None:
    nav = Path(__file__).parent / "data" / "trees" / "nav.xml"
    again = export(nav, tmp_path / "nav.xml")
    same_tree(nav, again)
    text = again.read_text()
    assert '<SubTree ID="Arrived" />' in text and '<Timeout msec="2500">' in text
    assert export(again, tmp_path / "twice.xml").read_text() == text


def test_export_refuses_what_the_other_dialect_cannot_say(tmp_path, capsys) -> None:
    nav = Path(__file__).parent / "data" / "trees" / "nav.xml"
    assert main(["tree", "export", str(nav), "-o", str(tmp_path / "nav.yaml")]) == 2
    assert 'nav.xml:line 6: a node YAML can write, got <SubTree ID="Arrived">' in \
        capsys.readouterr().err
    tree = write(tmp_path, "odd.yaml", "embodiment: nao\nroot:\n  timeout:\n    seconds: 0.0005"
                 "\n    child: {Stop: {}}\n")
    assert main(["tree", "export", str(tree), "-o", str(tmp_path / "odd.xml")]) == 2
    assert "a timeout of whole milliseconds for BT.CPP's msec, got 0.0005 s" in \
        capsys.readouterr().err
    assert main(["tree", "export", str(tree), "-o", str(tmp_path / "odd.json")]) == 2
    assert "a .xml, .yaml, .yml file for -o" in capsys.readouterr().err


# -- --tree-id -------------------------------------------------------------------------------

TWO_TREES = """\
<root BTCPP_format="4" main_tree_to_execute="Walk" embodiment="pioneer">
  <BehaviorTree ID="Walk"><StepForward/></BehaviorTree>
  <BehaviorTree ID="GiveUp"><AlwaysFailure/></BehaviorTree>
</root>
"""


def test_tree_id_picks_the_tree_of_every_verb(tiny, tmp_path, capsys, monkeypatch) -> None:
    tree = write(tmp_path, "two.xml", TWO_TREES)
    assert main(["tree", "check", str(tree), "--tree-id", "GiveUp"]) == 0
    assert capsys.readouterr().out == "ok: 1 node\n"
    code, report = run_report(tiny, tree, "--tree-id", "GiveUp", "--tick-while-running")
    assert (code, report["failure"], report["ticks"]) == (1, "the tree returned FAILURE", 1)
    world, map_file = tiny
    monkeypatch.setattr("sys.stdin", io.StringIO("s\nshow\nq\n"))
    assert main(["debug", str(tree), "--world", str(world), "--map", str(map_file),
                 "--tree-id", "GiveUp"]) == 0
    assert "  #1   AlwaysFailure [FAILURE]\n" in capsys.readouterr().out
    drawing = tmp_path / "give_up.txt"
    assert main(["tree", "show", str(tree), "--tree-id", "GiveUp", "-o", str(drawing)]) == 0
    assert drawing.read_text(encoding="utf-8") == "--> AlwaysFailure\n"
    yaml_file = export(tree, tmp_path / "give_up.yaml", "--tree-id", "GiveUp")
    assert "root:\n  always_failure: {}\n" in yaml_file.read_text()
    assert main(["tree", "check", str(tree), "--tree-id", "Nope"]) == 2
    assert "--tree-id: a BehaviorTree ID of " in capsys.readouterr().err
