"""SimDriver: simulated time, motion with seeded odometric noise, head timing, bumps, frames."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vtm_bt.drivers.base import Clocked, Driver, GroundTruth, wait_until_idle
from vtm_bt.drivers.sim import SimDriver
from vtm_bt.geometry import Pose
from vtm_bt.robots import NAO, PIONEER
from vtm_bt.world.loader import parse_world

ROOM = parse_world("""world: {name: room, size: [10, 8], wall_height: 2.5, seed: 3}
start: [2, 4, 0]
walls:
  - points: [[0, 0], [10, 0], [10, 8], [0, 8], [0, 0]]
landmarks:
  - name: poster
    segment: [[3, 7.99], [5, 7.99]]
    bottom: 0.2
    top: 1.2
    texture: {kind: procedural, seed: 5}
""", "room.yaml")


def run_until_idle(driver: SimDriver) -> int:
    """Advance tick by tick until the driver is idle; the number of ticks it took."""
    ticks = 0
    while driver.busy():
        driver.advance()
        ticks += 1
    return ticks


def walk_sequence(driver: SimDriver) -> Pose:
    for command, amount in [("walk", 0.5), ("turn", math.radians(45)), ("walk", 0.25),
                            ("turn", math.radians(-90)), ("walk", 0.5)]:
        getattr(driver, command)(amount)
        run_until_idle(driver)
    return driver.true_pose()


def test_implements_the_driver_protocols() -> None:
    driver = SimDriver(ROOM, "nao")
    assert isinstance(driver, Driver) and isinstance(driver, GroundTruth)
    assert isinstance(driver, Clocked)
    assert driver.robot is NAO and driver.world is ROOM
    assert driver.true_pose() == driver.odometry() == ROOM.start


def test_same_seed_same_true_pose_different_seed_differs() -> None:
    a = walk_sequence(SimDriver(ROOM, NAO, seed=1))
    b = walk_sequence(SimDriver(ROOM, NAO, seed=1))
    c = walk_sequence(SimDriver(ROOM, NAO, seed=2))
    assert a == b
    assert a.distance_to(c) > 1e-3


def test_odometry_integrates_the_commanded_motion() -> None:
    driver = SimDriver(ROOM, NAO, seed=4)
    walk_sequence(driver)
    # 0.5 m along +x, turn 45, 0.25 m, turn -90, 0.5 m: exact dead reckoning of the commands
    s = math.sqrt(0.5)
    expected = (2.0 + 0.5 + 0.25 * s + 0.5 * s, 4.0 + 0.25 * s - 0.5 * s, math.radians(-45))
    odometry = driver.odometry()
    assert (odometry.x, odometry.y, odometry.theta) == pytest.approx(expected, abs=1e-9)
    assert driver.true_pose().distance_to(odometry) > 1e-3  # noise moved the real robot


def odometry_error_after_walks(robot: str, seed: int) -> float:
    driver = SimDriver(ROOM, robot, seed=seed)
    for _ in range(10):
        driver.walk(0.25)
        wait_until_idle(driver)
    return driver.true_pose().distance_to(driver.odometry())


def test_nao_odometry_drifts_more_than_pioneer() -> None:
    nao = [odometry_error_after_walks("nao", seed) for seed in range(3)]
    pioneer = [odometry_error_after_walks("pioneer", seed) for seed in range(3)]
    # Nao: 10 % of 2.5 m in distance plus 12 deg/m of heading; Pioneer a tenth of that
    assert np.mean(nao) > 5 * np.mean(pioneer)
    assert 0.05 < np.mean(nao) < 1.0


def test_walking_a_nao_step_takes_two_and_a_half_seconds() -> None:
    driver = SimDriver(ROOM, NAO)
    driver.walk(0.25)  # at 0.1 m/s
    assert driver.busy()
    ticks = run_until_idle(driver)
    assert ticks == 50  # 50 ticks of 0.05 s
    assert driver.now() == pytest.approx(2.5) and driver.sim_time == driver.now()
    driver.advance(1.0)
    assert driver.true_pose().x == pytest.approx(2.25, abs=0.1)  # stopped, noise aside
    assert driver.odometry().x == pytest.approx(2.25, abs=1e-12)


def test_walk_ends_mid_tick_exactly() -> None:
    driver = SimDriver(ROOM, PIONEER)
    driver.walk(0.1)  # 1/3 s at 0.3 m/s: ends inside the seventh tick
    driver.advance(1.0)
    assert not driver.busy()
    assert driver.odometry().x == pytest.approx(2.1, abs=1e-12)


def test_turn_takes_angle_over_turn_speed() -> None:
    driver = SimDriver(ROOM, NAO, seed=5)
    driver.turn(math.radians(90))  # at 30 deg/s
    driver.advance(2.95)
    assert driver.busy()
    driver.advance(0.05)
    assert not driver.busy()
    assert driver.odometry().theta == pytest.approx(math.pi / 2)
    assert driver.true_pose().theta == pytest.approx(math.pi / 2, abs=math.radians(30))
    assert driver.true_pose().theta != pytest.approx(math.pi / 2, abs=1e-6)


def test_head_moves_at_head_speed_then_settles() -> None:
    driver = SimDriver(ROOM, NAO)
    driver.set_head(math.radians(60), 0.0)  # 0.5 s at 120 deg/s, then 0.5 s settling
    driver.advance(0.25)
    assert driver.head() == pytest.approx((math.radians(30), 0.0))
    driver.advance(0.25)
    assert driver.head() == pytest.approx((math.radians(60), 0.0))
    assert driver.busy()  # settling
    driver.advance(0.45)
    assert driver.busy()
    driver.advance(0.05)
    assert not driver.busy()
    driver.set_head(math.radians(60), 0.0)  # already there: nothing to wait for
    assert not driver.busy()


def test_head_is_clamped_to_limits() -> None:
    nao = SimDriver(ROOM, NAO)
    nao.set_head(3.0, -1.0)
    wait_until_idle(nao)
    assert nao.head() == pytest.approx((math.radians(119.5), math.radians(-29.5)))
    pioneer = SimDriver(ROOM, PIONEER)
    pioneer.set_head(0.5, 0.2)  # a Pioneer has no head
    assert pioneer.head() == (0.0, 0.0) and not pioneer.busy()


def test_stop_halts_everything() -> None:
    driver = SimDriver(ROOM, NAO)
    driver.walk(1.0)
    driver.set_head(1.0, 0.0)
    driver.advance(1.0)
    driver.stop()
    assert not driver.busy()
    pose, head = driver.true_pose(), driver.head()
    driver.advance(1.0)
    assert driver.true_pose() == pose and driver.head() == head


def test_set_velocity_drives_until_told_otherwise() -> None:
    driver = SimDriver(ROOM, PIONEER)
    driver.set_velocity(0.2, 0.0)
    assert not driver.busy()  # a continuous drive is nothing to wait for
    driver.advance(2.0)
    assert driver.odometry().x == pytest.approx(2.4)
    assert driver.true_pose().x == pytest.approx(2.4, abs=0.02)
    driver.set_velocity(5.0, 0.0)  # clipped to walk_speed 0.3
    driver.advance(1.0)
    assert driver.odometry().x == pytest.approx(2.7)
    driver.set_velocity(0.0, 0.0)
    driver.advance(1.0)
    assert driver.odometry().x == pytest.approx(2.7)


def test_walking_into_a_wall_bumps_and_stops_there() -> None:
    driver = SimDriver(ROOM, PIONEER, start=Pose(9.0, 4.0, 0.0))
    assert not driver.bumped()
    driver.walk(2.0)
    wait_until_idle(driver)
    assert driver.true_pose().x < 10.0 - 0.01 - PIONEER.radius + 0.005
    assert driver.odometry().x == pytest.approx(11.0)  # dead reckoning does not know
    assert driver.bumped()
    assert not driver.bumped()  # resting against the wall, not pushing: read once
    driver.walk(0.5)  # driven into the wall again: a stall
    driver.advance(0.1)
    assert driver.bumped() and driver.true_pose().x < 10.0 - 0.01 - PIONEER.radius + 0.005
    driver.walk(-1.0)
    wait_until_idle(driver)
    assert not driver.bumped()  # free again
    driver.walk(2.0)
    driver.advance(5.0)  # the wall is 1 m away: reached after 3.3 s
    driver.walk(-0.5)
    wait_until_idle(driver)
    assert driver.bumped()  # touched and left since the last call
    assert not driver.bumped()
    readings = driver.ranges()
    assert set(readings) == {"rangefinder_left", "rangefinder_right"}
    gap = 10.0 - 0.01 - driver.true_pose().x - 0.2
    assert readings["rangefinder_left"] == pytest.approx(gap, abs=0.02)


def test_teleport_stops_motion_and_optionally_resets_odometry() -> None:
    driver = SimDriver(ROOM, NAO)
    driver.walk(1.0)
    driver.advance(1.0)
    driver.teleport(Pose(5.0, 5.0, 1.0))
    assert not driver.busy() and driver.true_pose() == Pose(5.0, 5.0, 1.0)
    assert driver.odometry().x == pytest.approx(2.1)
    driver.teleport(Pose(6.0, 5.0, 0.0), reset_odometry=True)
    assert driver.odometry() == Pose(6.0, 5.0, 0.0)


def test_capture_renders_one_frame_per_camera_at_the_head_angles() -> None:
    nao = SimDriver(ROOM, NAO, start=Pose(4.0, 5.0, math.pi / 2))
    nao.set_head(math.radians(30), math.radians(-10))
    wait_until_idle(nao)
    (frame,) = nao.capture()
    assert frame.image.shape == (480, 640) and frame.image.dtype == np.uint8
    assert (frame.camera, frame.yaw, frame.pitch) == ("top", pytest.approx(math.radians(30)),
                                                      pytest.approx(math.radians(-10)))
    assert frame.focal_px == NAO.cameras[0].focal_px and frame.time == nao.now()
    nao.set_head(math.radians(90), 0.0)
    wait_until_idle(nao)
    assert not np.array_equal(nao.capture()[0].image, frame.image)  # looking elsewhere
    pioneer = SimDriver(ROOM, PIONEER)
    frames = pioneer.capture()
    assert [(f.camera, round(math.degrees(f.yaw))) for f in frames] == [("left", 25),
                                                                         ("right", -25)]
