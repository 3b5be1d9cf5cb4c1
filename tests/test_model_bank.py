"""Model bank: one index over all models, per-model ratio test, votes, RANSAC verification."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vtm_bt.errors import VtmError
from vtm_bt.geometry import Pose
from vtm_bt.vision.detector import build_models
from vtm_bt.vision.features import make_backend
from vtm_bt.vision.model import ObjectModel
from vtm_bt.vision.model_bank import ModelBank, _joined
from vtm_bt.world.synthetic_views import poster, random_quad, view

TARGET = 3


def _training(count: int = 20) -> list[tuple[np.ndarray, Pose, float]]:
    return [(view(poster(seed), random_quad(100 + seed)), Pose(0.0, 0.0, 0.0), 0.0)
            for seed in range(count)]


def _query() -> np.ndarray:
    """A new, smaller and more distorted view of model 3's poster."""
    return view(poster(TARGET), random_quad(999, scale=0.5, jitter=0.1))


@pytest.fixture(scope="module", params=["sift", "orb"])
def setup(request):
    backend = make_backend(request.param)
    models = build_models(_training(), backend)
    points, descriptors = backend.extract(_query())
    return backend, models, points, descriptors


def test_a_view_of_model_3_detects_model_3_only(setup):
    backend, models, points, descriptors = setup
    bank = ModelBank(models, backend.binary)
    found = bank.match(descriptors, points)
    assert [m.model for m in found] == [TARGET]
    match = found[0]
    assert match.inliers >= 7 and match.inliers == len(match.query_points)
    assert match.votes == pytest.approx(match.inliers / len(models[TARGET].keypoints))
    # Inliers map through one homography: query points lie on the poster's quad in the frame.
    quad = random_quad(999, scale=0.5, jitter=0.1)
    assert np.all(match.query_points.min(axis=0) >= quad.min(axis=0) - 3)
    assert np.all(match.query_points.max(axis=0) <= quad.max(axis=0) + 3)


def test_brute_force_hamming_finds_the_same_model():
    backend = make_backend("orb")
    models = build_models(_training(), backend)
    points, descriptors = backend.extract(_query())
    found = ModelBank(models, True, binary_index="bf").match(descriptors, points)
    assert [m.model for m in found] == [TARGET]


def test_subset_matching_uses_the_same_index(setup):
    backend, models, points, descriptors = setup
    bank = ModelBank(models, backend.binary)
    index = bank.index
    assert [m.model for m in bank.match(descriptors, points, subset={1, TARGET, 7})] == [TARGET]
    assert bank.match(descriptors, points, subset=[0, 1, 2, 4, 5]) == []
    assert bank.match(descriptors, points, subset=set()) == []
    assert bank.index is index and bank.builds == 1


def test_min_matches_threshold_is_respected(setup):
    backend, models, points, descriptors = setup
    bank = ModelBank(models, backend.binary)
    inliers = bank.match(descriptors, points)[0].inliers
    assert [m.model for m in bank.match(descriptors, points, min_matches=inliers)] == [TARGET]
    assert bank.match(descriptors, points, min_matches=inliers + 1) == []


def test_unverified_matches_keep_every_ratio_test_match(setup):
    backend, models, points, descriptors = setup
    bank = ModelBank(models, backend.binary)
    verified = bank.match(descriptors, points)[0]
    found = bank.match(descriptors, points, verify=False)
    raw = next(m for m in found if m.model == TARGET)
    assert found[0].model == TARGET  # most votes
    assert raw.inliers == len(raw.query_points) >= verified.inliers
    assert all(m.inliers >= 7 for m in found)


def test_overlapping_training_images_are_all_detected(setup):
    # Model 20 is a second view of model 3's poster: the two nearest neighbours of a matching
    # descriptor are then the same point in two models, which a plain 2-NN ratio test rejects.
    backend, models, points, descriptors = setup
    overlap = build_models([(view(poster(TARGET), random_quad(555)), Pose(0, 0, 0), 0.0)],
                           backend)[0]
    bank = ModelBank([*models, ObjectModel(20, overlap.keypoints, overlap.descriptors,
                                           overlap.image_size, overlap.pose)], backend.binary)
    found = {m.model: m.inliers for m in bank.match(descriptors, points)}
    assert set(found) == {TARGET, 20}
    assert min(found.values()) >= 30


def test_no_descriptors_no_matches(setup):
    backend, models, _, descriptors = setup
    bank = ModelBank(models, backend.binary)
    assert bank.match(descriptors[:0], np.zeros((0, 2), np.float32)) == []
    assert ModelBank([], backend.binary).match(descriptors, np.zeros((len(descriptors), 2))) == []
    assert len(bank) == 20 and len(ModelBank([], backend.binary)) == 0


def test_descriptors_of_another_backend_are_an_error(setup):
    backend, models, points, descriptors = setup
    bank = ModelBank(models, backend.binary)
    other = descriptors[:, :16].copy()
    with pytest.raises(VtmError, match="feature backend"):
        bank.match(other, points)


def test_models_must_fit_the_bank_kind(setup):
    backend, models, _, _ = setup
    with pytest.raises(VtmError, match="descriptors"):
        ModelBank(models, not backend.binary)
    with pytest.raises(VtmError, match="distinct"):
        ModelBank([models[0], models[0]], backend.binary)


def test_models_sliced_from_one_array_are_indexed_without_a_copy_and_match_the_same(setup):
    """A loaded map's models are slices of one descriptor array: the bank hands FLANN that
    memory (FLANN copies it anyway) instead of a concatenated copy of its own, and finds the
    same matches as from models that own their descriptors."""
    backend, models, points, descriptors = setup
    whole = np.concatenate([m.descriptors for m in models])
    starts = np.cumsum([0] + [len(m.descriptors) for m in models])
    sliced = [dataclasses.replace(m, descriptors=whole[a:b])
              for m, a, b in zip(models, starts[:-1], starts[1:], strict=True)]
    parts = [m.descriptors for m in sliced if len(m.descriptors)]
    joined = _joined(parts)
    assert np.shares_memory(joined, whole)
    np.testing.assert_array_equal(joined, whole[starts[0]:starts[-1]])
    reordered = parts[1:] + parts[:1]
    copied = _joined(reordered)
    assert not np.shares_memory(copied, whole)
    np.testing.assert_array_equal(copied, np.concatenate(reordered))
    found = ModelBank(sliced, backend.binary).match(descriptors, points)
    expected = ModelBank(models, backend.binary).match(descriptors, points)
    assert [(m.model, m.inliers) for m in found] == [(m.model, m.inliers) for m in expected]
    assert [m.model for m in found] == [TARGET]


def test_an_index_built_in_the_background_finds_the_same_matches(setup):
    backend, models, points, descriptors = setup
    now = ModelBank(models, backend.binary)
    later = ModelBank(models, backend.binary, background=True)
    found = later.match(descriptors, points)  # waits for the build
    assert later.builds == 1 and later.index is later.index
    assert [(m.model, m.inliers, m.votes) for m in found] == [
        (m.model, m.inliers, m.votes) for m in now.match(descriptors, points)]
    np.testing.assert_array_equal(later._search(descriptors)[0], now._search(descriptors)[0])
