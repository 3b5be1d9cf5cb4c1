"""Safety leaf: ObstacleAvoid, the higher-priority branch of the navigation tree."""

from __future__ import annotations

import math
from typing import Any

from py_trees.common import Access, Status

from behaviours import keys
from behaviours.base import Leaf, resource
from vtm_bt.drivers.base import Driver


class ObstacleAvoid(Leaf):
    """Evade while a range sensor reads closer than ``range`` metres or the body bumped.

    Fails at once when the way is clear, so a selector moves on to the visual step. When
    something is near it first stops and waits up to ``wait`` seconds (driver clock) for it to
    go away - a person crossing the path usually does; if it stays, it backs off after a bump,
    turns ``turn`` degrees away from the nearer side (sensors with a positive mount yaw are on
    the left) and walks ``clearance`` metres. RUNNING throughout, SUCCESS when done. An evasion
    moves the robot off its visual chain, so it also asks the next localisation to search
    every location (/localisation/objects = None). A preempted evasion stops the robot.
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
        self.bb.set(keys.AVOIDING, False)

    def initialise(self) -> None:
        self._plan: list[tuple[str, float]] = []
        self._waiting_since: float | None = None

    def update(self) -> Status:
        readings = self.driver.ranges()
        nearest = min(readings.values(), default=math.inf)
        self.bb.set(keys.NEAREST, nearest)
        blocked = nearest < self.range
        if self.status != Status.RUNNING:  # a fresh look
            bumped = self.driver.bumped()
            if not blocked and not bumped:
                self.bb.set(keys.AVOIDING, False)
                return Status.FAILURE
            self.driver.stop()
            self.bb.set(keys.AVOIDING, True)
            self.bb.set(keys.OBJECTS, None)
            if bumped:
                self._plan = self._evasion(readings, bumped=True)
            else:
                self._waiting_since = self.driver.now()
            self.feedback_message = f"obstacle at {nearest:.2f} m{' (bumped)' if bumped else ''}"
        if self._waiting_since is not None:
            if not blocked:
                return self._done("the way cleared")
            if self.driver.now() - self._waiting_since < self.wait:
                return Status.RUNNING
            self._waiting_since = None
            self._plan = self._evasion(readings, bumped=False)
        return self._continue(readings)

    def _evasion(self, readings: dict[str, float], bumped: bool) -> list[tuple[str, float]]:
        left = min((v for k, v in readings.items() if k in self._left), default=math.inf)
        right = min((v for k, v in readings.items() if k not in self._left), default=math.inf)
        away = -self.turn if left < right else self.turn  # nearer on the left: turn right
        plan = [("walk", -self.back_off)] if bumped else []
        return [*plan, ("turn", away), ("walk", self.clearance)]

    def _continue(self, readings: dict[str, float]) -> Status:
        if self.driver.busy():
            return Status.RUNNING
        if not self._plan:
            return self._done("evaded")
        kind, amount = self._plan.pop(0)
        if kind == "walk" and amount > 0 and min(readings.values(), default=math.inf) < self.range:
            self._plan = self._evasion(readings, False)[-2:]  # still blocked: turn again
            kind, amount = self._plan.pop(0)
        if kind == "walk":
            self.driver.walk(amount)
        else:
            self.driver.turn(amount)
        return Status.RUNNING

    def _done(self, why: str) -> Status:
        self.bb.set(keys.AVOIDING, False)
        self.feedback_message = why
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.status == Status.RUNNING:
            self.driver.stop()
            self.bb.set(keys.AVOIDING, False)
