"""Small planar geometry helpers shared by the world, the drivers and the controller.

Poses are (x, y, heading) in metres and radians, heading 0 along +x, counter-clockwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def wrap_angle(angle: float) -> float:
    """Wrap an angle in radians to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class Pose:
    """A planar pose: x, y in metres, theta in radians (0 = +x, counter-clockwise)."""

    x: float
    y: float
    theta: float

    def compose(self, dx: float, dy: float, dtheta: float = 0.0) -> Pose:
        """The pose reached by moving (dx, dy) in this pose's own frame, then turning dtheta."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose(self.x + c * dx - s * dy, self.y + s * dx + c * dy,
                    wrap_angle(self.theta + dtheta))

    def distance_to(self, other: Pose) -> float:
        """Euclidean distance in metres between the two positions."""
        return math.hypot(other.x - self.x, other.y - self.y)

    def as_array(self) -> np.ndarray:
        """[x, y, theta] as a float array."""
        return np.array([self.x, self.y, self.theta], dtype=float)

    def to_file(self) -> list[float]:
        """[x, y, heading in degrees], the form used in files and reports."""
        return [round(self.x, 4), round(self.y, 4), round(math.degrees(self.theta), 3)]

    @classmethod
    def from_degrees(cls, x: float, y: float, heading_deg: float) -> Pose:
        """A pose from a file's [x, y, degrees]."""
        return cls(float(x), float(y), wrap_angle(math.radians(float(heading_deg))))


def box_corners(center: np.ndarray, size: np.ndarray, angle: float) -> np.ndarray:
    """The (4, 2) corners, counter-clockwise, of a box of ``size`` (its own x and y extents,
    metres) centred at ``center`` and rotated by ``angle`` radians."""
    half = np.asarray(size, dtype=float) / 2.0
    local = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=float) * half
    c, s = math.cos(angle), math.sin(angle)
    return local @ np.array([[c, s], [-s, c]]) + np.asarray(center, dtype=float)


def box_distance(point: np.ndarray, center: np.ndarray, size: np.ndarray, angle: float) -> float:
    """Signed distance in metres from a point to a rotated box: negative inside it."""
    c, s = math.cos(angle), math.sin(angle)
    dx, dy = point[0] - center[0], point[1] - center[1]
    local = np.abs([c * dx + s * dy, -s * dx + c * dy]) - np.asarray(size, dtype=float) / 2.0
    outside = float(np.linalg.norm(np.maximum(local, 0.0)))
    return outside if outside > 0.0 else float(np.max(local))


def focal_length_px(width: int, height: int, diag_fov: float) -> float:
    """Focal distance in pixels from the image size and the diagonal field of view (eq. 4.3):
    sqrt(W^2 + H^2) / 2 / tan(diag_fov / 2).

    Args:
        width, height: image size, pixels.
        diag_fov: diagonal field of view, radians.

    Raises:
        ValueError: a field of view outside (0, pi).
    """
    if not 0.0 < diag_fov < math.pi:
        raise ValueError(f"diagonal field of view must be in (0, pi) radians, got {diag_fov}")
    return math.hypot(width, height) / 2.0 / math.tan(diag_fov / 2.0)
