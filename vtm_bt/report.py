"""The run report (docs/reports.md) and the result line printed after a run."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from vtm_bt.drivers.base import Driver, GroundTruth
from vtm_bt.geometry import Pose
from vtm_bt.localisation.route_plan import RouteStep
from vtm_bt.mapping.model import Place, TaughtMap
from vtm_bt.runner import Outcome
from vtm_bt.world.spec import Circle, PathSpec


def route_length(path: PathSpec) -> float:
    """Length of the path's route polyline, metres."""
    d = path.route[1:] - path.route[:-1]
    return float(sum(math.hypot(*v) for v in d))


def target_circle(path: PathSpec | None, taught: TaughtMap) -> Circle:
    """The path's target circle, or (without the world) the circle around the map's target
    locations."""
    if path is not None:
        return path.target
    xy = np.array([[loc.pose.x, loc.pose.y] for loc in taught.targets])
    center = xy.mean(axis=0)
    return Circle(center, float(np.max(np.hypot(*(xy - center).T))) if len(xy) else 0.0)


def build_report(outcome: Outcome, driver: Driver, path: PathSpec | None, taught: TaughtMap,
                 start: Pose, *, embodiment: str, tree: str | Path, world: str | Path,
                 map_file: str | Path, seed: int, sim_time: float,
                 wall_time: float, goal: Place | None = None,
                 route: RouteStep | None = None) -> dict[str, Any]:
    """Everything a report holds (docs/reports.md). ``reached`` needs the tree to have stopped and,
    where the true pose is known (simulator), that pose inside the target circle (the goal
    place's, going to one); elsewhere distances are from odometry. ``route``: the last route
    step of a run to a goal (its re-plans)."""
    final = driver.true_pose() if isinstance(driver, GroundTruth) else driver.odometry()
    target = Circle(np.array(goal.center), goal.radius) if goal is not None \
        else target_circle(path, taught)
    distance = math.hypot(final.x - target.center[0], final.y - target.center[1])
    inside = distance <= target.radius if isinstance(driver, GroundTruth) else True
    failure = outcome.failure
    if failure is None and outcome.stopped and not inside:
        failure = f"stopped {distance - target.radius:.2f} m outside the target circle"
    if failure is None and not outcome.stopped:
        failure = "did not stop"
    return {
        "reached": bool(outcome.stopped and inside),
        "stopped": outcome.stopped,
        "failure": failure,
        "steps": outcome.steps,
        "ticks": outcome.ticks,
        "tree_status": outcome.tree_status,
        "sim_time_s": round(sim_time, 2),
        "wall_time_s": round(wall_time, 2),
        "start_pose": start.to_file(),
        "final_pose": final.to_file(),
        "distance_to_target": round(distance, 3),
        "path_length": round(route_length(path), 3) if path is not None else None,
        "embodiment": embodiment,
        "tree": str(tree),
        "world": str(world),
        "map": str(map_file),
        "seed": seed,
        **({"goal": goal.name, "replans": route.replans if route is not None else 0}
           if goal is not None else {}),
    }


def result_line(report: dict[str, Any]) -> str:
    """One line summarising a run for the terminal."""
    verdict = "REACHED" if report["reached"] else "NOT REACHED"
    if report.get("goal"):
        verdict += f" {report['goal']}"
    why = "" if report["reached"] else f" ({report['failure']})"
    return (f"{verdict}{why}: {report['steps']} steps, {report['distance_to_target']:.2f} m from "
            f"the target centre, {report['sim_time_s'] / 60:.1f} simulated min, "
            f"{report['wall_time_s']:.1f} s wall")
