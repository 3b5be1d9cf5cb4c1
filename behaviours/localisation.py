"""Localisation leaves: EstimateLocation (eq. 4.6-4.7 with pruning) and AtTarget."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from py_trees.common import Access, Status

from behaviours import keys
from behaviours.base import Leaf, resource
from vtm_bt.drivers.base import Driver
from vtm_bt.geometry import Pose
from vtm_bt.localisation.estimate import DEFAULT_PROPERTIES, Estimate, estimate_location
from vtm_bt.mapping.model import Location
from vtm_bt.navigation import Navigation


class EstimateLocation(Leaf):
    """Nearest stored location to the current detections (eq. 4.7); fails without information.

    With ``prune`` the candidates follow section 5.3.2 (all, then the L/4 nearest the last
    estimate, L/2 plus every target once a target is among them) and the next Detect matches
    only the objects of the next candidates. The chain is broken - the next search covers
    every location - after a failure, when another leaf cleared /localisation/objects (an
    evasion or an exploring turn moved the robot off its chain), and when the winner shares
    fewer than ``min_coverage`` of the objects stored at it (the robot is not where the pruned
    candidates are: kidnapped, or facing elsewhere).

    Args:
        prune: use the search-space pruning of section 5.3.2.
        properties: detection properties compared (default: the covariance entries; the
            embodiments may add the heading-free "bearing" residual).
        scale: "log" (log-covariances, correlation; the default) or "raw" (the thesis' px^2).
        min_shared: objects a location must share with the detections to be considered.
        min_shared_fraction: a candidate must share at least this fraction of the objects that
            the best-sharing candidate shares.
        min_coverage: fraction of the winner's stored objects that must be seen to keep the
            pruned chain.
    """

    KEYS = {keys.DETECTIONS: Access.READ, keys.ESTIMATE: Access.WRITE,
            keys.OBJECTS: Access.WRITE}

    def __init__(self, name: str = "EstimateLocation", prune: bool = True,
                 properties: list[str] | None = None, scale: str = "log", min_shared: int = 2,
                 min_shared_fraction: float = 0.5, min_coverage: float = 0.3) -> None:
        super().__init__(name)
        self.prune = prune
        self.properties = tuple(properties or DEFAULT_PROPERTIES)
        self.scale = scale
        self.min_shared = min_shared
        self.min_shared_fraction = min_shared_fraction
        self.min_coverage = min_coverage

    def setup(self, **kwargs: Any) -> None:
        self.nav: Navigation = resource(kwargs, "navigation", self)
        self._last: Estimate | None = None

    def update(self) -> Status:
        search = self.nav.search
        if self.read(keys.OBJECTS) is None:
            self._last = None  # someone asked for a full search (or this is the first)
        candidates = search.candidates(self._last) if self.prune else None
        estimate = estimate_location(
            self.read(keys.DETECTIONS, []), self.nav.taught.locations, candidates,
            properties=self.properties, scale=self.scale, min_shared=self.min_shared,
            min_shared_fraction=self.min_shared_fraction)
        self.bb.set(keys.ESTIMATE, estimate)
        if estimate.location is None:
            self._last = None
            self.bb.set(keys.OBJECTS, None)
            self.feedback_message = estimate.reason
            return Status.FAILURE
        stored = len(self.nav.taught.locations[estimate.location].detections)
        chained = self.prune and estimate.shared >= self.min_coverage * stored
        self._last = estimate if chained else None
        self.bb.set(keys.OBJECTS, search.objects(search.candidates(estimate)) if chained else None)
        target = ", target" if estimate.is_target else ""
        self.feedback_message = (f"location {estimate.location} (d={estimate.distance:.3f}, "
                                 f"{estimate.shared}/{stored} shared{target})")
        return Status.SUCCESS


class AtTarget(Leaf):
    """Succeeds once consecutive fresh estimates have been target locations for long enough.

    One lucky estimate must not stop the robot, and the first target estimate comes as the
    robot reaches the rim of the target region (estimates err by about the field spacing), so
    arrival needs ``confirm`` target estimates, each sharing at least ``min_shared`` objects
    with its location, over an odometry path of at least ``depth`` times the target region's
    radius (the largest distance of a target location from their centroid) since the first; up
    to ``misses`` non-target estimates in a row are tolerated inside the streak (a robot that
    estimates every 5 cm sees the odd non-target one). Fails otherwise (the tree goes on).

    Args:
        confirm: target estimates needed in the streak.
        min_shared: objects each confirming estimate must share with its location.
        depth: path walked (odometry) since the first target estimate of the streak, in
            multiples of the target region's radius (so small target circles are not crossed).
        misses: consecutive non-target estimates that do not yet break the streak.
    """

    KEYS = {keys.ESTIMATE: Access.READ}

    def __init__(self, name: str = "AtTarget", confirm: int = 2, min_shared: int = 3,
                 depth: float = 0.83, misses: int = 0) -> None:
        super().__init__(name)
        self.confirm = confirm
        self.min_shared = min_shared
        self.depth = depth
        self.misses = misses

    def setup(self, **kwargs: Any) -> None:
        self.driver: Driver = resource(kwargs, "driver", self)
        nav: Navigation = resource(kwargs, "navigation", self)
        self.depth_m = self.depth * target_radius(nav.taught.targets)
        self._seen: Estimate | None = None
        self._streak = 0
        self._missed = 0
        self._last_pose: Pose | None = None  # odometry at the previous update in a streak
        self._walked = 0.0  # odometry path length since the streak's first target estimate

    def update(self) -> Status:
        estimate = self.read(keys.ESTIMATE)
        if self._last_pose is not None:
            here = self.driver.odometry()
            self._walked += self._last_pose.distance_to(here)
            self._last_pose = here
        if estimate is not None and estimate is not self._seen:
            self._seen = estimate
            if estimate.is_target and estimate.shared >= self.min_shared:
                self._streak += 1
                self._missed = 0
                if self._last_pose is None:
                    self._last_pose = self.driver.odometry()
            elif self._streak and self._missed < self.misses:
                self._missed += 1
            else:
                self._streak, self._missed, self._last_pose, self._walked = 0, 0, None, 0.0
        self.feedback_message = (f"{self._streak}/{self.confirm} target estimates, "
                                 f"{self._walked:.2f}/{self.depth_m:.2f} m inside")
        arrived = self._streak >= self.confirm and self._walked >= self.depth_m
        return Status.SUCCESS if arrived else Status.FAILURE


def target_radius(targets: Sequence[Location]) -> float:
    """The largest distance (metres) of a target location from the targets' centroid; 0 with
    fewer than two targets."""
    if len(targets) < 2:
        return 0.0
    xy = np.array([[t.pose.x, t.pose.y] for t in targets])
    return float(np.max(np.hypot(*(xy - xy.mean(axis=0)).T)))
