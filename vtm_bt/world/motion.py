"""Motion commands over simulated time: walks, turns, velocities and head moves, with noise.

A walk of d metres lasts |d| / walk_speed seconds and a turn of a radians |a| / turn_speed, as
commanded; the true-vs-commanded error of each command (``MotionNoise``) is drawn once from a
seeded generator when the command starts and realised by scaling the velocities the body really
executes (a walk's heading error makes it an arc, which adds about d * heading / 2 to its
sideways error). The odometry pose integrates the commanded motion only, so it drifts away
from the true pose and its errors accumulate. Head moves run at head_speed, then a settling pause of
settle_s seconds; ``busy()`` stays True until the head has settled and the body command ended.
Velocities are body frame (forward, left, counter-clockwise), metres, radians and seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vtm_bt.geometry import Pose
from vtm_bt.robots import RobotSpec

_EPS = 1e-9  # seconds: what is left of a command or a pause below this counts as done


class SimClock:
    """Simulated time in seconds; it only moves when told to."""

    def __init__(self, start: float = 0.0) -> None:
        self.now = float(start)

    def advance(self, dt: float) -> None:
        """Move the clock on by ``dt`` seconds."""
        self.now += dt


@dataclass(frozen=True)
class BodyVelocity:
    """A body-frame velocity: forward and lateral (left) m/s, angular rad/s (CCW)."""

    forward: float = 0.0
    lateral: float = 0.0
    angular: float = 0.0


STILL = BodyVelocity()


@dataclass
class _BodyCommand:
    """A body motion under way: what the body really does and what odometry believes."""

    true: BodyVelocity
    commanded: BodyVelocity
    remaining: float  # seconds; math.inf for set_velocity


def integrate(pose: Pose, forward: float, angular: float, dt: float) -> Pose:
    """The pose after driving at constant ``forward`` m/s and ``angular`` rad/s for ``dt`` s
    (an exact arc)."""
    turn = angular * dt
    if abs(turn) < 1e-12:
        return pose.compose(forward * dt, 0.0)
    radius = forward / angular
    return pose.compose(radius * math.sin(turn), radius * (1.0 - math.cos(turn)), turn)


class Motion:
    """The robot's motion state: the body command, the head and the odometry.

    Args:
        robot: speeds, head limits and noise.
        rng: the generator every command's error is drawn from.
        odometry: the odometry pose to start from.
    """

    def __init__(self, robot: RobotSpec, rng: np.random.Generator, odometry: Pose) -> None:
        self.robot = robot
        self.rng = rng
        self.odometry = odometry
        self._body: _BodyCommand | None = None
        self._head_from = (0.0, 0.0)
        self._head_to = (0.0, 0.0)
        self._head_elapsed = 0.0
        self._head_duration = 0.0
        self._settle_left = 0.0

    # --- commands ------------------------------------------------------------------------

    def walk(self, distance: float) -> None:
        """Start walking ``distance`` metres straight ahead (negative: backwards)."""
        if distance == 0.0:
            self._body = None
            return
        noise = self.robot.noise
        duration = abs(distance) / self.robot.walk_speed
        e_dist, e_side, e_head = self.rng.normal(
            0.0, [noise.distance_frac, noise.lateral_frac, noise.heading_per_m])
        true = BodyVelocity(forward=distance * (1.0 + e_dist) / duration,
                            lateral=e_side * abs(distance) / duration,
                            angular=e_head * abs(distance) / duration)
        commanded = BodyVelocity(forward=math.copysign(self.robot.walk_speed, distance))
        self._body = _BodyCommand(true, commanded, duration)

    def turn(self, angle: float) -> None:
        """Start turning in place by ``angle`` radians, counter-clockwise positive."""
        if angle == 0.0:
            self._body = None
            return
        duration = abs(angle) / self.robot.turn_speed
        error = self.rng.normal(0.0, self.robot.noise.turn_frac)
        true = BodyVelocity(angular=angle * (1.0 + error) / duration)
        commanded = BodyVelocity(angular=math.copysign(self.robot.turn_speed, angle))
        self._body = _BodyCommand(true, commanded, duration)

    def set_velocity(self, forward: float, angular: float) -> None:
        """Drive at ``forward`` m/s and ``angular`` rad/s (clipped to the robot's walk and turn
        speeds) until another command; this command's error is drawn once, now."""
        forward = float(np.clip(forward, -self.robot.walk_speed, self.robot.walk_speed))
        angular = float(np.clip(angular, -self.robot.turn_speed, self.robot.turn_speed))
        if forward == 0.0 and angular == 0.0:
            self._body = None
            return
        noise = self.robot.noise
        e_dist, e_side, e_head, e_turn = self.rng.normal(
            0.0, [noise.distance_frac, noise.lateral_frac, noise.heading_per_m, noise.turn_frac])
        true = BodyVelocity(forward=forward * (1.0 + e_dist), lateral=e_side * abs(forward),
                            angular=angular * (1.0 + e_turn) + e_head * abs(forward))
        self._body = _BodyCommand(true, BodyVelocity(forward=forward, angular=angular), math.inf)

    def set_head(self, yaw: float, pitch: float) -> None:
        """Start moving the head to (yaw, pitch) radians, clamped to the limits; a move that
        changes the angles is followed by the settling pause."""
        target = (float(np.clip(yaw, *self.robot.head_yaw_limits)),
                  float(np.clip(pitch, *self.robot.head_pitch_limits)))
        current = self.head()
        travel = max(abs(target[0] - current[0]), abs(target[1] - current[1]))
        if travel == 0.0:
            return
        self._head_from, self._head_to = current, target
        self._head_elapsed = 0.0
        speed = self.robot.head_speed
        self._head_duration = travel / speed if speed > 0.0 else 0.0
        self._settle_left = self.robot.settle_s

    def stop(self) -> None:
        """Stop the body and the head where they are; nothing is left to wait for."""
        self._body = None
        self._head_from = self._head_to = self.head()
        self._head_duration = self._head_elapsed = 0.0
        self._settle_left = 0.0

    # --- state ---------------------------------------------------------------------------

    def head(self) -> tuple[float, float]:
        """The head's current (yaw, pitch), radians."""
        if self._head_elapsed >= self._head_duration:
            return self._head_to
        k = self._head_elapsed / self._head_duration
        (y0, p0), (y1, p1) = self._head_from, self._head_to
        return (y0 + k * (y1 - y0), p0 + k * (p1 - p0))

    def velocity(self) -> BodyVelocity:
        """The body-frame velocity the body really executes now."""
        return self._body.true if self._body is not None else STILL

    def busy(self) -> bool:
        """True while a walk or turn runs, or the head moves or settles."""
        body_busy = self._body is not None and math.isfinite(self._body.remaining)
        return body_busy or self._head_elapsed < self._head_duration or self._settle_left > 0.0

    def time_to_change(self) -> float:
        """Seconds until the body velocity changes by itself (a walk or turn ends), or inf."""
        return self._body.remaining if self._body is not None else math.inf

    def advance(self, dt: float) -> None:
        """Let ``dt`` seconds pass (no longer than ``time_to_change()``): odometry integrates
        the commanded motion, the head moves, then settles."""
        if self._body is not None:
            step = min(dt, self._body.remaining)
            commanded = self._body.commanded
            self.odometry = integrate(self.odometry, commanded.forward, commanded.angular, step)
            self._body.remaining -= step
            if self._body.remaining <= _EPS:
                self._body = None
        moving = self._head_duration - self._head_elapsed
        if moving > dt:
            self._head_elapsed += dt
            return
        self._head_elapsed = self._head_duration
        self._settle_left -= dt - max(moving, 0.0)
        if self._settle_left <= _EPS:
            self._settle_left = 0.0
