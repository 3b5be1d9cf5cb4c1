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

    Fails at once when the way is clear, so a selector moves on to the visual step. Otherwise
    it backs off after a bump, turns ``turn`` degrees away from the nearer side (sensors with
    a positive mount yaw are on the left) and walks ``clearance`` metres, returning RUNNING
    throughout and SUCCESS when done. A preempted evasion stops the robot.
    """

    KEYS = {keys.NEAREST: Access.WRITE, keys.AVOIDING: Access.WRITE}

    def __init__(self, name: str = "ObstacleAvoid", range: float = 0.4, turn: float = 45.0,
                 clearance: float = 0.15, back_off: float = 0.1) -> None:
        super().__init__(name)
        self.range = range
        self.turn = math.radians(turn)
        self.clearance = clearance
        self.back_off = back_off

    def setup(self, **kwargs: Any) -> None:
        self.driver: Driver = resource(kwargs, "driver", self)
        self._left = {s.name for s in self.driver.robot.ranges if s.yaw > 0}
        self.bb.set(keys.AVOIDING, False)

    def initialise(self) -> None:
        self._plan: list[tuple[str, float]] = []

    def update(self) -> Status:
        readings = self.driver.ranges()
        nearest = min(readings.values(), default=math.inf)
        self.bb.set(keys.NEAREST, nearest)
        if self._plan or self.status == Status.RUNNING:
            return self._continue(readings)
        bumped = self.driver.bumped()
        if nearest >= self.range and not bumped:
            self.bb.set(keys.AVOIDING, False)
            return Status.FAILURE
        self._plan = self._evasion(readings, bumped)
        self.bb.set(keys.AVOIDING, True)
        self.feedback_message = f"obstacle at {nearest:.2f} m{' (bumped)' if bumped else ''}"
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
            self.bb.set(keys.AVOIDING, False)
            return Status.SUCCESS
        kind, amount = self._plan.pop(0)
        if kind == "walk" and amount > 0 and min(readings.values(), default=math.inf) < self.range:
            self._plan = self._evasion(readings, False)[-2:]  # still blocked: turn again
            kind, amount = self._plan.pop(0)
        if kind == "walk":
            self.driver.walk(amount)
        else:
            self.driver.turn(amount)
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.status == Status.RUNNING:
            self.driver.stop()
            self.bb.set(keys.AVOIDING, False)
