"""Going to a named place, end to end: a small room with a path each way, taught into one map
(``teach --all-paths``), its graph in ``map info``, FollowRoute tick by tick, ``run --goal``
from the far end (a U-turn at a junction) and the errors around it."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import SMALL_WORLD_YAML
from py_trees.common import Status

from vtm_bt import keys
from vtm_bt.cli import main
from vtm_bt.debugger import Debugger
from vtm_bt.errors import InputError
from vtm_bt.experiments.goals import goal_places, graph_starts
from vtm_bt.experiments.navigation import junction_pose
from vtm_bt.geometry import Pose, wrap_angle
from vtm_bt.jobs import run_tree, teach_map
from vtm_bt.localisation.indexed_map import KEPT_BANKS, IndexedMap
from vtm_bt.localisation.regions import RegionSearch
from vtm_bt.mapping.graph import build_graph
from vtm_bt.mapping.mapfile import load_map
from vtm_bt.mapping.model import ALL_PATHS
from vtm_bt.replay import read_trace, summary
from vtm_bt.world.free_space import free_space
from vtm_bt.world.loader import load_world

TWO_WAYS = SMALL_WORLD_YAML + """\
  back:
    route: [[2.8, 1.5], [0.8, 1.5]]
    field: {spacing: 0.4, width: 0.4, lookahead: 0.5}
    target: {center: [0.8, 1.5], radius: 0.52}
rooms:
  west_half: [[0, 0], [2, 0], [2, 3], [0, 3]]
  east_half: [[2, 0], [4, 0], [4, 3], [2, 3]]
places:
  window: {center: [1.6, 1.5], radius: 0.3}
"""
TREE = Path(__file__).resolve().parents[1] / "trees" / "go_to.yaml"


@pytest.fixture(scope="module")
def two_ways(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The world file and its map of both paths, taught with the Nao and ORB (about 15 s)."""
    folder = tmp_path_factory.mktemp("two_ways")
    world = folder / "two_ways.yaml"
    world.write_text(TWO_WAYS, encoding="utf-8")
    teach_map(world, None, "nao", "orb", folder / "both.vtm", quiet=True, all_paths=True)
    return world, folder / "both.vtm"


def test_teaching_all_paths_makes_one_map_of_places(two_ways, capsys) -> None:
    world, map_file = two_ways
    taught = load_map(map_file)
    assert taught.path == ALL_PATHS and taught.paths == ("straight", "back")
    assert sorted(taught.places) == ["back", "straight", "window"]
    window = taught.place("window")
    assert window.locations and all(abs(taught.locations[i].pose.x - 1.6) <= 0.3
                                    for i in window.locations)
    assert {loc.room for loc in taught.locations} == {"west_half", "east_half"}
    # one set of models for both paths: locations of either path store models of the other's
    # images
    first_back = next(loc.index for loc in taught.locations if loc.path == "back")
    models_of = {p: {m for loc in taught.locations if loc.path == p for m in loc.detections}
                 for p in taught.paths}
    assert any(m >= first_back for m in models_of["straight"]) or \
        models_of["straight"] & models_of["back"]
    assert main(["map", "info", str(map_file), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    graph = info["graph"]
    assert graph["paths"] == {"straight": 19, "back": 19}
    assert graph["junctions"]["back <-> straight"] > 0
    # all but a location or two at the field's rim, which share fewer than two objects with
    # the other path's locations nearby and have nothing ahead on their own
    assert all(p["reached_from"] >= 36 for p in graph["places"].values())
    assert graph["spacing_m"] == pytest.approx(0.4)


def test_follow_route_heads_back_along_the_other_path(two_ways, harness) -> None:
    world, map_file = two_ways
    tree = {"embodiment": "nao", "blackboard": {keys.GOAL: "back"},
            "root": {"sequence": {"name": "Step", "memory": True, "children": [
                {"LookAround": {}}, {"Detect": {}}, {"EstimateLocation": {"prune": True}},
                {"FollowRoute": {}}]}}}
    h = harness(tree, world, taught=load_map(map_file), start=Pose(2.6, 1.5, 0.0))
    ticks = h.tick_until(lambda t: t.status("Step") != Status.RUNNING, max_ticks=400)
    assert h.status("Step") == Status.SUCCESS and h.status("Step/FollowRoute") == \
        Status.SUCCESS, f"after {ticks} ticks"
    route = h.blackboard(keys.ROUTE)
    taught = load_map(map_file)
    assert route.location == h.blackboard(keys.ESTIMATE).location
    assert route.route[-1] in taught.place("back").locations
    assert abs(math.cos(route.heading)) > 0.7 and math.cos(route.heading) < 0  # west
    assert route.replans == 0


def test_run_goal_turns_round_and_stops_at_the_goal(two_ways, tmp_path, capsys) -> None:
    world, map_file = two_ways
    report = tmp_path / "r.json"
    trace = tmp_path / "run.jsonl"
    code = main(["run", str(TREE), "--world", str(world), "--map", str(map_file), "--goal",
                 "back", "--start", "2.6,1.5,0", "--report", str(report), "--trace", str(trace)])
    out = capsys.readouterr().out
    assert code == 0, out
    assert out.startswith("REACHED back: ")
    assert json.loads(trace.read_text().splitlines()[0])["goal"] == "back"  # the header
    assert ", goal back, " in summary(read_trace(trace))
    result = json.loads(report.read_text())
    assert result["reached"] and result["goal"] == "back"
    assert result["distance_to_target"] <= 0.52
    final = Pose(*result["final_pose"][:2], 0.0)
    assert final.x < 1.4  # at the west end, not at the straight path's target


def test_a_map_of_places_needs_a_known_goal(two_ways, tmp_path, capsys) -> None:
    world, map_file = two_ways
    with pytest.raises(InputError, match=r"--goal: a place to go to: this map holds 2 "
                                         r"paths; its places are back, straight, window"):
        run_tree(TREE, world, map_file)
    with pytest.raises(InputError, match=r"--goal: the map has no place 'kitchen'; it has "
                                         r"\['back', 'straight', 'window'\]"):
        run_tree(TREE, world, map_file, goal="kitchen")
    code = main(["teach", str(world), "--path", "back", "--all-paths", "-o",
                 str(tmp_path / "x.vtm")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "either --path or --all-paths" in err
    assert not (tmp_path / "x.vtm").exists()


def test_random_goals_start_near_locations_and_go_elsewhere(two_ways) -> None:
    world_file, map_file = two_ways
    world, taught = load_world(world_file), load_map(map_file)
    goals = goal_places(world, taught)
    assert goals == ["window"]  # the world's places: only one, so every path's is not used
    with pytest.raises(InputError, match="at least two places to go between"):
        graph_starts(world, taught, goals, 5, 0, 0.21)
    everything = sorted(taught.places)
    pairs = graph_starts(world, taught, everything, 30, 3, 0.21)
    assert pairs == graph_starts(world, taught, everything, 30, 3, 0.21)  # seeded
    # each run's pair from its own seed: chunks of an experiment compose exactly
    assert graph_starts(world, taught, everything, 10, 13, 0.21) == pairs[10:20]
    assert graph_starts(world, taught, everything, 10, 14, 0.21) != pairs[10:20]
    assert len({goal for _, goal in pairs}) == 3
    free = free_space(world, 0.21)
    for start, goal in pairs:
        place = taught.place(goal)
        nearest = min(taught.locations, key=lambda loc: start.distance_to(loc.pose))
        assert start.distance_to(nearest.pose) <= 0.15 + 1e-9 and free(start.x, start.y)
        assert math.hypot(start.x - place.center[0], start.y - place.center[1]) >= 1.5


def test_a_wrong_turn_puts_the_robot_at_a_junction(two_ways) -> None:
    world_file, map_file = two_ways
    world, taught = load_world(world_file), load_map(map_file)
    graph = build_graph(taught)
    rng = np.random.default_rng(0)
    goal = set(taught.place("back").locations)
    junctions = {a for a, _, j in graph.edges(data="junction") if j} - goal
    for _ in range(10):
        pose = junction_pose(world, taught, graph, "back", rng, 0.21)
        assert any(pose.distance_to(taught.locations[j].pose) <= 0.15 + 1e-9
                   and abs(wrap_angle(pose.theta - taught.locations[j].view_heading))
                   <= math.radians(20) + 1e-9 for j in junctions)


def test_each_neighbourhood_is_matched_in_an_index_of_its_own(two_ways) -> None:
    _, map_file = two_ways
    indexed = IndexedMap.from_map(load_map(map_file))
    assert isinstance(indexed.search, RegionSearch)
    search = RegionSearch(indexed.taught.locations, indexed.graph, cell=0.5)  # more of them
    indexed = dataclasses.replace(indexed, search=search)
    assert indexed.bank_for(None) is indexed.bank
    everything = frozenset(range(len(indexed.taught.models) + 1))  # one more than there are
    assert indexed.bank_for(everything) is indexed.bank  # in no neighbourhood
    neighbourhoods = sorted(set(search.models.values()), key=sorted)
    inner = next(iter(neighbourhoods[0]))  # a part of one: the smallest holding it
    smallest = min((m for m in neighbourhoods if inner in m), key=len)
    assert len(indexed.bank_for({inner})) == len(smallest)
    indexed._banks.clear()
    assert len(neighbourhoods) >= 3
    first = indexed.bank_for(neighbourhoods[0])
    assert len(first) == len(neighbourhoods[0]) and indexed.bank_for(neighbourhoods[0]) is first
    for models in neighbourhoods[1:3]:
        indexed.bank_for(models)
    assert len(indexed._banks) == KEPT_BANKS == 2  # the first was dropped ...
    again = indexed.bank_for(neighbourhoods[0])
    assert again is not first and len(again) == len(first)  # ... and is built again
    indexed._banks.clear()
    behind = indexed.bank_for(neighbourhoods[1], background=True)  # as Detect on a robot
    assert indexed.bank_for(neighbourhoods[1]) is behind  # kept while it builds
    assert behind.index is not None and behind.ready and behind.builds == 1


def test_debug_goes_to_the_place_too(two_ways) -> None:
    world, map_file = two_ways
    with pytest.raises(InputError, match="--goal: a place to go to"):
        Debugger.from_files(TREE, world, map_file)
    debugger = Debugger.from_files(TREE, world, map_file, goal="window")
    try:
        assert debugger.source.session.blackboard(keys.GOAL) == "window"
        assert debugger.source.session.header["goal"] == "window"
    finally:
        debugger.source.session.close()
