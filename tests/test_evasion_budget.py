"""Bounded evasions: ObstacleAvoid gives a run up after ``max_evasions`` evasions in a row with
no visual step in between, instead of evading until the time budget (a robot whose bumper
reports random stalls evaded for the whole 3600 s before)."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from py_trees.common import Status

from vtm_bt import keys
from vtm_bt.control.avoidance import EvasionBudget
from vtm_bt.drivers.sim import SimDriver
from vtm_bt.jobs import run_tree
from vtm_bt.robots import NAO

NAO_NAVIGATE = Path(__file__).resolve().parents[1] / "trees" / "nao_navigate.yaml"
F, R = Status.FAILURE, Status.RUNNING


def test_the_budget_counts_evasions_in_a_row_and_progress_starts_a_new_series() -> None:
    budget = EvasionBudget(2)
    assert [budget.begin(0), budget.begin(0)] == [None, None]
    assert budget.begin(0) == "gave up: 2 evasions in a row without progress (0 steps)"
    # a step walked since: a new series of two
    assert [budget.begin(1), budget.begin(1)] == [None, None]
    assert budget.begin(1) is not None
    with pytest.raises(ValueError, match="at least 1 evasion"):
        EvasionBudget(0)


def test_obstacle_avoid_gives_up_after_max_evasions_and_stops_the_robot(harness) -> None:
    h = harness({"name": "t", "embodiment": "nao",
                 "root": {"ObstacleAvoid": {"max_evasions": 2, "wait": 0.0}}})
    h.driver.ranges_override = {"sonar_left": 0.3, "sonar_right": 0.3}
    evasions = 0
    # each evasion: the robot walks into the blocked range (walk started outside the tree),
    # ObstacleAvoid RUNNING until boxed in (FAILURE); the third one fails at once, gave up
    for _ in range(3):
        h.driver.sim.walk(1.0)
        h.driver.sim.advance(0.1)
        mark = len(h.driver.calls)
        h.tick()
        if h.status("ObstacleAvoid") == R:
            evasions += 1
            h.tick_until(lambda h: h.status("ObstacleAvoid") != R, max_ticks=2000)
            assert h.blackboard(keys.GAVE_UP) is None
    assert evasions == 2 and h.status("ObstacleAvoid") == F
    assert h.blackboard(keys.GAVE_UP) == ("gave up: 2 evasions in a row without progress "
                                          "(0 steps)")
    assert h.node("ObstacleAvoid").feedback_message == h.blackboard(keys.GAVE_UP)
    assert "stop" in h.driver.calls[mark:] and not h.driver.sim.busy()


class StallingSim(SimDriver):
    """A simulator whose bumper reports a stall at random, a third of the calls (seeded)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.noise = random.Random(7)

    def bumped(self) -> bool:
        return self.noise.random() < 1 / 3


def test_a_robot_reporting_random_stalls_ends_its_run_with_a_reason(small_world, small_map):
    driver = StallingSim(small_world, NAO, seed=0, start=small_world.start)
    report = run_tree(NAO_NAVIGATE, small_world, small_map, driver=driver)
    assert not report["reached"]
    assert report["failure"].startswith("gave up: 10 evasions in a row without progress")
    assert report["sim_time_s"] < 600.0  # not the 3600 s budget
