"""One owner per motion: the leaves command the robot through handles.

py_trees stops (``terminate(INVALID)``) the lower-priority children of a selector *after* the
higher-priority child has ticked. A leaf that stopped "the robot" there would cancel the motion
the higher-priority leaf had just started (an evasion's back-off). So every motion command goes
through ``Actuators`` and returns a ``Motion`` handle; ``release(handle)`` stops the robot only
while that handle is still the latest command of its channel (the body, or the head), and
``running(handle)`` tells its owner whether its own motion is still under way.

The drivers have one ``stop()`` for body and head together, so releasing a body motion also
stops a head move that another leaf started at the same time (no shipped tree moves both at
once). Lengths are metres, angles radians (counter-clockwise / nose-up positive).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from vtm_bt.drivers.base import Driver

Channel = Literal["body", "head"]


@dataclass(frozen=True, eq=False)
class Motion:
    """One motion command; handles compare by identity.

    Attributes:
        channel: "body" (walk, turn, velocity) or "head".
        owner: who commanded it (a leaf's name), for messages and traces.
        command: what was commanded, e.g. "walk -0.100".
    """

    channel: Channel
    owner: str
    command: str


class Actuators:
    """The robot's body and head, each owned by the latest motion commanded on it.

    Args:
        driver: the robot; its sensors stay readable directly, its motions go through here.
    """

    def __init__(self, driver: Driver) -> None:
        self.driver = driver
        self._latest: dict[Channel, Motion | None] = {"body": None, "head": None}

    def walk(self, owner: str, distance: float) -> Motion:
        """Start walking ``distance`` metres straight ahead (negative: backwards)."""
        self.driver.walk(distance)
        return self._own("body", owner, f"walk {distance:+.3f}")

    def turn(self, owner: str, angle: float) -> Motion:
        """Start turning in place by ``angle`` radians, counter-clockwise positive."""
        self.driver.turn(angle)
        return self._own("body", owner, f"turn {angle:+.4f}")

    def set_velocity(self, owner: str, forward: float, angular: float) -> Motion:
        """Drive at ``forward`` m/s and ``angular`` rad/s until stopped or replaced."""
        self.driver.set_velocity(forward, angular)
        return self._own("body", owner, f"velocity {forward:+.3f} {angular:+.4f}")

    def set_head(self, owner: str, yaw: float, pitch: float) -> Motion:
        """Start moving the head to (yaw, pitch) radians, clamped by the driver."""
        self.driver.set_head(yaw, pitch)
        return self._own("head", owner, f"head {yaw:+.4f} {pitch:+.4f}")

    def owns(self, motion: Motion | None) -> bool:
        """Whether ``motion`` is still the latest command of its channel."""
        return motion is not None and self._latest[motion.channel] is motion

    def running(self, motion: Motion | None) -> bool:
        """Whether ``motion`` is its channel's latest command and the robot is still busy."""
        return self.owns(motion) and self.driver.busy()

    def release(self, motion: Motion | None) -> bool:
        """Stop the robot if ``motion`` still owns its channel; True when it did."""
        if not self.owns(motion):
            return False
        self.stop()
        return True

    def stop(self) -> None:
        """Stop every motion now, whoever owns it (Stop, an evasion taking over, the runner)."""
        self.driver.stop()
        self._latest = {"body": None, "head": None}

    def latest(self, channel: Channel) -> Motion | None:
        """The channel's latest command (None after a stop)."""
        return self._latest[channel]

    def _own(self, channel: Channel, owner: str, command: str) -> Motion:
        motion = Motion(channel, owner, command)
        self._latest[channel] = motion
        return motion
