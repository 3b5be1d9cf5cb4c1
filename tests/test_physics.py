"""The pymunk world: walls stop the robot, moving obstacles bounce at constant speed, and range
sensors read distances computed by hand from the sensor mounts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vtm_bt.geometry import Pose
from vtm_bt.robots import NAO, PIONEER, RangeSensor
from vtm_bt.world.loader import parse_world
from vtm_bt.world.physics import WALL_RADIUS, PhysicsWorld
from vtm_bt.world.ranges import read_ranges

ROOM = """world: {name: room, size: [10, 8], wall_height: 2.5}
start: [5, 4, 0]
walls:
  - points: [[0, 0], [10, 0], [10, 8], [0, 8], [0, 0]]
"""


def room(extra: str = "") -> PhysicsWorld:
    return PhysicsWorld(parse_world(ROOM + extra, "room.yaml"), PIONEER)


def test_driving_into_a_wall_never_passes_it() -> None:
    physics = room()
    physics.set_robot_pose(Pose(9.0, 4.0, 0.0))
    physics.set_robot_velocity(0.3, 0.0)
    xs = []
    for _ in range(50):  # 5 s at 0.3 m/s: 1.5 m of push, the wall is 0.73 m away
        physics.step(0.1)
        xs.append(physics.robot_pose().x)
    limit = 10.0 - WALL_RADIUS - PIONEER.radius
    assert max(xs) < limit + 0.005  # only the solver's 1 mm slop
    assert xs[-1] == pytest.approx(limit, abs=0.005)  # it did reach the wall
    assert physics.contacts_since_last() == 1
    assert physics.contacts_since_last() == 0  # counted once, then reset
    assert physics.touching()


def test_pushing_diagonally_slides_along_the_wall_into_the_corner() -> None:
    physics = room()
    physics.set_robot_pose(Pose(9.0, 6.0, math.radians(30)))
    physics.set_robot_velocity(0.3, 0.0)  # slides up the wall at 0.3 sin 30 = 0.15 m/s
    for _ in range(200):
        physics.step(0.1)
    pose = physics.robot_pose()
    limit = 10.0 - WALL_RADIUS - PIONEER.radius
    assert pose.x < limit + 0.005 and pose.y < 8.0 - WALL_RADIUS - PIONEER.radius + 0.005
    assert pose.y == pytest.approx(8.0 - WALL_RADIUS - PIONEER.radius, abs=0.005)


def test_robot_turns_and_drives_in_its_own_frame() -> None:
    physics = room()
    physics.set_robot_pose(Pose(5.0, 4.0, math.pi / 2))
    physics.set_robot_velocity(0.2, 0.0)
    physics.step(1.0)
    pose = physics.robot_pose()
    assert (pose.x, pose.y) == pytest.approx((5.0, 4.2), abs=1e-9)
    physics.set_robot_velocity(0.0, 0.5)
    physics.step(1.0)
    assert physics.robot_pose().theta == pytest.approx(math.pi / 2 + 0.5)
    assert physics.contacts_since_last() == 0


def test_moving_obstacle_keeps_speed_and_bounces_off_the_wall() -> None:
    physics = room("obstacles:\n  - circle: {center: [7, 2], radius: 0.3}\n"
                   "    velocity: [0.5, 0.0]\n  - box: {center: [2, 6], size: [1, 1]}\n")
    physics.set_robot_pose(Pose(2.0, 2.0, 0.0))
    physics.step(2.0)
    person, box = physics.obstacle_states()
    np.testing.assert_allclose(person.center, [8.0, 2.0], atol=1e-9)  # 0.5 m/s for 2 s
    np.testing.assert_allclose(box.center, [2.0, 6.0])
    assert [o.center[0] for o in physics.obstacle_states_moving()] == [person.center[0]]
    physics.step(4.0)  # reaches x = 10 - 0.01 - 0.3 after 3.38 s, then comes back
    person = physics.obstacle_states()[0]
    assert person.velocity[0] == pytest.approx(-0.5)
    assert np.hypot(*person.velocity) == pytest.approx(0.5)
    assert person.center[0] == pytest.approx(9.69 - 0.5 * (6.0 - 5.38), abs=0.01)
    assert person.center[1] == pytest.approx(2.0, abs=1e-6)


def test_moving_obstacle_bounces_off_a_landmark_box() -> None:
    physics = room("landmarks:\n  - name: crate\n    box: {center: [5, 6], size: [2, 1]}\n"
                   "    height: 0.8\n    texture: {kind: procedural, seed: 1}\n"
                   "obstacles:\n  - circle: {center: [5, 3], radius: 0.2}\n"
                   "    velocity: [0.0, 0.4]\n")
    physics.set_robot_pose(Pose(1.0, 1.0, 0.0))
    physics.step(6.0)  # the crate's face at y = 5.5 is met at y = 5.3 after 5.75 s
    person = physics.obstacle_states()[0]
    assert person.velocity[1] == pytest.approx(-0.4)
    assert person.center[1] == pytest.approx(5.3 - 0.4 * 0.25, abs=0.01)


def pose_facing_wall(gap: float, heading: float = 0.0) -> Pose:
    """The robot centre ``gap`` metres from the inner face of the x = 10 wall, facing +x."""
    return Pose(10.0 - WALL_RADIUS - gap, 4.0, heading)


def test_pioneer_rangefinder_reads_distance_from_its_mount() -> None:
    physics = room()
    pose = pose_facing_wall(1.0)
    physics.set_robot_pose(pose)
    readings = read_ranges(physics, pose, PIONEER.ranges)
    # both halves of the fan hold the ray straight ahead; the mount is 0.2 m ahead of the centre
    assert readings == {s.name: pytest.approx(1.0 - 0.2, abs=1e-9) for s in PIONEER.ranges}


def test_nao_sonars_read_along_their_nearest_ray() -> None:
    physics = PhysicsWorld(parse_world(ROOM, "room.yaml"), NAO)
    pose = pose_facing_wall(1.0)
    readings = read_ranges(physics, pose, NAO.ranges)
    # 7 rays over 60 deg around +-25 deg: the nearest-to-perpendicular rays are at -+5 deg,
    # from a mount 0.05 m ahead: (1.0 - 0.05) / cos(5 deg)
    expected = 0.95 / math.cos(math.radians(5))
    assert readings["sonar_left"] == pytest.approx(expected, abs=1e-9)
    assert readings["sonar_right"] == pytest.approx(expected, abs=1e-9)
    turned = read_ranges(physics, pose_facing_wall(1.0, math.radians(-25)), NAO.ranges)
    # turned 25 deg right, the left sonar's centre ray is perpendicular to the wall; its mount
    # (0.05, 0.04) rotated by -25 deg lies 0.05 cos 25 + 0.04 sin 25 nearer the wall
    a = math.radians(25)
    assert turned["sonar_left"] == pytest.approx(1.0 - 0.05 * math.cos(a) - 0.04 * math.sin(a),
                                                 abs=1e-9)


def test_nothing_within_reach_reads_max_and_too_near_reads_min() -> None:
    physics = room()
    far = Pose(2.0, 4.0, 0.0)  # the wall is 7.99 m ahead, beyond the 5 m range finder
    assert read_ranges(physics, far, PIONEER.ranges) == {s.name: 5.0 for s in PIONEER.ranges}
    near = pose_facing_wall(0.4)  # the mount is 0.2 m from the wall: below min_range 0.3
    assert read_ranges(physics, near, PIONEER.ranges) == {s.name: 0.3 for s in PIONEER.ranges}


def test_posters_are_invisible_but_boxes_and_obstacles_are_seen() -> None:
    sensor = (RangeSensor("beam", x=0.0, y=0.0, yaw=0.0, fov=0.0, rays=1, min_range=0.1,
                          max_range=5.0),)
    poster = room("landmarks:\n  - name: p\n    segment: [[6, 3], [6, 5]]\n    bottom: 0\n"
                  "    top: 2\n    texture: {kind: procedural, seed: 3}\n")
    assert read_ranges(poster, Pose(5.0, 4.0, 0.0), sensor)["beam"] == pytest.approx(4.99)
    box = room("landmarks:\n  - name: b\n    box: {center: [6.5, 4], size: [1, 2]}\n"
               "    height: 1\n    texture: {kind: procedural, seed: 3}\n")
    assert read_ranges(box, Pose(5.0, 4.0, 0.0), sensor)["beam"] == pytest.approx(1.0)
    person = room("obstacles:\n  - circle: {center: [7, 4], radius: 0.5}\n"
                  "    velocity: [-0.5, 0]\n")
    person.step(1.0)  # the person walked 0.5 m towards the robot
    assert read_ranges(person, Pose(5.0, 4.0, 0.0), sensor)["beam"] == pytest.approx(1.0)


def test_ranges_do_not_see_the_robot_itself() -> None:
    physics = room()
    pose = Pose(5.0, 4.0, 0.0)
    physics.set_robot_pose(pose)
    inside = (RangeSensor("inside", x=-0.2, y=0.0, yaw=math.pi, fov=0.0, rays=1, min_range=0.0,
                          max_range=8.0),)  # starts inside the body, looks back through it
    assert read_ranges(physics, pose, inside)["inside"] == pytest.approx(5.0 - 0.2 - 0.01)
