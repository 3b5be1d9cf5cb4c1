"""Search-space pruning while repeating a path (thesis section 5.3.2).

1. With no usable last estimate, all L locations are candidates (and every model is searched).
2. Otherwise the l = ceil(L * fraction) locations nearest the last estimate (distance between
   the stored poses, metres; every location tied with the last of them too), default L/4;
   only their objects are searched for.
3. When one of those is a target location, the l = ceil(L * target_fraction) nearest (default
   L/2) plus every target location.

The rule is applied afresh at every call from the last estimate alone: it keeps no state.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence

from vtm_bt.geometry import Pose
from vtm_bt.localisation.estimate import Estimate
from vtm_bt.localisation.tracking import OdometryTrack
from vtm_bt.mapping.model import Location


class LocationSearch:
    """What every search space shares: the locations by index, the models stored at them, and
    the full search without a usable last estimate. Subclasses choose ``_around(index)``.

    Raises:
        ValueError: two locations with one index.
    """

    def __init__(self, locations: Sequence[Location]) -> None:
        self._locations = {loc.index: loc for loc in locations}
        if len(self._locations) != len(locations):
            raise ValueError("location indices must be unique")

    def candidates(self, last: Estimate | None) -> list[int]:
        """Location indices to compare, ascending: every location without a usable last
        estimate, else those ``_around`` its location.

        Raises:
            ValueError: the estimate names a location that is not in this search space.
        """
        if last is None or last.location is None:
            return sorted(self._locations)
        if last.location not in self._locations:
            raise ValueError(f"location {last.location} is not in the search space")
        return self._around(last.location)

    def _around(self, index: int) -> list[int]:
        """The candidates after an estimate at location ``index``, ascending."""
        raise NotImplementedError

    def within(self, candidates: Collection[int], index: int, radius: float) -> list[int]:
        """The candidates at most ``radius`` metres from location ``index``, ascending."""
        centre = self._locations[index].pose
        return sorted(i for i in candidates
                      if centre.distance_to(self._locations[i].pose) <= radius + 1e-9)

    def position(self, index: int) -> tuple[float, float]:
        """(x, y) metres of location ``index``."""
        pose = self._locations[index].pose
        return pose.x, pose.y

    def view_heading(self, index: int) -> float:
        """The heading location ``index`` was taught facing, radians."""
        return self._locations[index].view_heading

    def objects(self, candidates: Collection[int]) -> frozenset[int]:
        """Model ids stored at the given locations: the only models worth searching for."""
        return frozenset(m for i in candidates for m in self._locations[i].detections)

    def stored(self, index: int) -> int:
        """How many objects location ``index`` stores."""
        return len(self._locations[index].detections)


class SearchSpace(LocationSearch):
    """Which stored locations (and which object models) to compare at the next estimate.

    Args:
        locations: the stored locations of the path.
        fraction: share of L searched near the last estimate (thesis: 1/4).
        target_fraction: share of L once a target is near (thesis: 1/2).

    Raises:
        ValueError: fractions outside (0, 1] or two locations with one index.
    """

    def __init__(self, locations: Sequence[Location], fraction: float = 0.25,
                 target_fraction: float = 0.5) -> None:
        if not (0.0 < fraction <= 1.0 and 0.0 < target_fraction <= 1.0):
            raise ValueError("fraction and target_fraction must lie in (0, 1]")
        super().__init__(locations)
        size = len(self._locations)
        self.near = max(1, math.ceil(size * fraction))
        self.near_target = max(1, math.ceil(size * target_fraction))
        self._targets = {i for i, loc in self._locations.items() if loc.is_target}

    def _nearest(self, index: int, count: int) -> list[int]:
        """The ``count`` locations nearest to ``index`` (metres), and every location tied with
        the last of them: cutting a tie by index would drop the location ahead on a route
        laid out on a grid."""
        centre = self._locations[index].pose
        dist = {i: centre.distance_to(loc.pose) for i, loc in self._locations.items()}
        order = sorted(dist, key=lambda i: (dist[i], i))
        cut = dist[order[min(count, len(order)) - 1]] + 1e-9
        return [i for i in order if dist[i] <= cut]

    def _around(self, index: int) -> list[int]:
        """The ``near`` locations nearest ``index``; once a target is among them the
        ``near_target`` nearest plus every target."""
        near = self._nearest(index, self.near)
        if self._targets.isdisjoint(near):
            return sorted(near)
        return sorted(set(self._nearest(index, self.near_target)) | self._targets)


LOST_AFTER = 3
"""Estimates in a row that failed or whose winner broke the coverage guard after which the
odometry track is reset."""


class PrunedChain:
    """The chain of pruned searches while repeating a path, and the rule that breaks it.

    Each estimate's candidates follow from the last chained estimate (``SearchSpace``). The
    chain is broken - the next search covers every location and every model - when the caller
    asks for a restart (an evasion or an exploring turn moved the robot off its chain), after
    an estimate without a location, and when the winner shares fewer than ``min_coverage`` of
    the objects stored at it (the robot is not where the pruned candidates are: kidnapped, or
    facing elsewhere).

    With a ``window`` (metres, > 0) the chained candidates are further cut to those within
    ``window`` of the last estimate: an estimate cannot jump across a building's neighbourhood
    (two doorways a few metres apart look alike to a robot facing the wall between them).

    With a ``track`` (``tracking.OdometryTrack``) the candidates - pruned or, after a restart,
    every location - are further cut to those inside the track's gate: near where odometry
    puts the robot since the last estimates, taught facing about the way it faces (or, when no
    location there was, facing any way: an evasion turned the robot). A restart, a single
    failed estimate and a single winner that breaks the coverage guard keep the track
    (odometry saw the evasion; one such estimate is often of a robot an evasion left facing
    elsewhere); it is reset (the robot is lost) after ``LOST_AFTER`` such estimates in a row -
    a kidnapped robot whose gated candidates share nothing with what it sees would otherwise
    explore on the spot for ever - and when its gate holds no candidate (that search is then
    not gated).

    Args:
        space: the search space of the path.
        min_coverage: fraction of the winner's stored objects that must be seen to chain.
        window: metres around the last estimate the chained candidates lie within (0: all
            the space gives).
        track: the odometry track gating the candidates (None: none).
    """

    def __init__(self, space: LocationSearch, min_coverage: float = 0.3,
                 window: float = 0.0, track: OdometryTrack | None = None) -> None:
        self.space = space
        self.min_coverage = min_coverage
        self.window = window
        self.track = track
        self._last: Estimate | None = None
        self._uncovered = 0  # estimates in a row that failed or broke the coverage guard

    def candidates(self, restart: bool = False, odometry: Pose | None = None) -> list[int]:
        """Location indices to compare next; every location (inside the track's gate) after a
        restart or a break.

        Args:
            restart: break the chain first.
            odometry: the odometry pose now (metres, odometry frame), for the track.
        """
        if restart:
            self._last = None
        candidates = self._around(self._last)
        if self.track is None or odometry is None:
            return candidates
        gate = self.track.gate(odometry)
        if gate is None:
            return candidates
        inside = [i for i in candidates
                  if gate.holds(*self.space.position(i), self.space.view_heading(i))]
        if not inside:  # facing where nothing was taught (an evasion turned it): the disc
            inside = [i for i in candidates if gate.holds(*self.space.position(i))]
        if not inside:
            self.track.reset()
        return inside or candidates

    def _around(self, last: Estimate | None) -> list[int]:
        candidates = self.space.candidates(last)
        if self.window > 0.0 and last is not None and last.location is not None:
            return self.space.within(candidates, last.location, self.window)
        return candidates

    def follow(self, estimate: Estimate, odometry: Pose | None = None,
               heading: float | None = None) -> frozenset[int] | None:
        """Record ``estimate``; the model ids to match next, or None for all (chain broken).

        Args:
            estimate: the estimate just made.
            odometry: the odometry pose it was made at, for the track.
            heading: the robot's heading then, radians in the map frame (None: the estimated
                location's view heading), for the track.
        """
        chained = (estimate.location is not None and estimate.shared
                   >= self.min_coverage * self.space.stored(estimate.location))
        self._last = estimate if chained else None
        if self.track is not None:
            self._uncovered = 0 if chained else self._uncovered + 1
            if self._uncovered >= LOST_AFTER:
                self.track.reset()
            elif chained and odometry is not None:
                self.track.update(self.space.position(estimate.location),
                                  self.space.view_heading(estimate.location)
                                  if heading is None else heading, odometry)
        return self.space.objects(self._around(estimate)) if chained else None
