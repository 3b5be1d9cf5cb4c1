"""Physical descriptions of the two robots: cameras, head, range sensors, motion and noise.

These are data for the simulator and for the leaves' defaults (section 3.3.2 of the thesis).
Angles are radians, lengths metres, times seconds. Leaf bindings live in another module.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vtm_bt.geometry import focal_length_px


@dataclass(frozen=True)
class CameraMount:
    """A camera on the robot: offset in the body frame (x forward, y left, z up), fixed yaw and
    pitch offsets (radians, counter-clockwise / nose-up positive), and its intrinsics."""

    name: str
    x: float
    y: float
    z: float
    yaw: float = 0.0
    pitch: float = 0.0
    width: int = 640
    height: int = 480
    diag_fov: float = math.radians(58.0)
    on_head: bool = True  # moves with the head yaw / pitch

    @property
    def focal_px(self) -> float:
        """Focal distance in pixels (eq. 4.3, ``vtm_bt.geometry.focal_length_px``)."""
        return focal_length_px(self.width, self.height, self.diag_fov)


@dataclass(frozen=True)
class RangeSensor:
    """A range sensor: a cone (sonar) or a fan of rays (range finder), body frame.

    ``yaw`` is the centre direction, ``fov`` the full opening angle, ``rays`` how many rays
    sample it; readings are clipped to [min_range, max_range] metres, and max_range means
    "nothing seen".
    """

    name: str
    x: float
    y: float
    yaw: float
    fov: float
    rays: int
    min_range: float
    max_range: float


@dataclass(frozen=True)
class MotionNoise:
    """Odometric noise of one walk or turn, as standard deviations.

    A walk of d metres really travels d * (1 + N(0, distance_frac)) and drifts sideways by
    N(0, lateral_frac) * d, while the heading changes by N(0, heading_per_m) * d; a turn of a
    radians really turns a * (1 + N(0, turn_frac)). The odometry reports the commanded motion.
    """

    distance_frac: float
    lateral_frac: float
    heading_per_m: float
    turn_frac: float


@dataclass(frozen=True)
class RobotSpec:
    """Everything the simulator needs to know about one robot."""

    name: str
    radius: float  # collision radius, metres
    cameras: tuple[CameraMount, ...]
    ranges: tuple[RangeSensor, ...]
    head_yaw_limits: tuple[float, float]  # radians
    head_pitch_limits: tuple[float, float]  # radians
    head_speed: float  # rad/s
    settle_s: float  # pause before a sharp image after a head move
    walk_speed: float  # m/s
    turn_speed: float  # rad/s
    noise: MotionNoise


NAO = RobotSpec(
    name="nao",
    radius=0.16,
    cameras=(CameraMount("top", x=0.05, y=0.0, z=0.50, width=640, height=480,
                         diag_fov=math.radians(58.0)),),
    ranges=(
        RangeSensor("sonar_left", x=0.05, y=0.04, yaw=math.radians(25), fov=math.radians(60),
                    rays=7, min_range=0.25, max_range=2.55),
        RangeSensor("sonar_right", x=0.05, y=-0.04, yaw=math.radians(-25),
                    fov=math.radians(60), rays=7, min_range=0.25, max_range=2.55),
    ),
    head_yaw_limits=(math.radians(-119.5), math.radians(119.5)),
    head_pitch_limits=(math.radians(-29.5), math.radians(38.5)),  # NAOqi: -38.5 up..29.5 down
    head_speed=math.radians(120.0),
    settle_s=0.5,
    walk_speed=0.1,
    turn_speed=math.radians(30.0),
    noise=MotionNoise(distance_frac=0.10, lateral_frac=0.05, heading_per_m=math.radians(12.0),
                      turn_frac=0.08),
)

PIONEER = RobotSpec(
    name="pioneer",
    radius=0.26,
    cameras=(
        CameraMount("left", x=0.15, y=0.06, z=1.0, yaw=math.radians(25.0), width=640, height=480,
                    diag_fov=math.radians(70.0), on_head=False),
        CameraMount("right", x=0.15, y=-0.06, z=1.0, yaw=math.radians(-25.0), width=640,
                    height=480, diag_fov=math.radians(70.0), on_head=False),
    ),
    # The Kinect-like range finder's 57-degree fan, read as its left and right halves.
    ranges=(
        RangeSensor("rangefinder_left", x=0.2, y=0.0, yaw=math.radians(14.25),
                    fov=math.radians(28.5), rays=15, min_range=0.3, max_range=5.0),
        RangeSensor("rangefinder_right", x=0.2, y=0.0, yaw=math.radians(-14.25),
                    fov=math.radians(28.5), rays=15, min_range=0.3, max_range=5.0),
    ),
    head_yaw_limits=(0.0, 0.0),
    head_pitch_limits=(0.0, 0.0),
    head_speed=0.0,
    settle_s=0.0,
    walk_speed=0.3,
    turn_speed=math.radians(60.0),
    noise=MotionNoise(distance_frac=0.01, lateral_frac=0.005, heading_per_m=math.radians(1.0),
                      turn_frac=0.01),
)

ROBOTS: dict[str, RobotSpec] = {r.name: r for r in (NAO, PIONEER)}


def robot_spec(name: str) -> RobotSpec:
    """The robot called ``name`` ("nao" or "pioneer").

    Raises:
        KeyError: naming the known robots.
    """
    try:
        return ROBOTS[name]
    except KeyError:
        raise KeyError(f"unknown embodiment {name!r}; expected one of {sorted(ROBOTS)}") from None
