"""Detect object models in camera frames, and build models from training images.

``Detector`` runs one feature backend and one model bank over frames: features of the frame,
matches against the bank (optionally a subset of it, the pruned search space), and the
properties of section 4.3.5 of every detected model. Over a look-around it keeps one detection
per model, its best view.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence

import numpy as np

from vtm_bt.geometry import Pose
from vtm_bt.vision.detection import Detection
from vtm_bt.vision.features import FeatureBackend
from vtm_bt.vision.model import Frame, ObjectModel, ViewFeatures
from vtm_bt.vision.model_bank import ModelBank
from vtm_bt.vision.properties import best_views, detection_from_match


class Detector:
    """Feature extraction + model bank matching + detection properties.

    Args:
        backend: the feature backend the bank's models were built with.
        bank: the object models.
        min_matches: fewest matches (verified inliers when ``verify``) for a detection; the
            thesis used 7 and 4.
        verify: verify each model's matches with a RANSAC homography (False: the thesis'
            unverified variant).
    """

    def __init__(self, backend: FeatureBackend, bank: ModelBank, min_matches: int = 7,
                 verify: bool = True) -> None:
        if bank.binary != backend.binary:
            raise ValueError(f"backend {backend.name!r} does not fit the bank's descriptors")
        self.backend = backend
        self.bank = bank
        self.min_matches = min_matches
        self.verify = verify

    def detect_frame(self, frame: Frame, subset: Collection[int] | None = None
                     ) -> list[Detection]:
        """The detections in one frame, most votes first; [] when the frame has fewer
        keypoints than ``min_matches`` (a plain wall)."""
        return self.detect_features(frame, *self.backend.extract(frame.image), subset)

    def detect_features(self, frame: Frame, keypoints: np.ndarray, descriptors: np.ndarray,
                        subset: Collection[int] | None = None) -> list[Detection]:
        """``detect_frame`` on features already extracted from ``frame`` by this backend."""
        if len(keypoints) < max(self.min_matches, 2):
            return []
        matches = self.bank.match(descriptors, keypoints, subset, self.min_matches, self.verify)
        return [detection_from_match(m, frame) for m in matches if len(m.query_points) >= 2]

    def detect_and_describe(self, frame: Frame, subset: Collection[int] | None = None,
                            keep: int | None = None) -> tuple[list[Detection], ViewFeatures]:
        """``detect_frame`` and the frame's features from one extraction: its ``keep``
        strongest keypoints (all when None), strongest first."""
        keypoints, descriptors, responses = self.backend.extract_ranked(frame.image)
        found = self.detect_features(frame, keypoints, descriptors, subset)
        order = np.argsort(-responses, kind="stable")[:keep]
        return found, ViewFeatures(frame.camera, frame.yaw, frame.pitch, keypoints[order],
                                   descriptors[order])

    def detect(self, frames: Sequence[Frame], subset: Collection[int] | None = None
               ) -> list[Detection]:
        """The best view of every model detected over a look-around, ordered by model id,
        each with the number of frames it appeared in."""
        return best_views(d for frame in frames for d in self.detect_frame(frame, subset))


def build_models(images: Sequence[tuple[np.ndarray, Pose, float]], backend: FeatureBackend,
                 min_keypoints: int = 10) -> list[ObjectModel]:
    """One object model per training image (section 4.3.2: every full image is an object).

    Args:
        images: (image, pose where it was taken, camera yaw relative to the body in radians).
        backend: the feature backend to describe them with.
        min_keypoints: images with fewer keypoints are skipped (they could never be detected).

    Returns:
        The models, with ids 0, 1, ... in the order of the images kept.
    """
    models: list[ObjectModel] = []
    for image, pose, camera_yaw in images:
        keypoints, descriptors = backend.extract(image)
        if len(keypoints) < min_keypoints:
            continue
        height, width = image.shape[:2]
        models.append(ObjectModel(id=len(models), keypoints=keypoints, descriptors=descriptors,
                                  image_size=(width, height), pose=pose,
                                  camera_yaw=float(camera_yaw)))
    return models
