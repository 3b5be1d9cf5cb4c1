"""Heading correction (eq. 4.9): sign, circular mean across +-pi, Pioneer fixed step; arrival."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.stats

from vtm_bt.geometry import Pose, wrap_angle
from vtm_bt.localisation.arrival import distance_to_go, goal_point
from vtm_bt.localisation.heading import fixed_step_turn, heading_correction, turn_for
from vtm_bt.mapping.model import Location
from vtm_bt.vision.detection import Detection


def det(model: int, body_x: float) -> Detection:
    return Detection(model=model, matches=10, centroid=(0.0, 0.0), body_x=body_x, body_y=0.0,
                     cov_x=1.0, cov_y=1.0, cov_xy=0.0, box=(0.0, 0.0, 1.0, 1.0))


def stored(**angles: float) -> Location:
    return Location(index=0, pose=Pose(0.0, 0.0, 0.0), is_target=False,
                    detections={int(k[1:]): det(int(k[1:]), a) for k, a in angles.items()})


def test_landmark_further_left_means_turn_left() -> None:
    # Taught facing a landmark dead ahead; now it appears 0.2 rad to the left: the robot
    # points 0.2 rad right of the taught heading and must turn 0.2 rad counter-clockwise.
    assert heading_correction([det(1, 0.2)], stored(m1=0.0)) == pytest.approx(0.2)
    assert heading_correction([det(1, -0.3)], stored(m1=0.1)) == pytest.approx(-0.4)


def test_correction_restores_taught_heading_geometrically() -> None:
    landmarks = {1: (3.0, 1.0), 2: (2.0, -2.0), 3: (-1.0, 4.0)}
    robot = (0.5, 0.5)

    def seen(heading: float) -> list[Detection]:
        return [det(m, wrap_angle(math.atan2(y - robot[1], x - robot[0]) - heading))
                for m, (x, y) in landmarks.items()]

    taught, now = 0.4, -0.5
    where = Location(0, Pose(*robot, taught), False, {d.model: d for d in seen(taught)})
    turn = heading_correction(seen(now), where)
    assert wrap_angle(now + turn) == pytest.approx(taught)


def test_mean_over_shared_objects_only() -> None:
    here = stored(m1=0.0, m2=0.0, m3=0.5)
    # Model 9 is not stored; model 3 is stored but not seen: (0.1 + 0.3) / 2.
    correction = heading_correction([det(1, 0.1), det(2, 0.3), det(9, 2.0)], here)
    assert correction == pytest.approx(0.2)
    assert heading_correction([det(9, 0.1)], here) is None
    assert heading_correction([], here) is None


def test_circular_mean_across_the_wrap() -> None:
    # Differences of +170 and -170 degrees average to 180, not to 0.
    here = stored(m1=0.0, m2=0.0)
    turn = heading_correction([det(1, math.radians(170)), det(2, math.radians(-170))], here)
    assert abs(turn) == pytest.approx(math.pi)
    # A stored -175 deg and a current +175 deg differ by -10 deg, not +350.
    turn = heading_correction([det(1, math.radians(175))], stored(m1=math.radians(-175)))
    assert turn == pytest.approx(math.radians(-10))


def test_the_circular_mean_is_scipys_to_rounding() -> None:
    """Eq. 4.9's mean is the circular mean scipy.stats.circmean computes; the code keeps its
    own one line (atan2 of the mean sine and cosine) because scipy's shifts the angles by pi
    and back, which changes the last bit of the result for most inputs, and the closed loop
    of a navigation run turns last-bit differences into other runs (see docs/method.md)."""
    rng = np.random.default_rng(11)
    for _ in range(200):
        diffs = rng.uniform(-math.pi, math.pi, int(rng.integers(1, 12)))
        if np.hypot(np.sin(diffs).mean(), np.cos(diffs).mean()) < 1e-3:
            continue  # no defined mean direction
        here = stored(**{f"m{i}": 0.0 for i in range(len(diffs))})
        turn = heading_correction([det(i, d) for i, d in enumerate(diffs)], here)
        reference = scipy.stats.circmean(diffs, high=math.pi, low=-math.pi)
        assert wrap_angle(turn - reference) == pytest.approx(0.0, abs=1e-9)


def test_fixed_step_turn() -> None:
    step, band = math.radians(5), math.radians(5)
    assert fixed_step_turn(math.radians(30), step, band) == step
    assert fixed_step_turn(math.radians(-6), step, band) == -step
    assert fixed_step_turn(math.radians(4.9), step, band) == 0.0
    assert fixed_step_turn(band, step, band) == 0.0
    assert fixed_step_turn(math.radians(350), step, band) == -step   # 350 deg is -10 deg
    with pytest.raises(ValueError):
        fixed_step_turn(0.1, 0.0, band)
    with pytest.raises(ValueError):
        fixed_step_turn(0.1, step, -0.1)


def test_correction_adds_the_steering_offset_of_a_location_taught_facing_elsewhere() -> None:
    # Taught facing 0 (the route), steering heading 30 deg: a robot that sees the landmarks
    # where they were stored faces the view heading and must still turn 30 deg left.
    loc = Location(index=0, pose=Pose(0.0, 0.0, math.radians(30.0)), is_target=False,
                   detections={1: det(1, 0.2), 2: det(2, -0.4)}, view=0.0)
    assert heading_correction([det(1, 0.2), det(2, -0.4)], loc) == pytest.approx(
        math.radians(30.0))
    assert heading_correction([det(1, 0.3), det(2, -0.3)], loc) == pytest.approx(
        math.radians(30.0) + 0.1)  # turned 0.1 rad right of the view heading as well


# --- arrival: the goal and the distance still to go ----------------------------------------

def test_goal_is_the_target_centroid_and_distance_to_go_runs_along_the_heading() -> None:
    targets = [Location(i, Pose(x, y, 0.0), True) for i, (x, y) in
               enumerate([(2.0, 1.0), (3.0, 1.0), (2.5, 2.0)])]
    goal = goal_point(targets)
    assert goal == pytest.approx([2.5, 4.0 / 3.0])
    assert distance_to_go(Pose(2.0, 1.0, 0.0), goal) == pytest.approx(0.5)  # facing +x
    assert distance_to_go(Pose(2.5, 1.0, math.pi / 2), goal) == pytest.approx(1.0 / 3.0)
    assert distance_to_go(Pose(3.0, 1.0, 0.0), goal) == pytest.approx(-0.5)  # past it
    # 45 degrees: (0.5, 1/3) . (cos 45, sin 45) = (0.5 + 1/3) / sqrt 2
    assert distance_to_go(Pose(2.0, 1.0, math.pi / 4), goal) == pytest.approx(
        (0.5 + 1.0 / 3.0) / math.sqrt(2.0))


def test_goal_needs_targets() -> None:
    with pytest.raises(ValueError, match="no target"):
        goal_point([])


def test_turn_for_each_embodiment() -> None:
    five = math.radians(5.0)
    # the Nao: the whole correction, clipped to +-max_turn
    assert turn_for(0.5) == 0.5 and turn_for(-2.0) == -math.pi / 2
    assert turn_for(1.2, max_turn=1.0) == 1.0
    # the Pioneer: a fixed 5 degrees toward it, nothing inside the +-5 degree dead band
    assert turn_for(0.3, step=five, dead_band=five) == five
    assert turn_for(-0.3, step=five, dead_band=five) == -five
    assert turn_for(math.radians(4.0), step=five, dead_band=five) == 0.0
