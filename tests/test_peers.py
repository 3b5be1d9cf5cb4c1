"""The peers of the thesis' method, by hand: most matches and the bag of visual words beside
eq. 4.7, Bearnav beside eq. 4.9 (``vtm_bt.localisation.estimate``, ``.bag_of_words``,
``.bearnav``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vtm_bt.geometry import Pose
from vtm_bt.localisation.bag_of_words import BagOfWords, BowIndex, BowVocabulary
from vtm_bt.localisation.bearnav import (
    bearnav_correction,
    bearnav_turn,
    horizontal_shifts,
    taught_view,
)
from vtm_bt.localisation.estimate import most_matches
from vtm_bt.mapping.model import Location
from vtm_bt.vision.detection import Detection
from vtm_bt.vision.features import make_backend
from vtm_bt.vision.model import ViewFeatures
from vtm_bt.world.synthetic_views import poster


def det(model: int, matches: int) -> Detection:
    return Detection(model, matches, (0.0, 0.0), 0.0, 0.0, 1.0, 1.0, 0.0, (0, 0, 1, 1))


def test_most_matches_sums_the_matches_of_stored_objects():
    locs = [Location(0, Pose(0, 0, 0), False, {1: det(1, 9), 2: det(2, 9)}),
            Location(1, Pose(1, 0, 0), False, {3: det(3, 9)}),
            Location(2, Pose(2, 0, 0), True, {2: det(2, 9), 3: det(3, 9)})]
    # now: model 2 with 5 matches, model 3 with 8 -> scores 5, 8, 13
    estimate = most_matches([det(2, 5), det(3, 8)], locs)
    assert (estimate.location, estimate.distance, estimate.shared) == (2, -13.0, 2)
    assert estimate.is_target and estimate.reason == "ok"
    assert [r[0] for r in estimate.ranking] == [2, 1, 0]
    # the pruned candidates only
    assert most_matches([det(2, 5), det(3, 8)], locs, candidates={0, 1}).location == 1
    # ties (5 = 5): more shared objects, then the lower index
    assert most_matches([det(1, 5), det(3, 5)], locs).location == 0
    assert most_matches([det(9, 5)], locs).reason == "no shared objects"
    assert most_matches([], locs).reason == "no detections"


def test_bow_tfidf_cosine_by_hand():
    counts = np.array([[2, 0, 1], [0, 3, 1]], float)
    index = BowIndex(counts)
    # smoothed idf ln((1 + 2) / (1 + n_w)) + 1: words 0, 1 (one place) ln 1.5 + 1; word 2 (both) 1
    a = math.log(1.5) + 1.0
    assert index.idf == pytest.approx([a, a, 1.0])
    # place 0: tf (2/3, 0, 1/3) -> (2a, 0, 1) / |.|; place 1: tf (0, 3/4, 1/4) -> (0, 3a, 1) / |.|
    p0 = np.array([2 * a, 0, 1]) / math.hypot(2 * a, 1)
    p1 = np.array([0, 3 * a, 1]) / math.hypot(3 * a, 1)
    assert index.vectors == pytest.approx(np.stack([p0, p1]))
    # query (1, 1, 5): tf-idf direction (a, a, 5)
    q = np.array([a, a, 5]) / math.sqrt(2 * a * a + 25)
    assert index.similarities(np.array([1, 1, 5])) == pytest.approx([p0 @ q, p1 @ q])
    assert index.best(np.array([0, 2, 0])) == 1
    # a word every place holds still weighs: place 0 holds it at a larger share
    assert index.best(np.array([0, 0, 4])) == 0
    assert index.best(np.array([0, 0, 0])) is None


def test_bow_vocabulary_finds_separated_clusters():
    rng = np.random.default_rng(0)
    centres = np.array([[0, 0], [10, 0], [0, 10]], np.float32)
    data = np.concatenate([c + rng.normal(0, 0.3, (50, 2)) for c in centres]).astype(np.float32)
    vocab = BowVocabulary.fit(data, 3, seed=1)
    assert sorted(vocab.counts(data).tolist()) == [50.0, 50.0, 50.0]
    words = vocab.words(centres)
    assert len(set(words.tolist())) == 3
    with pytest.raises(ValueError):
        BowVocabulary.fit(data[:2], 3)


def view(descriptors: np.ndarray, camera: str = "top", yaw: float = 0.0,
         points: np.ndarray | None = None) -> ViewFeatures:
    d = np.asarray(descriptors, np.float32)
    p = np.zeros((len(d), 2), np.float32) if points is None else np.asarray(points, np.float32)
    return ViewFeatures(camera, yaw, 0.0, p, d)


def test_bag_of_words_estimates_the_place_with_the_same_words():
    # three word clusters; place 0 sees words 0 and 1, place 1 words 1 and 2 (both taught views)
    rng = np.random.default_rng(2)
    centres = np.array([[0, 0], [10, 0], [0, 10]], np.float32)

    def near(word: int, n: int) -> np.ndarray:
        return (centres[word] + rng.normal(0, 0.2, (n, 2))).astype(np.float32)

    places = [Location(0, Pose(0, 0, 0), False, {4: det(4, 9)},
                       views=(view(near(0, 6)), view(near(1, 2), yaw=0.5))),
              Location(1, Pose(1, 0, 0), True, {4: det(4, 9), 5: det(5, 9)},
                       views=(view(near(1, 2)), view(near(2, 6), yaw=0.5)))]
    bow = BagOfWords(BowVocabulary(centres), places)
    assert bow.index.vectors.shape == (2, 3)
    query = [near(2, 5), near(1, 1)]
    estimate = bow.estimate(query, [det(5, 8), det(4, 8)])
    assert (estimate.location, estimate.is_target, estimate.shared) == (1, True, 2)
    # place 1 counts (0, 2, 6), query (0, 1, 5); idf (ln 1.5 + 1, 1, ln 1.5 + 1)
    c = math.log(1.5) + 1.0
    p1, q = np.array([0, 2 / 8, 6 * c / 8]), np.array([0, 1 / 6, 5 * c / 6])
    cosine = p1 @ q / np.linalg.norm(p1) / np.linalg.norm(q)
    assert estimate.distance == pytest.approx(1.0 - cosine)
    assert [r[0] for r in estimate.ranking] == [1, 0]
    assert bow.estimate([near(0, 4)]).location == 0
    assert bow.estimate([np.zeros((0, 2), np.float32)]).reason == "no words"
    with pytest.raises(ValueError, match=r"locations \[0\] have none"):
        BagOfWords(BowVocabulary(centres), [Location(0, Pose(0, 0, 0), False)])


def test_bearnav_turn_is_the_mode_shift_turned_into_an_angle():
    # 6 keypoints moved 40-44 px right, 2 outliers: the mode bin [40, 50) holds the mean 42
    shifts = np.array([40, 41, 42, 42, 43, 44, -200, 150], float)
    assert bearnav_turn(shifts, focal_px=721.6) == pytest.approx(-math.atan(42 / 721.6))
    assert bearnav_turn(np.array([1.0, 2.0]), 721.6) is None


def test_horizontal_shifts_of_a_shifted_image():
    image = poster(5, (640, 480))
    moved = np.full_like(image, 128)
    moved[:, 30:] = image[:, :-30]
    backend = make_backend("sift")
    shifts = horizontal_shifts(*backend.extract(moved), *backend.extract(image))
    assert len(shifts) > 20
    assert bearnav_turn(shifts, 700.0) == pytest.approx(-math.atan(30 / 700.0), abs=0.003)


def test_bearnav_correction_pairs_views_and_adds_the_steering_offset():
    backend = make_backend("orb")
    image = poster(5, (640, 480))
    moved = np.full_like(image, 128)
    moved[:, 30:] = image[:, :-30]
    taught_points, taught_desc = backend.extract(image)
    now_points, now_desc = backend.extract(moved)
    # taught facing 0.0, steering 0.2 rad: the turn is the image's plus 0.2
    location = Location(0, Pose(0, 0, 0.2), False, view=0.0, views=(
        ViewFeatures("top", 0.0, 0.0, taught_points, taught_desc),
        ViewFeatures("top", 0.5, 0.0, taught_points[:0], taught_desc[:0])))
    now = ViewFeatures("top", math.radians(0.5), 0.0, now_points, now_desc)
    assert taught_view(location, now) is location.views[0]
    assert taught_view(location, ViewFeatures("bottom", 0.0, 0.0, now_points, now_desc)) is None
    turn = bearnav_correction([now], location, 700.0)
    assert turn == pytest.approx(-math.atan(30 / 700.0) + 0.2, abs=0.003)
    # following a route that steers 0.5 rad there: the image's turn plus 0.5 - 0.0 (the view)
    routed = bearnav_correction([now], location, 700.0, steer=0.5)
    assert routed == pytest.approx(-math.atan(30 / 700.0) + 0.5, abs=0.003)
    # no view taught with that camera: no correction
    assert bearnav_correction([ViewFeatures("bottom", 0.0, 0.0, now_points, now_desc)],
                              location, 700.0) is None
