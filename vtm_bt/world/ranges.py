"""Range sensing in the simulated world: sonar cones and range-finder fans as rays.

Each sensor casts ``rays`` rays spread evenly over its opening angle from its mount on the body
and reads the nearest hit, clipped to [min_range, max_range] metres (max_range: nothing seen).
Rays see walls, landmark boxes and obstacles through pymunk queries, never the robot itself and
never posters (they are not in the physics space). The ray geometry for all sensors is one numpy
computation; the queries are one pymunk call per ray (about 5 us each).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vtm_bt.geometry import Pose
from vtm_bt.robots import RangeSensor
from vtm_bt.world.physics import SENSOR_FILTER, PhysicsWorld


def ray_geometry(robot_pose: Pose, sensors: Sequence[RangeSensor]) -> tuple[np.ndarray,
                                                                           np.ndarray]:
    """World-frame ray origins (R, 2) and unit directions (R, 2) of every sensor's rays, in
    sensor order, ``sensor.rays`` each, evenly spread from yaw - fov/2 to yaw + fov/2."""
    mounts = np.array([[s.x, s.y] for s in sensors], dtype=float)
    counts = np.array([s.rays for s in sensors])
    offsets = np.concatenate([np.linspace(-s.fov / 2, s.fov / 2, s.rays) if s.rays > 1
                              else np.zeros(1) for s in sensors])
    yaws = np.repeat([s.yaw for s in sensors], counts) + offsets + robot_pose.theta
    c, s = np.cos(robot_pose.theta), np.sin(robot_pose.theta)
    origins = mounts @ np.array([[c, s], [-s, c]]) + [robot_pose.x, robot_pose.y]
    return np.repeat(origins, counts, axis=0), np.stack([np.cos(yaws), np.sin(yaws)], axis=1)


def read_ranges(physics: PhysicsWorld, robot_pose: Pose,
                sensors: Sequence[RangeSensor]) -> dict[str, float]:
    """What every range sensor reads with the robot at ``robot_pose``.

    Args:
        physics: the world's space (its current obstacle positions are used).
        robot_pose: the pose the sensors are mounted on (world frame).
        sensors: the sensors, body frame.

    Returns:
        Sensor name -> the nearest hit over its rays in metres, clipped to
        [min_range, max_range]; max_range when no ray hits anything.
    """
    if not sensors:
        return {}
    origins, directions = ray_geometry(robot_pose, sensors)
    reach = np.repeat([s.max_range for s in sensors], [s.rays for s in sensors])
    ends = origins + directions * reach[:, None]
    hits = reach.copy()
    for i, (start, end) in enumerate(zip(origins.tolist(), ends.tolist(), strict=True)):
        info = physics.space.segment_query_first(start, end, 0.0, SENSOR_FILTER)
        if info is not None:
            hits[i] = info.alpha * reach[i]
    bounds = np.cumsum([0] + [s.rays for s in sensors])
    return {s.name: float(np.clip(hits[bounds[k]:bounds[k + 1]].min(), s.min_range, s.max_range))
            for k, s in enumerate(sensors)}
