"""Safety leaf: ObstacleAvoid, the higher-priority branch of the navigation tree."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Annotated, Any

from py_trees.common import Access, Status

from behaviours.base import Leaf, resource
from vtm_bt import keys
from vtm_bt.control.avoidance import Avoidance, AvoidParams, Command, EvasionBudget, Senses
from vtm_bt.drivers.base import Driver
from vtm_bt.drivers.ownership import Actuators, Motion
from vtm_bt.trees.leaf_ports import InputPort
from vtm_bt.trees.params import above, at_least, between

STATUS = {"clear": Status.FAILURE, "evading": Status.RUNNING, "evaded": Status.SUCCESS,
          "boxed_in": Status.FAILURE}


class ObstacleAvoid(Leaf):
    """Evade when the robot walks toward something closer than ``range`` metres, or bumped.

    The rule is ``vtm_bt.control.avoidance``: stop; wait up to ``wait`` seconds for the
    obstacle to leave (after a bump: back off ``back_off`` metres instead); turn in ``turn``-
    degree steps away from the nearer side until clear (at least once after a bump); walk
    ``clearance`` metres. FAILURE when the way is clear (a selector moves on to the visual
    step) and when boxed in (the reason is the feedback message), RUNNING while evading,
    SUCCESS when done. An evasion moves the robot off its visual chain, so it also asks the
    next localisation to search every location (/localisation/objects = None). Taking over,
    it stops whatever motion was under way; a preempted evasion stops only its own motion.

    More than ``max_evasions`` evasions in a row with no visual step walked in between (a
    bumper that reports false stalls, a robot trapped among people) give the run up: the robot
    stops, /nav/gave_up holds the reason (the runner ends the run with it) and the leaf fails.
    """

    KEYS = {keys.NEAREST: Access.WRITE, keys.AVOIDING: Access.WRITE, keys.OBJECTS: Access.WRITE,
            keys.STEPS: Access.READ, keys.GAVE_UP: Access.WRITE}
    PORTS = {"range": InputPort("set_range")}

    def __init__(self, name: str = "ObstacleAvoid", range: Annotated[float, above(0)] = 0.4,
                 turn: Annotated[float, between(0, 180, low_open=True)] = 45.0,
                 clearance: Annotated[float, at_least(0)] = 0.15,
                 back_off: Annotated[float, at_least(0)] = 0.1,
                 wait: Annotated[float, at_least(0)] = 4.0,
                 max_evasions: Annotated[int, at_least(1)] = 10) -> None:
        super().__init__(name)
        self.params = AvoidParams(range=range, turn=math.radians(turn), clearance=clearance,
                                  back_off=back_off, wait=wait)
        self.max_evasions = max_evasions

    def set_range(self, range: float) -> None:
        """The blocking range, metres (the ``range`` port's): from the next evasion on."""
        self.params = replace(self.params, range=range)

    def setup(self, **kwargs: Any) -> None:
        self.driver: Driver = resource(kwargs, "driver", self)
        self.actuators: Actuators = resource(kwargs, "actuators", self)
        here = self.driver.odometry()
        self.machine = Avoidance(self.params, {s.name for s in self.driver.robot.ranges
                                               if s.yaw > 0}, position=(here.x, here.y))
        self._motion: Motion | None = None
        self.budget = EvasionBudget(self.max_evasions)
        self.bb.set(keys.AVOIDING, False)

    def initialise(self) -> None:
        self.machine.params = self.params  # the range port may have changed it
        self.machine.reset()

    def update(self) -> Status:
        readings = self.driver.ranges()
        here = self.driver.odometry()
        was_clear = self.machine.phase == "clear"
        step = self.machine.step(Senses(
            readings=readings, bumped=self.driver.bumped(), position=(here.x, here.y),
            idle=not self.actuators.running(self._motion), now=self.driver.now()))
        if was_clear and step.state != "clear":
            reason = self.budget.begin(self.read(keys.STEPS, 0))
            if reason is not None:
                return self._give_up(reason)
        for command in step.commands:
            self._send(command)
        self.bb.set(keys.NEAREST, min(readings.values(), default=math.inf))
        self.bb.set(keys.AVOIDING, step.state == "evading")
        if step.state != "clear":
            self.bb.set(keys.OBJECTS, None)
        self.feedback_message = step.message
        return STATUS[step.state]

    def _give_up(self, reason: str) -> Status:
        self.actuators.stop()
        self._motion = None
        self.machine.reset()
        self.bb.set(keys.AVOIDING, False)
        self.bb.set(keys.GAVE_UP, reason)
        self.feedback_message = reason
        return Status.FAILURE

    def _send(self, command: Command) -> None:
        if command.kind == "stop":
            self.actuators.stop()
            self._motion = None
        elif command.kind == "walk":
            self._motion = self.actuators.walk(self.name, command.amount)
        else:
            self._motion = self.actuators.turn(self.name, command.amount)

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.status == Status.RUNNING:
            self.actuators.release(self._motion)
            self.bb.set(keys.AVOIDING, False)
