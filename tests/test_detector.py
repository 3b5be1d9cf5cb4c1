"""Detector: frames -> detections with properties; best view per model over a look-around."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vtm_bt.geometry import Pose, focal_length_px
from vtm_bt.vision.detector import Detector, build_models
from vtm_bt.vision.features import make_backend
from vtm_bt.vision.model import Frame, ObjectModel
from vtm_bt.vision.model_bank import ModelBank
from vtm_bt.world.synthetic_views import poster, random_quad, view

F = focal_length_px(640, 480, math.radians(58.0))
PLAIN = np.full((480, 640), 190, np.uint8)


def _frame(image: np.ndarray, yaw: float = 0.0, time: float = 0.0) -> Frame:
    return Frame(image, "top", yaw, 0.0, F, time)


@pytest.fixture(scope="module")
def models() -> list[ObjectModel]:
    images = [(view(poster(seed), random_quad(100 + seed)), Pose(seed, 0.0, 0.0), 0.1 * seed)
              for seed in range(8)]
    images.insert(2, (PLAIN, Pose(9.0, 0.0, 0.0), 0.0))
    return build_models(images, make_backend("sift"))


@pytest.fixture(scope="module")
def detector(models) -> Detector:
    return Detector(make_backend("sift"), ModelBank(models, binary=False))


def test_build_models_skips_featureless_images_and_numbers_the_rest(models):
    assert [m.id for m in models] == list(range(8))
    assert [m.pose.x for m in models] == [0, 1, 2, 3, 4, 5, 6, 7]  # the plain image is gone
    assert models[3].camera_yaw == pytest.approx(0.3)
    assert all(m.image_size == (640, 480) and len(m.keypoints) >= 10 for m in models)


def test_a_plain_wall_gives_no_detections(detector):
    assert detector.detect_frame(_frame(PLAIN)) == []
    assert detector.detect([_frame(PLAIN), _frame(np.zeros((480, 640, 3), np.uint8))]) == []


def test_detection_properties_come_from_the_matched_keypoints(detector):
    quad = random_quad(7, scale=0.4, jitter=0.05) + (150.0, 0.0)  # right of centre
    (found,) = detector.detect_frame(_frame(view(poster(4), quad), yaw=math.radians(30.0),
                                            time=3.0))
    assert found.model == 4 and found.matches >= 7 and found.time == 3.0
    cx, cy = found.centroid
    assert cx == pytest.approx(found.keypoints[:, 0].mean())
    assert quad[:, 0].min() < cx < quad[:, 0].max() and quad[:, 1].min() < cy < quad[:, 1].max()
    assert found.body_x == pytest.approx(math.radians(30.0) - math.atan((cx - 320.0) / F))
    assert found.body_x < math.radians(30.0)  # right of centre: clockwise of the head
    assert found.cov_x == pytest.approx(np.var(found.keypoints[:, 0], ddof=1), rel=1e-5)
    x0, y0, x1, y1 = found.box
    assert quad[:, 0].min() - 3 <= x0 < x1 <= quad[:, 0].max() + 3


def test_look_around_keeps_the_best_view_and_counts_views(detector):
    near = _frame(view(poster(5), random_quad(11, scale=0.8, jitter=0.04)), time=1.0)
    far = _frame(view(poster(5), random_quad(12, scale=0.35, jitter=0.04)), time=2.0)
    other = _frame(view(poster(1), random_quad(13, scale=0.6, jitter=0.05)), time=3.0)
    per_frame = {f.time: detector.detect_frame(f) for f in (near, far, other)}
    assert [[d.model for d in found] for found in per_frame.values()] == [[5], [5], [1]]
    best = detector.detect([near, far, _frame(PLAIN), other])
    assert [(d.model, d.views) for d in best] == [(1, 1), (5, 2)]
    most = max(per_frame[1.0][0].matches, per_frame[2.0][0].matches)
    assert best[1].matches == most and best[1].time == 2.0


def test_subset_limits_the_detected_models(detector):
    frame = _frame(view(poster(5), random_quad(11, scale=0.8, jitter=0.04)))
    assert detector.detect_frame(frame, subset={0, 1}) == []
    assert [d.model for d in detector.detect_frame(frame, subset={5})] == [5]


def test_backend_must_fit_the_bank(detector):
    with pytest.raises(ValueError):
        Detector(make_backend("orb"), detector.bank)
