"""Where the target is from a location estimate: the goal point and the distance still to go.

A target estimate says "the robot is near stored location L". The goal is the centroid of the
target locations (metres, map frame); the distance still to go is the goal's offset from L
along L's taught heading, the direction a robot that corrected its heading there is walking.
Added to the odometry path length at the estimate, it predicts the path length at which the
robot stands at the goal: odometry is locally accurate even when it has drifted globally.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from vtm_bt.geometry import Pose
from vtm_bt.mapping.model import Location


def goal_point(targets: Sequence[Location]) -> np.ndarray:
    """The centroid (x, y) in metres of the target locations; raises without targets."""
    if not targets:
        raise ValueError("the map has no target location")
    return np.mean([[t.pose.x, t.pose.y] for t in targets], axis=0)


def distance_to_go(location: Pose, goal: np.ndarray) -> float:
    """Metres from ``location`` to ``goal`` along the location's heading (negative: past it)."""
    return float((goal[0] - location.x) * math.cos(location.theta)
                 + (goal[1] - location.y) * math.sin(location.theta))
