"""The topological graph of a map: locations are nodes, the ways between them directed edges.

A map of several paths (``teach --all-paths``) is one graph (networkx ``DiGraph``, node = the
location's index):

- **Along a path**: location a -> b of the same path when they are at most ``neighbour``
  metres apart and b is not behind a (the offset b - a has no negative component along a's
  view heading): the rows of a path's field become a lattice walked forwards.
- **Junctions**: a <-> b (both directions) of two different paths when they are at most
  ``join`` metres apart and store at least ``join_shared`` of the same object models: close in
  the map frame and seeing the same things, so that no wall stands between them - or when
  they are at most ``same_spot`` metres apart, whatever they see: the same spot taught facing
  two ways (a corridor taught in both directions, seen by a robot whose cameras look only
  ahead); no wall fits between them, since locations keep the robot's radius + 5 cm from
  walls. The robot turns on the spot there, from one path's heading to the other's.

The radii default to 1.5 (``same_spot``: 0.5) times the map's own spacing (the median distance
from a location to the nearest one of its path), so a graph forms on maps of any field
spacing. The weight of
an edge is its length plus ``turn_cost`` metres per radian between the two view headings
(a U-turn costs about 1.6 m): routes do not zigzag between parallel paths taught in opposite
directions.

Named places (``TaughtMap.places``) are sets of nodes; rooms are node attributes. Pure numpy
and networkx: no I/O.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import networkx as nx
import numpy as np

from vtm_bt.geometry import wrap_angle
from vtm_bt.mapping.model import TaughtMap

NEIGHBOUR_SPACINGS = 1.5
"""Default ``neighbour`` and ``join`` radii, in multiples of the map's location spacing."""
SAME_SPOT_SPACINGS = 0.5
"""Default ``same_spot`` radius, in multiples of the map's location spacing."""


@dataclass(frozen=True)
class GraphRules:
    """How locations are joined (metres; None: ``NEIGHBOUR_SPACINGS`` x the map's spacing)."""

    neighbour: float | None = None
    join: float | None = None
    join_shared: int = 2
    same_spot: float | None = None  # 0: never join on distance alone
    turn_cost: float = 0.5  # metres per radian of view-heading change


def spacing(taught: TaughtMap) -> float:
    """The median distance (metres) from each location to the nearest one of its own path."""
    gaps = []
    for path in taught.paths:
        xy = _positions([loc for loc in taught.locations if (loc.path or taught.path) == path])
        if len(xy) > 1:
            d = _distances(xy, xy)
            np.fill_diagonal(d, np.inf)
            gaps.append(d.min(axis=1))
    return float(np.median(np.concatenate(gaps))) if gaps else 0.0


def build_graph(taught: TaughtMap, rules: GraphRules = GraphRules()) -> nx.DiGraph:
    """The graph of ``taught`` (see the module docstring).

    Node attributes: ``xy`` (x, y) metres, ``view`` and ``steer`` (the view heading and the
    path field's steering heading) radians, ``path``, ``room``. Edge
    attributes: ``weight`` (metres), ``length`` (metres), ``junction`` (True between paths).
    """
    locations = taught.locations
    step = spacing(taught)
    neighbour = rules.neighbour if rules.neighbour is not None else NEIGHBOUR_SPACINGS * step
    join = rules.join if rules.join is not None else NEIGHBOUR_SPACINGS * step
    same_spot = rules.same_spot if rules.same_spot is not None else SAME_SPOT_SPACINGS * step
    graph = nx.DiGraph()
    for loc in locations:
        graph.add_node(loc.index, xy=(loc.pose.x, loc.pose.y), view=loc.view_heading,
                       steer=loc.pose.theta, path=loc.path or taught.path, room=loc.room)
    if len(locations) < 2:
        return graph
    xy = _positions(locations)
    d = _distances(xy, xy)
    views = np.array([loc.view_heading for loc in locations])
    paths = np.array([loc.path or taught.path for loc in locations])
    same = paths[:, None] == paths[None, :]
    offset = xy[None, :, :] - xy[:, None, :]  # [a, b] = b - a
    ahead = offset[..., 0] * np.cos(views)[:, None] + offset[..., 1] * np.sin(views)[:, None]
    along = same & (d <= neighbour + 1e-9) & (ahead >= -1e-9)
    np.fill_diagonal(along, False)
    for a, b in zip(*np.nonzero(along), strict=True):
        _add(graph, locations, int(a), int(b), float(d[a, b]), rules.turn_cost, False)
    stored = [set(loc.detections) for loc in locations]
    for a, b in zip(*np.nonzero(~same & (d <= join + 1e-9)), strict=True):
        if a < b and ((same_spot > 0.0 and d[a, b] <= same_spot + 1e-9)
                      or len(stored[a] & stored[b]) >= rules.join_shared):
            for u, v in ((a, b), (b, a)):
                _add(graph, locations, int(u), int(v), float(d[a, b]), rules.turn_cost, True)
    return graph


def _add(graph: nx.DiGraph, locations: tuple, a: int, b: int, length: float,
         turn_cost: float, junction: bool) -> None:
    turn = abs(wrap_angle(locations[b].view_heading - locations[a].view_heading))
    graph.add_edge(locations[a].index, locations[b].index, length=length,
                   weight=length + turn_cost * turn, junction=junction)


def _positions(locations: list | tuple) -> np.ndarray:
    return np.array([[loc.pose.x, loc.pose.y] for loc in locations], float).reshape(-1, 2)


def _distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])


def junctions(graph: nx.DiGraph) -> dict[tuple[str, str], int]:
    """Junction edges between each pair of paths (a -> b and b -> a counted once), by the
    pair of path names in alphabetical order."""
    pairs: Counter[tuple[str, str]] = Counter()
    for a, b, junction in graph.edges(data="junction"):
        if junction and a < b:
            pa, pb = sorted((graph.nodes[a]["path"], graph.nodes[b]["path"]))
            pairs[(pa, pb)] += 1
    return dict(sorted(pairs.items()))


def graph_summary(taught: TaughtMap, graph: nx.DiGraph) -> dict:
    """The graph of a map as plain JSON-ready values (for ``vtm-bt map info``)."""
    rooms = Counter(graph.nodes[n]["room"] for n in graph)
    reach = {name: len(set(place.locations).union(*(nx.ancestors(graph, n)
                                                    for n in place.locations)))
             for name, place in taught.places.items()}
    return {
        "paths": {p: sum(1 for n in graph if graph.nodes[n]["path"] == p) for p in taught.paths},
        "places": {name: {"center": list(p.center), "radius": p.radius,
                          "locations": len(p.locations), "reached_from": reach[name]}
                   for name, p in taught.places.items()},
        "rooms": {str(k): v for k, v in sorted(rooms.items(), key=lambda kv: str(kv[0]))},
        "junctions": {f"{a} <-> {b}": n for (a, b), n in junctions(graph).items()},
        "nodes": graph.number_of_nodes(),
        "edges": graph.number_of_edges(),
        "strongly_connected": bool(graph.number_of_nodes())
        and nx.is_strongly_connected(graph),
        "spacing_m": round(spacing(taught), 3),
    }
