"""Where the target is from a location estimate: the goal point and the distance still to go.

A target estimate says "the robot is near stored location L". The goal is the centroid of the
target locations (metres, map frame); the distance still to go is the goal's offset from L
along L's steering heading (``pose.theta``), the direction a robot that corrected its heading
there is walking.
Added to the odometry path length at the estimate, it predicts the path length at which the
robot stands at the goal: odometry is locally accurate even when it has drifted globally.
``ArrivalRule`` turns a stream of estimates into "arrived" (AtTarget is its thin leaf).
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass

import numpy as np

from vtm_bt.geometry import Pose
from vtm_bt.localisation.estimate import Estimate
from vtm_bt.mapping.model import Location


def goal_point(targets: Sequence[Location]) -> np.ndarray:
    """The centroid (x, y) in metres of the target locations; raises without targets."""
    if not targets:
        raise ValueError("the map has no target location")
    return np.mean([[t.pose.x, t.pose.y] for t in targets], axis=0)


def distance_to_go(location: Pose, goal: np.ndarray) -> float:
    """Metres from ``location`` to ``goal`` along the location's heading (negative: past it)."""
    return float((goal[0] - location.x) * math.cos(location.theta)
                 + (goal[1] - location.y) * math.sin(location.theta))


@dataclass(frozen=True)
class ArrivalState:
    """Where the arrival rule stands after one observation.

    Attributes:
        arrived: the streak is long enough and the odometry path has reached the goal.
        targets: target estimates in the current streak.
        to_go: metres still to walk to the median predicted goal (inf: no prediction yet).
    """

    arrived: bool
    targets: int
    to_go: float


class ArrivalRule:
    """Arrival at the target from a stream of location estimates and odometry poses.

    One lucky estimate must not stop the robot, and the first target estimate comes as the
    robot reaches the rim of the target region (estimates err by about the field spacing), so
    arrival needs ``confirm`` target estimates in a row, each sharing at least ``min_shared``
    objects with its location, and an odometry path since the first of them at least as long
    as the median prediction of where the goal lies: every estimate of the streak predicts it
    as the path walked so far plus ``distance_to_go`` from the estimated location. Up to
    ``misses`` non-target estimates in a row are tolerated inside the streak; they do not count
    toward ``confirm`` but their predictions vote, so that early false target estimates at the
    rim cannot stop the robot on their own. Any other estimate ends the streak.

    With ``targets`` (a named place's locations, in a map of several paths) those are the
    target locations, and the predictions run along each location's view heading: the way a
    robot walks there on whichever route brought it, where its steering heading belongs to its
    own path.

    Args:
        locations: the stored locations, indexed by ``Location.index``.
        confirm: target estimates needed in the streak.
        min_shared: objects each confirming estimate must share with its location.
        misses: consecutive non-target estimates that do not yet break the streak.
        targets: the indices of the target locations (None: those flagged ``is_target``).

    Raises:
        ValueError: the locations hold no target.
    """

    def __init__(self, locations: Sequence[Location], confirm: int = 2, min_shared: int = 3,
                 misses: int = 0, targets: Collection[int] | None = None) -> None:
        self.place = targets is not None
        if targets is None:
            self.targets = frozenset(loc.index for loc in locations if loc.is_target)
            self.poses = {loc.index: loc.pose for loc in locations}
        else:
            self.targets = frozenset(targets)
            self.poses = {loc.index: loc.view_pose for loc in locations}
        self.goal = goal_point([loc for loc in locations if loc.index in self.targets])
        self.confirm = confirm
        self.min_shared = min_shared
        self.misses = misses
        self._seen: object | None = None
        self.reset()

    def reset(self) -> None:
        """End the streak."""
        self._targets = 0
        self._missed = 0
        self._last: Pose | None = None  # odometry at the previous observation in a streak
        self._walked = 0.0  # odometry path (m) since the streak's first target estimate
        self._goal_at: list[float] = []  # predicted path lengths (m) at the goal

    def observe(self, odometry: Pose, estimate: Estimate | None) -> ArrivalState:
        """One tick: the odometry pose now and the latest estimate (the same object as at the
        previous call when no new estimate was made; it then counts once)."""
        if self._last is not None:
            self._walked += self._last.distance_to(odometry)
            self._last = odometry
        if estimate is not None and estimate is not self._seen:
            self._seen = estimate
            at_target = estimate.location in self.targets if self.place else estimate.is_target
            if at_target and estimate.shared >= self.min_shared:
                self._targets += 1
                self._missed = 0
                if self._last is None:
                    self._last = odometry
                self._predict(estimate)
            elif self._targets and self._missed < self.misses:
                self._missed += 1
                self._predict(estimate)
            else:
                self.reset()
        to_go = float(np.median(self._goal_at)) - self._walked if self._goal_at else math.inf
        return ArrivalState(self._targets >= self.confirm and to_go <= 0.0, self._targets, to_go)

    def _predict(self, estimate: Estimate) -> None:
        if estimate.location is not None:
            pose = self.poses[estimate.location]
            self._goal_at.append(self._walked + distance_to_go(pose, self.goal))
