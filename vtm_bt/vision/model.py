"""What vision works on and makes: camera frames, object models, view features, and which
feature backend made them.

Pixels are (x right, y down) image coordinates; angles radians (counter-clockwise / nose-up
positive) relative to the robot body; times seconds on the driver's clock.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vtm_bt.geometry import Pose


@dataclass(frozen=True)
class Frame:
    """One camera image with the angles it was taken at.

    Attributes:
        image: (H, W) uint8 grey or (H, W, 3) uint8 BGR pixels.
        camera: the camera's name in the robot spec.
        yaw: camera yaw relative to the robot body (head yaw + mount yaw), radians, CCW positive.
        pitch: camera pitch relative to the body (head pitch + mount pitch), radians, up positive.
        focal_px: focal distance in pixels (eq. 4.3).
        time: the driver clock when the image was taken, seconds.
    """

    image: np.ndarray
    camera: str
    yaw: float
    pitch: float
    focal_px: float
    time: float


@dataclass(frozen=True)
class ObjectModel:
    """One training image turned into a model.

    Attributes:
        id: index of the model in the bank (0..M-1).
        keypoints: (N, 2) float32 pixel coordinates of the keypoints.
        descriptors: (N, D) float32 (SIFT, KAZE, SURF) or uint8 (ORB) descriptors.
        image_size: (width, height) of the training image, pixels.
        pose: where the image was taken (odometry or true pose while teaching), for reports.
        camera_yaw: camera yaw relative to the body when it was taken, radians.
    """

    id: int
    keypoints: np.ndarray
    descriptors: np.ndarray
    image_size: tuple[int, int]
    pose: Pose
    camera_yaw: float = 0.0


@dataclass(frozen=True)
class FeatureConfig:
    """Which feature backend built the models, and its parameters."""

    name: str
    params: dict[str, float | int | bool | str] = field(default_factory=dict)


VIEW_KEYPOINTS = 200
"""Keypoints a map keeps per image of a training location (strongest first), for the peers."""


@dataclass(frozen=True, eq=False)
class ViewFeatures:
    """The keypoints of one camera image taken at a training location.

    Attributes:
        camera: the camera's name in the robot spec.
        yaw, pitch: camera angles relative to the body, radians (as ``Frame``).
        keypoints: (N, 2) float32 pixel coordinates, strongest first.
        descriptors: (N, D) float32 or uint8 descriptors, in the same order.
    """

    camera: str
    yaw: float
    pitch: float
    keypoints: np.ndarray
    descriptors: np.ndarray
