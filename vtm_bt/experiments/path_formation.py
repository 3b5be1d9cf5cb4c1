"""Experiment 1 (thesis section 5.1): path formation on the U maze with 6 and 11 locations.

Reading of section 5.1: the robot ran each taught path from the same start; at location i it
was *given* i (it compared its detections with line i of the path file, so no location
estimate), corrected its orientation against location i (section 4.3.6) and walked on to the
next location; where it stopped, its position and heading were marked and compared with the
trained pose. Errors accumulate from leg to leg (the thesis' point: shorter legs, smaller
distance deviation). So one *pass* here: start at location 0's pose perturbed by a seeded offset
(the robot put down by hand), then at every location i: look around, detect, correct the
heading against location i, record the pose (distance and heading deviation from location i's
trained pose), and walk the trained distance to location i + 1. Deviations are summarised over
locations 1..L-1 (location 0 only shows the placement). ``restart=True`` instead puts the robot
at each location's trained pose perturbed before every leg (no accumulation).

The heading correction is eq. 4.9 (``"eq4.9"``) or the Bearnav baseline (``"bearnav"``, against
the views taught at the location, ``vtm_bt.localisation.bearnav``); both run with the same
seeds. Bearnav repeats a path by replaying the taught odometry and corrects the heading from
the image shift, which only works within about half the field of view; so at each location it
first turns by the taught heading change (trained heading i minus trained heading i - 1), then
corrects.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from vtm_bt.drivers.base import wait_until_idle
from vtm_bt.drivers.sim import SimDriver
from vtm_bt.embodiment.profiles import Embodiment, embodiment
from vtm_bt.experiments.common import cached_map, count, resolve_world, result_world
from vtm_bt.experiments.parallel import Pool, run_jobs
from vtm_bt.experiments.payload import Payload, pack, unpack
from vtm_bt.geometry import Pose, wrap_angle
from vtm_bt.localisation.bag_of_words import BowVocabulary, view_words
from vtm_bt.localisation.bearnav import bearnav_correction
from vtm_bt.localisation.heading import heading_correction
from vtm_bt.mapping.mapfile import load_map
from vtm_bt.mapping.model import Location, TaughtMap
from vtm_bt.teaching import look_around
from vtm_bt.vision.detector import Detector
from vtm_bt.vision.properties import best_views
from vtm_bt.world.loader import load_world
from vtm_bt.world.spec import WorldSpec

if TYPE_CHECKING:
    from matplotlib.figure import Figure

METHODS = ("eq4.9", "bearnav")
MAX_TURN = math.radians(90.0)


@dataclass(frozen=True)
class PassJob:
    """One seeded pass along a taught path (picklable); the map comes with the payload.

    Attributes:
        world: the world.
        embodiment: robot whose views and camera are used.
        method: "eq4.9" or "bearnav".
        seed: seeds the placement offsets and the walk noise.
        offset: (metres, radians): placement offsets are uniform within +-these.
        restart: place the robot at every location's (perturbed) trained pose before its leg.
        vocabulary: BOW word centres; when given, the pass records every stop's detections and
            word counts (experiment 2).
    """

    world: WorldSpec
    embodiment: str
    method: str
    seed: int
    offset: tuple[float, float] = (0.05, math.radians(5.0))
    restart: bool = False
    vocabulary: np.ndarray | None = None


def _perturb(pose: Pose, rng: np.random.Generator, offset: tuple[float, float]) -> Pose:
    dx, dy = rng.uniform(-offset[0], offset[0], 2)
    return Pose(pose.x + float(dx), pose.y + float(dy),
                wrap_angle(pose.theta + float(rng.uniform(-offset[1], offset[1]))))


def _ordered(taught: TaughtMap) -> list[Location]:
    return sorted(taught.locations, key=lambda loc: loc.index)


def repeat_pass(job: PassJob, payload: Payload) -> dict[str, Any]:
    """Run one pass; returns {"seed", "method", "stops": [...]}, one stop per location with the
    pose (file form), "distance" (m) and "angle_deg" deviations from the trained pose, and with
    a vocabulary also "detections" (Detection list) and "words" (word counts)."""
    if job.method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, not {job.method!r}")
    unpacked = unpack(payload)
    world, indexed = unpacked.world(job.world), unpacked.index
    taught = indexed.taught
    emb: Embodiment = embodiment(job.embodiment)
    locations = _ordered(taught)
    rng = np.random.default_rng(job.seed)
    driver = SimDriver(world, emb.robot, seed=job.seed,
                       start=_perturb(locations[0].pose, rng, job.offset))
    detector = Detector(indexed.backend, indexed.bank, min_matches=taught.min_matches)
    vocabulary = BowVocabulary(job.vocabulary) if job.vocabulary is not None else None
    stops = []
    for i, loc in enumerate(locations):
        if job.restart and i > 0:
            driver.teleport(_perturb(loc.pose, rng, job.offset))
        elif job.method == "bearnav" and i > 0:  # replay the taught turn, then correct
            driver.turn(wrap_angle(loc.pose.theta - locations[i - 1].pose.theta))
            wait_until_idle(driver)
        frames = look_around(driver, emb.views)
        seen = [detector.detect_and_describe(f) for f in frames]
        detections = best_views(d for found, _ in seen for d in found)
        views = [view for _, view in seen]
        turn = (heading_correction(detections, loc) if job.method == "eq4.9"
                else bearnav_correction(views, loc, frames[0].focal_px))
        if turn:
            driver.turn(max(-MAX_TURN, min(MAX_TURN, turn)))
            wait_until_idle(driver)
        pose = driver.true_pose()
        stop: dict[str, Any] = {
            "location": loc.index, "pose": pose.to_file(),
            "distance": round(pose.distance_to(loc.pose), 4),
            "angle_deg": round(math.degrees(wrap_angle(pose.theta - loc.pose.theta)), 3),
            "corrected": turn is not None}
        if vocabulary is not None:
            stop["detections"] = [d.without_keypoints() for d in detections]
            stop["words"] = view_words(vocabulary, [v.descriptors for v in views]).tolist()
        stops.append(stop)
        if i + 1 < len(locations):
            driver.walk(loc.pose.distance_to(locations[i + 1].pose))
            wait_until_idle(driver)
    driver.close()
    return {"seed": job.seed, "method": job.method, "stops": stops}


def _summary(passes: list[dict[str, Any]], count: int) -> dict[str, Any]:
    dist = np.array([[s["distance"] for s in p["stops"]] for p in passes])
    ang = np.abs(np.array([[s["angle_deg"] for s in p["stops"]] for p in passes]))
    per_location = [{"location": i, "distance_mean_m": round(float(dist[:, i].mean()), 4),
                     "distance_sd_m": round(float(dist[:, i].std()), 4),
                     "angle_mean_abs_deg": round(float(ang[:, i].mean()), 3),
                     "angle_sd_deg": round(float(ang[:, i].std()), 3)} for i in range(count)]
    return {"per_location": per_location,
            "distance_mean_m": round(float(dist[:, 1:].mean()), 4) if count > 1 else 0.0,
            "angle_mean_abs_deg": round(float(ang[:, 1:].mean()), 3) if count > 1 else 0.0,
            "reached": [[s["pose"] for s in p["stops"]] for p in passes]}


def path_formation(world: str = "u_maze", paths: tuple[str, ...] = ("u6", "u11"),
                   runs: int = 10, seed: int = 0, embodiment_name: str = "nao",
                   features: str = "orb", methods: tuple[str, ...] = METHODS,
                   offset: tuple[float, float] = (0.05, math.radians(5.0)),
                   restart: bool = False, cache: str | None = None,
                   workers: int | None = None, quiet: bool = False,
                   executor: str | Pool = "processes") -> dict[str, Any]:
    """Experiment 1: per-location deviation of the reached from the trained pose.

    Args:
        world: world file or shipped name; paths: its paths with explicit locations.
        runs: passes per path and method (run r has seed ``seed + r`` for every method).
        offset: placement offsets (metres, radians), uniform within +-.
        restart: independent legs instead of one continuous pass (see the module docstring).
        executor, workers: where the passes go (``parallel.open_pool``).

    Returns:
        {"experiment", "world", "embodiment", "runs", "seed", "methods", "paths": {name:
        {"locations", "spacing_m", "trained", "methods": {method: {"per_location",
        "distance_mean_m", "angle_mean_abs_deg", "reached"}}}}, "distance_smaller_with_more_
        locations", "finding"}.
    """
    world_file = str(resolve_world(world))
    spec = load_world(world_file)
    result: dict[str, Any] = {"experiment": "path-formation", "world": world_file,
                              "embodiment": embodiment_name, "runs": runs, "seed": seed,
                              "methods": list(methods), "restart": restart, "paths": {}}
    for name in paths:
        map_file = str(cached_map(world_file, name, embodiment_name, features, cache, quiet))
        taught = load_map(map_file)
        locations = _ordered(taught)
        jobs = [PassJob(spec, embodiment_name, m, seed + r, offset, restart)
                for m in methods for r in range(runs)]
        passes = run_jobs(repeat_pass, jobs, workers, f"path formation {name}", quiet,
                          executor=executor, shared=pack(map_file, spec))
        gaps = [a.pose.distance_to(b.pose) for a, b in zip(locations, locations[1:],
                                                           strict=False)]
        result["paths"][name] = {
            "locations": len(locations),
            "spacing_m": round(float(np.mean(gaps)), 3) if gaps else 0.0,
            "trained": [loc.pose.to_file() for loc in locations],
            "methods": {m: _summary([p for p in passes if p["method"] == m], len(locations))
                        for m in methods}}
    by_count = sorted(result["paths"].values(), key=lambda p: p["locations"])
    if len(by_count) >= 2 and methods:
        few, many = (p["methods"][methods[0]]["distance_mean_m"] for p in (by_count[0],
                                                                          by_count[-1]))
        agrees = many < few
        result["distance_smaller_with_more_locations"] = agrees
        result["finding"] = (f"{methods[0]}: mean distance deviation {few:.3f} m with "
                             f"{by_count[0]['locations']} locations, {many:.3f} m with "
                             f"{by_count[-1]['locations']}; the simulator "
                             f"{'agrees' if agrees else 'does not agree'} with the thesis")
    return result


def table(result: dict[str, Any]) -> str:
    """Per-location deviations as text, one block per path."""
    lines = []
    for name, p in result["paths"].items():
        lines.append(f"path {name}: {p['locations']} locations, {p['spacing_m']:.2f} m apart")
        lines.append("  loc  " + "".join(f"{m + ' dist (m)':>18}{m + ' |angle| (deg)':>22}"
                                         for m in p["methods"]))
        for i in range(p["locations"]):
            row = "".join(f"{s['per_location'][i]['distance_mean_m']:>11.3f} "
                          f"+-{s['per_location'][i]['distance_sd_m']:.3f}"
                          f"{s['per_location'][i]['angle_mean_abs_deg']:>15.1f} "
                          f"+-{s['per_location'][i]['angle_sd_deg']:.1f}"
                          for s in p["methods"].values())
            lines.append(f"  {i:>3}  {row}")
    if "finding" in result:
        lines.append(result["finding"])
    return "\n".join(lines)


METHOD_LABELS = {"eq4.9": "eq. 4.9", "bearnav": "Bearnav"}
METHOD_COLORS = {"eq4.9": 0, "bearnav": 3}
"""Legend names and indices into ``charts.COLORS`` (Bearnav's colour as in navigation)."""


def plot(result: dict[str, Any]) -> Figure:
    """Figures 5.2-5.3: trained and reached poses over the world's top view, one panel per path,
    and under each the mean distance deviation per location (bars: ±1 standard deviation over
    the passes)."""
    from vtm_bt.drawing.charts import COLORS, bar_plot, legend_outside, new_figure, pose_arrows

    world = load_world(result_world(result))
    paths = result["paths"]
    label = {m: METHOD_LABELS.get(m, m) for p in paths.values() for m in p["methods"]}
    colors = {label[m]: COLORS[METHOD_COLORS.get(m, 4 + i) % len(COLORS)]
              for i, m in enumerate(label)}
    columns = max(len(paths), 1)
    fig, axes = new_figure(max(4.3 * columns, 6.0), 8.4, rows=2, columns=columns,
                           sharey="row", height_ratios=(1.35, 0.65))
    handles: list = []
    for j, (name, p) in enumerate(paths.items()):
        trained = [Pose.from_degrees(*v) for v in p["trained"]]
        reached = {label[m]: [Pose.from_degrees(*v) for run in s["reached"] for v in run]
                   for m, s in p["methods"].items()}
        spec = world.paths.get(name)
        panel = pose_arrows(axes[0, j], world, spec, trained, reached, colors,
                            title=f"path {name}: {p['locations']} locations, "
                                  f"{p['spacing_m']:.2f} m apart")
        handles = handles or panel
        bars = {label[m]: [r["distance_mean_m"] for r in s["per_location"]]
                for m, s in p["methods"].items()}
        spread = {label[m]: [r["distance_sd_m"] for r in s["per_location"]]
                  for m, s in p["methods"].items()}
        bar_plot(axes[1, j], [str(i) for i in range(p["locations"])], bars,
                 "location (number on the top view)", "distance from the trained pose (m)",
                 errors=spread, colors=colors)
        axes[1, j].set_title(f"path {name}: mean of {count(result['runs'], 'pass')}, ±1 s.d.",
                             fontsize="medium")
        if j:
            axes[0, j].set_ylabel("")
            axes[1, j].set_ylabel("")
    how = "each leg from its perturbed trained pose" if result.get("restart") else \
        "continuous passes from location 0"
    fig.suptitle(f"Path formation: {Path(result['world']).stem}, "
                 f"{str(result['embodiment']).capitalize()}, {count(result['runs'], 'pass')} "
                 f"per path and method\n({how})")
    legend_outside(fig, [(h, f"{t} (reached poses, bars)" if t in colors else t)
                         for h, t in handles], where="bottom", columns=3 if columns > 1 else 2)
    return fig
