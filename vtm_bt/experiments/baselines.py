"""The thesis' peers, measured on the same routes and seeds (issue 5, item 5).

Location estimation, beside eq. 4.7:

- ``most_matches``: the stored location whose objects got the most matches now (the sum of
  the current matches of the objects it stores);
- a bag of visual words: a k-means vocabulary over the map's descriptors, one tf-idf word
  histogram per stored location (from the views taken there while teaching), and the location
  whose histogram has the largest cosine similarity with the current look-around's.

Heading correction, beside eq. 4.9: a Bearnav-style correction, the mode of the histogram of the
horizontal pixel shifts of keypoints matched between the current and the taught view (same
camera, same head angles), turned into an angle with the focal length:
``turn = -atan(shift / f)`` (a scene shifted right means the robot turned left: turn right).

Plain numpy and OpenCV on arrays; no simulator, no files.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from vtm_bt.mapping.model import Location
from vtm_bt.vision.detection import Detection


def most_matches(detections: Sequence[Detection], locations: Sequence[Location]) -> int | None:
    """Index of the location whose stored objects got the most current matches.

    Ties go to the lower location index; None when no location stores a detected object.
    """
    now = {d.model: d.matches for d in detections}
    best, best_score = None, 0
    for loc in sorted(locations, key=lambda loc: loc.index):
        score = sum(now.get(m, 0) for m in loc.detections)
        if score > best_score:
            best, best_score = loc.index, score
    return best


def _as_float(descriptors: np.ndarray) -> np.ndarray:
    """Float rows for k-means: binary descriptors (uint8) become their bits, 0 or 1."""
    if descriptors.dtype == np.uint8:
        return np.unpackbits(descriptors, axis=1).astype(np.float32)
    return np.ascontiguousarray(descriptors, np.float32)


class BowVocabulary:
    """Visual words: k-means centres over descriptors (float L2, binary as bits).

    Args:
        centres: (k, D') float32 word centres in the ``_as_float`` space.
    """

    def __init__(self, centres: np.ndarray) -> None:
        self.centres = np.ascontiguousarray(centres, np.float32)
        self._norms = (self.centres ** 2).sum(axis=1)

    @property
    def size(self) -> int:
        return len(self.centres)

    @classmethod
    def fit(cls, descriptors: np.ndarray, words: int, seed: int = 0,
            sample: int = 20_000) -> BowVocabulary:
        """k-means (k-means++ seeding, seeded) over at most ``sample`` random descriptors.

        Raises:
            ValueError: fewer descriptors than words.
        """
        data = _as_float(descriptors)
        if len(data) < words:
            raise ValueError(f"{len(data)} descriptors cannot make {words} words")
        rng = np.random.default_rng(seed)
        if len(data) > sample:
            data = data[rng.choice(len(data), sample, replace=False)]
        cv2.setRNGSeed(seed)
        criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 20, 1e-3)
        _, _, centres = cv2.kmeans(data, words, None, criteria, 1, cv2.KMEANS_PP_CENTERS)
        return cls(centres)

    def words(self, descriptors: np.ndarray) -> np.ndarray:
        """The nearest word of each descriptor, (N,) int."""
        if len(descriptors) == 0:
            return np.zeros(0, dtype=int)
        data = _as_float(descriptors)
        d2 = (data ** 2).sum(axis=1)[:, None] + self._norms[None, :] - 2.0 * data @ self.centres.T
        return np.argmin(d2, axis=1)

    def counts(self, descriptors: np.ndarray) -> np.ndarray:
        """Word counts of a set of descriptors, (k,) float."""
        return np.bincount(self.words(descriptors), minlength=self.size).astype(float)


class BowIndex:
    """tf-idf word histograms of stored places, queried by cosine similarity.

    tf = count / total words of the place; idf_w = ln((1 + N) / (1 + n_w)) + 1 with n_w the
    number of places holding word w (the smoothed idf of scikit-learn). The plain ln(N / n_w)
    gives a word every place holds no weight at all: with 9 places and 200 words nearly every
    word is everywhere, which left ORB's vectors almost empty (0.22 at n = 0) and SIFT's empty
    (no estimate at all).

    Args:
        counts: (N, k) word counts, one row per stored place.
    """

    def __init__(self, counts: np.ndarray) -> None:
        counts = np.asarray(counts, dtype=float)
        if counts.ndim != 2 or len(counts) == 0:
            raise ValueError("need a (places, words) count matrix with at least one place")
        held = (counts > 0).sum(axis=0)
        self.idf = np.log((1.0 + len(counts)) / (1.0 + held)) + 1.0
        self.vectors = np.stack([self.tfidf(row) for row in counts])

    def tfidf(self, counts: np.ndarray) -> np.ndarray:
        """Unit-length tf-idf vector of word counts (all zeros when nothing weighs)."""
        counts = np.asarray(counts, dtype=float)
        total = counts.sum()
        v = (counts / total if total > 0 else counts) * self.idf
        norm = float(np.linalg.norm(v))
        return v / norm if norm > 0 else v

    def similarities(self, counts: np.ndarray) -> np.ndarray:
        """Cosine similarity of the query counts with every place, (N,)."""
        return self.vectors @ self.tfidf(counts)

    def best(self, counts: np.ndarray) -> int | None:
        """Row of the most similar place (lowest row on ties); None when nothing is similar."""
        s = self.similarities(counts)
        return int(np.argmax(s)) if float(np.max(s)) > 0.0 else None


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
