"""Localisation leaves: EstimateLocation (eq. 4.6-4.7 with pruning) and AtTarget."""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from py_trees.common import Access, Status

from behaviours import keys
from behaviours.base import Leaf, resource
from vtm_bt.drivers.base import Driver
from vtm_bt.errors import VtmError
from vtm_bt.geometry import Pose
from vtm_bt.localisation.arrival import distance_to_go, goal_point
from vtm_bt.localisation.estimate import (
    DEFAULT_PROPERTIES,
    Estimate,
    estimate_location,
    most_matches,
)
from vtm_bt.navigation import Navigation

ESTIMATORS = ("eq4.7", "most-matches", "bag-of-words")
"""The thesis' nearest neighbour, and its two peers (``vtm_bt.localisation``)."""


class EstimateLocation(Leaf):
    """Nearest stored location to the current detections (eq. 4.7); fails without information.

    With ``prune`` the candidates follow section 5.3.2 (all, then the L/4 nearest the last
    estimate, L/2 plus every target once a target is among them) and the next Detect matches
    only the objects of the next candidates. The chain is broken - the next search covers
    every location - after a failure, when another leaf cleared /localisation/objects (an
    evasion or an exploring turn moved the robot off its chain), and when the winner shares
    fewer than ``min_coverage`` of the objects stored at it (the robot is not where the pruned
    candidates are: kidnapped, or facing elsewhere).

    ``method`` swaps the estimator for one of its peers, measured beside it by the experiments:
    "most-matches" (the location whose stored objects got the most matches now; pruned like
    eq. 4.7) or "bag-of-words" (tf-idf visual words of the look-around against those of the
    views taught at each location; always every location; needs a map of version 3).

    Args:
        method: "eq4.7" (the thesis), "most-matches" or "bag-of-words".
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

    def __init__(self, name: str = "EstimateLocation",
                 method: Literal["eq4.7", "most-matches", "bag-of-words"] = "eq4.7",
                 prune: bool = True, properties: list[str] | None = None, scale: str = "log",
                 min_shared: int = 2, min_shared_fraction: float = 0.5,
                 min_coverage: float = 0.3) -> None:
        super().__init__(name)
        if method not in ESTIMATORS:
            raise ValueError(f"method must be one of {ESTIMATORS}, not {method!r}")
        self.method = method
        if method == "bag-of-words":
            self.bb.register_key(keys.FEATURES, Access.READ)
        self.prune = prune
        self.properties = tuple(properties or DEFAULT_PROPERTIES)
        self.scale = scale
        self.min_shared = min_shared
        self.min_shared_fraction = min_shared_fraction
        self.min_coverage = min_coverage

    def setup(self, **kwargs: Any) -> None:
        self.nav: Navigation = resource(kwargs, "navigation", self)
        self._last: Estimate | None = None
        if self.method == "bag-of-words":
            try:
                self.nav.bag_of_words()
            except ValueError as error:
                raise VtmError(f"leaf {self.name!r}: {error}") from None

    def update(self) -> Status:
        search = self.nav.search
        if self.read(keys.OBJECTS) is None:
            self._last = None  # someone asked for a full search (or this is the first)
        candidates = search.candidates(self._last) if self.prune else None
        estimate = self._estimate(self.read(keys.DETECTIONS, []), candidates)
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

    def _estimate(self, detections: list, candidates: set[int] | None) -> Estimate:
        locations = self.nav.taught.locations
        if self.method == "most-matches":
            return most_matches(detections, locations, candidates)
        if self.method == "bag-of-words":
            return self.nav.bag_of_words().estimate(
                [v.descriptors for v in self.read(keys.FEATURES, [])], detections)
        return estimate_location(detections, locations, candidates,
                                 properties=self.properties, scale=self.scale,
                                 min_shared=self.min_shared,
                                 min_shared_fraction=self.min_shared_fraction)


class AtTarget(Leaf):
    """Succeeds once consecutive fresh target estimates put the robot at the target's centre.

    One lucky estimate must not stop the robot, and the first target estimate comes as the
    robot reaches the rim of the target region (estimates err by about the field spacing), so
    arrival needs ``confirm`` target estimates in a row, each sharing at least ``min_shared``
    objects with its location, and an odometry path since the first of them at least as long
    as the median prediction of where the goal (the target locations' centroid) lies: every
    estimate of the streak predicts it as the path walked so far plus the goal's offset from the
    estimated location along its heading (``vtm_bt.localisation.arrival``). Up to ``misses``
    non-target estimates in a row are tolerated inside the streak (a robot that estimates every
    5 cm sees the odd non-target one); they do not count toward ``confirm`` but their
    predictions, further ahead, do vote, so that early false target estimates at the rim cannot
    stop the robot on their own. Fails otherwise (the tree goes on).

    Args:
        confirm: target estimates needed in the streak.
        min_shared: objects each confirming estimate must share with its location.
        misses: consecutive non-target estimates that do not yet break the streak.
    """

    KEYS = {keys.ESTIMATE: Access.READ}

    def __init__(self, name: str = "AtTarget", confirm: int = 2, min_shared: int = 3,
                 misses: int = 0) -> None:
        super().__init__(name)
        self.confirm = confirm
        self.min_shared = min_shared
        self.misses = misses

    def setup(self, **kwargs: Any) -> None:
        self.driver: Driver = resource(kwargs, "driver", self)
        nav: Navigation = resource(kwargs, "navigation", self)
        self.locations = nav.taught.locations
        self.goal = goal_point(nav.taught.targets)
        self._seen: Estimate | None = None
        self._reset()

    def _reset(self) -> None:
        self._targets = 0  # target estimates in the streak
        self._missed = 0
        self._last_pose: Pose | None = None  # odometry at the previous update in a streak
        self._walked = 0.0  # odometry path length (m) since the streak's first target estimate
        self._goal_at: list[float] = []  # predicted path lengths (m) at the goal, one per estimate

    def update(self) -> Status:
        estimate = self.read(keys.ESTIMATE)
        if self._last_pose is not None:
            here = self.driver.odometry()
            self._walked += self._last_pose.distance_to(here)
            self._last_pose = here
        if estimate is not None and estimate is not self._seen:
            self._seen = estimate
            if estimate.is_target and estimate.shared >= self.min_shared:
                self._targets += 1
                self._missed = 0
                if self._last_pose is None:
                    self._last_pose = self.driver.odometry()
                self._predict(estimate)
            elif self._targets and self._missed < self.misses:
                self._missed += 1
                self._predict(estimate)
            else:
                self._reset()
        to_go = float(np.median(self._goal_at)) - self._walked if self._goal_at else math.inf
        self.feedback_message = (f"{self._targets}/{self.confirm} target estimates, "
                                 f"{to_go:.2f} m to go")
        arrived = self._targets >= self.confirm and to_go <= 0.0
        return Status.SUCCESS if arrived else Status.FAILURE

    def _predict(self, estimate: Estimate) -> None:
        """Add the path length (m) at which ``estimate`` puts the goal, when it has a location."""
        if estimate.location is not None:
            pose = self.locations[estimate.location].pose
            self._goal_at.append(self._walked + distance_to_go(pose, self.goal))
