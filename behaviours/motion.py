"""Motion leaves: CorrectOrientation (eq. 4.9), StepForward, Explore and Stop."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from py_trees.common import Access, Status

from behaviours.base import DriverAction, Leaf, resource
from vtm_bt import keys
from vtm_bt.drivers.ownership import Actuators, Motion
from vtm_bt.errors import VtmError
from vtm_bt.localisation.bearnav import bearnav_correction
from vtm_bt.localisation.heading import heading_correction, turn_for
from vtm_bt.localisation.indexed_map import IndexedMap
from vtm_bt.mapping.model import Location, require_views
from vtm_bt.trees.leaf_ports import EntryPort, InputPort
from vtm_bt.trees.params import NONZERO, at_least, between


class CorrectOrientation(DriverAction):
    """Turn toward the heading stored at the estimated location (eq. 4.9).

    The correction is the circular mean of (body_x now - body_x stored) over the objects the
    estimate shares, turned counter-clockwise. ``step`` = 0 turns the full correction (Nao),
    clipped to ``max_turn``; ``step`` > 0 turns that fixed amount toward it unless it lies within
    the ``dead_band`` (Pioneer), or in full (clipped) when it exceeds ``sharp_turn`` (> 0: a
    corner). All angles in degrees. Succeeds without turning when nothing is shared.

    Following a route (FollowRoute wrote /nav/route for the current estimate) the robot steers
    along the route's heading, not along the location's own path.

    ``method="bearnav"`` swaps eq. 4.9 for its peer, measured beside it by the experiments: the
    mode of the horizontal pixel shifts of the keypoints matched between the look-around's
    frames and the views taught at the estimated location (``vtm_bt.localisation.bearnav``;
    needs a map of version 3).
    """

    KEYS = {keys.ESTIMATE: Access.READ, keys.DETECTIONS: Access.READ,
            keys.ROUTE: Access.READ, keys.CORRECTION: Access.WRITE}
    PORTS = {"step": InputPort("set_step"), "estimate": EntryPort(keys.ESTIMATE)}

    def __init__(self, name: str = "CorrectOrientation",
                 step: Annotated[float, at_least(0)] = 0.0,
                 dead_band: Annotated[float, at_least(0)] = 0.0,
                 max_turn: Annotated[float, between(0, 180, low_open=True)] = 90.0,
                 method: Literal["eq4.9", "bearnav"] = "eq4.9",
                 sharp_turn: Annotated[float, between(0, 180)] = 0.0) -> None:
        super().__init__(name)
        if method not in ("eq4.9", "bearnav"):
            raise ValueError(f"method must be 'eq4.9' or 'bearnav', not {method!r}")
        self.method = method
        if method == "bearnav":
            self.bb.register_key(keys.FEATURES, Access.READ)
            self.bb.register_key(keys.FRAMES, Access.READ)
        self.set_step(step)
        self.dead_band = math.radians(dead_band)
        self.max_turn = math.radians(max_turn)
        self.sharp_turn = math.radians(sharp_turn)

    def set_step(self, step: float) -> None:
        """The fixed turn, degrees (0: the full correction); also the ``step`` port's."""
        self.step = math.radians(step)

    def setup(self, **kwargs: object) -> None:
        super().setup(**kwargs)
        self.map: IndexedMap = resource(kwargs, "indexed_map", self)
        if self.method == "bearnav":
            try:
                require_views(self.map.taught.locations, "Bearnav")
            except ValueError as error:
                raise VtmError(f"leaf {self.name!r}: {error}") from None

    def start(self) -> Motion | None:
        estimate = self.read(keys.ESTIMATE)
        correction = None
        if estimate is not None and estimate.location is not None:
            correction = self._correction(self.map.taught.locations[estimate.location])
        self.bb.set(keys.CORRECTION, correction)
        if correction is None:
            self.feedback_message = "nothing shared: no correction"
            return None
        turn = turn_for(correction, self.step, self.dead_band, self.max_turn, self.sharp_turn)
        self.feedback_message = (f"correction {math.degrees(correction):+.1f} deg, turn "
                                 f"{math.degrees(turn):+.1f} deg")
        return self.actuators.turn(self.name, turn) if turn != 0.0 else None

    def _correction(self, location: Location) -> float | None:
        route = self.read(keys.ROUTE)
        steer = route.heading if route is not None and route.location == location.index \
            else None
        if self.method == "bearnav":
            frames = self.read(keys.FRAMES, [])
            return (bearnav_correction(self.read(keys.FEATURES, []), location,
                                       frames[0].focal_px, steer=steer) if frames else None)
        return heading_correction(self.read(keys.DETECTIONS, []), location, steer)


class StepForward(DriverAction):
    """Walk ``step`` metres straight ahead (Nao 0.25, Pioneer 0.05); counts the steps."""

    KEYS = {keys.STEPS: Access.WRITE}
    PORTS = {"step": InputPort()}

    def __init__(self, name: str = "StepForward",
                 step: Annotated[float, NONZERO] = 0.25) -> None:
        super().__init__(name)
        self.step = step

    def setup(self, **kwargs: object) -> None:
        super().setup(**kwargs)
        self.steps = 0
        self.bb.set(keys.STEPS, 0)

    def start(self) -> Motion:
        return self.actuators.walk(self.name, self.step)

    def finished(self) -> Status:
        self.steps += 1
        self.bb.set(keys.STEPS, self.steps)
        return Status.SUCCESS


class Explore(DriverAction):
    """Nothing detected: turn in place by ``turn`` degrees to look elsewhere (section 5.2).

    Also widens the next detection to every object model.
    """

    KEYS = {keys.OBJECTS: Access.WRITE}
    PORTS = {"turn": InputPort("set_turn")}

    def __init__(self, name: str = "Explore",
                 turn: Annotated[float, between(-360, 360)] = 45.0) -> None:
        super().__init__(name)
        self.set_turn(turn)

    def set_turn(self, turn: float) -> None:
        """The turn, degrees counter-clockwise; also the ``turn`` port's."""
        self.turn = math.radians(turn)

    def start(self) -> Motion:
        self.bb.set(keys.OBJECTS, None)
        return self.actuators.turn(self.name, self.turn)


class Stop(Leaf):
    """Stop all motion and record that the tree believes it has arrived."""

    KEYS = {keys.ARRIVED: Access.WRITE}

    def __init__(self, name: str = "Stop") -> None:
        super().__init__(name)

    def setup(self, **kwargs: object) -> None:
        self.actuators: Actuators = resource(dict(kwargs), "actuators", self)

    def update(self) -> Status:
        self.actuators.stop()
        self.bb.set(keys.ARRIVED, True)
        return Status.SUCCESS
