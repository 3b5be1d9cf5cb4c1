"""What a Pioneer's microcontroller does between the ARCOS port and the wheels, for the server.

Pure state machines (no sockets, no clocks of their own), stepped by ``vtm_bt.serve.arcos_server``
in simulated time:

- :class:`MotionControl`: ARCOS' two independent motion channels. Translation is either a
  velocity set point (VEL) or a position move (MOVE, relative, done when the wheels have covered
  it); rotation is either a velocity set point (RVEL) or a heading (HEAD absolute, DHEAD relative
  to the current heading), held once reached. A command on one channel leaves the other alone:
  ARIA re-sends HEAD or RVEL every cycle while VEL or MOVE drives. SETV / SETRV cap the speeds
  (never above the robot's top speeds), SETA / SETRA set the accelerations (a positive argument)
  or decelerations (negative); STOP brings both channels to velocity 0 at the deceleration,
  ESTOP at once; ENABLE 0 cuts the motors. Position control follows the stopping-distance law
  v = sqrt(2 * decel * remaining), capped at the channel's maximum.
- :class:`Encoders`: odometry from what the wheels did, not from what was commanded: the body's
  true forward travel and rotation in each step, scaled by the wheels' calibration error (drawn
  once per robot); sideways pushes are not seen and a blocked robot's odometry stops.
- :class:`SonarCycle`: the sonar banks fire one transducer each every ``period`` seconds, in
  number order (banks of 8 consecutive numbers); a SIP carries the sonars fired since the last.

Units: metres, radians, seconds inside; the server converts to ARCOS units.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from vtm_bt.geometry import Pose

TRANS_ACCEL = 0.3  # m/s^2: ARCOS' default translational acceleration and deceleration
ROT_ACCEL = math.radians(100.0)  # rad/s^2: the default rotational acceleration and deceleration
MOVE_DONE = 0.001  # metres left of a MOVE that count as done
HEAD_DONE = math.radians(0.1)  # radians off a HEAD that count as reached


@dataclass
class _Channel:
    """One motion channel: its mode, set point and limits (m or rad based)."""

    top: float  # the robot's top speed: SETV / SETRV never go above it
    max_speed: float
    accel: float
    decel: float
    mode: str = "vel"  # "vel" | "move" (translation) | "head" (rotation)
    target: float = 0.0  # the velocity set point, or the MOVE distance / the HEAD heading
    speed: float = 0.0  # the commanded speed now (ramped)

    def ramp(self, wanted: float, dt: float) -> float:
        """Move ``speed`` toward ``wanted`` by at most the acceleration (speeding up) or the
        deceleration (slowing down) times ``dt``; return the new speed."""
        wanted = float(np.clip(wanted, -self.max_speed, self.max_speed))
        faster = abs(wanted) > abs(self.speed) and wanted * self.speed >= 0.0
        limit = (self.accel if faster else self.decel) * dt
        self.speed += float(np.clip(wanted - self.speed, -limit, limit))
        return self.speed

    def approach(self, remaining: float, dt: float) -> float:
        """Drive toward a goal ``remaining`` away (signed) and stop on it, not past it: speed
        up at the acceleration, then brake along the stopping-distance profile (which slows
        at the deceleration by itself); return the new speed."""
        reach = math.sqrt(2.0 * self.decel * abs(remaining))
        wanted = math.copysign(min(self.max_speed, reach, abs(remaining) / dt), remaining)
        if abs(wanted) < abs(self.speed) and wanted * self.speed > 0.0:
            self.speed = wanted
            return wanted
        return self.ramp(wanted, dt)


class MotionControl:
    """ARCOS' translation and rotation channels (see the module docstring).

    Args:
        top_speed: the robot's top forward speed, m/s.
        top_turn: its top turning speed, rad/s.
    """

    def __init__(self, top_speed: float, top_turn: float) -> None:
        self.trans = _Channel(top_speed, top_speed, TRANS_ACCEL, TRANS_ACCEL)
        self.rot = _Channel(top_turn, top_turn, ROT_ACCEL, ROT_ACCEL)
        self.enabled = False
        self._move_from: Pose | None = None

    # --- commands (already in m, rad) ----------------------------------------------------

    def enable(self, on: bool) -> None:
        """ENABLE: motors on or off; off stops both channels at once."""
        self.enabled = on
        if not on:
            self.emergency_stop()

    def set_max(self, channel: str, speed: float) -> None:
        """SETV ("trans") or SETRV ("rot"): the channel's maximum speed, up to its top."""
        chan = self._channel(channel)
        chan.max_speed = min(abs(speed), chan.top)

    def set_accel(self, channel: str, value: float) -> None:
        """SETA ("trans") or SETRA ("rot"): positive sets the acceleration, negative the
        deceleration; zero changes nothing."""
        chan = self._channel(channel)
        if value > 0:
            chan.accel = value
        elif value < 0:
            chan.decel = -value

    def velocity(self, channel: str, speed: float) -> None:
        """VEL ("trans") or RVEL ("rot"): a velocity set point on that channel only."""
        if self.enabled:
            chan = self._channel(channel)
            chan.mode, chan.target = "vel", speed

    def move(self, distance: float, odometry: Pose) -> None:
        """MOVE: travel ``distance`` metres (signed) from the current encoder pose."""
        if self.enabled:
            self.trans.mode, self.trans.target = "move", distance
            self._move_from = odometry

    def heading(self, theta: float) -> None:
        """HEAD (absolute encoder heading) or DHEAD (the caller adds the current heading)."""
        if self.enabled:
            self.rot.mode, self.rot.target = "head", theta

    def stop(self) -> None:
        """STOP: both channels to velocity 0, at their decelerations."""
        for chan in (self.trans, self.rot):
            chan.mode, chan.target = "vel", 0.0

    def emergency_stop(self) -> None:
        """ESTOP (and motors off): both channels at rest now."""
        self.stop()
        self.trans.speed = self.rot.speed = 0.0

    # --- control ---------------------------------------------------------------------------

    def step(self, dt: float, odometry: Pose) -> tuple[float, float]:
        """The wheel speeds for the next ``dt`` seconds: (forward m/s, turning rad/s)."""
        if not self.enabled:
            return 0.0, 0.0
        return self._trans_speed(dt, odometry), self._rot_speed(dt, odometry)

    @property
    def moving(self) -> bool:
        """True while either channel commands a non-zero speed."""
        return self.trans.speed != 0.0 or self.rot.speed != 0.0

    def _trans_speed(self, dt: float, odometry: Pose) -> float:
        chan = self.trans
        if chan.mode == "vel":
            return chan.ramp(chan.target, dt)
        start = self._move_from or odometry
        travelled = ((odometry.x - start.x) * math.cos(start.theta)
                     + (odometry.y - start.y) * math.sin(start.theta))
        remaining = chan.target - travelled
        if abs(remaining) <= MOVE_DONE:
            chan.mode, chan.target, chan.speed = "vel", 0.0, 0.0
            return 0.0
        return chan.approach(remaining, dt)

    def _rot_speed(self, dt: float, odometry: Pose) -> float:
        chan = self.rot
        if chan.mode == "vel":
            return chan.ramp(chan.target, dt)
        error = math.remainder(chan.target - odometry.theta, 2.0 * math.pi)
        if abs(error) <= HEAD_DONE and abs(chan.speed) <= chan.decel * dt:
            chan.speed = 0.0  # reached: the heading is held (a later push is turned back)
            return 0.0
        return chan.approach(error, dt)

    def _channel(self, channel: str) -> _Channel:
        return self.trans if channel == "trans" else self.rot


@dataclass
class Encoders:
    """Odometry from the wheels: integrates the body's true forward travel and rotation.

    Args:
        pose: the odometric pose to start from.
        distance_scale: travelled distance as the encoders count it, per true metre.
        turn_scale: rotation as they count it, per true radian.
    """

    pose: Pose
    distance_scale: float = 1.0
    turn_scale: float = 1.0

    def update(self, before: Pose, after: Pose) -> None:
        """Add the motion of the body from ``before`` to ``after`` (true poses, world frame)."""
        dx, dy = after.x - before.x, after.y - before.y
        forward = dx * math.cos(before.theta) + dy * math.sin(before.theta)
        turned = math.remainder(after.theta - before.theta, 2.0 * math.pi)
        dist, dtheta = forward * self.distance_scale, turned * self.turn_scale
        mid = self.pose.theta + dtheta / 2.0
        self.pose = Pose(self.pose.x + dist * math.cos(mid), self.pose.y + dist * math.sin(mid),
                         math.remainder(self.pose.theta + dtheta, 2.0 * math.pi))


@dataclass
class SonarCycle:
    """Which sonars have fired since the last SIP (see the module docstring).

    Args:
        present: the sonar numbers the robot has (the model's non-empty SonarUnit numbers).
        period: seconds between two firings in one bank.
        bank: sonars per bank (consecutive numbers).
    """

    present: Sequence[int]
    period: float = 0.04
    bank: int = 8
    _banks: list[list[int]] = field(init=False)
    _fired: set[int] = field(init=False, default_factory=set)
    _clock: float = field(init=False, default=0.0)
    _count: int = field(init=False, default=0)

    def __post_init__(self) -> None:
        banks: dict[int, list[int]] = {}
        for number in sorted(self.present):
            banks.setdefault(number // self.bank, []).append(number)
        self._banks = list(banks.values())

    def advance(self, dt: float) -> None:
        """Let ``dt`` seconds pass, firing the next sonar of every bank each ``period``."""
        self._clock += dt
        while self._clock >= self.period:
            self._clock -= self.period
            for sonars in self._banks:
                self._fired.add(sonars[self._count % len(sonars)])
            self._count += 1

    def take(self) -> list[int]:
        """The sonars fired since the last call, in number order."""
        fired, self._fired = sorted(self._fired), set()
        return fired
