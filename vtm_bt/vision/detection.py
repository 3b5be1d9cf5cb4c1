"""A detected object model and its keypoint statistics (thesis section 4.3.5).

Frames: pixel coordinates have their origin at the image's top-left corner, x to the right,
y downwards. Body angles are radians in the robot body frame: body_x counter-clockwise
positive (an object to the left is positive), body_y up positive.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

PROPERTY_NAMES: tuple[str, ...] = ("body_x", "body_y", "cov_x", "cov_y", "cov_xy")
"""The five properties of section 4.3.5, in the order property vectors use."""


@dataclass(frozen=True)
class Detection:
    """One object model found in a frame (or the best view of it over one look-around).

    Attributes:
        model: the object model's id in the model bank.
        matches: verified keypoint matches supporting the detection.
        centroid: mean (x, y) of the matched keypoints in the frame, pixels.
        body_x: horizontal angle of the centroid relative to the body, radians, CCW positive.
        body_y: vertical angle of the centroid relative to the body, radians, up positive.
        cov_x, cov_y, cov_xy: unbiased covariance of the matched keypoints (eq. 4.8), px^2.
        box: (x_min, y_min, x_max, y_max) of the matched keypoints, pixels.
        views: in how many frames of the look-around the model was detected.
        time: driver clock when it was (last) seen, seconds.
        camera: name of the camera of the frame it came from.
        keypoints: (K, 2) matched keypoint coordinates in pixels (not stored in maps).
    """

    model: int
    matches: int
    centroid: tuple[float, float]
    body_x: float
    body_y: float
    cov_x: float
    cov_y: float
    cov_xy: float
    box: tuple[float, float, float, float]
    views: int = 1
    time: float = 0.0
    camera: str = ""
    keypoints: np.ndarray | None = field(default=None, compare=False, repr=False)

    def vector(self, properties: tuple[str, ...] = PROPERTY_NAMES) -> np.ndarray:
        """The named properties as a float vector, in the order given."""
        return np.array([getattr(self, p) for p in properties], dtype=float)

    def without_keypoints(self) -> Detection:
        """A copy without the keypoint array (what a map stores)."""
        return replace(self, keypoints=None)
