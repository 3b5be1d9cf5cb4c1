"""Bag of visual words: the place-recognition peer of eq. 4.7 (issue 5, item 5).

A k-means vocabulary over the map's object-model descriptors; one tf-idf word histogram per
stored location, from the keypoints of the images taught there (``Location.views``); the
estimate is the location whose histogram has the largest cosine similarity with the current
look-around's. Both sides count the same keypoints: the ``VIEW_KEYPOINTS`` strongest of each
image (the map keeps no more; counting all of the current ones skewed the word shares toward
weak keypoints, and the places whose views had fewer keypoints than that won). Plain numpy and
OpenCV on arrays.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from vtm_bt.localisation.estimate import Estimate
from vtm_bt.mapping.model import Location, require_views
from vtm_bt.vision.detection import Detection
from vtm_bt.vision.model import VIEW_KEYPOINTS

WORDS = 200
"""Vocabulary size: 200 words over 9 to 90 places (experiment 2 and the navigation worlds)."""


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


def view_words(vocabulary: BowVocabulary, descriptors: Sequence[np.ndarray],
               keep: int = VIEW_KEYPOINTS) -> np.ndarray:
    """Word counts, (k,) float, of the ``keep`` first (strongest) descriptors of each image."""
    rows = [d[:keep] for d in descriptors if len(d)]
    if not rows:
        return np.zeros(vocabulary.size)
    return vocabulary.counts(np.concatenate(rows))


class BagOfWords:
    """The vocabulary and the places of a path: everything the bag-of-words estimate needs.

    Args:
        vocabulary: the visual words.
        locations: the stored locations, each with its taught views.

    Raises:
        ValueError: a location without taught views (a map of version 2 or older).
    """

    def __init__(self, vocabulary: BowVocabulary, locations: Sequence[Location]) -> None:
        if not locations:
            raise ValueError("the bag of words needs at least one location")
        require_views(locations, "the bag of words")
        self.vocabulary = vocabulary
        self.locations = tuple(locations)
        self.index = BowIndex(np.stack([self.counts([v.descriptors for v in loc.views])
                                        for loc in self.locations]))

    @classmethod
    def fit(cls, model_descriptors: np.ndarray, locations: Sequence[Location],
            words: int = WORDS, seed: int = 0) -> BagOfWords:
        """Fit the vocabulary on the models' descriptors, then index the locations."""
        return cls(BowVocabulary.fit(model_descriptors, words, seed), locations)

    def counts(self, descriptors: Sequence[np.ndarray]) -> np.ndarray:
        """Word counts of several images' descriptors, strongest first (``view_words``)."""
        return view_words(self.vocabulary, descriptors)

    def estimate(self, descriptors: Sequence[np.ndarray],
                 detections: Sequence[Detection] = ()) -> Estimate:
        """The location whose words are most like those of the current images.

        Args:
            descriptors: the descriptors of every current image, strongest first.
            detections: the current detections, only to fill ``Estimate.shared``.

        Returns:
            An estimate with ``distance`` = 1 - cosine similarity; no location ("no words")
            when nothing is similar.
        """
        return self.estimate_counts(self.counts(descriptors), detections)

    def estimate_counts(self, counts: np.ndarray,
                        detections: Sequence[Detection] = ()) -> Estimate:
        """``estimate`` from the current images' word counts, (k,)."""
        similarity = self.index.similarities(counts)
        order = np.argsort(-similarity, kind="stable")
        best = int(order[0])
        if similarity[best] <= 0.0:
            return Estimate(None, float("inf"), False, 0, len(self.locations), "no words")
        seen = {d.model for d in detections}
        shared = [len(seen & loc.detections.keys()) for loc in self.locations]
        ranking = tuple((self.locations[i].index, float(1.0 - similarity[i]), shared[i])
                        for i in order)
        winner = self.locations[best]
        return Estimate(winner.index, float(1.0 - similarity[best]), winner.is_target,
                        shared[best], len(self.locations), "ok", ranking)
