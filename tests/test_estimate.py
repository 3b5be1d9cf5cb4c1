"""Location estimate (eq. 4.6-4.7): hand-worked distances, guard, ties, scales, subsets."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vtm_bt.geometry import Pose
from vtm_bt.localisation.estimate import (
    DEFAULT_PROPERTIES,
    Estimate,
    estimate_location,
    property_vector,
)
from vtm_bt.mapping.model import Location
from vtm_bt.vision.detection import Detection


def det(model: int, cov_x: float, cov_y: float, cov_xy: float = 0.0, body_x: float = 0.0,
        body_y: float = 0.0) -> Detection:
    return Detection(model=model, matches=10, centroid=(320.0, 240.0), body_x=body_x,
                     body_y=body_y, cov_x=cov_x, cov_y=cov_y, cov_xy=cov_xy,
                     box=(0.0, 0.0, 640.0, 480.0))


def loc(index: int, *detections: Detection, target: bool = False) -> Location:
    return Location(index=index, pose=Pose(float(index), 0.0, 0.0), is_target=target,
                    detections={d.model: d for d in detections})


RAW_XY = ("cov_x", "cov_y")

# Current detections and four stored locations; distances on (cov_x, cov_y), raw px^2.
NOW = [det(0, 100, 100), det(1, 50, 80), det(2, 10, 10)]
LOCATIONS = [
    loc(0, det(0, 103, 104), det(1, 50, 80), det(7, 1, 1)),   # 5, 0        -> 5/2  = 2.5
    loc(1, det(0, 100, 100), det(1, 56, 88), det(2, 10, 10)),  # 0, 10, 0   -> 10/3 = 3.333
    loc(2, det(2, 13, 14), det(3, 99, 99)),                    # 5 (1 shared) -> 5
    loc(3, det(0, 112, 105), det(1, 50, 80), target=True),     # 13, 0      -> 13/2 = 6.5
]


def test_eq_4_7_by_hand_with_guard() -> None:
    e = estimate_location(NOW, LOCATIONS, properties=RAW_XY, scale="raw")
    assert (e.location, e.distance, e.shared, e.is_target, e.reason) == (0, 2.5, 2, False, "ok")
    assert e.candidates == 4
    # Location 2 shares 1 object (< min_shared 2 and < 0.5 * 3): ranked last, ineligible.
    assert [r[0] for r in e.ranking] == [0, 1, 3, 2]
    assert e.ranking[1] == (1, pytest.approx(10 / 3), 3)
    assert e.ranking[2] == (3, 6.5, 2)
    assert e.ranking[3] == (2, 5.0, 1)


def test_candidate_subset_and_target_flag() -> None:
    e = estimate_location(NOW, LOCATIONS, candidates={1, 3}, properties=RAW_XY, scale="raw")
    assert (e.location, e.candidates) == (1, 2)
    e = estimate_location(NOW, LOCATIONS, candidates=[3], properties=RAW_XY, scale="raw")
    assert (e.location, e.distance, e.is_target) == (3, 6.5, True)
    with pytest.raises(ValueError, match="not among"):
        estimate_location(NOW, LOCATIONS, candidates=[9])


def test_one_shared_object_cannot_beat_three_when_guarded() -> None:
    now = [det(0, 100, 100), det(1, 200, 200), det(2, 300, 300)]
    lone = loc(0, det(0, 100, 100))                                         # 1 shared, d = 0
    many = loc(1, det(0, 103, 104), det(1, 203, 204), det(2, 303, 304))     # 3 shared, d = 5
    guarded = estimate_location(now, [lone, many], properties=RAW_XY, scale="raw",
                                min_shared=1, min_shared_fraction=0.5)
    assert (guarded.location, guarded.distance, guarded.shared) == (1, 5.0, 3)
    by_count = estimate_location(now, [lone, many], properties=RAW_XY, scale="raw",
                                 min_shared=2, min_shared_fraction=0.0)
    assert by_count.location == 1
    thesis = estimate_location(now, [lone, many], properties=RAW_XY, scale="raw",
                               min_shared=1, min_shared_fraction=0.0)
    assert (thesis.location, thesis.distance, thesis.shared) == (0, 0.0, 1)


def test_ties_more_shared_then_lower_index() -> None:
    now = [det(0, 100, 100), det(1, 200, 200), det(2, 300, 300)]
    two = loc(0, det(0, 103, 104), det(1, 203, 204))                        # 5, 5 -> 5
    three = loc(1, det(0, 103, 104), det(1, 203, 204), det(2, 303, 304))    # 5, 5, 5 -> 5
    e = estimate_location(now, [two, three], properties=RAW_XY, scale="raw")
    assert (e.location, e.distance, e.shared) == (1, 5.0, 3)
    twin_a = loc(4, det(0, 103, 104), det(1, 200, 200))                     # 5, 0 -> 2.5
    twin_b = loc(2, det(0, 100, 100), det(2, 304, 303))                     # 0, 5 -> 2.5
    e = estimate_location(now, [twin_a, twin_b], properties=RAW_XY, scale="raw")
    assert (e.location, e.distance) == (2, 2.5)


def test_raw_and_log_disagree_when_a_near_landmark_dominates() -> None:
    # Object 0 is near (40000 px^2), object 1 far (200 px^2); cov_x = cov_y, cov_xy = 0.
    now = [det(0, 40000, 40000), det(1, 200, 200)]
    size_off_10pc = loc(0, det(0, 36000, 36000), det(1, 200, 200))
    far_off_4x = loc(1, det(0, 40000, 40000), det(1, 800, 800))
    raw = estimate_location(now, [size_off_10pc, far_off_4x], scale="raw")
    # raw: loc 0 = sqrt(2)*4000/2 = 2828.43; loc 1 = sqrt(2)*600/2 = 424.26
    assert raw.location == 1
    assert raw.distance == pytest.approx(math.sqrt(2) * 300)
    assert raw.ranking[1][1] == pytest.approx(math.sqrt(2) * 2000)
    log = estimate_location(now, [size_off_10pc, far_off_4x], scale="log")
    # log: loc 0 = sqrt(2)*ln(40000/36000)/2 = 0.0745; loc 1 = sqrt(2)*ln(4)/2 = 0.980
    assert log.location == 0
    assert log.distance == pytest.approx(math.sqrt(2) * math.log(40000 / 36000) / 2)
    assert log.ranking[1][1] == pytest.approx(math.sqrt(2) * math.log(4) / 2)


def test_property_vector_scales() -> None:
    d = det(0, 400.0, 100.0, cov_xy=-100.0, body_x=0.3, body_y=-0.1)
    np.testing.assert_allclose(property_vector(d, DEFAULT_PROPERTIES, "raw"), [400, 100, -100])
    np.testing.assert_allclose(property_vector(d, DEFAULT_PROPERTIES, "log"),
                               [math.log(400), math.log(100), -100 / 200])
    np.testing.assert_allclose(property_vector(d, ("body_x", "cov_y", "body_y"), "log"),
                               [0.3, math.log(100), -0.1])
    # A degenerate detection (zero spread) is clamped to 1 px^2, not -inf.
    np.testing.assert_allclose(property_vector(det(0, 0.0, 0.0), DEFAULT_PROPERTIES, "log"),
                               [0, 0, 0])
    with pytest.raises(ValueError, match="unknown properties"):
        property_vector(d, ("size",), "raw")
    with pytest.raises(ValueError, match="scale"):
        property_vector(d, DEFAULT_PROPERTIES, "sqrt")


def test_property_subsets_change_the_winner() -> None:
    # Same size at both locations; only the angle tells them apart (section 4.3.5.1 ablation).
    now = [det(0, 100, 100, body_x=0.5), det(1, 100, 100, body_x=-0.5)]
    a = loc(0, det(0, 100, 100, body_x=0.0), det(1, 100, 100, body_x=0.0))
    b = loc(1, det(0, 104, 103, body_x=0.5), det(1, 104, 103, body_x=-0.5))
    assert estimate_location(now, [a, b], properties=RAW_XY, scale="raw").location == 0
    angles = estimate_location(now, [a, b], properties=("body_x",), scale="raw")
    assert (angles.location, angles.distance) == (1, 0.0)
    # All five raw: a = sqrt(0.25) = 0.5 per object, b = 5 per object.
    five = estimate_location(now, [a, b], properties=("body_x", "body_y", "cov_x", "cov_y",
                                                      "cov_xy"), scale="raw")
    assert (five.location, five.distance) == (0, pytest.approx(0.5))


def test_not_enough_information() -> None:
    none = estimate_location([], LOCATIONS)
    assert none == Estimate(None, math.inf, False, 0, 4, "no detections")
    assert not none.ok
    unknown = estimate_location([det(42, 1, 1)], LOCATIONS)
    assert (unknown.location, unknown.reason, unknown.distance) == (None, "no shared objects",
                                                                    math.inf)
    # Only one object in common anywhere, but two required.
    few = estimate_location([det(2, 10, 10)], LOCATIONS)
    assert (few.location, few.reason) == (None, "too few shared objects")
    assert {r[0] for r in few.ranking} == {1, 2}
    assert estimate_location([det(2, 10, 10)], LOCATIONS, min_shared=1).location == 1


def test_bad_input() -> None:
    with pytest.raises(ValueError, match="one detection per object model"):
        estimate_location([det(0, 1, 1), det(0, 2, 2)], LOCATIONS)
    with pytest.raises(ValueError, match="min_shared"):
        estimate_location(NOW, LOCATIONS, min_shared=0)


def test_bearing_residual_is_heading_free_and_worked_by_hand() -> None:
    # Now: two objects at body_x 0.2 and -0.1 rad, equal covariances everywhere.
    now = [det(0, 100, 100, body_x=0.2), det(1, 100, 100, body_x=-0.1)]
    # A: stored bearings 0.1, -0.2: both differences are 0.1 (the robot only turned) -> 0.
    # B: stored 0.1, -0.3: differences 0.1, 0.2, mean 0.15 -> residuals -0.05, +0.05, times
    #    the weight 2 -> 0.1 each -> eq. 4.7 mean 0.1.
    a = loc(0, det(0, 100, 100, body_x=0.1), det(1, 100, 100, body_x=-0.2))
    b = loc(1, det(0, 100, 100, body_x=0.1), det(1, 100, 100, body_x=-0.3))
    e = estimate_location(now, [b, a], properties=("cov_x", "bearing"), bearing_weight=2.0)
    assert e.location == 0 and e.distance == pytest.approx(0.0, abs=1e-12)
    assert e.ranking[1] == (1, pytest.approx(0.1), 2)
    # Turning the robot (all bearings shifted, across the +-pi wrap too) changes nothing.
    turned = [det(0, 100, 100, body_x=0.2 + 3.0), det(1, 100, 100, body_x=-0.1 + 3.0)]
    again = estimate_location(turned, [b, a], properties=("cov_x", "bearing"),
                              bearing_weight=2.0)
    assert again.ranking[1][1] == pytest.approx(0.1)
    with pytest.raises(ValueError):
        property_vector(now[0], ("bearing",))
