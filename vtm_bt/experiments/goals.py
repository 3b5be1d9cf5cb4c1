"""Experiment 3 on a map of places: from anywhere on the graph to a random other place.

``navigation --goals random``: every path of the world is taught into one map (``teach
--all-paths``, cached); run r starts near a random location of the map (uniform over the
locations, within 0.15 m of it, facing its view heading within +-20 degrees, clear of anything
solid by the robot's radius + 5 cm) and goes to a random place (the world's ``places``, or
every place of the map when the world names none) that does not hold that location and lies
at least 1.5 m away. With ``kidnap_after`` = k the robot is teleported once, after k steps, to a
random junction facing down one of its paths: a wrong turn, from which it must re-plan.

The result has the shape of ``navigation.navigation``'s (its table and figure serve), with the
goal and the re-plans of every run, and the graph's counts in the summary.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import networkx as nx
import numpy as np

from vtm_bt import shipped
from vtm_bt.embodiment.profiles import embodiment
from vtm_bt.errors import InputError
from vtm_bt.experiments.common import START_JITTER, cached_map, resolve_world
from vtm_bt.experiments.navigation import (
    ALPHA,
    RunJob,
    field_density,
    min_matches,
    navigation_run,
    recording_file,
    run_detail,
    summarise,
)
from vtm_bt.experiments.parallel import Pool, run_jobs
from vtm_bt.experiments.payload import Payload, pack
from vtm_bt.experiments.studies import STUDIES, occlude, study_curve
from vtm_bt.geometry import Pose, wrap_angle
from vtm_bt.mapping.graph import build_graph, junctions, spacing
from vtm_bt.mapping.mapfile import load_map
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.report import route_length
from vtm_bt.world.free_space import free_space
from vtm_bt.world.loader import load_world
from vtm_bt.world.spec import WorldSpec

GOAL_TREE = "go_to"
MIN_GOAL_DISTANCE_M = 1.5
START_RADIUS_M = 0.15
PAIR_STREAM = 17
"""Entropy mixed into a run's seed for its start/goal pair, so that the pair's random stream
is not the simulator's (which takes the same seed)."""


def goal_places(world: WorldSpec, taught: TaughtMap) -> list[str]:
    """The places runs may go to: the world's ``places`` (else all of the map's), each holding
    at least one location, sorted by name."""
    names = sorted(world.places) if world.places else sorted(taught.places)
    return [n for n in names if n in taught.places and taught.places[n].locations]


def graph_starts(world: WorldSpec, taught: TaughtMap, goals: list[str], count: int,
                 seed: int, margin: float, tries: int = 100_000) -> list[tuple[Pose, str]]:
    """(start pose, goal place) of ``count`` runs (see the module docstring); run r (from 0)
    draws its pair from its own seed ``seed + r``, so that ``count`` = 20 with ``seed`` = 20
    gives runs 21-40 of ``count`` = 100 with ``seed`` = 0 (experiments split into chunks
    compose exactly).

    Raises:
        InputError: fewer than two places, or no free start for a run after ``tries`` draws.
    """
    if len(goals) < 2:
        raise InputError(world.source or world.name, "places",
                         f"at least two places to go between, found {goals}")
    free = free_space(world, margin)
    return [_pair(world, taught, goals, free, seed + r, tries) for r in range(count)]


def _pair(world: WorldSpec, taught: TaughtMap, goals: list[str],
          free: Callable[[float, float], bool], seed: int, tries: int) -> tuple[Pose, str]:
    """One run's (start pose, goal place), drawn from ``seed`` alone."""
    rng = np.random.default_rng((PAIR_STREAM, seed))
    for _ in range(tries):
        loc = taught.locations[int(rng.integers(len(taught.locations)))]
        r, a = START_RADIUS_M * math.sqrt(rng.uniform()), rng.uniform(0.0, 2.0 * math.pi)
        x, y = loc.pose.x + r * math.cos(a), loc.pose.y + r * math.sin(a)
        heading = wrap_angle(loc.view_heading + rng.uniform(-START_JITTER, START_JITTER))
        goal = goals[int(rng.integers(len(goals)))]
        place = taught.places[goal]
        if (free(x, y) and loc.index not in place.locations
                and math.hypot(x - place.center[0], y - place.center[1]) >= MIN_GOAL_DISTANCE_M):
            return Pose(float(x), float(y), heading), goal
    raise InputError(world.source or world.name, "paths",
                     f"a free start near the map's locations and a place "
                     f">= {MIN_GOAL_DISTANCE_M} m from it in {tries} draws (seed {seed})")


@dataclass(frozen=True)
class GoalSetup:
    """What runs between places on one world share."""

    world_file: str
    world: WorldSpec
    taught: TaughtMap
    graph: nx.DiGraph
    tree: str
    pairs: list[tuple[Pose, str]]
    threshold: int | None
    payload: Payload


def prepare_goals(world: str, embodiment_name: str, runs: int, seed: int, features: str,
                  tree: str | None, cache: str | None, quiet: bool) -> GoalSetup:
    """Resolve the files, teach (or fetch) the map of all paths, draw the starts and goals."""
    world_file = str(resolve_world(world))
    spec = load_world(world_file)
    map_file = str(cached_map(world_file, None, embodiment_name, features, cache, quiet,
                              all_paths=True))
    taught = load_map(map_file)
    tree_file = shipped.resolve("trees", tree or GOAL_TREE, "--tree")
    margin = embodiment(embodiment_name).robot.radius + 0.05
    return GoalSetup(world_file, spec, taught, build_graph(taught), str(tree_file),
                     graph_starts(spec, taught, goal_places(spec, taught), runs, seed, margin),
                     min_matches(tree_file, embodiment_name), pack(map_file, spec, tree_file))


def _jobs(setup: GoalSetup, embodiment_name: str, seed: int, max_steps: int | None,
          record_dir: str | None, record_failures: bool, kidnap_after: int = 0,
          label: str = "", world: WorldSpec | None = None) -> list[RunJob]:
    return [RunJob(r + 1, world or setup.world, embodiment_name, start, seed + r,
                   max_steps or 0, kidnap_after=kidnap_after, goal=goal,
                   record=recording_file(record_dir, r + 1, seed + r, label),
                   record_failures=record_failures)
            for r, (start, goal) in enumerate(setup.pairs)]


def _summary(setup: GoalSetup, detail: list[dict[str, Any]]) -> dict[str, Any]:
    taught = setup.taught
    main = summarise(detail)
    return {"trained_objects": len(taught.models),
            "vector_field_locations": len(taught.locations),
            "target_locations": len(taught.targets),
            "density_locations_per_m2": round(field_density(taught), 2),
            "path_length_m": round(sum(route_length(setup.world.path(p))
                                       for p in taught.paths), 1),
            "paths": len(taught.paths), "places": len(taught.places),
            "junction_edges": sum(junctions(setup.graph).values()),
            "convergence": main["rate"],
            "mean_replans": round(float(np.mean([d["replans"] for d in detail])), 2)
            if detail else None,
            **{k: main[k] for k in ("mean_steps_successful", "mean_sim_minutes_successful",
                                    "mean_wall_seconds")}}


def goal_navigation(world: str = "building", embodiment_name: str = "nao", runs: int = 20,
                    seed: int = 0, features: str = "orb", tree: str | None = None,
                    max_steps: int | None = None, cache: str | None = None,
                    workers: int | None = None, quiet: bool = False,
                    executor: str | Pool = "processes", record_dir: str | None = None,
                    record_failures: bool = False, kidnap_after: int = 0) -> dict[str, Any]:
    """``runs`` runs between random start locations and goal places (run r: seed
    ``seed + r``); ``max_steps`` None: three times the route's steps from the start, plus 20
    (``jobs.goal_budget``). Returns the result (see the module docstring)."""
    setup = prepare_goals(world, embodiment_name, runs, seed, features, tree, cache, quiet)
    jobs = _jobs(setup, embodiment_name, seed, max_steps, record_dir, record_failures,
                 kidnap_after)
    reports = run_jobs(navigation_run, jobs, workers, f"navigation {setup.world.name} (goals)",
                       quiet, executor=executor, shared=setup.payload)
    detail = [run_detail(r, spacing(setup.taught), setup.threshold) for r in reports]
    main = summarise(detail)
    return {"experiment": "navigation", "goals": "random", "world": setup.world_file,
            "path": "(all paths)", "embodiment": embodiment_name, "tree": setup.tree,
            "seed": seed, "max_steps": max_steps, "kidnap_after": kidnap_after,
            **{k: main[k] for k in ("runs", "successes", "rate", "ci_low", "ci_high")},
            "alpha": ALPHA, "summary": _summary(setup, detail), "runs_detail": detail,
            "baselines": {}}


GOAL_STUDIES = ("occlusion", "kidnapped")
"""The studies that run between places: landmarks removed after teaching, and a wrong turn
(the robot put at a random junction after k steps)."""


def goal_study(name: str, world: str = "building", embodiment_name: str = "nao",
               runs: int = 20, seed: int = 0, values: tuple[float, ...] | None = None,
               features: str = "orb", tree: str | None = None, max_steps: int | None = None,
               mode: str = "remove", cache: str | None = None, workers: int | None = None,
               quiet: bool = False, executor: str | Pool = "processes",
               record_dir: str | None = None, record_failures: bool = False
               ) -> dict[str, Any]:
    """A study (``GOAL_STUDIES``) between places: every value runs the same starts, goals and
    seeds; the result has ``studies.study``'s shape.

    Raises:
        ValueError: another study.
    """
    if name not in GOAL_STUDIES:
        raise ValueError(f"with goals, the studies are {GOAL_STUDIES}, not {name!r}")
    xlabel, defaults = STUDIES[name]
    if name == "kidnapped":
        xlabel = "kidnapped to a junction after k steps (0: never)"
    values = tuple(values) if values is not None else defaults
    setup = prepare_goals(world, embodiment_name, runs, seed, features, tree, cache, quiet)
    jobs = []
    for value in values:
        label = f"{name}{value:g}"
        if name == "occlusion":
            for job in _jobs(setup, embodiment_name, seed, max_steps, record_dir,
                             record_failures, label=label):
                jobs.append(replace(job, world=occlude(setup.world, value, job.seed, mode)))
        else:
            jobs += _jobs(setup, embodiment_name, seed, max_steps, record_dir,
                          record_failures, kidnap_after=int(value), label=label)
    reports = run_jobs(navigation_run, jobs, workers, f"{name} {setup.world.name} (goals)",
                       quiet, executor=executor, shared=setup.payload)
    detail = [run_detail(r, spacing(setup.taught), setup.threshold) for r in reports]
    curve = study_curve(detail, values, runs)
    return {"experiment": name, "study": name, "goals": "random", "x": xlabel,
            "world": setup.world_file, "path": "(all paths)", "embodiment": embodiment_name,
            "seed": seed, "runs": runs, "alpha": ALPHA, "values": list(values),
            **({"mode": mode} if name == "occlusion" else {}), **curve,
            "mean_replans": [round(float(np.mean([d["replans"] for d in rows])), 2)
                             for rows in curve["runs_detail"].values()],
            "baselines": {}}
