"""Obstacle avoidance as a state machine: range readings and bumps in, stop / walk / turn out.

The robot evades when it walks toward something closer than ``range`` metres, or when it
bumped. Something near a robot that stands still (looking around, turning in place) is no
danger and is left alone. An evasion:

1. stops; after a bump it backs off ``back_off`` metres, otherwise it waits up to ``wait``
   seconds for the obstacle to go away (a person crossing the path usually does) and is done
   if it does;
2. turns in ``turn`` steps away from the nearer side (sensors with a positive mount yaw are on
   the left), always the same way, until every reading is at least ``range``: at most a full
   circle, and at least once after a bump (the range sensors may not see what the body hit);
3. walks ``clearance`` metres; a bump on that walk backs off and turns again.

Still blocked after a full circle is "boxed in". ``EvasionBudget`` bounds the evasions in a row
that no progress separates (a robot whose bumper reports false stalls would otherwise evade for
ever). Units: metres, radians, seconds (the
driver's clock); the odometry position (metres) tells whether the robot is moving.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass
from typing import Literal

MOVING_M = 1e-3
"""The odometry position must change by more than this between steps for 'moving'."""


@dataclass(frozen=True)
class AvoidParams:
    """Range (m) that counts as blocked, turn step (rad), clearance walk and back-off (m),
    and the longest wait for an obstacle to leave (s)."""

    range: float = 0.4
    turn: float = math.radians(45.0)
    clearance: float = 0.15
    back_off: float = 0.1
    wait: float = 4.0

    def __post_init__(self) -> None:
        if self.range <= 0 or self.turn <= 0 or self.clearance < 0 or self.back_off < 0 \
                or self.wait < 0:
            raise ValueError(f"avoidance parameters out of range: {self}")


@dataclass(frozen=True)
class Senses:
    """What the machine reads each step.

    Attributes:
        readings: range sensor name -> metres.
        bumped: the body pushed against something since the previous step.
        position: odometry (x, y), metres.
        idle: the evasion's last command has ended (or there is none).
        now: the driver's clock, seconds.
    """

    readings: Mapping[str, float]
    bumped: bool
    position: tuple[float, float]
    idle: bool
    now: float


@dataclass(frozen=True)
class Command:
    """A motion command: "stop", "walk" (metres) or "turn" (radians, CCW)."""

    kind: Literal["stop", "walk", "turn"]
    amount: float = 0.0


State = Literal["clear", "evading", "evaded", "boxed_in"]


@dataclass(frozen=True)
class Step:
    """The machine's answer: its state, the commands to send now (in order) and why."""

    state: State
    commands: tuple[Command, ...] = ()
    message: str = ""


class Avoidance:
    """One robot's evasions.

    Args:
        params: the thresholds and motion sizes.
        left: names of the range sensors on the robot's left (positive mount yaw).
        position: the odometry (x, y) in metres before the first step (None: the first step
            does not count as moving).
    """

    def __init__(self, params: AvoidParams, left: Collection[str],
                 position: tuple[float, float] | None = None) -> None:
        self.params = params
        self.left = frozenset(left)
        self.max_turns = round(2 * math.pi / params.turn)
        self._was_at = position
        self.reset()

    def reset(self) -> None:
        """Forget the evasion under way (the next step looks afresh)."""
        self.phase: Literal["clear", "wait", "back", "turn", "walk"] = "clear"
        self._since = 0.0
        self._direction = 1.0
        self._turns = 0
        self._must_turn = 0
        self._message = ""

    def step(self, senses: Senses) -> Step:
        """Advance by one tick; see the module docstring for the rule."""
        moving = self._moved(senses.position)
        nearest = min(senses.readings.values(), default=math.inf)
        blocked = nearest < self.params.range
        idle = senses.idle
        commands: list[Command] = []
        if self.phase == "clear":
            if not senses.bumped and not (blocked and moving):
                return Step("clear", message=f"clear ({nearest:.2f} m)")
            self._begin(senses, nearest)
            commands.append(Command("stop"))
            idle = True
        elif self.phase == "walk" and senses.bumped:
            self.phase, self._must_turn = "back", self._turns + 1
            self._message = "bumped while walking clear"
            commands.append(Command("stop"))
            idle = True
        if not idle:
            return Step("evading", tuple(commands), self._message)
        return self._next(senses, blocked, commands)

    def _next(self, senses: Senses, blocked: bool, commands: list[Command]) -> Step:
        p = self.params
        if self.phase == "wait":
            if not blocked:
                return self._finish("evaded", commands, "the way cleared")
            if senses.now - self._since < p.wait:
                return Step("evading", tuple(commands), self._message)
            self.phase = "turn"
        if self.phase == "back":
            self.phase = "turn"
            return self._evading(commands, Command("walk", -p.back_off))
        if self.phase == "turn":
            if self._turns < self.max_turns and (blocked or self._turns < self._must_turn):
                self._turns += 1
                return self._evading(commands, Command("turn", self._direction * p.turn))
            if blocked:
                return self._finish("boxed_in", commands, f"boxed in: blocked after "
                                    f"{self._turns} turns of {math.degrees(p.turn):.0f} deg")
            self.phase = "walk"
            return self._evading(commands, Command("walk", p.clearance))
        return self._finish("evaded", commands, "evaded")

    def _begin(self, senses: Senses, nearest: float) -> None:
        self.phase = "back" if senses.bumped else "wait"
        self._since = senses.now
        self._direction = self._away(senses.readings)
        self._turns = 0
        self._must_turn = 1 if senses.bumped else 0
        self._message = f"obstacle at {nearest:.2f} m{' (bumped)' if senses.bumped else ''}"

    def _evading(self, commands: list[Command], command: Command) -> Step:
        return Step("evading", (*commands, command), self._message)

    def _finish(self, state: State, commands: list[Command], why: str) -> Step:
        self.reset()
        return Step(state, tuple(commands), why)

    def _moved(self, position: tuple[float, float]) -> bool:
        was, self._was_at = self._was_at, position
        return was is not None and math.dist(was, position) > MOVING_M

    def _away(self, readings: Mapping[str, float]) -> float:
        """+1 (turn left, CCW) when the nearer reading is on the right, else -1."""
        left = min((v for k, v in readings.items() if k in self.left), default=math.inf)
        right = min((v for k, v in readings.items() if k not in self.left), default=math.inf)
        return -1.0 if left < right else 1.0


class EvasionBudget:
    """At most ``limit`` evasions in a row without progress in between.

    Progress is any count that grows while the robot gets on with its job (the visual steps
    walked); an evasion that begins after it grew starts a new series.

    Raises:
        ValueError: limit below 1.
    """

    def __init__(self, limit: int) -> None:
        if limit < 1:
            raise ValueError(f"at least 1 evasion must be allowed, got {limit}")
        self.limit = limit
        self._progress: int | None = None
        self._series = 0

    def begin(self, progress: int) -> str | None:
        """Count an evasion beginning with ``progress`` reached; the reason to give up when it
        is one too many, else None."""
        if progress != self._progress:
            self._progress, self._series = progress, 0
        self._series += 1
        if self._series <= self.limit:
            return None
        return f"gave up: {self.limit} evasions in a row without progress ({progress} steps)"
