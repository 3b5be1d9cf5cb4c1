"""The graph of a map of several paths, routes over it and the neighbourhood search, on a
hand-made map whose edges, routes and headings are worked out by hand.

Paths (spacing 0.3 m): ``main`` along y = 0 from x = 0 to 1.8 facing east (main0..main6);
``side`` north from (0.9, 0) to (0.9, 0.9) facing north (side0..side3); ``back`` along y = 0
from x = 1.8 to 0 facing west (back0..back6); ``wall`` a single location 0.3 m south of main3
that sees none of its objects (a location behind a wall). Stored models: main i {i, i + 1};
side0 {3, 4, 20} (shares 3 and 4 with main3; 20 seen faintly, with 10 matches, the others
with 30), side j {20 + j, 21 + j}; back k {40 + k,
41 + k}, back0 also {6, 7} (shares with main6), back6 also {0, 1} (shares with main0).
main i, back 6 - i and (for i = 3) side0 stand on the same spot: joined whatever they see.
"""

from __future__ import annotations

import math

import networkx as nx
import pytest

from vtm_bt.geometry import Pose
from vtm_bt.localisation.estimate import Estimate
from vtm_bt.localisation.regions import RegionSearch
from vtm_bt.localisation.route_plan import RoutePlanner, RouteStep
from vtm_bt.mapping.graph import GraphRules, build_graph, graph_summary, junctions, spacing
from vtm_bt.mapping.model import ALL_PATHS, Location, Place, TaughtMap
from vtm_bt.vision.detection import Detection
from vtm_bt.vision.model import FeatureConfig


def det(model: int, matches: int = 30) -> Detection:
    return Detection(model=model, matches=matches, centroid=(0.0, 0.0), body_x=0.0, body_y=0.0,
                     cov_x=1.0, cov_y=1.0, cov_xy=0.0, box=(0.0, 0.0, 1.0, 1.0))


def build() -> tuple[TaughtMap, dict[str, int]]:
    specs: list[tuple[str, float, float, float, set[int], str | None]] = []
    for i in range(7):
        specs.append((f"main{i}", 0.3 * i, 0.0, 0.0, {i, i + 1}, "hall"))
    for j in range(4):
        specs.append((f"side{j}", 0.9, 0.3 * j, math.pi / 2,
                      {3, 4, 20} if j == 0 else {20 + j, 21 + j}, "hall" if j < 2 else "room"))
    for k in range(7):
        extra = {6, 7} if k == 0 else {0, 1} if k == 6 else set()
        specs.append((f"back{k}", 1.8 - 0.3 * k, 0.0, math.pi, {40 + k, 41 + k} | extra,
                      "hall"))
    specs.append(("wall0", 0.9, -0.3, 0.0, {90, 91}, "other"))
    locations, names = [], {}
    for index, (name, x, y, view, models, room) in enumerate(specs):
        names[name] = index
        stored = {m: det(m, 10 if (name, m) == ("side0", 20) else 30) for m in models}
        locations.append(Location(index, Pose(x, y, view), False, stored,
                                  view=view, path=name.rstrip("0123456789"), room=room))
    places = {"top": Place("top", (0.9, 0.9), 0.1, (names["side3"],)),
              "end": Place("end", (1.8, 0.0), 0.1, (names["main6"],))}
    taught = TaughtMap("w", ALL_PATHS, "nao", FeatureConfig("orb", {}), (), tuple(locations),
                       places=places)
    return taught, names


TAUGHT, N = build()
GRAPH = build_graph(TAUGHT)


def edge(a: str, b: str) -> bool:
    return GRAPH.has_edge(N[a], N[b])


def test_spacing_is_the_median_gap_within_paths() -> None:
    assert spacing(TAUGHT) == pytest.approx(0.3)


def test_a_path_is_walked_forwards_only() -> None:
    assert edge("main0", "main1") and not edge("main1", "main0")
    assert not edge("main0", "main2")  # 0.6 m: beyond 1.5 spacings
    assert edge("side0", "side1") and not edge("side1", "side0")
    assert GRAPH.edges[N["main0"], N["main1"]]["weight"] == pytest.approx(0.3)


def test_junctions_join_close_locations_that_see_the_same_objects() -> None:
    assert edge("main3", "side0") and edge("side0", "main3")  # 0 m apart, share 3 and 4
    assert not edge("main3", "side1")  # 0.3 m apart, share nothing
    assert not edge("main3", "wall0") and not edge("wall0", "main3")  # behind a wall
    turn = GRAPH.edges[N["main3"], N["side0"]]
    assert turn["junction"] and turn["weight"] == pytest.approx(0.5 * math.pi / 2)
    assert GRAPH.edges[N["main6"], N["back0"]]["weight"] == pytest.approx(0.5 * math.pi)


def test_the_same_spot_taught_two_ways_is_a_junction_whatever_it_sees() -> None:
    assert edge("main2", "back4") and edge("back4", "main2")  # share nothing, 0 m apart
    assert edge("back3", "side0")
    assert not edge("main2", "back3")  # 0.3 m apart and nothing shared
    assert junctions(GRAPH) == {("back", "main"): 7, ("back", "side"): 1, ("main", "side"): 1}
    strict = build_graph(TAUGHT, GraphRules(same_spot=0.0))
    assert junctions(strict) == {("back", "main"): 2, ("main", "side"): 1}


def test_the_summary_counts_places_rooms_and_junctions() -> None:
    info = graph_summary(TAUGHT, GRAPH)
    assert info["paths"] == {"main": 7, "side": 4, "back": 7, "wall": 1}
    assert info["rooms"] == {"hall": 16, "other": 1, "room": 2}
    assert info["junctions"] == {"back <-> main": 7, "back <-> side": 1, "main <-> side": 1}
    assert info["places"]["top"]["reached_from"] == 18  # all but wall0
    assert info["places"]["end"]["reached_from"] == 15  # not from side1..3 nor wall0
    assert info["strongly_connected"] is False


def test_the_route_turns_at_the_junction_toward_the_goal() -> None:
    planner = RoutePlanner(GRAPH, TAUGHT.places["top"].locations)
    names = {v: k for k, v in N.items()}
    route = planner.route(N["main0"])
    assert [names[n] for n in route] == ["main0", "main1", "main2", "main3", "side0", "side1",
                                         "side2", "side3"]
    assert planner.heading(route) == pytest.approx(0.0)  # 0.6 m ahead: main2
    assert planner.heading(planner.route(N["main2"])) == pytest.approx(math.pi / 4)  # side1
    assert planner.heading(planner.route(N["main3"])) == pytest.approx(math.pi / 2)
    assert planner.heading(planner.route(N["side3"])) == pytest.approx(math.pi / 2)  # at goal
    assert planner.cost(N["main0"]) == pytest.approx(0.9 + 0.5 * math.pi / 2 + 0.9)


def test_on_its_own_path_the_route_steers_the_field_heading() -> None:
    # A field pulls a robot beside its path back onto it: its steering heading (pose.theta)
    # differs from the view heading. Give main0 and side1 such headings.
    pull = {N["main0"]: 0.2, N["side1"]: math.pi / 2 - 0.3}
    locations = tuple(Location(loc.index, Pose(loc.pose.x, loc.pose.y,
                                               pull.get(loc.index, loc.pose.theta)),
                               False, loc.detections, view=loc.view, path=loc.path,
                               room=loc.room) for loc in TAUGHT.locations)
    taught = TaughtMap("w", ALL_PATHS, "nao", FeatureConfig("orb", {}), (), locations,
                       places=TAUGHT.places)
    planner = RoutePlanner(build_graph(taught), taught.places["top"].locations)
    # main0 -> main2 (0.6 m) stays on main: main0's own field heading, not the polyline's 0
    assert planner.heading(planner.route(N["main0"])) == pytest.approx(0.2)
    assert planner.heading(planner.route(N["side1"])) == pytest.approx(math.pi / 2 - 0.3)
    # main2 -> main3 -> side0 leaves main within 0.6 m: toward the polyline point (side1)
    assert planner.heading(planner.route(N["main2"])) == pytest.approx(math.pi / 4)


def test_the_same_junction_heads_elsewhere_for_another_goal() -> None:
    planner = RoutePlanner(GRAPH, TAUGHT.places["end"].locations)
    assert planner.heading(planner.route(N["side0"])) == pytest.approx(0.0)  # back east
    assert planner.route(N["side2"]) is None and not planner.reaches(N["side2"])
    assert planner.step(N["side2"]) is None


def test_an_estimate_off_the_route_is_a_replan() -> None:
    planner = RoutePlanner(GRAPH, TAUGHT.places["top"].locations)
    first = planner.step(N["main0"])
    assert first is not None and first.replans == 0
    on = planner.step(N["main2"], first)  # on the route: no re-plan
    assert on.replans == 0
    near = planner.step(N["back2"], on)  # facing the other way, but 0.3 m from main3
    assert near.replans == 0
    off = planner.step(N["back1"], on)  # 0.6 m from main3, the nearest node on its route
    assert off.replans == 1 and off.route[-1] == N["side3"]
    names = {v: k for k, v in N.items()}
    assert [names[n] for n in off.route] == ["back1", "back2", "back3", "side0", "side1",
                                             "side2", "side3"]  # right turn at the junction
    again = planner.step(N["back3"], off)
    assert again.replans == 1


def test_a_planner_needs_a_goal_in_the_graph() -> None:
    with pytest.raises(ValueError, match="a goal of locations of the graph"):
        RoutePlanner(GRAPH, [])
    with pytest.raises(ValueError, match=r"\[999\]"):
        RoutePlanner(GRAPH, [999])


def at(index: int | None) -> Estimate:
    return Estimate(index, 0.1, False, 2, 19, "ok") if index is not None else \
        Estimate(None, math.inf, False, 0, 19, "no detections")


def test_the_search_covers_the_neighbourhood_of_the_last_estimate() -> None:
    search = RegionSearch(TAUGHT.locations, GRAPH, cell=1.0)
    everything = list(range(len(TAUGHT.locations)))
    assert search.candidates(None) == everything and search.candidates(at(None)) == everything
    # main0 lies in cell (hall, 0, 0) with main0..main3, side0, side1, back3..back6; edges
    # join it to (hall, 1, 0) (main4..main6, back0..back2) and (room, 0, 0) (side2, side3)
    near = search.candidates(at(N["main0"]))
    assert near == [i for i in everything if i != N["wall0"]]  # wall0: no edge to it
    assert search.candidates(at(N["side3"])) == sorted(N[n] for n in ["main0", "main1",
                                                                     "main2", "main3",
                                                                     "side0", "side1",
                                                                     "side2", "side3",
                                                                     "back3", "back4",
                                                                     "back5", "back6"])
    assert search.objects(near) == search.models[search.cell_of[N["main0"]]]
    # side0's faint view of model 20 (10 matches, fewer than the 20 asked for) is not
    # searched for after an estimate, nor counted by the coverage guard
    assert 20 not in search.objects(near) and 3 in search.objects(near)
    assert search.stored(N["side0"]) == 2
    every = RegionSearch(TAUGHT.locations, GRAPH, cell=1.0, strong=1)
    assert 20 in every.objects(near) and every.stored(N["side0"]) == 3
    with pytest.raises(ValueError, match="location 99"):
        search.candidates(at(99))


def test_a_map_of_one_path_has_a_lattice_without_junctions() -> None:
    one = TaughtMap("w", "main", "nao", FeatureConfig("orb", {}), (),
                    tuple(loc for loc in TAUGHT.locations if loc.path == "main"))
    graph = build_graph(one)
    assert junctions(graph) == {} and graph.number_of_edges() == 6
    assert nx.is_directed_acyclic_graph(graph)


def test_route_steps_record_where_they_start() -> None:
    step = RoutePlanner(GRAPH, TAUGHT.places["top"].locations).step(N["side1"])
    assert step == RouteStep(N["side1"], (N["side1"], N["side2"], N["side3"]), math.pi / 2,
                             pytest.approx(0.6), 0)
