"""The taught map with its indexes: feature backend, one matcher index over every object model,
the search space of the pruned estimate and, on first use, the bag of visual words.

Built once per map (building the matcher index and fitting the vocabulary are the expensive
parts) and handed to the leaves through ``BehaviourTree.setup(indexed_map=...)``. Nothing in
it changes while a tree runs, so one instance can serve run after run on the same map.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vtm_bt.localisation.bag_of_words import BagOfWords
from vtm_bt.localisation.pruning import SearchSpace
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.vision.features import FeatureBackend, backend_from_config
from vtm_bt.vision.model_bank import ModelBank


@dataclass
class IndexedMap:
    """What the visual leaves share: the map, the backend that built it, one index over it."""

    taught: TaughtMap
    backend: FeatureBackend
    bank: ModelBank
    search: SearchSpace
    _bag_of_words: BagOfWords | None = field(default=None, repr=False)

    def bag_of_words(self) -> BagOfWords:
        """The bag-of-words baseline over this map (k-means fitted on first use: seconds).

        Raises:
            ValueError: the map keeps no taught views (version 2 or older).
        """
        if self._bag_of_words is None:
            self._bag_of_words = BagOfWords.fit(
                np.concatenate([m.descriptors for m in self.taught.models]),
                self.taught.locations)
        return self._bag_of_words

    @classmethod
    def from_map(cls, taught: TaughtMap) -> IndexedMap:
        """Index every object model of ``taught`` once."""
        backend = backend_from_config(taught.features)
        bank = ModelBank(taught.models, binary=backend.binary)
        return cls(taught=taught, backend=backend, bank=bank,
                   search=SearchSpace(taught.locations))
