"""Every object model in one matcher index, with per-model ratio test, votes and verification.

The thesis matched each frame against each model's own K-NN matcher in turn (section 4.3.2);
that costs one search per model. Here all models' descriptors sit in one index (FLANN
randomised kd-trees for float descriptors; FLANN LSH, key size 20, or brute-force Hamming for
binary ones), and one k-nearest-neighbour search per frame serves every model.

Ratio test, per model (chosen to reproduce the thesis' per-model matchers on a merged index):
the two nearest neighbours in a merged index are often the same physical point seen in two
overlapping training images, so a plain 2-NN ratio test would throw good matches away. For each
query descriptor and each model among its k nearest neighbours, the model's nearest neighbour
passes when its distance is below ``ratio`` times the distance of that same model's second
nearest neighbour. When the model has no second neighbour among the k, the k-th (last returned)
neighbour's distance stands in for it: the model's true second neighbour is at least that far,
so the test is the per-model 2-NN test or stricter. A model's test never looks at other models'
neighbours, so matching against a subset of models just drops the others' results: no rebuild.

Votes are the surviving matches of a model divided by its keypoint count (big models do not win
by size). A model with at least ``min_matches`` matches (distinct pixel pairs) is verified
geometrically: a RANSAC homography from model to frame keypoints (OpenCV's USAC_DEFAULT, a
locally optimised RANSAC, at most 500 iterations; plain cv2.RANSAC took 4-9 ms per model here
against 0.1-0.8 ms for the same inliers), which must map the model image to a convex, unmirrored
quadrilateral in front of the camera; its inliers, again at least ``min_matches``, are the
match. ``verify=False`` is the thesis' unverified variant: every ratio-test match counts, so
unrelated models with ``min_matches`` chance matches are detected too.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass

import cv2
import numpy as np

from vtm_bt.errors import VtmError
from vtm_bt.vision.model import ObjectModel

RANSAC_MAX_ITERS = 500
"""RANSAC iteration cap (OpenCV's default of 2000 costs up to 5x more per look-around)."""

LSH_PARAMS = {"table_number": 8, "key_size": 20, "multi_probe_level": 0}
"""FLANN LSH for binary descriptors. Measured on 431 ORB models (215k descriptors, 500 query
descriptors, k=8): multi-probe level 1 searched in about 80 ms, level 0 with 8 tables in 12 ms
keeping about 75 % of the exact (brute-force) RANSAC inliers; key size 12 makes buckets huge."""

_FLANN_KDTREE = 1
_FLANN_LSH = 6


@dataclass(frozen=True)
class ModelMatch:
    """The matches of one object model in one frame.

    Attributes:
        model: the object model's id.
        query_points: (K, 2) float32 matched keypoints in the frame, pixels (the RANSAC
            inliers when verified).
        model_points: (K, 2) float32 corresponding keypoints in the model's image, pixels.
        votes: K divided by the model's keypoint count.
        inliers: K after verification; equal to the ratio-test match count when unverified.
    """

    model: int
    query_points: np.ndarray
    model_points: np.ndarray
    votes: float
    inliers: int


_BUILDER = ThreadPoolExecutor(max_workers=1, thread_name_prefix="model-bank")
"""Builds the indexes of banks made with ``background=True``, one at a time."""

RNG_SEED = 12345
"""Seed of OpenCV's global RNG before index building and matching, for reproducible runs."""


class ModelBank:
    """All object models in one nearest-neighbour index.

    Args:
        models: the object models; their ids must be distinct.
        binary: True for binary descriptors (Hamming), False for float ones (L2).
        ratio: Lowe's ratio for the per-model ratio test (see the module docstring).
        k: neighbours searched per query descriptor; models further than the k-th neighbour
            get no match from that descriptor.
        checks: FLANN search effort (leaves visited); more is slower and more exact.
        binary_index: "lsh" (FLANN LSH, key size 20) or "bf" (exact brute-force Hamming).
        ransac_px: RANSAC reprojection threshold, pixels.
        background: build the index in a background thread (OpenCV releases the interpreter
            while it builds) and return at once; the first search waits for it. The same
            index: its RNG is seeded in that thread.

    Attributes:
        builds: how many times an index was built (once, at construction).
    """

    def __init__(self, models: Sequence[ObjectModel], binary: bool, ratio: float = 0.8,
                 k: int = 8, checks: int = 32, binary_index: str = "lsh",
                 ransac_px: float = 5.0, background: bool = False) -> None:
        if not 0.0 < ratio <= 1.0:
            raise ValueError(f"ratio must be in (0, 1], got {ratio}")
        if k < 2:
            raise ValueError(f"k must be at least 2, got {k}")
        if binary_index not in ("lsh", "bf"):
            raise ValueError(f"binary_index must be 'lsh' or 'bf', got {binary_index!r}")
        ids = [m.id for m in models]
        if len(set(ids)) != len(ids):
            raise VtmError("object model ids must be distinct")
        self.binary = binary
        self.ratio = ratio
        self.k = k
        self.checks = checks
        self.binary_index = binary_index
        self.ransac_px = ransac_px
        self.builds = 0
        self._models = {m.id: m for m in models}
        self._dtype = np.uint8 if binary else np.float32
        usable = [m for m in models if len(m.descriptors)]
        self._width = self._check_descriptors(usable)
        parts = [np.ascontiguousarray(m.descriptors, self._dtype) for m in usable]
        # Row r of the index is row r - offsets[p] of model usable[p], p = _positions(r): no
        # per-row label or keypoint arrays (24 bytes a descriptor, 20 MB on a building).
        self._usable = usable
        self._offsets = np.cumsum([0] + [len(p) for p in parts])
        self._ids = np.array([m.id for m in usable], np.int64)
        self._index: object = None
        self._pending: Future | None = None
        if usable and background:
            self._pending = _BUILDER.submit(self._build, parts)
        elif usable:
            self._index = self._build(parts)

    def __len__(self) -> int:
        """Number of object models in the bank."""
        return len(self._models)

    @property
    def ready(self) -> bool:
        """Whether the index is built (or its background build has ended): a search then
        does not wait."""
        return self._pending is None or self._pending.done()

    @property
    def index(self) -> object:
        """The nearest-neighbour index (None: no model has descriptors); waits for a
        background build to finish, and raises what it raised."""
        if self._pending is not None:
            self._index = self._pending.result()
            self._pending = None
        return self._index

    def _check_descriptors(self, models: Sequence[ObjectModel]) -> int:
        widths = {m.descriptors.shape[1] for m in models}
        kinds = {m.descriptors.dtype == np.uint8 for m in models}
        if len(widths) > 1:
            raise VtmError(f"object models mix descriptor lengths {sorted(widths)}")
        if kinds and kinds != {self.binary}:
            expected = "binary (uint8)" if self.binary else "float"
            raise VtmError(f"object models do not hold {expected} descriptors")
        return widths.pop() if widths else 0

    def _build(self, parts: list[np.ndarray]) -> object:
        """The index over the descriptors of ``parts`` (one array per model). FLANN and the
        matcher keep copies of their own, so the bank keeps none."""
        self.builds += 1
        cv2.setRNGSeed(RNG_SEED)  # FLANN's randomised trees and LSH tables: reproducible
        if self.binary and self.binary_index == "bf":
            # One train matrix per model keeps each under BFMatcher's 2^18-row limit.
            matcher = cv2.BFMatcher(cv2.NORM_HAMMING)
            matcher.add(parts)
            return matcher
        params = ({"algorithm": _FLANN_LSH, **LSH_PARAMS} if self.binary
                  else {"algorithm": _FLANN_KDTREE, "trees": 4})
        return cv2.flann_Index(_joined(parts), params)

    def _search(self, descriptors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Q, k) global row indices (-1: none) and distances (L2 or Hamming; inf: none)."""
        k = min(self.k, int(self._offsets[-1]))
        if isinstance(self.index, cv2.BFMatcher):
            rows = np.full((len(descriptors), k), -1, np.int64)
            dists = np.full((len(descriptors), k), np.inf)
            offsets = self._offsets
            for q, neighbours in enumerate(self.index.knnMatch(descriptors, k=k)):
                for j, m in enumerate(neighbours):
                    rows[q, j] = offsets[m.imgIdx] + m.trainIdx
                    dists[q, j] = m.distance
            return rows, dists
        rows, dists = self.index.knnSearch(descriptors, k, params={"checks": self.checks})
        rows = rows.astype(np.int64).reshape(len(descriptors), k)
        dists = dists.astype(np.float64).reshape(len(descriptors), k)
        invalid = (rows < 0) | (rows >= self._offsets[-1])
        rows[invalid] = -1
        dists[invalid] = np.inf
        if not self.binary:
            dists = np.sqrt(dists)  # flann_Index returns squared L2 distances
        return rows, dists

    def _positions(self, rows: np.ndarray) -> np.ndarray:
        """The bank position (index into the usable models) of each global row (>= 0)."""
        return np.searchsorted(self._offsets, rows, side="right") - 1

    def _ratio_matches(self, descriptors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Query and global row index of every (query, model) nearest neighbour that passes
        the per-model ratio test."""
        rows, dists = self._search(descriptors)
        labels = np.where(rows >= 0, self._ids[self._positions(np.maximum(rows, 0))], -1)
        k = rows.shape[1]
        same = labels[:, :, None] == labels[:, None, :]
        before = np.tri(k, k, -1, dtype=bool)  # before[j, i]: i comes before j
        earlier = (same & before[None]).sum(axis=2)  # same-model neighbours ahead of j
        first = (earlier == 0) & (rows >= 0)
        second = (earlier == 1) & (rows >= 0)
        # For each first occurrence, the distance of the same model's second occurrence, or
        # else of the last valid neighbour in the row.
        last = np.take_along_axis(dists, ((rows >= 0).sum(axis=1) - 1)[:, None], axis=1)
        second_dist = np.where(same & second[:, None, :], dists[:, None, :], np.inf).min(axis=2)
        bound = np.where(np.isfinite(second_dist), second_dist, last)
        passed = first & (dists < self.ratio * bound)
        queries, slots = np.nonzero(passed)
        return queries, rows[queries, slots]

    def match(self, descriptors: np.ndarray, keypoints: np.ndarray,
              subset: Collection[int] | None = None, min_matches: int = 7,
              verify: bool = True) -> list[ModelMatch]:
        """The object models found among one frame's features.

        Args:
            descriptors: (Q, D) descriptors of the frame, of the bank's kind and length.
            keypoints: (Q, 2) their pixel coordinates in the frame.
            subset: model ids to consider (the pruned search space); None for all.
            min_matches: fewest matches (and RANSAC inliers, when verifying) for a detection.
            verify: check each model's matches with a RANSAC homography and keep the inliers.

        Returns:
            One ModelMatch per detected model, most votes first.

        Raises:
            VtmError: when the descriptors do not fit the bank (another feature backend).
        """
        cv2.setRNGSeed(RNG_SEED)  # RANSAC sampling: the same frame gives the same detections
        if min_matches < 1:
            raise ValueError(f"min_matches must be at least 1, got {min_matches}")
        if self.index is None or len(descriptors) == 0:
            return []
        if descriptors.dtype != self._dtype or descriptors.shape[1] != self._width:
            raise VtmError(f"frame descriptors ({descriptors.shape[1]} x {descriptors.dtype}) "
                           f"do not fit the models ({self._width} x {np.dtype(self._dtype)}); "
                           "use the feature backend the map was taught with")
        queries, rows = self._ratio_matches(np.ascontiguousarray(descriptors))
        positions = self._positions(rows)
        labels = self._ids[positions]
        if subset is not None:
            keep = np.isin(labels, np.fromiter(subset, np.int64))
            queries, rows, positions, labels = (queries[keep], rows[keep], positions[keep],
                                                labels[keep])
        order = np.argsort(labels, kind="stable")
        models, starts, counts = np.unique(labels[order], return_index=True, return_counts=True)
        found = []
        for model, start, count in zip(models, starts, counts, strict=True):
            if count < min_matches:
                continue
            picked = order[start:start + count]
            at = int(positions[picked[0]])
            train = self._usable[at].keypoints[rows[picked] - self._offsets[at]]
            result = self._verified(int(model), keypoints[queries[picked]],
                                    train.astype(np.float32), min_matches, verify)
            if result is not None:
                found.append(result)
        found.sort(key=lambda m: (-m.votes, m.model))
        return found

    def _verified(self, model: int, query: np.ndarray, train: np.ndarray, min_matches: int,
                  verify: bool) -> ModelMatch | None:
        # SIFT keeps one keypoint per dominant orientation, so the same pixel pair can match
        # twice: count it once.
        pairs = np.unique(np.hstack([query, train]).astype(np.float32), axis=0)
        query, train = pairs[:, :2], pairs[:, 2:]
        if len(query) < min_matches:
            return None
        if verify:
            if len(query) < 4:
                return None
            homography, mask = cv2.findHomography(train, query, cv2.USAC_DEFAULT, self.ransac_px,
                                                  maxIters=RANSAC_MAX_ITERS)
            if homography is None or not _plausible(homography, self._models[model].image_size):
                return None
            inlier = mask.ravel().astype(bool)
            if inlier.sum() < min_matches:
                return None
            query, train = query[inlier], train[inlier]
        size = len(self._models[model].descriptors)
        return ModelMatch(model, query, train, len(query) / size, len(query))


def _joined(parts: list[np.ndarray]) -> np.ndarray:
    """The rows of ``parts`` (non-empty, C-contiguous, one dtype and width) as one array: a
    view when they follow one another in the memory of one array (the models of a loaded map
    are slices of one), else a copy."""
    base = parts[0].base
    address = [p.__array_interface__["data"][0] for p in parts]
    if not (isinstance(base, np.ndarray) and base.flags.c_contiguous
            and all(p.base is base for p in parts)
            and all(a + p.nbytes == b for a, p, b in zip(address[:-1], parts, address[1:],
                                                         strict=False))):
        return np.concatenate(parts)
    start = address[0] - base.__array_interface__["data"][0]
    stop = start + sum(p.nbytes for p in parts)
    return base.reshape(-1).view(np.uint8)[start:stop].view(parts[0].dtype).reshape(
        -1, *parts[0].shape[1:])


def _plausible(homography: np.ndarray, image_size: tuple[int, int]) -> bool:
    """Whether a model-to-frame homography could be a camera view of the (planar) model: its
    image corners land in front of the camera as a convex, unmirrored quadrilateral. Random
    matches tend to fit folded or collapsed homographies."""
    width, height = image_size
    corners = np.array([[0, 0, 1], [width, 0, 1], [width, height, 1], [0, height, 1]], float)
    mapped = corners @ homography.T
    if np.any(mapped[:, 2] <= 0):
        return False
    quad = mapped[:, :2] / mapped[:, 2:]
    edges = np.roll(quad, -1, axis=0) - quad
    following = np.roll(edges, -1, axis=0)
    turns = edges[:, 0] * following[:, 1] - edges[:, 1] * following[:, 0]  # z of edge cross
    return bool(np.all(turns > 0))
