"""Safety leaf: ObstacleAvoid, the higher-priority branch of the navigation tree."""

from __future__ import annotations

import math
from typing import Any

from py_trees.common import Access, Status

from behaviours import keys
from behaviours.base import Leaf, resource
from vtm_bt.drivers.base import Driver


class ObstacleAvoid(Leaf):
    """Evade when the robot walks toward something closer than ``range`` metres, or bumped.

    Fails at once when the way is clear, so a selector moves on to the visual step. Something
    near a robot that stands still (looking around, turning in place) is no danger and does not
    interrupt it: a person passing by would otherwise restart the look-around again and again.
    When the robot moves toward something near it first stops and waits up to ``wait``
    seconds (driver clock) for it to go away - a person crossing the path usually does (after
    a bump it backs off instead). If
    it stays, the robot turns in ``turn``-degree steps away from the side that was nearer
    (sensors with a positive mount yaw are on the left), always the same way, until every
    sensor reads at least ``range`` (at most a full circle), then walks ``clearance`` metres.
    RUNNING throughout, SUCCESS when done. An evasion moves the robot off its visual chain, so
    it also asks the next localisation to search every location (/localisation/objects =
    None). A preempted evasion stops the robot.
    """

    KEYS = {keys.NEAREST: Access.WRITE, keys.AVOIDING: Access.WRITE, keys.OBJECTS: Access.WRITE}

    def __init__(self, name: str = "ObstacleAvoid", range: float = 0.4, turn: float = 45.0,
                 clearance: float = 0.15, back_off: float = 0.1, wait: float = 4.0) -> None:
        super().__init__(name)
        self.range = range
        self.turn = math.radians(turn)
        self.clearance = clearance
        self.back_off = back_off
        self.wait = wait

    def setup(self, **kwargs: Any) -> None:
        self.driver: Driver = resource(kwargs, "driver", self)
        self._left = {s.name for s in self.driver.robot.ranges if s.yaw > 0}
        self._was_at = self.driver.odometry()
        self.bb.set(keys.AVOIDING, False)

    def _moving(self) -> bool:
        """Whether the odometry position changed since the previous tick (more than 1 mm)."""
        here = self.driver.odometry()
        moved = here.distance_to(self._was_at) > 1e-3
        self._was_at = here
        return moved

    def initialise(self) -> None:
        self._phase = "clear"  # wait -> back -> turn (repeated) -> walk -> done
        self._waiting_since = 0.0
        self._direction = 1.0
        self._turns = 0

    def update(self) -> Status:
        readings = self.driver.ranges()
        nearest = min(readings.values(), default=math.inf)
        self.bb.set(keys.NEAREST, nearest)
        blocked = nearest < self.range
        moving = self._moving()
        if self._phase == "clear":  # a fresh look
            bumped = self.driver.bumped()
            if not bumped and not (blocked and moving):
                self.bb.set(keys.AVOIDING, False)
                return Status.FAILURE
            self.driver.stop()
            self.bb.set(keys.AVOIDING, True)
            self.bb.set(keys.OBJECTS, None)
            self._direction = self._away(readings)
            self._phase = "back" if bumped else "wait"
            self._waiting_since = self.driver.now()
            self.feedback_message = f"obstacle at {nearest:.2f} m{' (bumped)' if bumped else ''}"
        if self.driver.busy():
            return Status.RUNNING
        if self._phase == "wait":
            if not blocked:
                return self._done("the way cleared")
            if self.driver.now() - self._waiting_since < self.wait:
                return Status.RUNNING
            self._phase = "turn"
        if self._phase == "back":
            self.driver.walk(-self.back_off)
            self._phase = "turn"
            return Status.RUNNING
        if self._phase == "turn":
            if blocked and self._turns < round(2 * math.pi / self.turn):
                self.driver.turn(self._direction * self.turn)  # keep one direction: no dithering
                self._turns += 1
                return Status.RUNNING
            self._phase = "walk"
            if not blocked:
                self.driver.walk(self.clearance)
                return Status.RUNNING
        return self._done("evaded" if not blocked else "boxed in: tried every direction")

    def _away(self, readings: dict[str, float]) -> float:
        """+1 (turn left, CCW) when the nearer reading is on the right, else -1."""
        left = min((v for k, v in readings.items() if k in self._left), default=math.inf)
        right = min((v for k, v in readings.items() if k not in self._left), default=math.inf)
        return -1.0 if left < right else 1.0

    def _done(self, why: str) -> Status:
        self.bb.set(keys.AVOIDING, False)
        self.feedback_message = why
        self._phase = "clear"
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.status == Status.RUNNING:
            self.driver.stop()
            self.bb.set(keys.AVOIDING, False)
