"""Bearnav-style heading correction: the peer of eq. 4.9 (issue 5, item 5).

Bearnav (Krajnik et al.) repeats a taught path and corrects the heading from the image alone:
the mode of the histogram of horizontal pixel shifts of keypoints matched between the current
and the taught view (same camera, same head angles), turned into an angle with the focal
length: ``turn = -atan(shift / f)`` (a scene shifted right means the robot turned left: turn
right). Here the taught views are those of the estimated location (``Location.views``), and the
location's steering offset is added as eq. 4.9 does. Plain numpy and OpenCV on arrays.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from vtm_bt.geometry import wrap_angle
from vtm_bt.localisation.heading import steer_offset
from vtm_bt.mapping.model import Location
from vtm_bt.vision.model import ViewFeatures

SAME_VIEW = math.radians(1.0)
"""Two views are the same view when their camera matches and yaw and pitch agree within this."""


def horizontal_shifts(now_points: np.ndarray, now_descriptors: np.ndarray,
                      taught_points: np.ndarray, taught_descriptors: np.ndarray,
                      ratio: float = 0.8) -> np.ndarray:
    """Horizontal pixel shift (u now - u taught) of every keypoint pair passing Lowe's ratio
    test between two views (L2 for float descriptors, Hamming for binary)."""
    if len(now_descriptors) < 2 or len(taught_descriptors) < 2:
        return np.zeros(0)
    norm = cv2.NORM_HAMMING if now_descriptors.dtype == np.uint8 else cv2.NORM_L2
    pairs = cv2.BFMatcher(norm).knnMatch(now_descriptors, taught_descriptors, k=2)
    good = [p[0] for p in pairs if len(p) == 2 and p[0].distance < ratio * p[1].distance]
    return np.array([now_points[m.queryIdx][0] - taught_points[m.trainIdx][0] for m in good],
                    dtype=float)


def bearnav_turn(shifts: np.ndarray, focal_px: float, bin_px: float = 10.0,
                 min_votes: int = 3) -> float | None:
    """Bearnav's heading correction from horizontal shifts: the mode of their histogram.

    Args:
        shifts: horizontal shifts u now - u taught, pixels.
        focal_px: focal distance, pixels.
        bin_px: histogram bin width, pixels; the mode is the mean shift inside the fullest bin.
        min_votes: fewer shifts than this give no correction.

    Returns:
        The counter-clockwise turn in radians (-atan(mode / f)); None without enough shifts.
    """
    shifts = np.asarray(shifts, dtype=float)
    if len(shifts) < min_votes:
        return None
    bins = np.floor(shifts / bin_px).astype(int)
    values, counts = np.unique(bins, return_counts=True)
    mode_bin = values[np.argmax(counts)]
    mode = float(shifts[bins == mode_bin].mean())
    return -math.atan(mode / focal_px)


def taught_view(location: Location, now: ViewFeatures) -> ViewFeatures | None:
    """The view taught at ``location`` with the same camera and head angles as ``now``."""
    for view in location.views:
        if (view.camera == now.camera and abs(view.yaw - now.yaw) <= SAME_VIEW
                and abs(view.pitch - now.pitch) <= SAME_VIEW):
            return view
    return None


def bearnav_correction(views: Sequence[ViewFeatures], location: Location, focal_px: float,
                       bin_px: float = 10.0, min_votes: int = 3,
                       steer: float | None = None) -> float | None:
    """The Bearnav turn against the views taught at ``location``, plus the steering offset.

    Args:
        views: the current images' features (every view of the look-around).
        location: the estimated location, with its taught views.
        focal_px: the cameras' focal distance, pixels.
        steer: the heading to steer along from there, radians in the map frame (a route's);
            None: the location's own (``heading.steer_offset``).

    Returns:
        The counter-clockwise turn in radians, in [-pi, pi); None with fewer than
        ``min_votes`` shifts (or no taught view to compare with).
    """
    shifts = [horizontal_shifts(now.keypoints, now.descriptors, taught.keypoints,
                                taught.descriptors)
              for now in views if (taught := taught_view(location, now)) is not None]
    turn = bearnav_turn(np.concatenate(shifts) if shifts else np.zeros(0), focal_px, bin_px,
                        min_votes)
    return None if turn is None else wrap_angle(turn + steer_offset(location, steer))
