"""Geometric properties of a detection (thesis sections 4.3.3 and 4.3.5): pure functions.

Sign convention. Pixels: origin at the image's top-left corner, x to the right, y down; the
image centre is (W/2, H/2). Focal distance (eq. 4.1-4.3): f = sqrt(W^2 + H^2) / 2 /
tan(diag_fov / 2), e.g. 640x480 at 58 degrees gives 400 / tan(29 deg) = 721.6 px. Angle of a
pixel offset (eq. 4.4-4.5): atan(offset / f). Body angles add the camera's yaw and pitch
relative to the body (radians, yaw counter-clockwise positive, pitch up positive):

    body_x = yaw - atan((cx - W/2) / f)     an object right of centre is clockwise: negative
    body_y = pitch - atan((cy - H/2) / f)   an object below centre is downwards: negative

so a head turned left (positive yaw) adds positive body_x.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import replace

import numpy as np

from vtm_bt.vision.detection import Detection
from vtm_bt.vision.model import Frame
from vtm_bt.vision.model_bank import ModelMatch


def body_angles(cx: float, cy: float, width: int, height: int, focal_px: float, yaw: float,
                pitch: float) -> tuple[float, float]:
    """Angles of an image point relative to the robot body (eq. 4.4-4.5 plus head angles).

    Args:
        cx, cy: the point in pixels (x right, y down).
        width, height: image size, pixels.
        focal_px: focal distance, pixels.
        yaw, pitch: camera yaw (CCW positive) and pitch (up positive) relative to the body,
            radians.

    Returns:
        (body_x, body_y) in radians: body_x counter-clockwise positive, body_y up positive.
    """
    body_x = yaw - math.atan((cx - width / 2.0) / focal_px)
    body_y = pitch - math.atan((cy - height / 2.0) / focal_px)
    return body_x, body_y


def keypoint_statistics(points: np.ndarray) -> tuple[tuple[float, float], float, float, float,
                                                     tuple[float, float, float, float]]:
    """Centroid, unbiased covariance (eq. 4.8) and bounding box of keypoints.

    Args:
        points: (N, 2) pixel coordinates, N >= 2.

    Returns:
        centroid (x, y) px, cov_x, cov_y, cov_xy in px^2 (divided by N - 1), and the box
        (x_min, y_min, x_max, y_max) px fitted around the points.
    """
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or points.shape[1] != 2 or len(points) < 2:
        raise ValueError(f"expected (N, 2) points with N >= 2, got shape {points.shape}")
    centroid = points.mean(axis=0)
    cov = np.cov(points, rowvar=False)  # unbiased: divided by N - 1
    cov_x, cov_y, cov_xy = float(cov[0, 0]), float(cov[1, 1]), float(cov[0, 1])
    low, high = points.min(axis=0), points.max(axis=0)
    box = (float(low[0]), float(low[1]), float(high[0]), float(high[1]))
    return (float(centroid[0]), float(centroid[1])), cov_x, cov_y, cov_xy, box


def detection_from_match(match: ModelMatch, frame: Frame) -> Detection:
    """The Detection of one model match in a frame, from its matched frame keypoints.

    The frame gives the image size, focal distance and camera yaw / pitch (see the module
    docstring for the angle convention), its time and camera name.
    """
    height, width = frame.image.shape[:2]
    centroid, cov_x, cov_y, cov_xy, box = keypoint_statistics(match.query_points)
    body_x, body_y = body_angles(centroid[0], centroid[1], width, height, frame.focal_px,
                                 frame.yaw, frame.pitch)
    return Detection(model=match.model, matches=len(match.query_points), centroid=centroid,
                     body_x=body_x, body_y=body_y, cov_x=cov_x, cov_y=cov_y, cov_xy=cov_xy,
                     box=box, views=1, time=frame.time, camera=frame.camera,
                     keypoints=match.query_points)


def best_views(detections: Iterable[Detection]) -> list[Detection]:
    """One detection per model over a look-around: its best view.

    The best view is the one with the most matches (the first such on ties); its ``views``
    becomes the number of detections of that model given (one per frame it appeared in) and
    its ``time`` the latest of their times.

    Returns:
        The best views, ordered by model id.
    """
    best: dict[int, Detection] = {}
    views: dict[int, int] = {}
    latest: dict[int, float] = {}
    for detection in detections:
        model = detection.model
        views[model] = views.get(model, 0) + detection.views
        latest[model] = max(latest.get(model, detection.time), detection.time)
        if model not in best or detection.matches > best[model].matches:
            best[model] = detection
    return [replace(best[m], views=views[m], time=latest[m]) for m in sorted(best)]
