"""Perception leaves: LookAround (head scan or fixed cameras) and Detect (object models)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Annotated, Any

from py_trees.common import Access, Status

from behaviours.base import Leaf, resource
from vtm_bt import keys
from vtm_bt.drivers.base import Clocked, Driver
from vtm_bt.drivers.ownership import Actuators, Motion
from vtm_bt.localisation.indexed_map import IndexedMap
from vtm_bt.localisation.memory import DetectionMemory
from vtm_bt.trees.leaf_ports import InputPort
from vtm_bt.trees.params import FINITE, NON_EMPTY, at_least
from vtm_bt.vision.detection import Detection
from vtm_bt.vision.detector import Detector
from vtm_bt.vision.model import Frame, ViewFeatures
from vtm_bt.vision.properties import best_views


def scan_views(yaws_deg: Sequence[float],
               pitches_deg: Sequence[float]) -> list[tuple[float, float]]:
    """Head (yaw, pitch) views in radians: every pitch at every yaw, sweeping yaw in order and
    alternating the pitch order so the head never jumps back (section 4.3.4: 10 views)."""
    views = []
    for i, yaw in enumerate(yaws_deg):
        pitches = pitches_deg if i % 2 == 0 else list(reversed(pitches_deg))
        views.extend((math.radians(yaw), math.radians(p)) for p in pitches)
    return views


Angles = Annotated[list[Annotated[float, FINITE]], NON_EMPTY]
"""A non-empty list of finite angles, degrees."""


class LookAround(Leaf):
    """Capture frames from every camera at each head view; RUNNING while the head moves.

    With one view at (0, 0) (the Pioneer's fixed cameras) it captures at once and succeeds in
    the same tick. The head stays at the last view; the next scan runs the views in reverse
    order, so the head never sweeps back across its whole range for nothing.

    Args:
        yaws: head yaw of each column of views, degrees (CCW positive).
        pitches: head pitches tried at each yaw, degrees (up positive).
    """

    KEYS = {keys.FRAMES: Access.WRITE}

    def __init__(self, name: str = "LookAround", yaws: Angles | None = None,
                 pitches: Angles | None = None) -> None:
        super().__init__(name)
        self.views = scan_views(yaws if yaws is not None else [0.0],
                                pitches if pitches is not None else [0.0])

    def setup(self, **kwargs: Any) -> None:
        self.driver: Driver = resource(kwargs, "driver", self)
        self.actuators: Actuators = resource(kwargs, "actuators", self)
        self._order = list(reversed(self.views))  # reversed again by the first initialise()
        self._motion: Motion | None = None

    def initialise(self) -> None:
        self._order.reverse()
        self._next = 0
        self._requested = -1  # index of the view the head was last sent to
        self._frames: list[Frame] = []

    def update(self) -> Status:
        if self.driver.busy():  # no image while anything moves
            return Status.RUNNING
        while self._next < len(self._order):
            yaw, pitch = self._order[self._next]
            if self._requested != self._next and self._head_differs(yaw, pitch):
                self._motion = self.actuators.set_head(self.name, yaw, pitch)  # clamped
                self._requested = self._next
                return Status.RUNNING
            self._frames.extend(self.driver.capture())
            self._next += 1
        self.bb.set(keys.FRAMES, self._frames)
        self.feedback_message = f"{len(self._frames)} frames"
        return Status.SUCCESS

    def _head_differs(self, yaw: float, pitch: float) -> bool:
        now_yaw, now_pitch = self.driver.head()
        return abs(now_yaw - yaw) > 1e-3 or abs(now_pitch - pitch) > 1e-3

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.status == Status.RUNNING:
            self.actuators.release(self._motion)


class Detect(Leaf):
    """Match the look-around's frames against the object models, one frame per tick.

    Only the models of /localisation/objects are matched when EstimateLocation pruned them,
    in the neighbourhood's own index on a map of several paths. Building a neighbourhood's
    index takes 0.1-1 s on a building: on a robot (a driver in real time) it builds in the
    background and Detect stays RUNNING until it is ready, so that the tree goes on ticking
    (ObstacleAvoid, the stop conditions) meanwhile; a simulated clock stands still while it
    builds, so a simulated run waits for it within the tick (the same run on any machine).

    Writes the remembered detections (best view per model; detections not seen for
    ``forget_after`` seconds drop out) and the features of every frame (what the baselines'
    estimators compare). Fails when nothing is remembered: the tree then needs more
    information (Explore).

    Args:
        min_matches: verified matches a model needs to count as detected (thesis: 7, also 4).
        verify: check matches with a RANSAC homography (False: the thesis' unverified variant).
        forget_after: a detection not seen again within this many seconds (driver clock) before
            the current look-around began is forgotten; 0 keeps only the current look-around.
    """

    KEYS = {keys.FRAMES: Access.READ, keys.OBJECTS: Access.READ,
            keys.DETECTIONS: Access.WRITE, keys.FEATURES: Access.WRITE}
    PORTS = {"min_matches": InputPort()}

    def __init__(self, name: str = "Detect", min_matches: Annotated[int, at_least(1)] = 7,
                 verify: bool = True, forget_after: Annotated[float, at_least(0)] = 20.0) -> None:
        super().__init__(name)
        self.min_matches = min_matches
        self.verify = verify
        self.memory = DetectionMemory(forget_after=forget_after)

    def setup(self, **kwargs: Any) -> None:
        self.driver: Driver = resource(kwargs, "driver", self)
        self.map: IndexedMap = resource(kwargs, "indexed_map", self)
        self.detector = Detector(self.map.backend, self.map.bank, min_matches=self.min_matches,
                                 verify=self.verify)
        self._real_time = not isinstance(self.driver, Clocked)
        self.memory.clear()

    def initialise(self) -> None:
        self.detector.min_matches = self.min_matches  # the min_matches port may have changed it
        self._frames: list[Frame] = list(self.read(keys.FRAMES, []))
        self._look_started = min((f.time for f in self._frames), default=self.driver.now())
        self._subset = self.read(keys.OBJECTS)
        self.detector.bank = self.map.bank_for(  # a neighbourhood's own index
            self._subset, background=self._real_time)
        self._found: list[Detection] = []
        self._features: list[ViewFeatures] = []

    def update(self) -> Status:
        if self._frames and self._real_time and not self.detector.bank.ready:
            self.feedback_message = "waiting for the matcher index"
            return Status.RUNNING
        if self._frames:
            found, features = self.detector.detect_and_describe(self._frames.pop(0),
                                                                self._subset)
            self._found.extend(found)
            self._features.append(features)
            if self._frames:
                return Status.RUNNING
        self.memory.update(best_views(self._found), self.driver.now())
        remembered = self.memory.current(self._look_started)
        self.bb.set(keys.DETECTIONS, remembered)
        self.bb.set(keys.FEATURES, self._features)
        self.feedback_message = f"{len(self._found)} in view, {len(remembered)} remembered"
        return Status.SUCCESS if remembered else Status.FAILURE
