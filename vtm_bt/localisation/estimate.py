"""Nearest-neighbour location estimate over stored locations (thesis eq. 4.6-4.7).

For every candidate location the distance is the mean, over the objects it shares with the
current detections, of the Euclidean distance between property vectors (eq. 4.6 per object,
eq. 4.7 the mean); the location with the smallest mean wins. Objects a location stores but the
robot does not see now, and objects seen now but not stored there, are ignored (section 4.3.5).

Two scales for the property vectors:

- ``"raw"``: the properties as stored (covariances in px^2, angles in radians), as the thesis.
  Covariances span 130 to 44,000 px^2, so near landmarks rule the distance.
- ``"log"`` (default): scale-free covariances: ``cov_x -> log(cov_x)``, ``cov_y -> log(cov_y)``
  (a ratio of sizes becomes a difference) and ``cov_xy -> cov_xy / sqrt(cov_x cov_y)`` (the
  correlation, in [-1, 1]). ``body_x`` and ``body_y`` stay radians.

A guard against a location winning on very few shared objects: a location is eligible only if it
shares at least ``min_shared`` objects and at least ``min_shared_fraction`` of the largest
shared-object count over the candidates. ``min_shared=1, min_shared_fraction=0`` is the thesis.

An extra property, ``"bearing"``, measures where the robot stands from the objects' bearings
without depending on its heading: for one location, the bearing differences
(body_x now - body_x stored) of the shared objects are all equal to the heading error when the
robot stands exactly there; standing elsewhere spreads them (parallax). The bearing component of
each object is its difference minus the circular mean of the location's differences (radians,
times ``bearing_weight``). It is not one of the thesis' properties; choose it explicitly.

Ties on distance: the location sharing more objects wins, then the lower location index.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from operator import attrgetter

import numpy as np

from vtm_bt.mapping.model import Location
from vtm_bt.vision.detection import PROPERTY_NAMES, Detection

DEFAULT_PROPERTIES: tuple[str, ...] = ("cov_x", "cov_y", "cov_xy")
"""Section 4.3.5.1: the covariance entries only (angles mislead near turns)."""

SCALES: tuple[str, ...] = ("raw", "log")

BEARING = "bearing"
"""The heading-free bearing residual (see the module docstring); not a Detection field."""

COV_FLOOR_PX2 = 1.0
"""Variances below one square pixel are clamped before the log (sub-pixel spread means nothing)."""


@dataclass(frozen=True)
class Estimate:
    """The outcome of one location estimate.

    Attributes:
        location: index (``Location.index``) of the nearest location; None when there is not
            enough information (see ``reason``).
        distance: eq. 4.7 mean distance of the winner, in the units of the chosen scale
            (inf when ``location`` is None).
        is_target: the winner is a target location.
        shared: objects the winner shares with the current detections.
        candidates: how many locations were compared.
        reason: ``"ok"``, ``"no detections"``, ``"no shared objects"`` (no candidate stores any
            detected object) or ``"too few shared objects"`` (none passes the shared-object guard).
        ranking: (location index, distance, shared) of every candidate sharing an object,
            eligible ones first, each part best first; ``ranking[0]`` is the winner when "ok".
    """

    location: int | None
    distance: float
    is_target: bool
    shared: int
    candidates: int
    reason: str
    ranking: tuple[tuple[int, float, int], ...] = ()

    @property
    def ok(self) -> bool:
        """A location was found."""
        return self.location is not None


def _check(properties: Sequence[str], scale: str) -> None:
    if scale not in SCALES:
        raise ValueError(f"scale must be one of {SCALES}, not {scale!r}")
    if not properties:
        raise ValueError("at least one property is needed")
    unknown = [p for p in properties if p not in (*PROPERTY_NAMES, BEARING)]
    if unknown:
        raise ValueError(f"unknown properties {unknown}; known: {(*PROPERTY_NAMES, BEARING)}")


def _vectors(detections: Sequence[Detection], properties: Sequence[str],
             scale: str) -> np.ndarray:
    """(len(detections), len(properties)) property vectors in the chosen scale."""
    wanted = set(properties) - {BEARING}
    if BEARING in properties:
        wanted.add("body_x")
    if scale == "log":
        wanted |= {"cov_x", "cov_y"}
    fields = [f for f in PROPERTY_NAMES if f in wanted]
    raw = np.array([attrgetter(*fields)(d) for d in detections],
                   dtype=float).reshape(len(detections), len(fields))
    col = {name: raw[:, i] for i, name in enumerate(fields)}
    if scale == "log":
        var_x = np.maximum(col["cov_x"], COV_FLOOR_PX2)
        var_y = np.maximum(col["cov_y"], COV_FLOOR_PX2)
        if "cov_xy" in col:
            col["cov_xy"] = np.clip(col["cov_xy"] / np.sqrt(var_x * var_y), -1.0, 1.0)
        col["cov_x"], col["cov_y"] = np.log(var_x), np.log(var_y)
    if BEARING in properties:
        col[BEARING] = col["body_x"]
    return np.stack([col[p] for p in properties], axis=1)


def property_vector(detection: Detection, properties: Sequence[str] = DEFAULT_PROPERTIES,
                    scale: str = "log") -> np.ndarray:
    """The property vector eq. 4.6 compares, for one detection.

    Args:
        detection: a current or stored detection.
        properties: names from ``PROPERTY_NAMES``, in the order wanted.
        scale: ``"raw"`` (px^2 and radians as stored) or ``"log"`` (see the module docstring).

    Returns:
        A float vector, one entry per property.

    Raises:
        ValueError: an unknown property or scale.
    """
    _check(properties, scale)
    if BEARING in properties:
        raise ValueError("the bearing residual compares a location, not one detection")
    return _vectors([detection], properties, scale)[0]


def _not_enough(reason: str, candidates: int,
                ranking: tuple[tuple[int, float, int], ...] = ()) -> Estimate:
    return Estimate(None, math.inf, False, 0, candidates, reason, ranking)


def estimate_location(detections: Sequence[Detection], locations: Sequence[Location],
                      candidates: Collection[int] | None = None,
                      properties: Sequence[str] = DEFAULT_PROPERTIES, scale: str = "log",
                      min_shared: int = 2, min_shared_fraction: float = 0.5,
                      bearing_weight: float = 4.0) -> Estimate:
    """The stored location nearest the current detections (eq. 4.7), with a shared-object guard.

    Args:
        detections: current detections, at most one per object model.
        locations: the stored locations of the path.
        candidates: indices (``Location.index``) to compare; None compares all (the pruned
            search space of section 5.3.2 comes from ``SearchSpace.candidates``).
        properties: which properties make the vectors (default: the covariance entries).
        scale: ``"log"`` (default) or ``"raw"`` (the thesis' px^2 values).
        min_shared: a location must share at least this many objects to win (1 = thesis).
        min_shared_fraction: ... and at least this fraction of the largest shared count among
            the candidates (0 = thesis).
        bearing_weight: scale of the ``"bearing"`` residual (per radian), when it is chosen.

    Returns:
        The estimate; ``location`` None with the reason when there is not enough information.

    Raises:
        ValueError: bad properties or scale, two detections of one model, a candidate index not
            among the locations, or a negative guard.
    """
    _check(properties, scale)
    if min_shared < 1 or not 0.0 <= min_shared_fraction <= 1.0:
        raise ValueError("min_shared must be >= 1 and min_shared_fraction within [0, 1]")
    by_index = {loc.index: loc for loc in locations}
    if candidates is None:
        chosen = list(by_index.values())
    else:
        missing = sorted(set(candidates) - by_index.keys())
        if missing:
            raise ValueError(f"candidate locations {missing} are not among the locations")
        chosen = [by_index[i] for i in sorted(set(candidates))]
    if not detections:
        return _not_enough("no detections", len(chosen))
    now = {d.model: d for d in detections}
    if len(now) != len(detections):
        raise ValueError("at most one detection per object model is expected")
    row = {m: i for i, m in enumerate(now)}
    now_vectors = _vectors(list(now.values()), properties, scale)

    compared: list[tuple[int, int]] = []          # (location index, shared objects)
    current_rows: list[int] = []
    stored: list[Detection] = []
    for loc in chosen:
        shared = [m for m in loc.detections if m in row]
        if shared:
            compared.append((loc.index, len(shared)))
            current_rows.extend(row[m] for m in shared)
            stored.extend(loc.detections[m] for m in shared)
    if not compared:
        return _not_enough("no shared objects", len(chosen))
    counts = np.array([n for _, n in compared])
    starts = np.cumsum(counts) - counts
    diff = now_vectors[current_rows] - _vectors(stored, properties, scale)
    if BEARING in properties:
        col = list(properties).index(BEARING)
        turn = np.angle(np.exp(1j * diff[:, col]))  # wrapped bearing differences
        mean = np.angle(np.add.reduceat(np.exp(1j * turn), starts))  # per-location heading
        diff[:, col] = bearing_weight * np.angle(np.exp(1j * (turn - np.repeat(mean, counts))))
    per_object = np.linalg.norm(diff, axis=1)
    means = np.add.reduceat(per_object, starts) / counts
    scored = [(i, float(d), n) for (i, n), d in zip(compared, means, strict=True)]

    most = max(s for _, _, s in scored)
    needed = max(min_shared, min_shared_fraction * most)
    scored.sort(key=lambda r: (r[2] < needed, r[1], -r[2], r[0]))
    ranking = tuple(scored)
    index, distance, shared = ranking[0]
    if shared < needed:
        return _not_enough("too few shared objects", len(chosen), ranking)
    return Estimate(index, distance, by_index[index].is_target, shared, len(chosen), "ok",
                    ranking)


def most_matches(detections: Sequence[Detection], locations: Sequence[Location],
                 candidates: Collection[int] | None = None) -> Estimate:
    """The peer of eq. 4.7 "most matches": the location whose stored objects got the most
    matches now (the sum of the current matches of the objects it stores).

    Returns:
        An estimate with ``distance`` = minus that sum; ties go to the location sharing more
        objects, then the lower index; no location when no candidate stores a detected object.
    """
    chosen = [loc for loc in locations if candidates is None or loc.index in candidates]
    if not detections:
        return _not_enough("no detections", len(chosen))
    now = {d.model: d.matches for d in detections}
    scored = []
    for loc in chosen:
        shared = [m for m in loc.detections if m in now]
        if shared:
            scored.append((loc.index, -float(sum(now[m] for m in shared)), len(shared)))
    if not scored:
        return _not_enough("no shared objects", len(chosen))
    scored.sort(key=lambda r: (r[1], -r[2], r[0]))
    index, distance, shared_count = scored[0]
    winner = next(loc for loc in chosen if loc.index == index)
    return Estimate(index, distance, winner.is_target, shared_count, len(chosen), "ok",
                    tuple(scored))
