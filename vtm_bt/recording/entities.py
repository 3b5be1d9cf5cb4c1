"""Entity paths, node-status levels and colours of a recording.

The top view (``world/...``) is in world metres with y flipped (``y_view = height - y``,
``height`` the world's extent, 0 without a world) so that it shows upright, as ``vtm-bt world
show`` draws it: rerun's 2D views put y down. Camera views (``camera/<camera>/...``) are in
image pixels, as the robot saw them.
"""

from __future__ import annotations

import colorsys
import math

from vtm_bt.drawing import topview

TICK, ROBOT_TIME = "tick", "robot_time"
"""The timelines: the tick number (a sequence, from 1) and the robot's clock (a duration in
seconds: simulated seconds in the simulator)."""

WALLS, LANDMARKS, OBSTACLES = "world/walls", "world/landmarks", "world/obstacles"
PEOPLE = "world/people"
ROUTE, FIELD, TARGET = "world/path/route", "world/path/field", "world/path/target"
ROBOT = {"true": "world/robot/true", "odometry": "world/robot/odometry"}
TRAJECTORY = {"true": "world/trajectory/true", "odometry": "world/trajectory/odometry"}
ESTIMATE = "world/estimate"
NODES, FEEDBACK, BLACKBOARD = "tree/nodes", "tree/feedback", "tree/blackboard"
DISTANCES, CORRECTION = "plots/estimate_distance", "plots/correction_deg"
BEST_FEW = 3
"""How many of the estimate's best locations get a distance curve (rank 1 is the winner)."""


def camera(name: str, part: str = "") -> str:
    """``camera/<name>`` (the image), or one of its overlays: ``keypoints``, ``detections``."""
    return f"camera/{name}" + (f"/{part}" if part else "")


def node(uid: int) -> str:
    """A tree node's entity, by its unique id (its path is a static property there)."""
    return f"{NODES}/{uid}"


STATUS_LEVEL = {"SUCCESS": 1.0, "RUNNING": 0.5, "FAILURE": 0.0, "SKIPPED": -0.5,
                "INVALID": -1.0}
"""A status as a number, so that the node statuses plot as curves."""

RGB = tuple[int, int, int]


def _rgb(bgr: topview.Color) -> RGB:
    return bgr[2], bgr[1], bgr[0]


WALL, OBSTACLE, MOVING = _rgb(topview.WALL), _rgb(topview.OBSTACLE), _rgb(topview.MOVING)
ROUTE_COLOR, LOCATION = _rgb(topview.ROUTE), _rgb(topview.LOCATION)
TARGET_LOCATION, TARGET_COLOR = _rgb(topview.TARGET_LOCATION), _rgb(topview.TARGET)
POSE_COLOR: dict[str, RGB] = {"true": (20, 120, 220), "odometry": (230, 140, 20)}
ESTIMATE_COLOR: RGB = (200, 30, 160)
KEYPOINT: RGB = (255, 220, 0)


def model_color(model: int) -> RGB:
    """A fixed colour per object model: hues a golden angle apart, so neighbours differ."""
    hue = (model * 0.618033988749895) % 1.0
    r, g, b = colorsys.hsv_to_rgb(hue, 0.85, 1.0)
    return round(255 * r), round(255 * g), round(255 * b)


def circle(x: float, y: float, radius: float, sides: int = 48) -> list[tuple[float, float]]:
    """A closed polygon around (x, y), in the caller's coordinates."""
    return [(x + radius * math.cos(2 * math.pi * k / sides),
             y + radius * math.sin(2 * math.pi * k / sides)) for k in range(sides + 1)]
