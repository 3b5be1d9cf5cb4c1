"""How far a floor point is from everything solid: walls, landmark boxes, static obstacles.

Plain numpy geometry over the WorldSpec (metres); used to keep training locations and random
starts out of walls.
"""

from __future__ import annotations

import math

import numpy as np

from vtm_bt.world.spec import WorldSpec


def box_corners(center: np.ndarray, size: np.ndarray, angle: float) -> np.ndarray:
    """(4, 2) corners of a rotated box (size = extent along its own x and y, angle radians)."""
    hx, hy = size[0] / 2.0, size[1] / 2.0
    local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    c, s = math.cos(angle), math.sin(angle)
    return local @ np.array([[c, s], [-s, c]]) + np.asarray(center, dtype=float)


def solid_segments(world: WorldSpec) -> np.ndarray:
    """(S, 2, 2) segments of every wall, landmark box and static box obstacle."""
    segs = []
    for wall in world.walls:
        segs.extend(zip(wall.points[:-1], wall.points[1:], strict=True))
    boxes = [(lm.center, lm.size, lm.angle) for lm in world.landmarks if lm.kind == "box"]
    boxes += [(ob.center, ob.size, ob.angle) for ob in world.obstacles
              if ob.kind == "box" and not ob.moving]
    for center, size, angle in boxes:
        corners = box_corners(center, size, angle)
        segs.extend(zip(corners, np.roll(corners, -1, axis=0), strict=True))
    return np.array(segs, dtype=float).reshape(-1, 2, 2)


def clearance(world: WorldSpec, x: float, y: float) -> float:
    """Distance in metres from (x, y) to the nearest solid thing (static circles included);
    negative inside a box or circle obstacle's footprint is not distinguished (0 there)."""
    p = np.array([x, y])
    best = math.inf
    segs = solid_segments(world)
    if len(segs):
        a, b = segs[:, 0], segs[:, 1]
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(
            np.einsum("ij,ij->i", ab, ab), 1e-12), 0.0, 1.0)
        best = float(np.min(np.linalg.norm(a + t[:, None] * ab - p, axis=1)))
    for ob in world.obstacles:
        if ob.kind == "circle" and not ob.moving:
            best = min(best, max(0.0, float(np.hypot(*(p - ob.center))) - ob.radius))
    return best
