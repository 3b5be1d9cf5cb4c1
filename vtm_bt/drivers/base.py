"""The Driver protocol every embodiment's leaves talk to, and the optional ground-truth side.

Motion commands (``set_head``, ``walk``, ``turn``, ``set_velocity``) start a motion and return
at once; ``busy()`` tells whether it is still going, so a behaviour-tree leaf can return RUNNING
across ticks and never block. Angles are radians (counter-clockwise / nose-up positive), lengths
metres, times seconds on the driver's own clock (``now()``).

Simulator-only facts (the true pose, teleporting, advancing simulated time) are not part of
``Driver``; a driver that has them also implements ``GroundTruth`` and ``Clocked``, which reports,
teaching and the simulated runner use when present.
"""

from __future__ import annotations

import time
from typing import Protocol, runtime_checkable

from vtm_bt.errors import DriverError
from vtm_bt.geometry import Pose
from vtm_bt.robots import RobotSpec
from vtm_bt.vision.model import Frame


@runtime_checkable
class Driver(Protocol):
    """What the leaves may ask of a robot, simulated or real."""

    robot: RobotSpec

    def capture(self) -> list[Frame]:
        """One frame from every camera at the current head angles. Raises DriverError if a
        camera returns nothing."""
        ...

    def set_head(self, yaw: float, pitch: float) -> None:
        """Start moving the head to (yaw, pitch), clamped to the robot's limits."""
        ...

    def head(self) -> tuple[float, float]:
        """The current head (yaw, pitch) in radians."""
        ...

    def walk(self, distance: float) -> None:
        """Start walking ``distance`` metres straight ahead (negative: backwards)."""
        ...

    def turn(self, angle: float) -> None:
        """Start turning in place by ``angle`` radians, counter-clockwise positive."""
        ...

    def set_velocity(self, forward: float, angular: float) -> None:
        """Drive continuously at ``forward`` m/s and ``angular`` rad/s until told otherwise."""
        ...

    def busy(self) -> bool:
        """True while a head move (with its settling pause), a walk or a turn is under way."""
        ...

    def ranges(self) -> dict[str, float]:
        """The latest reading of every range sensor, metres, keyed by sensor name; a sensor
        that sees nothing reads its max_range."""
        ...

    def bumped(self) -> bool:
        """True when, since the last call, the body hit something or was driven into it: a
        bumper or a new contact, or a stall (the wheels pushing against an obstacle). A body
        that rests against something without pushing has not bumped. Reading clears it."""
        ...

    def odometry(self) -> Pose:
        """The robot's own estimate of its pose (dead reckoning) since it was started."""
        ...

    def now(self) -> float:
        """The driver's clock in seconds."""
        ...

    def stop(self) -> None:
        """Stop all motion now."""
        ...

    def close(self) -> None:
        """Stop and release the robot (cameras, connections)."""
        ...


@runtime_checkable
class GroundTruth(Protocol):
    """Simulator-only side interface: what reports and teaching may read or do."""

    def true_pose(self) -> Pose:
        """The robot's real pose in the world frame."""
        ...

    def teleport(self, pose: Pose, reset_odometry: bool = False) -> None:
        """Put the robot at ``pose`` (teaching, kidnapping); motion stops."""
        ...


@runtime_checkable
class Clocked(Protocol):
    """A driver whose time only moves when told to (the simulator)."""

    def advance(self, dt: float) -> None:
        """Advance the world by ``dt`` seconds of simulated time."""
        ...


def wait_until_idle(driver: Driver, timeout: float = 120.0, period: float = 0.05) -> None:
    """Block until ``driver.busy()`` is false: used outside the tree (teaching, scripts).

    A Clocked driver is advanced by ``period`` per poll; a real one is polled every ``period``
    seconds of wall time. ``timeout`` is in the driver's own seconds.

    Raises:
        DriverError: when the motion has not ended within ``timeout``.
    """
    start = driver.now()
    while driver.busy():
        if driver.now() - start > timeout:
            driver.stop()
            raise DriverError(f"motion did not finish within {timeout:.0f} s")
        if isinstance(driver, Clocked):
            driver.advance(period)
        else:
            time.sleep(period)
