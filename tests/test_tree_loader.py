"""Tree loader: YAML and BehaviorTree.CPP XML build the same py_trees tree; bad files fail."""

from __future__ import annotations

import functools
import time
from pathlib import Path
from typing import Any

import py_trees
import pytest
from py_trees.common import Status
from py_trees.ports import BehaviourWithPorts, PortInformation

from vtm_bt.embodiment.profiles import REGISTRIES as SHIPPED
from vtm_bt.errors import InputError
from vtm_bt.trees import build_tree, load_tree
from vtm_bt.trees.nodes import controls, decorators
from vtm_bt.trees.nodes.ports import Port

DATA = Path(__file__).parent / "data" / "trees"
S, F, R, INV = Status.SUCCESS, Status.FAILURE, Status.RUNNING, Status.INVALID


class Dummy(py_trees.behaviour.Behaviour):
    """A leaf that succeeds; keeps its parameters for the structure comparisons."""

    def __init__(self, name: str, range: float = 0.4, min_matches: int = 5,
                 offsets: tuple[float, ...] = (), mode: str | None = None) -> None:
        super().__init__(name)
        self.params = {"range": range, "min_matches": min_matches, "offsets": offsets,
                       "mode": mode}

    def update(self) -> Status:
        return S


class PioneerLook(Dummy):
    """Pioneer's LookAround: another class bound to the same leaf name."""


class Reader(BehaviourWithPorts, register=False):
    """A typed-ports leaf: reads its `target` input port."""

    INPUT_PORTS = {"target": PortInformation(data_type=str)}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def update(self) -> Status:
        return S if self.get_input("target") else F


LEAVES = ("AtTarget", "Stop", "ObstacleAvoid", "LookAround", "Detect", "StepForward")
NAO = {name: Dummy for name in LEAVES} | {"Queue": py_trees.behaviours.StatusQueue,
                                          "Reader": Reader}
PIONEER = NAO | {"LookAround": functools.partial(PioneerLook, range=2.0)}
REGISTRIES = {"nao": NAO, "pioneer": PIONEER}


def shape(node: py_trees.behaviour.Behaviour) -> tuple[Any, ...]:
    """Everything the loader decides about a node: class, name, flags, policy, ports, params."""
    extra: dict[str, Any] = {}
    for attr in ("memory", "num_failures", "num_success", "duration"):
        if hasattr(node, attr):
            extra[attr] = getattr(node, attr)
    for attr, value in vars(node).items():
        if isinstance(value, Port):
            extra[attr] = value.key or value.constant
    if isinstance(node, py_trees.composites.Parallel):
        extra["policy"] = type(node.policy).__name__
        extra["synchronise"] = node.policy.synchronise
    if isinstance(node, Dummy):
        extra.update(node.params)
    return (type(node).__name__, node.name, extra, tuple(shape(c) for c in node.children))


def test_yaml_and_xml_build_the_same_tree() -> None:
    yaml_tree = load_tree(DATA / "nav.yaml", REGISTRIES)
    xml_tree = load_tree(DATA / "nav.xml", REGISTRIES)
    # The same but for two nodes: where nav.yaml names py_trees' selector (memory false) and
    # retry, nav.xml's ReactiveFallback and RetryUntilSuccessful are BT.CPP's (SKIPPED; the
    # retry loops within a tick); below them, the same nodes.
    # nav.yaml's subtree file is inlined; nav.xml's <SubTree ID="Arrived"> stays a node, over
    # the same tree.
    (_, _, _, (y_arrived, y_avoid, y_retry)) = shape(yaml_tree.root)
    (_, _, _, (x_subtree, x_avoid, x_retry)) = shape(xml_tree.root)
    assert x_subtree[:3] == ("SubTree", "Arrived", {})
    assert (y_arrived, y_avoid, y_retry[3]) == (x_subtree[3][0], x_avoid, x_retry[3])
    assert (type(xml_tree.root), xml_tree.root.name) == (controls.ReactiveFallback, "Navigate")
    assert (x_retry[:3]) == ("RetryUntilSuccessful", "Keep trying", {"limit": 3})
    root = yaml_tree.root
    assert (root.name, type(root), root.memory) == ("Navigate", py_trees.composites.Selector, False)
    arrived, avoid, retry = root.children
    assert (arrived.name, arrived.memory, [c.name for c in arrived.children]) == (
        "Arrived", False, ["AtTarget", "Stop"])  # inlined from arrived.yaml
    assert avoid.params["range"] == 0.5
    assert (type(retry), retry.name, retry.num_failures) == (
        py_trees.decorators.Retry, "Keep trying", 3)
    step = retry.decorated
    assert (step.name, step.memory) == ("Visual step", True)
    detect, timeout = step.children[1:]
    assert detect.params["min_matches"] == 7 and isinstance(detect.params["min_matches"], int)
    assert (type(timeout), timeout.msec.constant) == (decorators.Timeout, 2500)  # robot clock
    assert yaml_tree.name == xml_tree.name == "nav"
    assert yaml_tree.embodiment == xml_tree.embodiment == "nao"
    # subtree blackboards merge in, the including file wins
    assert yaml_tree.blackboard == {"/nav/path": "kitchen", "/nav/arrive_radius": 0.3}
    assert xml_tree.blackboard == {}
    assert yaml_tree.source == DATA / "nav.yaml"


def test_parallel_is_bt_cpp_in_xml_and_py_trees_in_yaml(tmp_path: Path) -> None:
    xml = tmp_path / "par.xml"
    xml.write_text('<root BTCPP_format="4"><BehaviorTree ID="par">'
                   '<Sequence name="Both">'
                   '<Parallel name="All"><Stop/><AtTarget/></Parallel>'
                   '<Parallel name="One" success_count="1"><Stop/><AtTarget/></Parallel>'
                   "</Sequence></BehaviorTree></root>")
    doc = {"name": "par", "root": {"sequence": {"name": "Both", "memory": True, "children": [
        {"parallel": {"name": "All", "children": [{"Stop": None}, {"AtTarget": None}]}},
        {"parallel": {"name": "One", "policy": "success_on_one",
                      "children": [{"Stop": None}, {"AtTarget": None}]}}]}}}
    from_xml = shape(load_tree(xml, REGISTRIES, embodiment="nao").root)
    from_dict = shape(build_tree(doc, REGISTRIES, embodiment="nao").root)
    assert [c[:3] for c in from_xml[3]] == [
        ("Parallel", "All", {"success_count": -1, "failure_count": 1}),
        ("Parallel", "One", {"success_count": 1, "failure_count": 1})]
    assert [c[2] for c in from_dict[3]] == [{"policy": "SuccessOnAll", "synchronise": True},
                                            {"policy": "SuccessOnOne", "synchronise": False}]
    # BT.CPP's failure_count, which py_trees' Parallel lacks, is no longer refused
    parallel = load_tree(DATA / "bad_parallel.xml", REGISTRIES, embodiment="nao").root
    assert (type(parallel), parallel.failure_count.constant) == (controls.Parallel, 2)


def test_success_on_selected_picks_children_by_name() -> None:
    doc = {"root": {"parallel": {"policy": "success_on_selected", "selected": ["B"],
                                 "synchronise": False, "children": [
                                     {"Stop": {"name": "A"}}, {"Stop": {"name": "B"}}]}}}
    root = build_tree(doc, REGISTRIES, embodiment="nao").root
    assert [c.name for c in root.policy.children] == ["B"]
    assert root.policy.synchronise is False
    doc["root"]["parallel"]["selected"] = ["C"]
    with pytest.raises(InputError, match=r"<dict>:root\.parallel\.selected: names of children"):
        build_tree(doc, REGISTRIES, embodiment="nao")


def ticking_tree(work_memory: bool, fmt: str, tmp_path: Path) -> py_trees.behaviour.Behaviour:
    """Reactive selector [Guard, Work(sequence) [A, B]] of scripted StatusQueue leaves."""
    if fmt == "yaml":
        text = f"""
root:
  selector:
    name: Root
    memory: false
    children:
      - Queue: {{name: Guard, queue: [failure, failure, success], eventually: success}}
      - sequence:
          name: Work
          memory: {str(work_memory).lower()}
          children:
            - Queue: {{name: A, queue: [success], eventually: failure}}
            - Queue: {{name: B, queue: [running], eventually: success}}
"""
    else:
        work = "Sequence" if work_memory else "ReactiveSequence"
        text = f"""<root BTCPP_format="4"><BehaviorTree ID="t">
<ReactiveFallback name="Root">
  <Queue name="Guard" queue="failure;failure;success" eventually="success"/>
  <{work} name="Work">
    <Queue name="A" queue="success" eventually="failure"/>
    <Queue name="B" queue="running" eventually="success"/>
  </{work}>
</ReactiveFallback></BehaviorTree></root>"""
    path = tmp_path / f"tick.{fmt}"
    path.write_text(text)
    return load_tree(path, REGISTRIES, embodiment="nao").root


def tick_statuses(root: py_trees.behaviour.Behaviour, ticks: int) -> list[dict[str, Status]]:
    tree = py_trees.trees.BehaviourTree(root)
    seen = []
    for _ in range(ticks):
        tree.tick()
        print(py_trees.display.unicode_tree(root, show_status=True))
        seen.append({node.name: node.status for node in root.iterate()})
    return seen


@pytest.mark.parametrize("fmt", ["yaml", "xml"])
def test_reactive_selector_over_memory_sequence_tick_by_tick(fmt: str, tmp_path: Path) -> None:
    seen = tick_statuses(ticking_tree(True, fmt, tmp_path), 3)
    # tick 1: Guard fails; Work ticks A (success) then B (running) -> Root running
    assert seen[0] == {"Root": R, "Guard": F, "Work": R, "A": S, "B": R}
    # tick 2: reactive Root re-ticks Guard (fails); Work has memory: resumes at B (success),
    #         A is not ticked again (its queue would now give failure)
    assert seen[1] == {"Root": S, "Guard": F, "Work": S, "A": S, "B": S}
    # tick 3: Guard succeeds -> Root success; Root was not RUNNING, so nothing is interrupted
    #         and Work (not ticked) keeps its last status
    assert seen[2] == {"Root": S, "Guard": S, "Work": S, "A": S, "B": S}


@pytest.mark.parametrize("fmt", ["yaml", "xml"])
def test_reactive_sequence_reticks_its_first_child(fmt: str, tmp_path: Path) -> None:
    seen = tick_statuses(ticking_tree(False, fmt, tmp_path), 2)
    # tick 1 as with memory
    assert seen[0] == {"Root": R, "Guard": F, "Work": R, "A": S, "B": R}
    # tick 2: reactive Work starts again at A, whose queue is empty -> failure; B invalidated
    assert seen[1] == {"Root": F, "Guard": F, "Work": F, "A": F, "B": INV}


def test_embodiment_override_picks_another_registry() -> None:
    nao = load_tree(DATA / "nav.yaml", REGISTRIES)
    pioneer = load_tree(DATA / "nav.yaml", REGISTRIES, embodiment="pioneer")
    look = lambda t: next(n for n in t.root.iterate() if n.name == "LookAround")  # noqa: E731
    assert type(look(nao)) is Dummy
    assert type(look(pioneer)) is PioneerLook and look(pioneer).params["range"] == 2.0
    assert pioneer.embodiment == "pioneer"
    with pytest.raises(InputError, match=r"--embodiment: an embodiment among nao, pioneer, "
                                         r"got 'pionner' \(did you mean 'pioneer'\?\)"):
        load_tree(DATA / "nav.yaml", REGISTRIES, embodiment="pionner")


def test_class_override_and_parameter_conversion() -> None:
    doc = {"root": {"sequence": {"children": [
        {"Stop": {"class": "py_trees.behaviours.Failure", "name": "Never"}},
        {"Detect": {"offsets": [1, 2.5], "mode": None, "range": 1}},
    ]}}}
    never, detect = build_tree(doc, REGISTRIES, embodiment="nao").root.children
    assert type(never) is py_trees.behaviours.Failure and never.name == "Never"
    assert detect.params["offsets"] == (1.0, 2.5)  # list -> tuple[float, ...]
    assert detect.params["range"] == 1.0 and isinstance(detect.params["range"], float)


def test_ports_leaf_is_wired_to_the_blackboard() -> None:
    py_trees.blackboard.Blackboard.clear()
    doc = {"root": {"sequence": {"children": [{"Reader": {"name": "Keyed",
                                                          "target": "{/nav/path}"}},
                                              {"Reader": {"name": "Const", "target": "hall"}}]}}}
    keyed, const = build_tree(doc, REGISTRIES, embodiment="nao").root.children
    py_trees.blackboard.Blackboard.set("/nav/path", "kitchen")
    assert keyed.get_input("target") == "kitchen"
    assert const.get_input("target") == "hall"
    py_trees.blackboard.Blackboard.clear()


BAD_FILES = [
    ("bad_unknown_leaf.yaml", 5, "unknown leaf 'Detekt'", "did you mean 'Detect'?"),
    ("bad_type.yaml", 7, "expected float for 'range', got str 'far'", "leaf 'ObstacleAvoid'"),
    ("bad_syntax.yaml", 5, "valid YAML", "flow sequence from line 4"),
    ("bad_composite.yaml", 3, "unknown 'selecter'", "did you mean 'selector'?"),
    ("bad_missing_child.yaml", 5, "one 'child:' node under inverter", ""),
    ("bad_policy.yaml", 4, "for 'policy' of parallel", "did you mean 'success_on_all'?"),
    ("bad_param.yaml", 5, "got 'rang'", "did you mean 'range'?"),
    ("bad_tag.xml", 3, "leaf <ReactiveFalback>", "did you mean 'ReactiveFallback'?"),
    ("bad_malformed.xml", 5, "well-formed XML (mismatched tag)", ""),
    ("bad_cycle.xml", 8, "subtrees without a cycle, got main -> A -> main", ""),
    ("bad_type.xml", 5, "expected float for 'range', got str 'far'", ""),
]


@pytest.mark.parametrize(("file", "line", "expected", "suggestion"), BAD_FILES)
def test_bad_tree_files_name_file_line_and_expectation(
        file: str, line: int, expected: str, suggestion: str) -> None:
    with pytest.raises(InputError) as caught:
        load_tree(DATA / file, REGISTRIES, embodiment="nao")
    message = str(caught.value)
    assert message.startswith(f"{DATA / file}:line {line}: "), message
    assert expected in message and suggestion in message, message


def test_subtree_cycle_names_the_chain() -> None:
    with pytest.raises(InputError) as caught:
        load_tree(DATA / "cycle_a.yaml", REGISTRIES)
    assert str(caught.value) == (f"{DATA / 'cycle_b.yaml'}:line 5: subtrees without a cycle, "
                                 "got cycle_a.yaml -> cycle_b.yaml -> cycle_a.yaml")


@pytest.mark.parametrize(("leaf", "where", "expected"), [
    ({"Detect": {"min_matches": True}}, "min_matches",
     "expected int for 'min_matches', got bool True"),
    ({"Detect": {"min_matches": 7.5}}, "min_matches", "expected int for 'min_matches'"),
    ({"Detect": {"offsets": [1, "x"]}}, "offsets", "expected a list of float for 'offsets'"),
    ({"Detect": {"mode": 3}}, "mode", "expected str or None for 'mode', got int 3"),
    ({"Queue": {"queue": ["sucess"], "eventually": None}}, "queue",
     "expected a list of one of 'success', 'failure', 'running', 'invalid' for 'queue'"),
    ({"Queue": {"queue": []}}, None,
     "parameter 'eventually' (one of 'success', 'failure', 'running', 'invalid' or None)"),
    ({"Stop": {"class": "py_trees.behaviours.Sucess"}}, "class",
     "got 'py_trees.behaviours.Sucess' (did you mean 'py_trees.behaviours.Success'?)"),
    ({"Stop": {"class": "pathlib.Path"}}, "class", "a registered leaf class for 'class'"),
    ({"Stop": {"class": "no_such_pkg.Leaf"}}, "class", "entry-point group 'vtm_bt.leaves'"),
    ({"Detect": {"mode": "{/nav/mode}"}}, "mode", "only for ports; its ports: none"),
    ({"retry": {"times": 0, "child": {"Stop": None}}}, "times", "at least 1"),
    ({"oneshot": {"policy": "on_sucessful_completion", "child": {"Stop": None}}}, "policy",
     "(did you mean 'on_successful_completion'?)"),
    ({"sequence": {"children": []}}, "children", "at least one node"),
    ({"sequence": {"memroy": True, "children": [{"Stop": None}]}}, "memroy",
     "(did you mean 'memory'?)"),
])
def test_bad_nodes_in_a_dict_name_the_key_path(leaf: dict, where: str | None,
                                               expected: str) -> None:
    with pytest.raises(InputError) as caught:
        build_tree({"root": leaf}, REGISTRIES, embodiment="nao", source="t.yaml")
    (kind,) = leaf
    place = f"root.{kind}" + (f".{where}" if where else "")
    assert str(caught.value).startswith(f"t.yaml:{place}: "), str(caught.value)
    assert expected in str(caught.value), str(caught.value)


def test_yaml_specific_errors(tmp_path: Path) -> None:
    dup = tmp_path / "dup.yaml"
    dup.write_text("root:\n  Stop: {}\nroot:\n  Stop: {}\n")
    with pytest.raises(InputError, match=r"dup\.yaml:line 3: each key once, 'root' is repeated "
                                         r"\(first on line 1\)"):
        load_tree(dup, REGISTRIES, embodiment="nao")
    top = tmp_path / "top.yaml"
    top.write_text("embodiment: nao\nbalckboard: {}\nroot: {Stop: {}}\n")
    with pytest.raises(InputError, match=r"top\.yaml:line 2: .*did you mean 'blackboard'"):
        load_tree(top, REGISTRIES)
    none = tmp_path / "none.yaml"
    none.write_text("root: {Stop: {}}\n")
    with pytest.raises(InputError, match=r"none\.yaml: an embodiment .* one of nao, pioneer"):
        load_tree(none, REGISTRIES)
    assert load_tree(none, {"nao": NAO}).name == "none"  # the only embodiment; name from stem


def test_dict_subtree_is_relative_to_base_dir_and_can_be_renamed() -> None:
    doc = {"root": {"inverter": {"child": {"subtree": {"file": "arrived.yaml",
                                                        "name": "Home"}}}}}
    tree = build_tree(doc, REGISTRIES, embodiment="nao", base_dir=DATA)
    inlined = tree.root.decorated
    assert (type(inlined), inlined.name) == (py_trees.composites.Sequence, "Home")
    assert [c.name for c in inlined.children] == ["AtTarget", "Stop"]
    assert tree.blackboard == {"/nav/path": "ignored", "/nav/arrive_radius": 0.3}
    with pytest.raises(InputError, match=r"<dict>:root\.inverter\.child\.subtree: an existing "
                                         r"tree file for subtree, 'missing\.yaml' not found"):
        build_tree({"root": {"inverter": {"child": {"subtree": {"file": "missing.yaml"}}}}},
                   REGISTRIES, "nao", base_dir=DATA)


@pytest.mark.parametrize("tree_file", ["nao_navigate.yaml", "pioneer_navigate.yaml",
                                       "navigate_with_retry.yaml"])
def test_shipped_trees_take_the_embodiment_defaults(tree_file: str) -> None:
    trees = Path(__file__).parent.parent / "trees"
    for name, prune, confirm in (("nao", True, 2), ("pioneer", False, 4)):
        root = load_tree(trees / tree_file, SHIPPED, embodiment=name).root
        leaf = {n.name: n for n in root.iterate()}
        assert leaf["EstimateLocation"].prune is prune, (tree_file, name)
        assert leaf["AtTarget"].confirm == confirm


def test_yaml_aliases_are_refused_fast(tmp_path: Path) -> None:
    laughs = "".join(f"{name}: &{name} [{','.join([f'*{prev}' if prev else 'lol'] * 9)}]\n"
                     for prev, name in zip([None, *"abcdefgh"], "abcdefghi", strict=True))
    path = tmp_path / "laughs.yaml"
    path.write_text("root:\n  Stop: {}\n" + laughs)  # 9**9 strings if the aliases expanded
    started = time.process_time()  # CPU time: what other jobs on the machine do not change
    with pytest.raises(InputError) as caught:
        load_tree(path, REGISTRIES, embodiment="nao")
    assert time.process_time() - started < 0.5
    assert str(caught.value).startswith(f"{path}:line 3: a value without an anchor (&a); ")
    assert "aliases (*name) are not allowed in vtm-bt files" in str(caught.value)
    alias = tmp_path / "alias.yaml"
    alias.write_text("root:\n  sequence:\n    children:\n      - Stop: {}\n      - *leaf\n")
    with pytest.raises(InputError, match=r"alias\.yaml:line 5: a value instead of an alias "
                                         r"\(\*leaf\)"):
        load_tree(alias, REGISTRIES, embodiment="nao")


@pytest.mark.parametrize(("fmt", "text", "where", "expected"), [
    ("xml", '<root BTCPP_format="4">\n<BehaviorTree ID="t"><Stop/></BehaviorTree></root>', "",
     'an embodiment (<root embodiment="..."> in the file, or --embodiment), one of nao, '
     "pioneer"),
    ("xml", '<root BTCPP_format="4"\n      embodiment="pionner">\n<BehaviorTree ID="t"><Stop/>'
     "</BehaviorTree></root>", ":line 1", "an embodiment among nao, pioneer, got 'pionner' "
     "(did you mean 'pioneer'?)"),
    ("yaml", "root: {Stop: {}}\n", "", "an embodiment ('embodiment:' in the file, or "
     "--embodiment), one of nao, pioneer"),
    ("yaml", "name: t\nembodiment: naoo\nroot: {Stop: {}}\n", ":line 2",
     "an embodiment among nao, pioneer, got 'naoo' (did you mean 'nao'?)"),
])
def test_embodiment_errors_speak_the_dialect_with_the_line(tmp_path: Path, fmt: str, text: str,
                                                           where: str, expected: str) -> None:
    path = tmp_path / f"t.{fmt}"
    path.write_text(text)
    with pytest.raises(InputError) as caught:
        load_tree(path, REGISTRIES)
    assert str(caught.value) == f"{path}{where}: {expected}"


def test_typed_port_constants_survive_the_runner_clearing_the_blackboard(harness) -> None:
    registries = {"nao": {**SHIPPED["nao"], "Reader": Reader}}
    h = harness({"embodiment": "nao", "root": {"Reader": {"target": "hall"}}},
                registries=registries)
    # the Session cleared the blackboard, then wrote the tree's initial values
    assert h.tick() == S and h.node("Reader").get_input("target") == "hall"
