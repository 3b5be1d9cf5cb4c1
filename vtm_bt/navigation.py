"""The taught map made ready for navigation: feature backend, model bank, search space.

Built once per run (building the matcher index is the expensive part) and handed to the leaves
through ``BehaviourTree.setup(navigation=...)``.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

from vtm_bt.localisation.bag_of_words import BagOfWords
from vtm_bt.localisation.pruning import SearchSpace
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.vision.features import FeatureBackend, backend_from_config
from vtm_bt.vision.model_bank import ModelBank

_BAGS: dict[bytes, BagOfWords] = {}
"""Bags of words already fitted in this process, by map content (k-means takes seconds; an
experiment's worker runs many runs on one map)."""


def _content_key(taught: TaughtMap) -> bytes:
    digest = hashlib.blake2b(digest_size=16)
    for model in taught.models:
        digest.update(np.ascontiguousarray(model.descriptors).data)
    for loc in taught.locations:
        for view in loc.views:
            digest.update(np.ascontiguousarray(view.descriptors).data)
    return digest.digest()


@dataclass
class Navigation:
    """What the visual leaves share: the map, the backend that built it, one index over it."""

    taught: TaughtMap
    backend: FeatureBackend
    bank: ModelBank
    search: SearchSpace
    _bag_of_words: BagOfWords | None = field(default=None, repr=False)

    def bag_of_words(self) -> BagOfWords:
        """The bag-of-words baseline over this map (fitted on first use, once per process and
        map content).

        Raises:
            ValueError: the map keeps no taught views (version 2 or older).
        """
        if self._bag_of_words is None:
            key = _content_key(self.taught)
            if key not in _BAGS:
                if len(_BAGS) >= 4:
                    _BAGS.pop(next(iter(_BAGS)))
                _BAGS[key] = BagOfWords.fit(
                    np.concatenate([m.descriptors for m in self.taught.models]),
                    self.taught.locations)
            self._bag_of_words = _BAGS[key]
        return self._bag_of_words

    @classmethod
    def from_map(cls, taught: TaughtMap) -> Navigation:
        """Index every object model of ``taught`` once."""
        backend = backend_from_config(taught.features)
        bank = ModelBank(taught.models, binary=backend.binary)
        return cls(taught=taught, backend=backend, bank=bank,
                   search=SearchSpace(taught.locations))
