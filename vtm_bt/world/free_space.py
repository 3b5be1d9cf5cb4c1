"""How far a floor point is from everything solid: walls, landmark boxes, static obstacles.

Plain numpy geometry over the WorldSpec (metres); used to keep training locations and random
starts out of walls and furniture.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from vtm_bt.geometry import box_distance
from vtm_bt.world.spec import WorldSpec


def clearance(world: WorldSpec, x: float, y: float) -> float:
    """Distance in metres from (x, y) to the nearest wall, box or static circle; 0 or less
    inside a box or circle footprint (signed for boxes and circles)."""
    p = np.array([x, y], dtype=float)
    best = math.inf
    for wall in world.walls:
        a, b = wall.points[:-1], wall.points[1:]
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", p - a, ab)
                    / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12), 0.0, 1.0)
        best = min(best, float(np.min(np.linalg.norm(a + t[:, None] * ab - p, axis=1))))
    for lm in world.landmarks:
        if lm.kind == "box":
            best = min(best, box_distance(p, lm.center, lm.size, lm.angle))
    for ob in world.obstacles:
        if ob.moving:
            continue
        if ob.kind == "box":
            best = min(best, box_distance(p, ob.center, ob.size, ob.angle))
        else:
            best = min(best, float(np.hypot(*(p - ob.center))) - ob.radius)
    return best


def free_space(world: WorldSpec, margin: float) -> Callable[[float, float], bool]:
    """A test "is (x, y) at least ``margin`` metres from everything solid" for ``world``."""
    return lambda x, y: clearance(world, x, y) >= margin
