"""End-to-end navigation on the shipped lounge: the shipped trees reach the target, a person
walking into the robot and the white shelf make ObstacleAvoid take over, and a kidnapped robot
re-localises. Seeded, so each run is the same every time."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from vtm_bt.experiments.navigation import Kidnapper
from vtm_bt.geometry import Pose, box_distance
from vtm_bt.jobs import run_tree, teach_map
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.world.loader import load_world
from vtm_bt.world.spec import WorldSpec

ROOT = Path(__file__).resolve().parent.parent
NAO_TREE = ROOT / "trees" / "nao_navigate.yaml"
PIONEER_TREE = ROOT / "trees" / "pioneer_navigate.yaml"


@pytest.fixture(scope="module")
def lounge() -> WorldSpec:
    return load_world(ROOT / "worlds" / "lounge.yaml")


@pytest.fixture(scope="module")
def lounge_nao(lounge: WorldSpec) -> TaughtMap:
    return teach_map(lounge, None, "nao", "orb", None, quiet=True)


def tick_records(trace: Path) -> list[dict]:
    """The trace's tick records (its header, line 1, left out)."""
    return [json.loads(line) for line in trace.read_text().splitlines()[1:]]


def avoiding_ticks(trace: Path) -> list[int]:
    """Ticks at which ObstacleAvoid was RUNNING."""
    records = tick_records(trace)
    return [r["tick"] for r in records if r["statuses"].get("Navigate/ObstacleAvoid") == "RUNNING"]


def test_nao_reaches_the_kitchen_from_the_start(lounge: WorldSpec, lounge_nao: TaughtMap) -> None:
    report = run_tree(NAO_TREE, lounge, lounge_nao, seed=1)
    assert report["reached"], report
    assert report["distance_to_target"] <= lounge.path().target.radius
    assert 18 <= report["steps"] <= 40  # the route is 6.1 m: 25 steps of 0.25 m


def test_pioneer_reaches_the_kitchen_from_the_start(lounge: WorldSpec) -> None:
    taught = teach_map(lounge, None, "pioneer", "orb", None, quiet=True)
    report = run_tree(PIONEER_TREE, lounge, taught, seed=1)
    assert report["reached"], report


def test_a_person_walking_into_the_robot_is_avoided(lounge: WorldSpec, lounge_nao: TaughtMap,
                                                    tmp_path: Path) -> None:
    # The person walks down the route toward the robot (head-on), slowly: they must meet.
    person = dataclasses.replace(
        next(o for o in lounge.obstacles if o.moving), center=np.array([3.2, 3.0]),
        velocity=np.array([-0.08, 0.0]))
    world = dataclasses.replace(
        lounge, obstacles=tuple(o for o in lounge.obstacles if not o.moving) + (person,))
    trace = tmp_path / "trace.jsonl"
    report = run_tree(NAO_TREE, world, lounge_nao, seed=2, trace_file=trace)
    assert avoiding_ticks(trace), "ObstacleAvoid never took over"
    assert report["reached"], report


def test_the_white_shelf_is_avoided(lounge: WorldSpec, lounge_nao: TaughtMap,
                                    tmp_path: Path) -> None:
    shelf = next(o for o in lounge.obstacles if o.kind == "box" and o.shade == 235)
    normal = shelf.angle + math.pi / 2  # the shelf's long side faces the route
    # Start 0.35 m from the shelf's face, facing it (the sonars react at 0.4 m).
    gap = 0.35 + shelf.size[1] / 2
    start = Pose(shelf.center[0] - gap * math.cos(normal),
                 shelf.center[1] - gap * math.sin(normal), normal)
    trace = tmp_path / "trace.jsonl"
    report = run_tree(NAO_TREE, lounge, lounge_nao, seed=3, start=start, trace_file=trace)
    assert avoiding_ticks(trace), "ObstacleAvoid never took over"
    poses = [record["true_pose"] for record in tick_records(trace)]
    closest = min(box_distance(np.array(p[:2]), shelf.center, shelf.size, shelf.angle)
                  for p in poses)
    assert closest > 0.16, f"the robot (radius 0.16 m) came within {closest:.2f} m"
    assert report["reached"], report


def test_a_kidnapped_robot_relocalises_and_arrives(lounge: WorldSpec,
                                                   lounge_nao: TaughtMap) -> None:
    kidnapper = Kidnapper(lounge, lounge.path(), after=6, radius=0.4, seed=4, margin=0.21)
    report = run_tree(NAO_TREE, lounge, lounge_nao, seed=4, on_tick=kidnapper)
    assert kidnapper.to is not None
    assert report["reached"], report
