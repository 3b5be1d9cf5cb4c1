"""Routes to a named place over the map's graph, and the heading each route asks for.

``RoutePlanner`` runs one multi-source Dijkstra (networkx) from the goal's locations over the
reversed graph, once per goal: every location then has its shortest route to the goal, so
re-planning after a wrong turn, an evasion or a kidnapping is looking the new location up.

Headings belong to the route, not to the location: where the route leaves L's path within
``lookahead`` metres (a junction, a doorway onto another path), the robot steers from location
L toward the point ``lookahead`` metres further along the route's polyline (through the
locations' positions): at a junction that is the other path's direction (a turn on the spot).
While the route stays on L's path it steers L's own field heading (``mapping.field``: toward
the point ``lookahead`` along the path's centre line), which pulls a robot beside the path
back onto it; a polyline through the locations of a side row of the field would run parallel
to the path and keep it beside (a doorway is narrower than the field). Radians, map frame.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from dataclasses import dataclass

import networkx as nx
import numpy as np


@dataclass(frozen=True)
class RouteStep:
    """Where a route goes on from one location estimate.

    Attributes:
        location: the estimated location (index) the route starts at.
        route: location indices from ``location`` to the goal (both included).
        heading: the steering heading at ``location``, radians in the map frame.
        to_go: the route's cost to the goal, metres (edge weights: length plus turns).
        replans: how many estimates so far fell off the route planned before them.
    """

    location: int
    route: tuple[int, ...]
    heading: float
    to_go: float
    replans: int = 0


class RoutePlanner:
    """Shortest routes from every location to one goal (a set of locations).

    Args:
        graph: the map's graph (``mapping.graph.build_graph``).
        goal: the goal place's location indices.
        lookahead: how far along the route the steering heading aims, metres.

    Raises:
        ValueError: an empty goal, or goal locations that are not in the graph.
    """

    def __init__(self, graph: nx.DiGraph, goal: Collection[int], lookahead: float = 0.6
                 ) -> None:
        goal = sorted(set(goal))
        missing = [g for g in goal if g not in graph]
        if not goal or missing:
            raise ValueError(f"a goal of locations of the graph, not {missing or 'none'}")
        self.graph = graph
        self.goal = frozenset(goal)
        self.lookahead = lookahead
        self._cost, self._paths = nx.multi_source_dijkstra(graph.reverse(copy=False), goal,
                                                           weight="weight")

    def reaches(self, location: int) -> bool:
        """Whether a route leads from ``location`` to the goal."""
        return location in self._cost

    def cost(self, location: int) -> float:
        """The route's cost from ``location``, metres (inf: no route)."""
        return self._cost.get(location, math.inf)

    def route(self, location: int) -> tuple[int, ...] | None:
        """Location indices from ``location`` to the goal, or None without a route."""
        path = self._paths.get(location)
        return tuple(reversed(path)) if path is not None else None

    def heading(self, route: tuple[int, ...]) -> float:
        """The steering heading (radians) at ``route[0]``: its path's field heading while the
        route stays on that path for ``lookahead`` metres (or to its end), else toward the
        point ``lookahead`` metres along the route (the last location's view heading when the
        rest of the route stays where it is: a turn on the spot is the last step)."""
        nodes = self.graph.nodes
        xy = [np.asarray(nodes[n]["xy"], float) for n in route]
        here, walked, point = xy[0], 0.0, xy[0]
        for i in range(1, len(route)):
            length = float(np.hypot(*(xy[i] - xy[i - 1])))
            if walked + length >= self.lookahead:
                point = xy[i - 1] + (xy[i] - xy[i - 1]) * ((self.lookahead - walked)
                                                             / max(length, 1e-12))
                ahead = route[:i + 1]
                break
            walked += length
            point = xy[i]
        else:
            ahead = route
        if all(nodes[n]["path"] == nodes[route[0]]["path"] for n in ahead):
            return float(nodes[route[0]]["steer"])
        offset = point - here
        if float(np.hypot(*offset)) < 1e-3:
            return float(nodes[route[-1]]["view"])
        return math.atan2(float(offset[1]), float(offset[0]))

    def step(self, location: int, previous: RouteStep | None = None,
             off_route: float = 0.5) -> RouteStep | None:
        """The route on from an estimate at ``location``; None without a route.

        A re-plan is counted when ``location`` is farther than ``off_route`` metres from every
        location still ahead on ``previous``'s route (a wrong turn, an evasion, a kidnapping).
        """
        route = self.route(location)
        if route is None:
            return None
        replans = previous.replans if previous is not None else 0
        if previous is not None and not self._near(location, previous.route, off_route):
            replans += 1
        return RouteStep(location, route, self.heading(route), self.cost(location), replans)

    def _near(self, location: int, route: tuple[int, ...], radius: float) -> bool:
        here = np.asarray(self.graph.nodes[location]["xy"], float)
        return any(float(np.hypot(*(np.asarray(self.graph.nodes[n]["xy"]) - here))) <= radius
                   for n in route)
