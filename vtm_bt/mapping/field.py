"""Training locations of a path: the vector field leading along a route to its target.

A path's training locations are either given explicitly (``PathSpec.locations``) or laid out as
a vector field (``PathSpec.field``, docs/worlds.md ``field: {spacing, width, lookahead}``):

- rows: every ``spacing`` metres of arc length along the route polyline (0, s, 2 s, ... and the
  route's end too when the last sample falls more than s/2 short of it), and at lateral offsets
  j * spacing for |j * spacing| <= width on either side of the route (left normal of the
  segment the sample lies on);
- corner fans: on the outside of every bend, rings of radius j * spacing (j >= 1) around the
  vertex, from the incoming segment's normal to the outgoing one's at about ``spacing`` apart,
  filling the wedge the two segments' rows leave open (a round join);
- the target fill: a grid of pitch ``spacing`` centred on the target centre and aligned with the
  route's final direction, clipped to the target circle;
- a candidate closer than spacing / 2 to one already laid out is dropped (inner corners, rows
  that meet the target grid).

Headings: a location outside the target circle faces the point ``lookahead`` metres further along
the route than its own projection on the route (clipped to the route's end), so locations off
the route steer back to it (parallel headings would give no pull back). A location inside
the target circle faces along the route's final direction: that is how the robot faces when it
arrives, so what it sees there matches what was stored; and such a location is a target anyway.

View headings: the robot is taught facing the route's own direction at the location's
projection (from the projection toward the route point ``lookahead`` further on; the final
direction inside the target), not its steering heading. Every row across the route then stores
its views facing the same way, so the estimate tells rows apart by where the robot stands, not
by which way it faces: with steering headings as view headings a robot beside the route and
turned away from it matched the mirror row on the other side, which faces that way (Pioneer,
lounge). Heading correction adds the steering offset (``Location.steer_offset``).

Everything is metres and radians in the world frame. Pure numpy: no I/O.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vtm_bt.geometry import Pose, wrap_angle
from vtm_bt.world.route import EPS, Route, bends
from vtm_bt.world.spec import PathSpec


@dataclass(frozen=True)
class TrainingLocation:
    """One place the robot is taught at: index in the path, pose (its heading the steering
    heading), target flag, and the heading it faces while taught there (radians)."""

    index: int
    pose: Pose
    is_target: bool
    view: float


def training_locations(path: PathSpec,
                       keep: Callable[[float, float], bool] | None = None
                       ) -> list[TrainingLocation]:
    """The training locations of a path, in teaching order.

    Explicit ``path.locations`` are used as given (``keep`` is not applied to them); otherwise
    the vector field of ``path.field`` is laid out as the module docstring describes. Either way
    a location is a target when it lies inside ``path.target``.

    Args:
        path: the path to teach.
        keep: optional filter on field candidates, called with (x, y) in metres; a candidate is
            kept when it returns True. Pass e.g. ``lambda x, y: clearance(world, x, y) >= 0.2``
            (vtm_bt.world.free_space) so that no location lies next to a wall or an obstacle.

    Returns:
        The locations, indexed 0..N-1.

    Raises:
        ValueError: when the path has neither explicit locations nor a field, or its route
            has zero length.
    """
    if path.locations is not None:
        poses = [(pose, pose.theta) for pose in path.locations]
    elif path.field is not None:
        poses = _field_poses(path, keep)
    else:
        raise ValueError(f"path {path.name!r} has neither locations nor a field")
    return [TrainingLocation(i, pose, path.target.contains(pose.x, pose.y), view)
            for i, (pose, view) in enumerate(poses)]


def _left(direction: np.ndarray) -> np.ndarray:
    return np.array([-direction[1], direction[0]])


def _field_points(route: Route, spacing: float, width: float, target_center: np.ndarray,
                  target_radius: float) -> list[np.ndarray]:
    """Candidate positions (rows, corner fans, target grid) before de-duplication."""
    rows = int(math.floor(width / spacing + EPS))
    offsets = [j * spacing for j in range(-rows, rows + 1)]
    arcs = list(np.arange(0.0, route.length + EPS, spacing))
    if route.length - arcs[-1] > spacing / 2.0:
        arcs.append(route.length)
    points = []
    for s in arcs:
        normal = _left(route.dirs[route.segment_at(s)])
        base = route.point_at(s)
        points += [base + off * normal for off in offsets]
    for k, turn in bends(route):
        d_in = route.dirs[k - 1]
        outside = -_left(d_in) if turn > 0 else _left(d_in)  # a left turn's outside: right
        start = math.atan2(outside[1], outside[0])
        vertex = route.starts[k]
        for j in range(1, rows + 1):
            radius = j * spacing
            count = max(int(round(abs(turn) * radius / spacing)) - 1, 0)
            for m in range(count + 2):  # both ends too: the first is a row's missing end
                a = start + turn * m / (count + 1)
                points.append(vertex + radius * np.array([math.cos(a), math.sin(a)]))
    final = route.dirs[-1]
    n = int(math.floor(target_radius / spacing + EPS))
    for i in range(-n, n + 1):
        for j in range(-n, n + 1):
            if math.hypot(i, j) * spacing <= target_radius + EPS:
                points.append(target_center + spacing * (i * final + j * _left(final)))
    return points


def _field_poses(path: PathSpec, keep: Callable[[float, float], bool] | None
                 ) -> list[tuple[Pose, float]]:
    """(pose with the steering heading, view heading) of every kept field location."""
    spec = path.field
    assert spec is not None
    route = Route(path.route)
    final_heading = math.atan2(route.dirs[-1][1], route.dirs[-1][0])
    candidates = _field_points(route, spec.spacing, spec.width, np.asarray(path.target.center),
                               path.target.radius)
    kept: list[np.ndarray] = []
    poses = []
    for p in candidates:
        if any(float(np.linalg.norm(p - q)) < spec.spacing / 2.0 for q in kept):
            continue
        if keep is not None and not keep(float(p[0]), float(p[1])):
            continue
        kept.append(p)
        if path.target.contains(float(p[0]), float(p[1])):
            heading = view = final_heading
        else:
            s = route.project(p)
            ahead = route.point_at(s + spec.lookahead)
            heading = _direction(ahead - p, final_heading)
            view = _direction(ahead - route.point_at(s), final_heading)
        poses.append((Pose(float(p[0]), float(p[1]), wrap_angle(heading)), wrap_angle(view)))
    return poses


def _direction(vector: np.ndarray, fallback: float) -> float:
    """The heading (radians) of ``vector``; ``fallback`` for a zero vector."""
    if float(np.linalg.norm(vector)) <= EPS:
        return fallback
    return math.atan2(float(vector[1]), float(vector[0]))
