"""Detection properties (thesis eq. 4.1-4.8): focal distance, body angles, keypoint statistics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vtm_bt.geometry import focal_length_px
from vtm_bt.vision.detection import Detection
from vtm_bt.vision.model import Frame
from vtm_bt.vision.model_bank import ModelMatch
from vtm_bt.vision.properties import (
    best_views,
    body_angles,
    detection_from_match,
    keypoint_statistics,
)

F_NAO = 400.0 / math.tan(math.radians(29.0))  # sqrt(640^2 + 480^2) / 2 = 400 px


def test_focal_length_of_the_nao_camera():
    assert focal_length_px(640, 480, math.radians(58.0)) == pytest.approx(721.6, abs=0.05)
    assert focal_length_px(640, 480, math.radians(58.0)) == pytest.approx(F_NAO)


def test_focal_length_rejects_a_field_of_view_in_degrees():
    with pytest.raises(ValueError):
        focal_length_px(640, 480, 58.0)


def test_body_x_right_of_centre_with_head_turned_left():
    body_x, body_y = body_angles(420.0, 240.0, 640, 480, F_NAO, math.radians(30.0), 0.0)
    assert body_x == pytest.approx(math.radians(30.0) - math.atan(100.0 / 721.6), abs=1e-4)
    assert body_y == pytest.approx(0.0)


def test_body_x_left_of_centre_is_counter_clockwise_positive():
    body_x, _ = body_angles(220.0, 240.0, 640, 480, F_NAO, 0.0, 0.0)
    assert body_x == pytest.approx(math.atan(100.0 / F_NAO))
    assert body_x > 0


def test_body_y_below_centre_with_head_pitched_down():
    # 50 px below the centre, head pitched 10 deg down (pitch up positive).
    _, body_y = body_angles(320.0, 290.0, 640, 480, F_NAO, 0.0, math.radians(-10.0))
    assert body_y == pytest.approx(math.radians(-10.0) - math.atan(50.0 / F_NAO))
    assert math.degrees(body_y) == pytest.approx(-10.0 - 3.9636, abs=1e-3)


def test_keypoint_statistics_are_the_unbiased_covariance():
    rng = np.random.default_rng(4)
    points = rng.normal((300.0, 200.0), (40.0, 15.0), size=(57, 2))
    centroid, cov_x, cov_y, cov_xy, box = keypoint_statistics(points)
    expected = np.cov(points.T, ddof=1)
    assert centroid == pytest.approx(tuple(points.mean(axis=0)))
    assert (cov_x, cov_y, cov_xy) == pytest.approx((expected[0, 0], expected[1, 1],
                                                    expected[0, 1]))
    assert box == pytest.approx((*points.min(axis=0), *points.max(axis=0)))


def test_keypoint_statistics_by_hand():
    # x = 0, 2, 4 (mean 2), y = 1, 1, 4 (mean 2): sum dx^2 = 8, dy^2 = 6, dx dy = 6; N - 1 = 2.
    centroid, cov_x, cov_y, cov_xy, box = keypoint_statistics(np.array([[0, 1], [2, 1], [4, 4]]))
    assert centroid == (2.0, 2.0)
    assert (cov_x, cov_y, cov_xy) == (4.0, 3.0, 3.0)
    assert box == (0.0, 1.0, 4.0, 4.0)


def test_keypoint_statistics_need_two_points():
    with pytest.raises(ValueError):
        keypoint_statistics(np.array([[1.0, 2.0]]))


def test_detection_from_match_uses_the_frame_angles():
    points = np.array([[400, 200], [440, 200], [440, 280], [400, 280]], np.float32)
    match = ModelMatch(5, points, points, 0.1, 4)
    frame = Frame(np.zeros((480, 640), np.uint8), "top", math.radians(30.0),
                  math.radians(10.0), F_NAO, 12.5)
    d = detection_from_match(match, frame)
    assert (d.model, d.matches, d.views, d.time, d.camera) == (5, 4, 1, 12.5, "top")
    assert d.centroid == (420.0, 240.0)
    assert d.body_x == pytest.approx(math.radians(30.0) - math.atan(100.0 / F_NAO))
    assert d.body_y == pytest.approx(math.radians(10.0))
    assert (d.cov_x, d.cov_y, d.cov_xy) == pytest.approx((1600 / 3, 6400 / 3, 0.0))
    assert d.box == (400.0, 200.0, 440.0, 280.0)


def _detection(model: int, matches: int, time: float) -> Detection:
    return Detection(model, matches, (0.0, 0.0), float(matches), 0.0, 1.0, 1.0, 0.0,
                     (0.0, 0.0, 1.0, 1.0), time=time)


def test_best_views_keep_the_view_with_most_matches_and_count_views():
    seen = [_detection(1, 10, 0.0), _detection(2, 8, 0.5), _detection(1, 30, 1.0),
            _detection(1, 20, 2.0)]
    best = best_views(seen)
    assert [d.model for d in best] == [1, 2]
    assert (best[0].matches, best[0].body_x, best[0].views, best[0].time) == (30, 30.0, 3, 2.0)
    assert (best[1].matches, best[1].views, best[1].time) == (8, 1, 0.5)
    assert best_views([]) == []
