"""Hierarchical search over a map of places: rooms and cells narrow what each estimate compares.

The pruning of section 5.3.2 (``pruning.SearchSpace``: the L/4 locations nearest the last
estimate) grows with the map: at building scale L/4 is hundreds of locations and their models.
Here the locations are grouped once, at load, into *cells*: the locations of one room (the
world's ``rooms``; a map without rooms has one) within one square of ``cell`` metres. The
*neighbourhood* of a cell is the cell and every cell a graph edge joins it to (through a
doorway, along a corridor, at a junction). After an estimate at location L the candidates are
the locations of the neighbourhood of L's cell, and the models matched next are the models
stored there: a bounded piece of the building, whatever its size. With no usable estimate, or
when the coverage guard of ``pruning.PrunedChain`` breaks the chain, every location is compared.

Only the objects a location stores *strongly* (with at least ``strong`` verified matches when
it was taught) are searched for after an estimate: a location also stores faint views of far
training images (down a corridor: a third of what a Nao location stores has fewer than 20
matches), whose statistics are noisy and which cost a neighbourhood's index as much as strong
ones. ``objects`` and ``stored`` (the coverage guard's denominator) count the strong ones; a
full search still matches every model.

``RegionSearch`` is a ``pruning.LocationSearch`` like ``SearchSpace``, so ``PrunedChain`` drives
either. Pure numpy and networkx: no I/O.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence

import networkx as nx

from vtm_bt.localisation.pruning import LocationSearch
from vtm_bt.mapping.model import Location

CELL_M = 1.0
"""Side of a cell, metres: a neighbourhood (the cell and the cells graph edges join it to) then
spans about 3 m of corridor, or a piece of a room and what its door opens onto. A corridor
location stores what it sees down the corridor (100 models with the Nao on the shipped
building), so the models of a neighbourhood, hence the size and search time of its index, grow
with its locations: 3 m cells gave the Nao's neighbourhoods 300-1200 models, 1 m cells 200-700."""

STRONG_MATCHES = 20
"""Fewest matches (taught) for a stored object to be searched for after an estimate. On the
shipped building the neighbourhood a location lies in then holds 340 models on average instead
of 457 with the Nao (122-524), 237 instead of 317 with the Pioneer; a Nao location keeps 67 of
its 102 objects on average and at least 7."""

Cell = tuple[str, int, int]


class RegionSearch(LocationSearch):
    """Candidates and models per neighbourhood of cells (see the module docstring).

    Args:
        locations: the map's locations (their ``room``; None: one room for all).
        graph: the map's graph (``mapping.graph.build_graph``).
        cell: side of a cell, metres.
        strong: fewest taught matches of an object searched for after an estimate (1: all).
    """

    def __init__(self, locations: Sequence[Location], graph: nx.DiGraph,
                 cell: float = CELL_M, strong: int = STRONG_MATCHES) -> None:
        if cell <= 0.0:
            raise ValueError("cell must be > 0 metres")
        super().__init__(locations)
        self._strong: dict[int, frozenset[int]] = {
            loc.index: frozenset(m for m, d in loc.detections.items() if d.matches >= strong)
            for loc in locations}
        self.cell_of: dict[int, Cell] = {
            loc.index: (loc.room or "", math.floor(loc.pose.x / cell),
                        math.floor(loc.pose.y / cell)) for loc in locations}
        members: dict[Cell, set[int]] = {}
        for index, c in self.cell_of.items():
            members.setdefault(c, set()).add(index)
        touching: dict[Cell, set[Cell]] = {c: {c} for c in members}
        for a, b in graph.edges():
            touching[self.cell_of[a]].add(self.cell_of[b])
            touching[self.cell_of[b]].add(self.cell_of[a])
        self.neighbourhoods: dict[Cell, tuple[int, ...]] = {
            c: tuple(sorted(set().union(*(members[n] for n in near))))
            for c, near in touching.items()}
        self.models: dict[Cell, frozenset[int]] = {
            c: self.objects(near) for c, near in self.neighbourhoods.items()}

    def objects(self, candidates: Collection[int]) -> frozenset[int]:
        """Model ids stored strongly at the given locations: those searched for next."""
        return frozenset().union(*(self._strong[i] for i in candidates))

    def stored(self, index: int) -> int:
        """How many objects location ``index`` stores strongly."""
        return len(self._strong[index])

    def _around(self, index: int) -> list[int]:
        """The neighbourhood of the cell of location ``index``."""
        return list(self.neighbourhoods[self.cell_of[index]])
