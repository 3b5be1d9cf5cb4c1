"""The runner (Session): budgets, arrival, the robot stopped on interrupts and faults, the
per-tick trace (docs/reports.md), and the whole Nao navigation tree on the small map."""

from __future__ import annotations

import io
import json
import math
from pathlib import Path

import pytest
from py_trees.common import Status

from vtm_bt.drivers.sim import SimDriver
from vtm_bt.embodiment.profiles import REGISTRIES
from vtm_bt.errors import DriverError
from vtm_bt.runner import Session
from vtm_bt.trees.loader import build_tree

NAO_NAVIGATE = Path(__file__).resolve().parents[1] / "trees" / "nao_navigate.yaml"
S, F, R, INV = Status.SUCCESS, Status.FAILURE, Status.RUNNING, Status.INVALID
TRACE_FIELDS = {"kind", "tick", "time", "true_pose", "odometry", "statuses", "changed"}


def walker() -> dict:
    """A tree that walks Nao steps forever: Walk (sequence) [StepForward]."""
    return {"name": "walker", "embodiment": "nao",
            "root": {"sequence": {"name": "Walk", "children": [{"StepForward": {}}]}}}


@pytest.mark.parametrize(("fault", "failure"), [
    (KeyboardInterrupt(), "interrupted"),
    (DriverError("link to the robot lost"), "DriverError: link to the robot lost"),
])
def test_run_stops_the_robot_on_interrupt_and_on_faults(harness, fault: BaseException,
                                                        failure: str) -> None:
    h = harness(walker())

    def strike(tree) -> None:  # after tick 11 (py_trees counts it after the handlers)
        if tree.count == 10:
            h.driver.faults["busy"] = fault

    h.session.tree.add_post_tick_handler(strike)
    outcome = h.session.run(max_steps=5)
    # Mid-step (a step lasts 50 ticks) busy() fails in tick 12: 11 ticks completed.
    assert (outcome.stopped, outcome.failure, outcome.ticks, outcome.steps) == (
        False, failure, 11, 0)
    assert h.driver.calls[-1] == "stop"
    assert not h.driver.sim.busy()
    pose = h.true_pose
    h.driver.advance(1.0)
    assert h.true_pose == pose


def test_camera_fault_ends_the_run_with_the_robot_stopped(harness) -> None:
    h = harness({"embodiment": "nao", "root": {"LookAround": {}}})
    h.driver.faults["capture"] = DriverError("camera 'top' returned no image")
    outcome = h.session.run()
    # ticks 1-20 move the head to the first view; the capture in tick 21 fails, so 20 ticks
    # were completed
    assert (outcome.stopped, outcome.failure, outcome.ticks) == (
        False, "DriverError: camera 'top' returned no image", 20)
    calls = h.driver.calls
    assert calls[-1] == "stop" and "capture" in calls[-3:]  # the failed capture, then stops
    assert not h.driver.sim.busy()


def test_halt_stops_the_running_leaves(harness) -> None:
    h = harness(walker())
    # ticks 1-3: Walk RUNNING, StepForward RUNNING
    h.tick(3)
    assert h.statuses() == {"Walk": R, "Walk/StepForward": R}, h.draw()
    h.session.halt()
    # after halt: both INVALID; StepForward's terminate stopped the robot, then the runner did
    assert h.statuses() == {"Walk": INV, "Walk/StepForward": INV}, h.draw()
    assert h.driver.calls[-2:] == ["stop", "stop"]


def test_run_ends_on_the_step_and_tick_budgets(harness) -> None:
    h = harness(walker())
    outcome = h.session.run(max_steps=2)
    # Two steps of 50 RUNNING ticks + 1 SUCCESS tick each.
    assert (outcome.stopped, outcome.failure, outcome.ticks, outcome.steps) == (
        False, "step budget spent (2 steps)", 102, 2)
    assert h.driver.calls[-1] == "stop"
    h = harness(walker())
    outcome = h.session.run(max_ticks=7)
    assert (outcome.failure, outcome.ticks, outcome.steps) == ("tick budget spent (7 ticks)", 7,
                                                               0)


def test_run_ends_when_the_tree_arrives(harness) -> None:
    h = harness({"embodiment": "nao", "root": {"Stop": {}}})
    outcome = h.session.run()
    assert (outcome.stopped, outcome.failure, outcome.ticks) == (True, None, 1)


def test_trace_records_every_tick_as_json(small_world) -> None:
    loaded = build_tree(walker(), REGISTRIES)
    driver = SimDriver(small_world, "nao", seed=0)
    stream = io.StringIO()
    session = Session(loaded, driver, None, tick_period=0.05, trace=stream)
    for _ in range(52):
        session.tick()
    header, *records = [json.loads(line) for line in stream.getvalue().splitlines()]
    assert header["kind"] == "header" and header["tree"]["nodes"][1]["path"] == "Walk/StepForward"
    assert len(records) == 52
    assert all(set(r) == TRACE_FIELDS for r in records)
    first_tick = records[0]["tick"]
    assert [r["tick"] for r in records] == list(range(first_tick, first_tick + 52))
    # Sim time is read after the tick, before the tick period passes.
    assert [r["time"] for r in records[:3]] == pytest.approx([0.0, 0.05, 0.1])
    first, done, next_step = records[0], records[50], records[51]
    assert first["true_pose"] == pytest.approx([0.8, 1.5, 0.0])
    assert first["odometry"] == pytest.approx([0.8, 1.5, 0.0])
    # ticks 1-50: Walk RUNNING, StepForward RUNNING; tick 51: both SUCCESS, /nav/steps = 1
    assert first["statuses"] == {"Walk": "RUNNING", "Walk/StepForward": "RUNNING"}
    assert done["statuses"] == {"Walk": "SUCCESS", "Walk/StepForward": "SUCCESS"}
    assert done["changed"] == {"/nav/steps": 1}
    assert records[25]["changed"] == {}
    # The odometry is the commanded 0.25 m; the true pose differs by the walk noise.
    assert done["odometry"][0] == pytest.approx(1.05)
    assert math.hypot(done["true_pose"][0] - 0.8, done["true_pose"][1] - 1.5) == pytest.approx(
        0.25, rel=0.35)
    assert next_step["statuses"] == {"Walk": "RUNNING", "Walk/StepForward": "RUNNING"}
    session.close()


def test_trace_numbers_ticks_from_one(small_world) -> None:
    stream = io.StringIO()
    session = Session(build_tree(walker(), REGISTRIES), SimDriver(small_world, "nao"), None,
                      tick_period=0.05, trace=stream)
    session.tick()
    assert json.loads(stream.getvalue().splitlines()[1])["tick"] == session.tree.count == 1
    session.close()


def test_nao_navigate_reaches_the_target_of_the_small_map(harness, small_map,
                                                          small_world) -> None:
    h = harness(NAO_NAVIGATE, taught=small_map)
    path = small_world.path()
    assert h.true_pose.distance_to(h.world.start) == 0.0
    h.tick_until(lambda h: h.session.arrived, max_ticks=3000)
    estimates = [(round(p.x, 2), round(p.y, 2), e.location, e.is_target)
                 for p, e in h.session.recorder.estimates]
    pose = h.true_pose
    assert path.target.contains(pose.x, pose.y), (pose, estimates)
    # The last tick: Navigate SUCCESS through Arrived [AtTarget, Stop]; the rest not ticked.
    assert h.statuses() == {
        "Navigate": S, "Navigate/Arrived": S, "Navigate/Arrived/AtTarget": S,
        "Navigate/Arrived/Stop": S, "Navigate/ObstacleAvoid": INV,
        "Navigate/Visual step": INV, "Navigate/Visual step/LookAround": INV,
        "Navigate/Visual step/Detect": INV, "Navigate/Visual step/EstimateLocation": INV,
        "Navigate/Visual step/CorrectOrientation": INV, "Navigate/Visual step/StepForward": INV,
        "Navigate/Explore": INV}, h.draw()
    # 2 m to the target circle's centre; it stops within 0.45 m of it: 6 to 10 steps of 0.25 m.
    assert 6 <= h.session.steps <= 10, estimates
    assert estimates[-1][3] and estimates[-2][3]  # two target estimates confirmed it
    assert not h.driver.sim.busy()
    json.dumps(h.session.recorder.last)  # the last trace record holds only JSON values


def test_a_finished_run_leaves_no_blackboard_state_behind(harness) -> None:
    """Experiment workers run many runs in one process: each run shuts its tree down and
    releases every blackboard client with its values."""
    from py_trees.blackboard import Blackboard

    before = set(Blackboard.clients)
    for run in range(2):
        h = harness(walker())
        tree_clients = {c.id() for n in h.root.iterate() for c in n.blackboards}
        assert tree_clients | {h.session.bb.id()} <= set(Blackboard.clients)
        outcome = h.session.run(max_steps=1)
        assert (outcome.steps, h.session.closed) == (1, True), run
        assert not (tree_clients | {h.session.bb.id()}) & set(Blackboard.clients)
        # no value is left that no client holds (values still shared with other tests' open
        # sessions stay theirs)
        assert set(Blackboard.storage) <= set(Blackboard.metadata)
        assert h.root.status == INV  # halted: shutdown() after stop()
    assert set(Blackboard.clients) <= before
