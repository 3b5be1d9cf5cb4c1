"""The top view's static scene: walls, landmarks, static obstacles, the taught path's route,
its field of training locations (with their steering headings) and the target circle."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from vtm_bt.geometry import box_corners
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.recording import entities as ent
from vtm_bt.world.spec import Obstacle, PathSpec, WorldSpec

Flip = Callable[[Sequence[tuple[float, float]] | np.ndarray], np.ndarray]
"""World (x, y) points, metres -> top-view points (``RunWriter.top``)."""

ARROW = 0.15
"""Length of a location's heading arrow, metres."""


def obstacle_outline(obstacle: Obstacle) -> np.ndarray:
    """The (N, 2) closed outline of an obstacle at its current place, world metres."""
    if obstacle.kind == "circle":
        return np.array(ent.circle(float(obstacle.center[0]), float(obstacle.center[1]),
                                   obstacle.radius))
    corners = box_corners(obstacle.center, obstacle.size, obstacle.angle)
    return np.vstack([corners, corners[:1]])


def log_scene(rr: Any, stream: Any, top: Flip, world: WorldSpec, path: PathSpec | None,
              taught: TaughtMap | None) -> None:
    """Log the static scene (``static=True``: it holds on every timeline)."""
    stream.log(ent.WALLS, rr.LineStrips2D([top(w.points) for w in world.walls],
                                          colors=ent.WALL, radii=0.02), static=True)
    outlines, names = [], []
    for lm in world.landmarks:
        if lm.kind == "segment":
            outlines.append(top(lm.segment))
        else:
            corners = box_corners(lm.center, lm.size, lm.angle)
            outlines.append(top(np.vstack([corners, corners[:1]])))
        names.append(lm.name)
    if outlines:
        stream.log(ent.LANDMARKS, rr.LineStrips2D(
            outlines, labels=names, colors=[ent.model_color(k) for k in range(len(names))],
            radii=0.03), static=True)
    still = [top(obstacle_outline(o)) for o in world.obstacles if not o.moving]
    if still:
        stream.log(ent.OBSTACLES, rr.LineStrips2D(still, colors=ent.OBSTACLE, radii=0.015),
                   static=True)
    if path is not None:
        stream.log(ent.ROUTE, rr.LineStrips2D([top(path.route)], colors=ent.ROUTE_COLOR,
                                              radii=0.015), static=True)
        target = path.target
        stream.log(ent.TARGET, rr.LineStrips2D(
            [top(ent.circle(target.center[0], target.center[1], target.radius))],
            colors=ent.TARGET_COLOR, radii=0.015, labels=["target"]), static=True)
    if taught is not None and taught.locations:
        xy = np.array([[loc.pose.x, loc.pose.y] for loc in taught.locations])
        ahead = np.array([[ARROW * math.cos(loc.pose.theta), ARROW * math.sin(loc.pose.theta)]
                          for loc in taught.locations])
        colors = [ent.TARGET_LOCATION if loc.is_target else ent.LOCATION
                  for loc in taught.locations]
        origins = top(xy)
        stream.log(ent.FIELD, rr.Arrows2D(origins=origins, vectors=top(xy + ahead) - origins,
                                          colors=colors, radii=0.008), static=True)
        stream.log(f"{ent.FIELD}/locations", rr.Points2D(
            origins, colors=colors, radii=0.025,
            labels=[str(loc.index) for loc in taught.locations]), static=True)
