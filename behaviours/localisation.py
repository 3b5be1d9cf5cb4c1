"""Localisation leaves: EstimateLocation (eq. 4.6-4.7 with pruning), FollowRoute (the route
to a named place) and AtTarget."""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from py_trees.common import Access, Status

from behaviours.base import Leaf, resource
from vtm_bt import keys
from vtm_bt.drivers.base import Driver
from vtm_bt.errors import VtmError
from vtm_bt.localisation.arrival import ArrivalRule
from vtm_bt.localisation.estimate import (
    BEARING,
    DEFAULT_PROPERTIES,
    SCALES,
    Estimate,
    estimate_location,
    most_matches,
)
from vtm_bt.localisation.heading import taught_heading_turn
from vtm_bt.localisation.indexed_map import IndexedMap
from vtm_bt.localisation.pruning import PrunedChain
from vtm_bt.localisation.route_plan import RouteStep
from vtm_bt.localisation.tracking import OdometryTrack
from vtm_bt.trees.leaf_ports import EntryPort
from vtm_bt.trees.params import NON_EMPTY, at_least, between
from vtm_bt.vision.detection import PROPERTY_NAMES

ESTIMATORS = ("eq4.7", "most-matches", "bag-of-words")
"""The thesis' nearest neighbour, and its two peers (``vtm_bt.localisation``)."""


class EstimateLocation(Leaf):
    """Nearest stored location to the current detections (eq. 4.7); fails without information.

    With ``prune`` the candidates follow section 5.3.2 (all, then the L/4 nearest the last
    estimate, L/2 plus every target once a target is among them) and the next Detect matches
    only the objects of the next candidates; on a map of several paths the candidates are the
    neighbourhood of the last estimate instead (``vtm_bt.localisation.regions``). The chain
    is broken - the next search covers every location - after a failure, when another leaf
    cleared /localisation/objects (an evasion or an exploring turn moved the robot off its
    chain), and when the winner shares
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
        window: metres around the last estimate that the pruned candidates lie within (0: the
            whole pruned set; ``PrunedChain``).
        track: metres, the standard error of an estimate for the odometry track that gates
            the candidates (0: no track; ``vtm_bt.localisation.tracking``); needs ``prune``.
    """

    KEYS = {keys.DETECTIONS: Access.READ, keys.ESTIMATE: Access.WRITE,
            keys.OBJECTS: Access.WRITE}
    PORTS = {"estimate": EntryPort(keys.ESTIMATE)}

    def __init__(self, name: str = "EstimateLocation",
                 method: Literal["eq4.7", "most-matches", "bag-of-words"] = "eq4.7",
                 prune: bool = True, properties: Annotated[list[str], NON_EMPTY] | None = None,
                 scale: str = "log", min_shared: Annotated[int, at_least(1)] = 2,
                 min_shared_fraction: Annotated[float, between(0, 1)] = 0.5,
                 min_coverage: Annotated[float, between(0, 1)] = 0.3,
                 window: Annotated[float, at_least(0)] = 0.0,
                 track: Annotated[float, at_least(0)] = 0.0) -> None:
        super().__init__(name)
        if method not in ESTIMATORS:
            raise ValueError(f"method must be one of {ESTIMATORS}, not {method!r}")
        self.method = method
        if method == "bag-of-words":
            self.bb.register_key(keys.FEATURES, Access.READ)
        self.prune = prune
        self.properties = tuple(properties or DEFAULT_PROPERTIES)
        unknown = sorted(set(self.properties) - {*PROPERTY_NAMES, BEARING})
        if unknown:
            raise ValueError(f"properties must be among {[*PROPERTY_NAMES, BEARING]}, not "
                             f"{unknown}")
        if scale not in SCALES:
            raise ValueError(f"scale must be one of {SCALES}, not {scale!r}")
        self.scale = scale
        self.min_shared = min_shared
        self.min_shared_fraction = min_shared_fraction
        self.min_coverage = min_coverage
        self.window = window
        self.track = track

    def setup(self, **kwargs: Any) -> None:
        self.map: IndexedMap = resource(kwargs, "indexed_map", self)
        tracking = self.prune and self.track > 0.0
        self.chain = PrunedChain(self.map.search, self.min_coverage, self.window,
                                 OdometryTrack(self.track) if tracking else None) \
            if self.prune else None
        self.driver: Driver | None = resource(kwargs, "driver", self) if tracking else None
        if self.method == "bag-of-words":
            try:
                self.map.bag_of_words()
            except ValueError as error:
                raise VtmError(f"leaf {self.name!r}: {error}") from None

    def update(self) -> Status:
        restart = self.read(keys.OBJECTS) is None  # someone asked for a full search
        odometry = self.driver.odometry() if self.driver else None
        candidates = self.chain.candidates(restart, odometry) if self.chain else None
        detections = self.read(keys.DETECTIONS, [])
        estimate = self._estimate(detections, candidates)
        self.bb.set(keys.ESTIMATE, estimate)
        self.bb.set(keys.OBJECTS, self.chain.follow(estimate, odometry,
                                                    self._heading(estimate, detections))
                    if self.chain else None)
        if estimate.location is None:
            self.feedback_message = estimate.reason
            return Status.FAILURE
        stored = self.map.search.stored(estimate.location)
        target = ", target" if estimate.is_target else ""
        self.feedback_message = (f"location {estimate.location} (d={estimate.distance:.3f}, "
                                 f"{estimate.shared}/{stored} shared{target})")
        return Status.SUCCESS

    def _heading(self, estimate: Estimate, detections: list) -> float | None:
        """The robot's heading (radians, map frame) from the bearings ``detections`` share
        with the estimated location (eq. 4.9); None without a track, a location or a shared
        object."""
        if estimate.location is None or self.driver is None:
            return None
        location = self.map.taught.locations[estimate.location]
        turn = taught_heading_turn(detections, location)
        return None if turn is None else location.view_heading - turn

    def _estimate(self, detections: list, candidates: set[int] | None) -> Estimate:
        locations = self.map.taught.locations
        if self.method == "most-matches":
            return most_matches(detections, locations, candidates)
        if self.method == "bag-of-words":
            return self.map.bag_of_words().estimate(
                [v.descriptors for v in self.read(keys.FEATURES, [])], detections)
        return estimate_location(detections, locations, candidates,
                                 properties=self.properties, scale=self.scale,
                                 min_shared=self.min_shared,
                                 min_shared_fraction=self.min_shared_fraction)


class FollowRoute(Leaf):
    """The route from the estimated location to the goal place (/nav/goal) over the map's graph.

    Writes a ``RouteStep`` (the route, the steering heading at the estimated location that
    CorrectOrientation then turns to, the cost still to go, the re-plans so far) and succeeds;
    fails without a goal, an estimate or a route from there (the tree explores).
    An estimate farther than ``off_route`` metres from the rest of the last route counts as a
    re-plan (``vtm_bt.localisation.route_plan``).

    Args:
        off_route: metres from the planned route beyond which an estimate is a re-plan.
    """

    KEYS = {keys.ESTIMATE: Access.READ, keys.GOAL: Access.READ, keys.ROUTE: Access.WRITE}
    PORTS = {"estimate": EntryPort(keys.ESTIMATE), "goal": EntryPort(keys.GOAL)}

    def __init__(self, name: str = "FollowRoute",
                 off_route: Annotated[float, at_least(0)] = 0.5) -> None:
        super().__init__(name)
        self.off_route = off_route

    def setup(self, **kwargs: Any) -> None:
        self.map: IndexedMap = resource(kwargs, "indexed_map", self)
        self._last: RouteStep | None = None

    def update(self) -> Status:
        goal = self.read(keys.GOAL)
        estimate: Estimate | None = self.read(keys.ESTIMATE)
        if goal is None:
            self.feedback_message = "no goal (run --goal PLACE)"
            return Status.FAILURE
        if estimate is None or estimate.location is None:
            self.feedback_message = "no location estimate"
            return Status.FAILURE
        try:
            planner = self.map.planner(goal)
        except KeyError as error:
            raise VtmError(f"leaf {self.name!r}: {error.args[0]}") from None
        step = planner.step(estimate.location, self._last, self.off_route)
        if step is None:
            self.feedback_message = f"no route from location {estimate.location} to {goal!r}"
            return Status.FAILURE
        self._last = step
        self.bb.set(keys.ROUTE, step)
        self.feedback_message = (f"{len(step.route) - 1} locations ({step.to_go:.1f} m) to "
                                 f"{goal!r}, heading {math.degrees(step.heading):+.0f} deg, "
                                 f"{step.replans} re-plans")
        return Status.SUCCESS


class AtTarget(Leaf):
    """Succeeds once consecutive fresh target estimates put the robot at the target's centre.

    The rule is ``vtm_bt.localisation.arrival.ArrivalRule``: ``confirm`` target estimates in a
    row, each sharing at least ``min_shared`` objects, and an odometry path since the first of
    them as long as the median of their predictions of the goal (the target locations'
    centroid); up to ``misses`` non-target estimates in a row are tolerated inside the streak
    and their predictions vote. Fails otherwise (the tree goes on). With a goal (/nav/goal) the
    target is that place's locations, not the map's target locations.

    Args:
        confirm: target estimates needed in the streak.
        min_shared: objects each confirming estimate must share with its location.
        misses: consecutive non-target estimates that do not yet break the streak.
    """

    KEYS = {keys.ESTIMATE: Access.READ, keys.GOAL: Access.READ}
    PORTS = {"estimate": EntryPort(keys.ESTIMATE), "goal": EntryPort(keys.GOAL)}

    def __init__(self, name: str = "AtTarget", confirm: Annotated[int, at_least(1)] = 2,
                 min_shared: Annotated[int, at_least(0)] = 3,
                 misses: Annotated[int, at_least(0)] = 0) -> None:
        super().__init__(name)
        self.confirm = confirm
        self.min_shared = min_shared
        self.misses = misses

    def setup(self, **kwargs: Any) -> None:
        self.driver: Driver = resource(kwargs, "driver", self)
        self.map: IndexedMap = resource(kwargs, "indexed_map", self)
        self._goal: str | None = None
        self.rule = self._rule(None)

    def _rule(self, goal: str | None) -> ArrivalRule:
        try:
            targets = self.map.taught.place(goal).locations if goal is not None else None
        except KeyError as error:
            raise VtmError(f"leaf {self.name!r}: {error.args[0]}") from None
        try:
            return ArrivalRule(self.map.taught.locations, self.confirm, self.min_shared,
                               self.misses, targets=targets)
        except ValueError as error:
            raise VtmError(f"leaf {self.name!r}: {error}") from None

    def update(self) -> Status:
        goal = self.read(keys.GOAL)
        if goal != self._goal:
            self._goal, self.rule = goal, self._rule(goal)
        state = self.rule.observe(self.driver.odometry(), self.read(keys.ESTIMATE))
        self.feedback_message = (f"{state.targets}/{self.confirm} target estimates, "
                                 f"{state.to_go:.2f} m to go")
        return Status.SUCCESS if state.arrived else Status.FAILURE
