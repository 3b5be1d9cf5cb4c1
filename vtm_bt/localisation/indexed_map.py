"""The taught map with its indexes: feature backend, one matcher index over every object model,
the search space of the pruned estimate and, on first use, the bag of visual words, the graph,
the matcher index of each neighbourhood and the route planner of each goal.

A map of one path prunes as section 5.3.2 (``pruning.SearchSpace``); a map of several paths
searches by neighbourhood (``regions.RegionSearch``) and matches each neighbourhood's models in
an index of their own, so that a frame costs what the neighbourhood holds, not the building.

Built once per map (building the matcher index and fitting the vocabulary are the expensive
parts) and handed to the leaves through ``BehaviourTree.setup(indexed_map=...)``. Nothing in
it changes while a tree runs, so one instance can serve run after run on the same map.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Collection
from dataclasses import dataclass, field
from functools import cached_property

import networkx as nx
import numpy as np

from vtm_bt.localisation.bag_of_words import BagOfWords
from vtm_bt.localisation.pruning import LocationSearch, SearchSpace
from vtm_bt.localisation.regions import RegionSearch
from vtm_bt.localisation.route_plan import RoutePlanner
from vtm_bt.mapping.graph import build_graph
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.vision.features import FeatureBackend, backend_from_config
from vtm_bt.vision.model_bank import ModelBank

KEPT_BANKS = 2
"""Neighbourhood indexes kept at once: the one in use and the last one (a robot at a cell's edge
goes back and forth). Each holds FLANN's copy of its models' descriptors and its hash tables,
about 0.16 MB a model (100-155 MB for 580-970 models; with the 3 m cells of before, a Pioneer
run on the shipped building peaked at 2.0 GB keeping every one, 1.5 GB keeping 6)."""


@dataclass
class IndexedMap:
    """What the visual leaves share: the map, the backend that built it, one index over it."""

    taught: TaughtMap
    backend: FeatureBackend
    bank: ModelBank
    search: LocationSearch
    _bag_of_words: BagOfWords | None = field(default=None, repr=False)
    _graph: nx.DiGraph | None = field(default=None, repr=False)
    _banks: OrderedDict[frozenset[int], ModelBank] = field(default_factory=OrderedDict,
                                                           repr=False)
    _planners: dict[str, RoutePlanner] = field(default_factory=dict, repr=False)

    @property
    def graph(self) -> nx.DiGraph:
        """The map's topological graph (``mapping.graph``), built on first use."""
        if self._graph is None:
            self._graph = build_graph(self.taught)
        return self._graph

    def bank_for(self, subset: Collection[int] | None, background: bool = False) -> ModelBank:
        """The matcher index to search for ``subset`` of the models: a neighbourhood's own
        when ``subset`` is one or lies within one (the smallest), else the map's. The
        ``KEPT_BANKS`` neighbourhoods used last keep theirs; another one's is built again
        (the same index: its RNG is seeded), in a background thread with ``background``
        (``ModelBank.ready`` says when it is built; a search waits for it)."""
        if not isinstance(self.search, RegionSearch) or subset is None:
            return self.bank
        key = frozenset(subset)
        if key not in self._neighbourhood_models:
            holding = [m for m in self._neighbourhood_models if key <= m]
            if not holding:
                return self.bank
            key = min(holding, key=lambda m: (len(m), sorted(m)))
        if key in self._banks:
            self._banks.move_to_end(key)
            return self._banks[key]
        while len(self._banks) >= KEPT_BANKS:  # before building: never one bank too many
            self._banks.popitem(last=False)
        self._banks[key] = ModelBank([self.taught.models[m] for m in sorted(key)],
                                     binary=self.backend.binary, background=background)
        return self._banks[key]

    @cached_property
    def _neighbourhood_models(self) -> frozenset[frozenset[int]]:
        """The model sets of the neighbourhoods (the search never changes: computed once)."""
        assert isinstance(self.search, RegionSearch)
        return frozenset(self.search.models.values())

    def planner(self, goal: str) -> RoutePlanner:
        """The routes to the named place (one Dijkstra per goal, kept).

        Raises:
            KeyError: the map has no such place (the message names those it has).
        """
        if goal not in self._planners:
            self._planners[goal] = RoutePlanner(self.graph, self.taught.place(goal).locations)
        return self._planners[goal]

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
        """Index every object model of ``taught`` once. The merged index builds in the
        background (seconds at building scale, while a run loads its world and camera); the
        first search over every model waits for it."""
        backend = backend_from_config(taught.features)
        bank = ModelBank(taught.models, binary=backend.binary, background=True)
        if len(taught.paths) == 1:
            return cls(taught=taught, backend=backend, bank=bank,
                       search=SearchSpace(taught.locations))
        graph = build_graph(taught)
        return cls(taught=taught, backend=backend, bank=bank,
                   search=RegionSearch(taught.locations, graph), _graph=graph)
