"""The arrival rule on plain data (vtm_bt.localisation.arrival), numbers worked out by hand.

Locations on a line along +x, 0.5 m apart, all facing +x; 4 and 5 are targets, so the goal is
their centroid (2.25, 0). An estimate at location i predicts the goal 2.25 - 0.5 i metres
further along the path walked so far.
"""

from __future__ import annotations

import math

import pytest

from vtm_bt.geometry import Pose
from vtm_bt.localisation.arrival import ArrivalRule, distance_to_go, goal_point
from vtm_bt.localisation.estimate import Estimate
from vtm_bt.mapping.model import Location

LOCATIONS = [Location(i, Pose(0.5 * i, 0.0, 0.0), i in (4, 5)) for i in range(7)]


def est(index: int, shared: int = 5) -> Estimate:
    return Estimate(index, 0.1, index in (4, 5), shared, 7, "ok")


def at(x: float) -> Pose:
    return Pose(x, 0.0, 0.0)


def test_goal_and_distance_to_go() -> None:
    assert goal_point([LOCATIONS[4], LOCATIONS[5]]) == pytest.approx([2.25, 0.0])
    assert distance_to_go(LOCATIONS[4].pose, goal_point(LOCATIONS[4:6])) == pytest.approx(0.25)
    assert distance_to_go(Pose(3.0, 0.0, math.pi), goal_point(LOCATIONS[4:6])) == \
        pytest.approx(0.75)  # facing back toward it
    with pytest.raises(ValueError, match="no target"):
        ArrivalRule(LOCATIONS[:3])


def test_two_target_estimates_then_the_median_prediction() -> None:
    rule = ArrivalRule(LOCATIONS, confirm=2, min_shared=3)
    first = est(4)
    s = rule.observe(at(1.9), first)  # predicts the goal 0.25 m ahead
    assert (s.arrived, s.targets, s.to_go) == (False, 1, pytest.approx(0.25))
    s = rule.observe(at(2.0), first)  # the same estimate again: walked 0.1, not counted again
    assert (s.targets, s.to_go) == (1, pytest.approx(0.15))
    s = rule.observe(at(2.1), est(4))  # walked 0.2; predicts 0.2 + 0.25 = 0.45; median 0.35
    assert (s.arrived, s.targets, s.to_go) == (False, 2, pytest.approx(0.15))
    s = rule.observe(at(2.3), est(4))  # walked 0.4, predicts 0.65; median(.25 .45 .65) = .45
    assert (s.arrived, s.to_go) == (False, pytest.approx(0.05))
    s = rule.observe(at(2.36), est(5))  # walked 0.46; 5 is 0.25 past the goal: 0.21
    assert s.arrived and s.targets == 4
    assert s.to_go == pytest.approx((0.25 + 0.45) / 2 - 0.46)  # median of .21 .25 .45 .65


def test_a_non_target_or_a_weak_estimate_ends_the_streak() -> None:
    rule = ArrivalRule(LOCATIONS, confirm=2, min_shared=3)
    rule.observe(at(1.9), est(4))
    s = rule.observe(at(2.0), est(3))
    assert (s.targets, s.to_go) == (0, math.inf)
    rule.observe(at(2.0), est(4))
    s = rule.observe(at(2.1), est(5, shared=2))  # shares 2 < 3: does not confirm
    assert (s.targets, s.arrived) == (0, False)


def test_tolerated_misses_vote_but_do_not_confirm() -> None:
    rule = ArrivalRule(LOCATIONS, confirm=2, min_shared=3, misses=1)
    rule.observe(at(1.0), est(4))  # an early false target estimate: predicts 0.25 m on
    s = rule.observe(at(1.1), est(2))  # tolerated miss at 2: predicts 0.1 + 1.25 = 1.35
    assert (s.targets, s.arrived) == (1, False)
    s = rule.observe(at(1.2), est(2))  # a second miss in a row ends the streak
    assert s.targets == 0
    rule.observe(at(1.0), est(4))
    rule.observe(at(1.1), est(2))  # miss: 1.35
    s = rule.observe(at(1.2), est(4))  # 0.2 + 0.25 = 0.45; median(0.25, 1.35, 0.45) = 0.45
    assert (s.targets, s.arrived, s.to_go) == (2, False, pytest.approx(0.25))
