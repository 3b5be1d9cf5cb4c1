"""Ports on vtm-bt's own leaves (``vtm_bt.trees.leaf_ports``) and the constraints on leaf
parameters (``Annotated`` checks read by ``vtm_bt.trees.params``).

Navigation results are measured on the shipped trees, so they must tick exactly as they did
before the ports came in: ``data/trees/shipped_ticks.json`` was written by :func:`record` (every
shipped tree on both embodiments, on a small world taught with ORB in a second: each tick's
statuses, one letter per node, and a digest of the whole blackboard), and every tick must still
match it. The digests hold the detections, whose last digits depend on OpenCV's ORB and FLANN:
the file records the OpenCV version it was written with (first before the ports came
in, then again, the statuses unchanged, with 5.1.0 when that was released), and with another
version only the statuses are compared.
"""

from __future__ import annotations

import dataclasses
import enum
import hashlib
import json
import math
import typing
from collections.abc import Callable
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
from py_trees.blackboard import Blackboard
from py_trees.common import Status

from vtm_bt import keys
from vtm_bt.embodiment.profiles import REGISTRIES
from vtm_bt.errors import InputError
from vtm_bt.jobs import teach_map
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.trees import build_tree, load_tree
from vtm_bt.trees.leaf_ports import EntryPort, InputPort, ports_of
from vtm_bt.trees.params import accepted_parameters, behaviour_class, checks_of
from vtm_bt.world.loader import load_world
from vtm_bt.world.spec import WorldSpec

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING

TREES = Path(__file__).resolve().parents[1] / "trees"
DATA = Path(__file__).parent / "data" / "trees"
SNAPSHOT = DATA / "shipped_ticks.json"

TINY_WORLD = """\
world: {name: tiny, size: [3, 2], wall_height: 2.5, seed: 5}
walls:
  - points: [[0, 0], [3, 0], [3, 2], [0, 2], [0, 0]]
    texture: {kind: plain, shade: 205}
landmarks:
  - {name: s1, segment: [[0.6, 0.01], [1.4, 0.01]], bottom: 0.2, top: 0.9,
     texture: {kind: procedural, seed: 61}}
  - {name: e1, segment: [[2.99, 0.5], [2.99, 1.5]], bottom: 0.2, top: 0.9,
     texture: {kind: procedural, seed: 64}}
  - {name: n1, segment: [[1.4, 1.99], [0.6, 1.99]], bottom: 0.2, top: 0.9,
     texture: {kind: procedural, seed: 66}}
start: [0.8, 1.0, 0]
paths:
  straight:
    route: [[0.8, 1.0], [1.6, 1.0]]
    field: {spacing: 0.4, width: 0.0, lookahead: 0.5}
    target: {center: [1.6, 1.0], radius: 0.3}
    starts: {center: [0.8, 1.0], radius: 0.2}
"""
#: Ticks run per embodiment: the Nao's first visual step ends at tick 210 (a 10-view look-around
#: first), the Pioneer steps every 6 ticks.
TICKS = {"nao": 215, "pioneer": 50}
CASES = [f"{tree} {robot}" for tree in ("localise.yaml", "nao_navigate.yaml",
                                        "pioneer_navigate.yaml", "navigate_with_retry.yaml")
         for robot in ("nao", "pioneer")]
SHORT = {"SUCCESS": "S", "FAILURE": "F", "RUNNING": "R", "INVALID": "-"}


def canonical(value: Any) -> Any:
    """A value as plain, exactly comparable data (floats as hex, arrays as digests)."""
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return value.hex()
    if isinstance(value, enum.Enum):
        return value.name
    if isinstance(value, np.ndarray):
        data = np.ascontiguousarray(value).tobytes()
        return ["array", value.dtype.str, value.shape, hashlib.sha256(data).hexdigest()]
    if isinstance(value, np.generic):
        return canonical(value.item())
    if isinstance(value, list | tuple):
        return [canonical(v) for v in value]
    if isinstance(value, set | frozenset):
        return sorted((canonical(v) for v in value), key=repr)
    if isinstance(value, dict):
        return sorted(([canonical(k), canonical(v)] for k, v in value.items()), key=repr)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return [type(value).__name__, [canonical(getattr(value, f.name))
                                       for f in dataclasses.fields(value)]]
    return [type(value).__name__, canonical(vars(value)) if hasattr(value, "__dict__")
            else repr(value)]


def record(harness: Callable[..., Any], case: str, world: WorldSpec,
           taught: TaughtMap) -> dict[str, Any]:
    """Run a shipped tree: its node paths, and each tick's statuses (one letter per node) and
    a digest of the whole blackboard."""
    tree_file, robot = case.split()
    h = harness(TREES / tree_file, world, taught=taught, embodiment_name=robot)
    paths = list(h.statuses())
    ticks = []
    for _ in range(TICKS[robot]):
        h.tick()
        statuses = h.statuses()
        board = repr(canonical(dict(Blackboard.storage)))
        ticks.append("".join(SHORT[statuses[p].name] for p in paths) + " "
                     + hashlib.sha256(board.encode()).hexdigest()[:16])
    return {"paths": paths, "ticks": ticks}


@pytest.fixture(scope="module")
def tiny_world(tmp_path_factory: pytest.TempPathFactory) -> WorldSpec:
    path = tmp_path_factory.mktemp("tiny") / "tiny.yaml"
    path.write_text(TINY_WORLD, encoding="utf-8")
    return load_world(path)


@pytest.fixture(scope="module")
def tiny_map(tiny_world: WorldSpec) -> TaughtMap:
    return teach_map(tiny_world, None, "nao", "orb", None, quiet=True)


@pytest.mark.parametrize("case", CASES)
def test_shipped_trees_tick_as_before(harness, tiny_world, tiny_map, case: str) -> None:
    snapshot = json.loads(SNAPSHOT.read_text(encoding="utf-8"))
    expected = snapshot["cases"][case]
    same_opencv = snapshot["opencv"] == cv2.__version__
    got = record(harness, case, tiny_world, tiny_map)
    assert got["paths"] == expected["paths"]
    for tick, (now, before) in enumerate(zip(got["ticks"], expected["ticks"], strict=True), 1):
        if same_opencv:
            assert now == before, f"{case}: tick {tick} differs"
        else:  # the detections' last digits are OpenCV's: the statuses only
            assert now.split()[0] == before.split()[0], f"{case}: tick {tick}'s statuses differ"


# --- the ports: declared once, read by both dialects -------------------------------------------

LEAF_CLASSES = sorted({behaviour_class(f) for r in REGISTRIES.values() for f in r.values()},
                      key=lambda c: c.__name__)
PORTED = {"StepForward": ["step"], "CorrectOrientation": ["step", "estimate"],
          "Explore": ["turn"], "ObstacleAvoid": ["range"], "Detect": ["min_matches"],
          "EstimateLocation": ["estimate"], "AtTarget": ["estimate", "goal"], "LookAround": [],
          "Stop": [], "FollowRoute": ["estimate", "goal"]}
"""The ports docs/trees.md's table lists."""


@pytest.mark.parametrize("cls", LEAF_CLASSES, ids=lambda c: c.__name__)
def test_every_declared_port_is_a_parameter_or_an_entry_of_the_leaf(cls: type) -> None:
    accepted = accepted_parameters(cls)
    assert list(ports_of(cls)) == PORTED[cls.__name__]
    for param, port in ports_of(cls).items():
        if isinstance(port, InputPort):
            assert param in accepted.hints and param not in accepted.required
            assert port.apply is None or callable(getattr(cls, port.apply))
        else:
            assert isinstance(port, EntryPort) and port.key in cls.KEYS
            assert param not in accepted.hints


def walk_tree(step: str, fmt: str, tmp_path: Path) -> Path:
    """A Nao that walks three steps, the step size given as ``step`` (in either dialect)."""
    if fmt == "xml":
        text = (f'<root BTCPP_format="4" embodiment="nao"><BehaviorTree ID="walk">'
                f'<Repeat num_cycles="3"><StepForward step="{step}"/></Repeat>'
                "</BehaviorTree></root>")
    else:
        value = f"'{step}'" if step.startswith("{") else step
        text = ("embodiment: nao\nroot:\n  repeat_node:\n    num_cycles: 3\n    child:\n"
                f"      StepForward: {{step: {value}}}\n")
    path = tmp_path / f"walk.{fmt}"
    path.write_text(text, encoding="utf-8")
    return path


def motions(h: Any, ticks: int) -> list[tuple[int, str]]:
    """Tick ``ticks`` times; (tick, command) of each body motion the tree started."""
    started: list[tuple[int, str]] = []
    seen = None
    for tick in range(1, ticks + 1):
        h.tick()
        latest = h.session.actuators.latest("body")
        if latest is not seen:
            seen = latest
            started.append((tick, latest.command))
        if tick == 1:
            Blackboard.set("/step_size", 0.2)  # read again only when the next step starts
    return started


@pytest.mark.parametrize("fmt", ["xml", "yaml"])
def test_a_step_port_reads_the_entry_when_each_step_starts(harness, tmp_path, fmt) -> None:
    h = harness(walk_tree("{step_size}", fmt, tmp_path))
    Blackboard.set("/step_size", 0.1)
    # a step of d metres at the Nao's 0.1 m/s is RUNNING for 20 d / 0.1 ticks of 0.05 s; the
    # Repeat starts the next step in the tick the last one ended (BT.CPP's Repeat)
    assert motions(h, 101) == [(1, "walk +0.100"), (21, "walk +0.200"), (61, "walk +0.200")]
    assert h.root.status == S and h.blackboard(keys.STEPS) == 3


def test_a_constant_step_is_an_ordinary_parameter(tmp_path) -> None:
    for fmt in ("xml", "yaml"):
        leaf = load_tree(walk_tree("0.1", fmt, tmp_path), REGISTRIES).root.decorated
        assert leaf.step == 0.1 and "initialise" not in vars(leaf)
        assert [c.name for c in leaf.blackboards] == ["StepForward"]


@pytest.mark.parametrize(("held", "error"), [
    (None, r"StepForward: port 'step' reads /step_size, which holds no value"),
    (math.nan, r"port 'step' needs a finite number other than 0, /step_size holds nan"),
    (0, r"port 'step' needs a finite number other than 0, /step_size holds 0"),
    ("far", r"port 'step' needs float, /step_size holds 'far'"),
])
def test_a_bad_entry_stops_the_tick_naming_port_and_entry(harness, tmp_path, held, error) -> None:
    h = harness(walk_tree("{step_size}", "xml", tmp_path))
    if held is not None:
        Blackboard.set("/step_size", held)
    with pytest.raises(RuntimeError, match=error):
        h.tick()


def test_text_entries_convert_as_bt_cpp_converts_them(harness, tmp_path) -> None:
    tree = tmp_path / "walk.xml"
    tree.write_text('<root BTCPP_format="4" embodiment="nao"><BehaviorTree ID="walk">'
                    '<Sequence><SetBlackboard output_key="size" value="0.05"/>'
                    '<StepForward step="{size}"/></Sequence></BehaviorTree></root>')
    h = harness(tree)
    h.tick()
    assert h.session.actuators.latest("body").command == "walk +0.050"


def test_a_range_port_holds_for_a_whole_evasion(harness, tmp_path) -> None:
    tree = tmp_path / "avoid.xml"
    tree.write_text('<root BTCPP_format="4" embodiment="nao"><BehaviorTree ID="a">'
                    '<ObstacleAvoid range="{=}"/></BehaviorTree></root>')
    h = harness(tree)
    h.driver.ranges_override = {"left": 0.6, "right": 0.6}
    Blackboard.set("/range", 0.5)
    h.tick()  # read at the start: 0.6 m is clear of 0.5 m
    assert h.status("ObstacleAvoid") == F and h.node("ObstacleAvoid").params.range == 0.5
    Blackboard.set("/range", 0.8)  # a clear ObstacleAvoid starts again each tick
    h.session.actuators.walk("test", 1.0)  # the rule evades only a robot that walks
    for _ in range(3):
        h.tick()
    assert h.status("ObstacleAvoid") == R and h.node("ObstacleAvoid").params.range == 0.8
    Blackboard.set("/range", 0.1)  # not read while evading
    h.tick()
    assert h.status("ObstacleAvoid") == R and h.node("ObstacleAvoid").params.range == 0.8


LOCALISE = """<root BTCPP_format="4" embodiment="pioneer"><BehaviorTree ID="localise">
  <Sequence>
    <LookAround/>
    <Detect min_matches="{min_matches}"/>
    <EstimateLocation estimate="{here}"/>
    <Inverter><AtTarget estimate="{here}"/></Inverter>
  </Sequence>
</BehaviorTree></root>"""


def test_the_estimate_moves_to_the_entry_a_tree_names(harness, tmp_path, tiny_world,
                                                       tiny_map) -> None:
    tree = tmp_path / "localise.xml"
    tree.write_text(LOCALISE)
    h = harness(tree, tiny_world, taught=tiny_map)
    # the Pioneer's two fixed cameras: tick 1 looks and matches the first frame, tick 2 the
    # second; min_matches is read when Detect starts, in tick 1
    Blackboard.set("/min_matches", 10_000)  # no model has that many matches
    assert [h.tick() for _ in range(2)] == [R, F] and h.status("Sequence/Detect") == F
    Blackboard.set("/min_matches", 7)
    assert [h.tick() for _ in range(2)] == [R, S]
    here = h.blackboard("/here")
    assert here is not None and here.location is not None
    assert h.blackboard(keys.ESTIMATE) is None  # EstimateLocation wrote /here instead
    assert h.node("Sequence/EstimateLocation").bb.remappings[keys.ESTIMATE] == "/here"


# --- constraints: one place, the leaf's signature ---------------------------------------------

@pytest.mark.parametrize(("leaf", "param", "value", "expected"), [
    ("ObstacleAvoid", "range", math.nan, "a finite number above 0"),
    ("ObstacleAvoid", "range", -1.0, "a finite number above 0"),
    ("ObstacleAvoid", "turn", 0.0, "a finite number above 0 and at most 180"),
    ("StepForward", "step", math.inf, "a finite number other than 0"),
    ("CorrectOrientation", "step", -5.0, "a finite number at least 0"),
    ("Detect", "min_matches", -100, "a finite number at least 1"),
    ("Detect", "forget_after", math.inf, "a finite number at least 0"),
    ("LookAround", "yaws", [], "a non-empty list"),
    ("LookAround", "pitches", [0.0, math.nan], "a finite number (not nan or inf)"),
    ("EstimateLocation", "min_coverage", 1.5, "a finite number from 0 to 1"),
    ("EstimateLocation", "properties", [], "a non-empty list"),
    ("AtTarget", "confirm", 0, "a finite number at least 1"),
    ("Explore", "turn", math.nan, "a finite number from -360 to 360"),
])
def test_out_of_range_parameters_are_refused_at_load(leaf, param, value, expected) -> None:
    doc = {"embodiment": "nao", "root": {"sequence": {"children": [
        {"Stop": {}}, {leaf: {param: value}}]}}}
    with pytest.raises(InputError) as caught:
        build_tree(doc, REGISTRIES, source="t.yaml")
    message = str(caught.value)
    assert message.startswith(f"t.yaml:root.sequence.children[1].{leaf}.{param}: expected "
                              f"{expected} for '{param}', got "), message


@pytest.mark.parametrize(("text", "line", "expected"), [
    ('<ObstacleAvoid range="nan"/>', 3, "expected a finite number above 0 for 'range', got nan "
                                        "(<ObstacleAvoid>)"),
    ('<StepForward step="inf"/>', 3, "expected a finite number other than 0 for 'step', got "
                                     "inf"),
    ('<Detect min_matches="-100"/>', 3, "expected a finite number at least 1 for "
                                        "'min_matches', got -100"),
    ('<LookAround yaws="0;nan"/>', 3, "expected a finite number (not nan or inf) for 'yaws'"),
    ('<Timeout msec="-1"><Stop/></Timeout>', 3, "'msec' of <Timeout> at least 0"),
])
def test_out_of_range_xml_attributes_are_refused_with_their_line(tmp_path, text, line,
                                                                  expected) -> None:
    path = tmp_path / "bad.xml"
    path.write_text(f'<root BTCPP_format="4" embodiment="nao">\n<BehaviorTree ID="t">\n'
                    f"{text}\n</BehaviorTree></root>")
    with pytest.raises(InputError) as caught:
        load_tree(path, REGISTRIES)
    assert str(caught.value).startswith(f"{path}:line {line}: "), str(caught.value)
    assert expected in str(caught.value), str(caught.value)


@pytest.mark.parametrize("seconds", [".nan", ".inf", "-1"])
def test_a_yaml_timeout_of_nan_or_inf_seconds_is_refused(tmp_path, seconds) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(f"embodiment: nao\nroot:\n  timeout:\n    seconds: {seconds}\n"
                    "    child: {Stop: {}}\n")
    with pytest.raises(InputError, match=r"t\.yaml:line 4: 'seconds' of timeout a finite "
                                         r"number above 0, got"):
        load_tree(path, REGISTRIES)


def test_ports_take_a_key_only_where_declared(tmp_path) -> None:
    doc = {"embodiment": "nao", "root": {"LookAround": {"yaws": "{wide}"}}}
    with pytest.raises(InputError, match=r"<dict>:root\.LookAround\.yaws: a value for 'yaws' "
                                         r"of leaf 'LookAround' \(\{key\} references are only "
                                         r"for ports; its ports: none\)"):
        build_tree(doc, REGISTRIES)
    doc = {"embodiment": "nao", "root": {"EstimateLocation": {"estimate": "here"}}}
    with pytest.raises(InputError, match=r"estimate: a \{key\} naming the entry for port "
                                         r"'estimate' of leaf 'EstimateLocation', got 'here'"):
        build_tree(doc, REGISTRIES)


def test_constraints_are_annotations_of_the_signature() -> None:
    hint = accepted_parameters(REGISTRIES["nao"]["StepForward"]).hints["step"]
    base, checks = checks_of(hint)
    assert base is float and [c.words for c in checks] == ["a finite number other than 0"]
    assert typing.get_type_hints(behaviour_class(REGISTRIES["nao"]["StepForward"]).__init__
                                 )["step"] is float  # to type checkers, a float
