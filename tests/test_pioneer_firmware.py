"""The served Pioneer's firmware model: ARCOS' two motion channels, the wheel encoders and the
sonar banks, stepped by hand (numbers worked out from the stopping-distance law)."""

from __future__ import annotations

import math

import pytest

from vtm_bt.geometry import Pose
from vtm_bt.serve.pioneer_firmware import (
    MOVE_DONE,
    ROT_ACCEL,
    TRANS_ACCEL,
    Encoders,
    MotionControl,
    SonarCycle,
)

DT = 0.01
AT_REST = Pose(0.0, 0.0, 0.0)


def control() -> MotionControl:
    ctl = MotionControl(top_speed=0.3, top_turn=math.radians(60.0))
    ctl.enable(True)
    return ctl


def drive(ctl: MotionControl, seconds: float, pose: Pose = AT_REST) -> tuple[Pose, list]:
    """Step the control for ``seconds`` with perfect wheels; the pose and the speeds."""
    speeds = []
    for _ in range(round(seconds / DT)):
        v, w = ctl.step(DT, pose)
        speeds.append((v, w))
        theta = pose.theta + w * DT
        pose = Pose(pose.x + v * DT * math.cos(theta), pose.y + v * DT * math.sin(theta), theta)
    return pose, speeds


def test_vel_ramps_at_the_acceleration_and_is_capped_by_setv():
    ctl = control()
    ctl.velocity("trans", 0.2)
    _, speeds = drive(ctl, 0.5)
    # 0.3 m/s^2 for 0.5 s: 0.15 m/s, still below the set point
    assert speeds[-1][0] == pytest.approx(TRANS_ACCEL * 0.5)
    ctl.set_max("trans", 0.1)
    _, speeds = drive(ctl, 1.0)
    assert speeds[-1][0] == pytest.approx(0.1)
    ctl.set_max("trans", 5.0)  # above the robot's top speed: capped at 0.3
    ctl.velocity("trans", 1.0)
    _, speeds = drive(ctl, 2.0)
    assert speeds[-1][0] == pytest.approx(0.3)


def test_seta_sets_acceleration_with_a_positive_and_deceleration_with_a_negative_argument():
    ctl = control()
    ctl.set_accel("trans", 0.1)
    ctl.set_accel("trans", -0.5)
    ctl.velocity("trans", 0.3)
    _, speeds = drive(ctl, 1.0)
    assert speeds[-1][0] == pytest.approx(0.1)  # 1 s at 0.1 m/s^2
    ctl.stop()
    _, speeds = drive(ctl, 0.1)
    assert speeds[-1][0] == pytest.approx(0.1 - 0.5 * 0.1)  # slowing down at 0.5 m/s^2


def test_move_ends_on_the_distance_without_overshoot_while_head_is_resent():
    ctl = control()
    ctl.move(0.5, AT_REST)
    pose, speeds = AT_REST, []
    for _ in range(1000):  # ARIA re-sends HEAD 0 every 100 ms cycle while MOVE drives
        if len(speeds) % 10 == 0:
            ctl.heading(0.0)
        pose, more = drive(ctl, DT, pose)
        speeds += more
    assert pose.x == pytest.approx(0.5, abs=MOVE_DONE)
    assert max(v for v, _ in speeds) == pytest.approx(0.3)  # it reached the cruise speed
    assert speeds[-1] == (0.0, 0.0) and not ctl.moving


def test_a_heading_command_leaves_the_translation_alone():
    ctl = control()
    ctl.velocity("trans", 0.15)
    drive(ctl, 1.0)
    ctl.heading(math.radians(30.0))  # the old server zeroed the translation here
    pose, speeds = drive(ctl, 3.0)
    assert all(v == pytest.approx(0.15) for v, _ in speeds)
    assert math.degrees(pose.theta) == pytest.approx(30.0, abs=0.1)


def test_head_turns_the_short_way_and_holds_the_heading():
    ctl = control()
    start = Pose(0.0, 0.0, math.radians(170.0))
    ctl.heading(math.radians(-170.0))  # 20 degrees counter-clockwise across 180
    pose, speeds = drive(ctl, 3.0, start)
    assert all(w >= 0.0 for _, w in speeds)
    assert math.degrees(pose.theta) == pytest.approx(190.0, abs=0.1)
    pushed = Pose(pose.x, pose.y, pose.theta - math.radians(5.0))  # knocked off its heading
    pose, _ = drive(ctl, 2.0, pushed)
    assert math.degrees(pose.theta) == pytest.approx(190.0, abs=0.1)


def test_a_short_turn_never_exceeds_the_stopping_speed():
    ctl = control()
    ctl.heading(math.radians(5.0))
    _, speeds = drive(ctl, 2.0)
    # from rest, accelerating and braking at 100 deg/s^2 over 5 degrees peaks near
    # sqrt(100 * 5) = 22.4 deg/s (half the way each), far below the 60 deg/s cap
    assert max(math.degrees(w) for _, w in speeds) == pytest.approx(22.4, abs=1.5)
    assert pytest.approx(math.radians(100.0)) == ROT_ACCEL


def test_stop_decelerates_both_channels_and_estop_and_motors_off_stop_at_once():
    ctl = control()
    ctl.velocity("trans", 0.3)
    ctl.velocity("rot", math.radians(40.0))
    drive(ctl, 2.0)
    ctl.stop()
    _, speeds = drive(ctl, 0.1)
    assert speeds[-1][0] == pytest.approx(0.3 - TRANS_ACCEL * 0.1)
    assert speeds[-1][1] == pytest.approx(math.radians(40.0) - ROT_ACCEL * 0.1)
    _, speeds = drive(ctl, 2.0)
    assert speeds[-1] == (0.0, 0.0)
    ctl.velocity("trans", 0.3)
    drive(ctl, 1.0)
    ctl.emergency_stop()
    assert ctl.step(DT, AT_REST) == (0.0, 0.0)
    ctl.velocity("trans", 0.3)
    ctl.enable(False)
    ctl.velocity("trans", 0.3)  # ignored while the motors are off
    assert ctl.step(DT, AT_REST) == (0.0, 0.0)


def test_encoders_count_the_wheels_not_sideways_pushes_and_stop_when_the_body_does():
    enc = Encoders(Pose(1.0, 2.0, 0.0), distance_scale=1.01, turn_scale=0.99)
    enc.update(Pose(0.0, 0.0, 0.0), Pose(0.5, 0.0, 0.0))
    assert (enc.pose.x, enc.pose.y) == pytest.approx((1.505, 2.0))
    enc.update(Pose(0.5, 0.0, 0.0), Pose(0.5, 0.3, 0.0))  # pushed sideways: wheels still
    assert (enc.pose.x, enc.pose.y) == pytest.approx((1.505, 2.0))
    enc.update(Pose(0.5, 0.3, 0.0), Pose(0.5, 0.3, 1.0))
    assert enc.pose.theta == pytest.approx(0.99)
    enc.update(Pose(0.5, 0.3, 1.0), Pose(0.5, 0.3, 1.0))  # blocked: nothing moves
    assert enc.pose.theta == pytest.approx(0.99) and enc.pose.x == pytest.approx(1.505)


def test_sonar_banks_fire_one_sonar_each_per_period_in_number_order():
    cycle = SonarCycle(list(range(16)), period=0.04)
    cycle.advance(0.1)  # two firings per bank
    assert cycle.take() == [0, 1, 8, 9]
    cycle.advance(0.1)  # 0.2 s in: five firings in all
    assert cycle.take() == [2, 3, 4, 10, 11, 12]
    assert cycle.take() == []
    cycle.advance(1.0)  # more than a whole cycle: every sonar once
    assert cycle.take() == list(range(16))
    sparse = SonarCycle([0, 1, 2, 8, 9], period=0.04)  # a bank with gaps cycles over its own
    sparse.advance(0.16)
    assert sparse.take() == [0, 1, 2, 8, 9]
