"""A path's route as the field layout reads it: a polyline with arc length, projection and bends,
and a closed-form bound on the candidates a path's field lays out (checked by the world
loader before any layout: a fine spacing would otherwise hang the teaching).

Metres and radians in the world frame; pure numpy.
"""

from __future__ import annotations

import math

import numpy as np

from vtm_bt.world.spec import PathSpec

EPS = 1e-9


class Route:
    """A polyline with arc-length lookup and projection."""

    def __init__(self, points: np.ndarray) -> None:
        points = np.asarray(points, dtype=float)
        steps = np.diff(points, axis=0)
        lengths = np.linalg.norm(steps, axis=1)
        keep = lengths > EPS
        if not np.any(keep):
            raise ValueError("a route needs at least two distinct points")
        self.starts = points[:-1][keep]
        self.lengths = lengths[keep]
        self.dirs = steps[keep] / self.lengths[:, None]
        self.cum = np.concatenate([[0.0], np.cumsum(self.lengths)])
        self.length = float(self.cum[-1])

    def segment_at(self, s: float) -> int:
        """Index of the segment holding arc length s (a vertex belongs to the next one)."""
        i = int(np.searchsorted(self.cum, s, side="right")) - 1
        return min(max(i, 0), len(self.lengths) - 1)

    def point_at(self, s: float) -> np.ndarray:
        s = min(max(s, 0.0), self.length)
        i = self.segment_at(s)
        return self.starts[i] + self.dirs[i] * (s - self.cum[i])

    def project(self, point: np.ndarray) -> float:
        """Arc length of the route point nearest to ``point``."""
        t = np.clip(np.einsum("ij,ij->i", point - self.starts, self.dirs), 0.0, self.lengths)
        nearest = self.starts + self.dirs * t[:, None]
        i = int(np.argmin(np.linalg.norm(nearest - point, axis=1)))
        return float(self.cum[i] + t[i])


def bends(route: Route) -> list[tuple[int, float]]:
    """(vertex index k, signed turn from segment k - 1 to k in radians) of every bend."""
    turns = []
    for k in range(1, len(route.lengths)):
        d_in, d_out = route.dirs[k - 1], route.dirs[k]
        turn = math.atan2(d_in[0] * d_out[1] - d_in[1] * d_out[0], float(d_in @ d_out))
        if abs(turn) >= EPS:
            turns.append((k, turn))
    return turns


def field_candidates(path: PathSpec) -> float:
    """At most how many candidates ``path.field`` lays out before thinning (rows, corner fans,
    target grid), in closed form: cheap however fine the spacing (inf beyond any float).

    Raises:
        ValueError: when the path has no field, or its route has zero length.
    """
    if path.field is None:
        raise ValueError(f"path {path.name!r} has no field")
    spacing = path.field.spacing
    route = Route(path.route)
    rows = _floor(path.field.width / spacing + EPS)
    stations = _floor(route.length / spacing + EPS) + 2.0
    fans = sum(abs(turn) * rows * (rows + 1.0) / 2.0 + 2.0 * rows for _, turn in bends(route))
    side = 2.0 * _floor(path.target.radius / spacing + EPS) + 1.0
    return stations * (2.0 * rows + 1.0) + fans + side * side


def _floor(value: float) -> float:
    """math.floor that keeps inf (a float ratio can overflow to it)."""
    return float(math.floor(value)) if math.isfinite(value) else value
