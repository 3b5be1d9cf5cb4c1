"""Plain dataclasses describing a world file after validation (docs/worlds.md).

Everything is in metres and radians (the loader converts the file's degrees). Nothing here
knows about pymunk or rendering; the physics, the camera and the top view all read these.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vtm_bt.geometry import Pose


@dataclass(frozen=True)
class Texture:
    """How a surface looks. kind: "plain" (shade 0-255), "procedural" (seeded) or "image"."""

    kind: str
    shade: int = 200
    seed: int = 0
    path: Path | None = None  # absolute path of the image, for kind == "image"


@dataclass(frozen=True)
class Wall:
    """A static, physical, visible polyline from the floor to the world's wall height."""

    points: np.ndarray  # (N, 2) metres, N >= 2
    texture: Texture


@dataclass(frozen=True)
class Landmark:
    """A textured thing the camera sees: a flat poster (segment) or a physical box.

    For a segment, ``segment`` is (2, 2) and the poster spans ``bottom``..``top`` metres above
    the floor. For a box, ``center`` (2,), ``size`` (2,) (extent along its own x and y) and
    ``angle`` (radians) place it, ``bottom`` is 0 and ``top`` its height; every face is textured.
    """

    name: str
    kind: str  # "segment" | "box"
    bottom: float
    top: float
    texture: Texture
    segment: np.ndarray | None = None
    center: np.ndarray | None = None
    size: np.ndarray | None = None
    angle: float = 0.0

    @property
    def physical(self) -> bool:
        """Boxes collide with the robot; posters do not."""
        return self.kind == "box"


@dataclass(frozen=True)
class Obstacle:
    """A physical body, plain to the camera: a circle or a box, static or moving.

    ``velocity`` (m/s, world frame) is zero for static obstacles; moving ones bounce off walls.
    """

    kind: str  # "circle" | "box"
    center: np.ndarray
    radius: float = 0.0
    size: np.ndarray | None = None
    angle: float = 0.0
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    height: float = 1.7
    shade: int = 90

    @property
    def moving(self) -> bool:
        return bool(np.any(self.velocity != 0.0))


@dataclass(frozen=True)
class Circle:
    """A circle on the floor: centre (x, y) in metres and radius in metres."""

    center: np.ndarray
    radius: float

    def contains(self, x: float, y: float) -> bool:
        return float(np.hypot(x - self.center[0], y - self.center[1])) <= self.radius


@dataclass(frozen=True)
class FieldSpec:
    """Training locations as a vector field along a route (docs/worlds.md ``field``), metres."""

    spacing: float
    width: float
    lookahead: float


@dataclass(frozen=True)
class PathSpec:
    """A path the robot can be taught: route, training locations (field or explicit), target."""

    name: str
    route: np.ndarray  # (N, 2) metres
    target: Circle
    starts: Circle
    field: FieldSpec | None = None
    locations: tuple[Pose, ...] | None = None  # explicit training locations


@dataclass(frozen=True)
class Room:
    """A named area of the floor (docs/worlds.md ``rooms``): a simple polygon, metres."""

    name: str
    polygon: np.ndarray  # (N, 2), N >= 3, not closed

    def contains(self, x: float, y: float) -> bool:
        """Whether (x, y) lies inside the polygon or on its edge (even-odd rule)."""
        pts = self.polygon
        inside = False
        for (x1, y1), (x2, y2) in zip(pts, np.roll(pts, -1, axis=0), strict=True):
            if _on_segment(x, y, x1, y1, x2, y2):
                return True
            if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
                inside = not inside
        return inside


def _on_segment(x: float, y: float, x1: float, y1: float, x2: float, y2: float) -> bool:
    cross = (x2 - x1) * (y - y1) - (y2 - y1) * (x - x1)
    return (abs(cross) <= 1e-9 and min(x1, x2) - 1e-9 <= x <= max(x1, x2) + 1e-9
            and min(y1, y2) - 1e-9 <= y <= max(y1, y2) + 1e-9)


@dataclass(frozen=True)
class WorldSpec:
    """A validated world file."""

    name: str
    size: tuple[float, float]
    wall_height: float
    seed: int
    lighting: float
    walls: tuple[Wall, ...]
    landmarks: tuple[Landmark, ...]
    obstacles: tuple[Obstacle, ...]
    start: Pose
    paths: dict[str, PathSpec]
    source: Path | None = None  # the file it was loaded from
    rooms: tuple[Room, ...] = ()
    places: dict[str, Circle] = field(default_factory=dict)  # besides the paths' targets

    def room_at(self, x: float, y: float) -> str | None:
        """The name of the first room whose polygon holds (x, y) metres, or None."""
        return next((room.name for room in self.rooms if room.contains(x, y)), None)

    def path(self, name: str | None = None) -> PathSpec:
        """The named path, or the only one when ``name`` is None.

        Raises:
            KeyError: with a message naming the valid paths, or the file when it has none.
        """
        if not self.paths:
            raise KeyError(f"world {self.name!r} has no paths; teaching needs one (add a "
                           f"paths: mapping to {self.source or 'the world file'})")
        if name is None:
            if len(self.paths) == 1:
                return next(iter(self.paths.values()))
            raise KeyError(f"world {self.name!r} has paths {sorted(self.paths)}; choose one")
        if name not in self.paths:
            raise KeyError(f"world {self.name!r} has no path {name!r}; it has {sorted(self.paths)}")
        return self.paths[name]
