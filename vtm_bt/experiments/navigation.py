"""Experiment 3 (thesis section 5.3): convergence to the target from random starts.

Every run starts at a random pose in the path's ``starts`` circle (``common.sample_starts``) and
runs the embodiment's navigation tree with ``vtm_bt.jobs.run_tree`` on a worker (``parallel``),
against the cached map, which reaches the workers with the tree as a ``payload.Payload``. The
result holds the per-run table (like Table 5.2), the summary (like Table 5.1) and the
convergence rate with its Clopper-Pearson limits (alpha = 0.01, figures 5.7 and 5.9). The
robustness studies (``studies``) reuse ``RunJob`` and ``navigation_run`` with a changed
world, lighting or a kidnapping.

The baselines (``BASELINES``) run the same starts and seeds with one leaf's method swapped for
its peer: the estimator (most matches, bag of words, beside eq. 4.7) or the heading correction
(Bearnav, beside eq. 4.9); everything else in the tree stays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import cv2
import networkx as nx
import numpy as np

from vtm_bt import shipped
from vtm_bt.embodiment.profiles import REGISTRIES, embodiment
from vtm_bt.experiments.common import (
    cached_map,
    confidence,
    count,
    default_tree,
    resolve_world,
    sample_starts,
    setting,
)
from vtm_bt.experiments.parallel import Pool, run_jobs
from vtm_bt.experiments.payload import Payload, pack, unpack
from vtm_bt.experiments.stats import clopper_pearson, rate_with_limits
from vtm_bt.geometry import Pose, wrap_angle
from vtm_bt.jobs import run_tree
from vtm_bt.mapping.mapfile import load_map
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.report import route_length
from vtm_bt.runner import Session
from vtm_bt.trees.loader import load_tree
from vtm_bt.world.free_space import free_space
from vtm_bt.world.loader import load_world
from vtm_bt.world.spec import PathSpec, WorldSpec

if TYPE_CHECKING:
    from matplotlib.figure import Figure

ALPHA = 0.01
METHOD_LABEL = "eq. 4.7 + 4.9"
BASELINE_LABELS = {"most-matches": "most matches", "bag-of-words": "bag of words",
                   "bearnav": "Bearnav"}
METHOD_COLORS = {"": 0, "most-matches": 1, "bag-of-words": 2, "bearnav": 3}
"""Index into ``charts.COLORS`` of each method (the same colour in every figure)."""

BASELINES: dict[str, dict[str, dict[str, Any]]] = {
    "most-matches": {"EstimateLocation": {"method": "most-matches"}},
    "bag-of-words": {"EstimateLocation": {"method": "bag-of-words"}},
    "bearnav": {"CorrectOrientation": {"method": "bearnav"}},
}
"""Baseline name -> the leaf options (``run_tree(leaf_options=...)``) that make it."""


def check_baselines(names: tuple[str, ...]) -> tuple[str, ...]:
    """The names, checked against ``BASELINES``.

    Raises:
        ValueError: naming the unknown ones and the known.
    """
    unknown = [n for n in names if n not in BASELINES]
    if unknown:
        raise ValueError(f"unknown baselines {unknown}; known: {list(BASELINES)}")
    return tuple(names)


@dataclass(frozen=True)
class RunJob:
    """One navigation run (picklable); the tree and the map come with the payload.

    Attributes:
        run: the run's number (1-based, for tables).
        world: the world, changed or not (occlusion, moving obstacles).
        embodiment: binds the tree's leaves.
        start: start pose; seed: run seed (motion and camera noise, kidnapping).
        max_steps: step budget.
        driver_options: extra SimDriver arguments (``lighting``).
        kidnap_after: teleport the robot once after this many steps (0: never).
        kidnap_radius: ... to a random free point within this distance of the route, metres.
        baseline: a name from ``BASELINES`` ("": the thesis' method).
        record: the Rerun recording the worker writes of the run ("": none).
        record_failures: keep ``record`` only when the run failed.
        goal: go to this place of a map of several paths ("": the path's target); a
            kidnapping then puts the robot at a random junction (``junction_pose``).
    """

    run: int
    world: WorldSpec
    embodiment: str
    start: Pose
    seed: int
    max_steps: int
    driver_options: dict[str, Any] = field(default_factory=dict)
    kidnap_after: int = 0
    kidnap_radius: float = 0.5
    baseline: str = ""
    record: str = ""
    record_failures: bool = False
    goal: str = ""


def recording_file(folder: str | Path | None, run: int, seed: int, *parts: str) -> str:
    """The recording of run ``run`` in ``folder``: ``run003-seed2[-PART...].rrd`` (parts: a
    study's value, a baseline); "" without a folder. Absolute: the workers write it."""
    if not folder:
        return ""
    name = "-".join([f"run{run:03d}", f"seed{seed}", *(p for p in parts if p)])
    return str(Path(folder).resolve() / f"{name}.rrd")


def kidnap_pose(world: WorldSpec, path: PathSpec, rng: np.random.Generator, radius: float,
                margin: float, jitter: float = math.radians(20.0), tries: int = 10_000) -> Pose:
    """A random free pose within ``radius`` metres of the route, before the target circle,
    facing along the route within +-``jitter`` radians.

    Raises:
        ValueError: no free point found.
    """
    route = np.asarray(path.route, float)
    seg = np.diff(route, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    usable = max(cum[-1] - path.target.radius - radius, 0.0)
    free = free_space(world, margin)
    for _ in range(tries):
        s = rng.uniform(0.0, usable)
        i = min(int(np.searchsorted(cum, s, side="right")) - 1, len(seg) - 1)
        direction = seg[i] / lengths[i]
        base = route[i] + (s - cum[i]) * direction
        r, a = radius * math.sqrt(rng.uniform()), rng.uniform(0.0, 2.0 * math.pi)
        x, y = base[0] + r * math.cos(a), base[1] + r * math.sin(a)
        if free(x, y) and not path.target.contains(x, y):
            heading = math.atan2(direction[1], direction[0]) + rng.uniform(-jitter, jitter)
            return Pose(float(x), float(y), wrap_angle(heading))
    raise ValueError(f"no free point within {radius} m of the route of {path.name!r}")


def junction_pose(world: WorldSpec, taught: TaughtMap, graph: nx.DiGraph, goal: str,
                  rng: np.random.Generator, margin: float, jitter: float = math.radians(20.0),
                  tries: int = 10_000) -> Pose:
    """A wrong turn: a random free pose within 0.15 m of a random junction location (one with
    an edge to another path) outside the goal place, facing that location's view heading
    within +-``jitter`` radians - down whichever path it belongs to.

    Raises:
        ValueError: the map has no junction, or no free point was found.
    """
    goal_locations = set(taught.place(goal).locations)
    junctions = sorted({a for a, _, j in graph.edges(data="junction") if j} - goal_locations)
    if not junctions:
        raise ValueError("the map has no junction outside the goal")
    free = free_space(world, margin)
    for _ in range(tries):
        loc = taught.locations[junctions[int(rng.integers(len(junctions)))]]
        r, a = 0.15 * math.sqrt(rng.uniform()), rng.uniform(0.0, 2.0 * math.pi)
        x, y = loc.pose.x + r * math.cos(a), loc.pose.y + r * math.sin(a)
        if free(x, y):
            return Pose(float(x), float(y),
                        wrap_angle(loc.view_heading + rng.uniform(-jitter, jitter)))
    raise ValueError("no free point near the junctions")


class Kidnapper:
    """An ``on_tick`` callback that teleports the robot once, after ``after`` steps, to a
    random pose near the route (``kidnap_pose``) or, with ``to_junction`` = (taught map, its
    graph, goal), at a random junction (``junction_pose``)."""

    def __init__(self, world: WorldSpec, path: PathSpec | None, after: int, radius: float,
                 seed: int, margin: float,
                 to_junction: tuple[TaughtMap, nx.DiGraph, str] | None = None) -> None:
        self.world, self.path, self.after, self.radius = world, path, after, radius
        self.margin = margin
        self.to_junction = to_junction
        self.rng = np.random.default_rng([seed, 7])
        self.to: Pose | None = None

    def __call__(self, session: Session) -> None:
        if self.to is None and session.steps >= self.after:
            if self.to_junction is not None:
                self.to = junction_pose(self.world, *self.to_junction, self.rng, self.margin)
            else:
                assert self.path is not None
                self.to = kidnap_pose(self.world, self.path, self.rng, self.radius,
                                      self.margin)
            session.driver.teleport(self.to)  # type: ignore[attr-defined]


def navigation_run(job: RunJob, payload: Payload) -> dict[str, Any]:
    """One run: the run_tree report plus "run", "baseline", "recording" (the file, or None)
    and, when kidnapped, "kidnapped_to"; its "tree" and "map" are the client's files."""
    unpacked = unpack(payload)
    world = unpacked.world(job.world)
    taught = unpacked.index.taught
    kidnapper = None
    if job.kidnap_after > 0:
        margin = embodiment(job.embodiment).robot.radius + 0.05
        if job.goal:
            kidnapper = Kidnapper(world, None, job.kidnap_after, job.kidnap_radius, job.seed,
                                  margin, (taught, unpacked.index.graph, job.goal))
        else:
            kidnapper = Kidnapper(world, world.path(taught.path), job.kidnap_after,
                                  job.kidnap_radius, job.seed, margin)
    report = run_tree(unpacked.tree, world, unpacked.index, embodiment_name=job.embodiment,
                      start=job.start, seed=job.seed, max_steps=job.max_steps or None,
                      driver_options=dict(job.driver_options) or None, on_tick=kidnapper,
                      leaf_options=BASELINES[job.baseline] if job.baseline else None,
                      record_file=job.record or None, goal=job.goal or None)
    recording: str | None = job.record or None
    if recording and job.record_failures and report["reached"]:
        Path(recording).unlink(missing_ok=True)
        recording = None
    report.update(run=job.run, baseline=job.baseline, tree=payload.tree, map=payload.map_file,
                  recording=recording)
    if kidnapper is not None:
        report["kidnapped_to"] = kidnapper.to.to_file() if kidnapper.to else None
        if kidnapper.to is None and report["reached"]:
            report["failure"] = "arrived before the kidnapping"
    return report


def default_max_steps(path: PathSpec, step: float) -> int:
    """Three times the steps of the route's length, plus 20."""
    return int(math.ceil(3.0 * route_length(path) / step)) + 20


def location_spacing(taught: TaughtMap, path: PathSpec) -> float:
    """Distance between locations: the field's spacing, else the mean nearest-neighbour gap."""
    if path.field is not None:
        return path.field.spacing
    xy = np.array([[loc.pose.x, loc.pose.y] for loc in taught.locations])
    if len(xy) < 2:
        return 0.0
    d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    return float(d.min(axis=1).mean())


def field_density(taught: TaughtMap) -> float:
    """Locations per square metre over the convex hull of their positions."""
    xy = np.array([[loc.pose.x, loc.pose.y] for loc in taught.locations], np.float32)
    if len(xy) < 3:
        return 0.0
    area = cv2.contourArea(cv2.convexHull(xy))
    return len(xy) / area if area > 0 else 0.0


def min_matches(tree: str | Path, embodiment_name: str) -> int | None:
    """The Detect leaf's matches threshold in a tree, if it has one."""
    loaded = load_tree(tree, REGISTRIES, embodiment_name)
    return next((int(n.min_matches) for n in loaded.root.iterate()
                 if hasattr(n, "min_matches")), None)


@dataclass(frozen=True)
class Setup:
    """What a set of runs on one world shares (``payload``: what goes to the workers)."""

    world_file: str
    world: WorldSpec
    path: PathSpec
    tree: str
    map_file: str
    taught: TaughtMap
    embodiment: str
    max_steps: int
    payload: Payload


def prepare(world: str, path: str | None, embodiment_name: str, features: str,
            tree: str | None, max_steps: int | None, cache: str | None,
            quiet: bool) -> Setup:
    """Resolve the files, teach (or fetch) the map, pick the step budget."""
    world_file = str(resolve_world(world))
    spec = load_world(world_file)
    map_file = str(cached_map(world_file, path, embodiment_name, features, cache, quiet))
    taught = load_map(map_file)
    path_spec = spec.path(taught.path)
    emb = embodiment(embodiment_name)
    tree_file = shipped.resolve("trees", tree, "--tree") if tree else default_tree(embodiment_name)
    return Setup(world_file, spec, path_spec, str(tree_file),
                 map_file, taught, embodiment_name,
                 max_steps or default_max_steps(path_spec, emb.step),
                 pack(map_file, spec, tree_file))


def run_detail(report: dict[str, Any], spacing: float, threshold: int | None) -> dict[str, Any]:
    """One row of the per-run table (Table 5.2)."""
    return {"run": report["run"], "success": report["reached"],
            "distance_between_locations_m": round(spacing, 3), "matches_threshold": threshold,
            "steps": report["steps"], "sim_minutes": round(report["sim_time_s"] / 60.0, 2),
            "wall_seconds": report["wall_time_s"], "failure": report["failure"],
            "start_pose": report["start_pose"], "final_pose": report["final_pose"],
            "distance_to_target_m": report["distance_to_target"],
            "recording": report.get("recording"),
            **({"goal": report["goal"], "replans": report["replans"]} if "goal" in report
               else {}),
            **({"kidnapped_to": report["kidnapped_to"]} if "kidnapped_to" in report else {})}


def summarise(detail: list[dict[str, Any]]) -> dict[str, Any]:
    """Convergence, its limits and the means over the successful runs of a set of runs."""
    good = [d for d in detail if d["success"]]

    def mean(key: str, rows: list[dict[str, Any]]) -> float | None:
        return round(float(np.mean([d[key] for d in rows])), 2) if rows else None

    return {**rate_with_limits([d["success"] for d in detail], ALPHA),
            "mean_steps_successful": mean("steps", good),
            "mean_sim_minutes_successful": mean("sim_minutes", good),
            "mean_wall_seconds": mean("wall_seconds", detail)}


def navigation(world: str = "lounge", embodiment_name: str = "nao", runs: int = 20,
               seed: int = 0, path: str | None = None, features: str = "orb",
               tree: str | None = None, max_steps: int | None = None,
               baselines: tuple[str, ...] = (), cache: str | None = None,
               workers: int | None = None, quiet: bool = False,
               executor: str | Pool = "processes", record_dir: str | None = None,
               record_failures: bool = False) -> dict[str, Any]:
    """Experiment 3: ``runs`` runs from random starts (run r has seed ``seed + r``).

    Args:
        baselines: names from ``BASELINES``, each run on the same starts and seeds.
        record_dir: a Rerun recording per run in this folder (``recording_file``);
            ``record_failures``: only the failed runs keep theirs.
        executor, workers: where the runs go (``parallel.open_pool``).

    Returns:
        {"experiment", "world", "path", "embodiment", "tree", "runs", "successes", "rate",
        "ci_low", "ci_high", "alpha", "summary": {...Table 5.1}, "runs_detail": [...Table 5.2],
        "baselines": {name: {"leaf_options", "runs", "successes", "rate", "ci_low", "ci_high",
        "mean_steps_successful", ..., "runs_detail"}}}.
    """
    check_baselines(baselines)
    setup = prepare(world, path, embodiment_name, features, tree, max_steps, cache, quiet)
    margin = embodiment(embodiment_name).robot.radius + 0.05
    starts = sample_starts(setup.world, setup.path, runs, seed, margin)
    methods = ("", *baselines)
    threshold = min_matches(setup.tree, embodiment_name)  # a bad tree fails before the runs
    jobs = [RunJob(r + 1, setup.world, embodiment_name, starts[r], seed + r, setup.max_steps,
                   baseline=b, record=recording_file(record_dir, r + 1, seed + r, b),
                   record_failures=record_failures)
            for b in methods for r in range(runs)]
    reports = run_jobs(navigation_run, jobs, workers, f"navigation {setup.world.name}", quiet,
                       executor=executor, shared=setup.payload)
    spacing = location_spacing(setup.taught, setup.path)
    details = {b: [run_detail(r, spacing, threshold) for r in reports[k * runs:(k + 1) * runs]]
               for k, b in enumerate(methods)}
    detail = details[""]
    main = summarise(detail)
    summary = {"trained_objects": len(setup.taught.models),
               "vector_field_locations": len(setup.taught.locations),
               "target_locations": len(setup.taught.targets),
               "density_locations_per_m2": round(field_density(setup.taught), 2),
               "path_length_m": round(route_length(setup.path), 3),
               "convergence": main["rate"],
               **{k: main[k] for k in ("mean_steps_successful", "mean_sim_minutes_successful",
                                       "mean_wall_seconds")}}
    return {"experiment": "navigation", "world": setup.world_file, "path": setup.path.name,
            "embodiment": embodiment_name, "tree": setup.tree, "seed": seed,
            "max_steps": setup.max_steps,
            **{k: main[k] for k in ("runs", "successes", "rate", "ci_low", "ci_high")},
            "alpha": ALPHA, "summary": summary, "runs_detail": detail,
            "baselines": {b: {"leaf_options": BASELINES[b], **summarise(details[b]),
                              "runs_detail": details[b]} for b in baselines}}


def table(result: dict[str, Any]) -> str:
    """Table 5.2 (per run) and Table 5.1 (summary) as text."""
    lines = [f"{'run':>4} {'success':>8} {'dist(m)':>8} {'thresh':>6} {'steps':>6} "
             f"{'sim min':>8} {'wall s':>8}  why it failed"]
    for d in result["runs_detail"]:
        lines.append(f"{d['run']:>4} {'good' if d['success'] else 'bad':>8} "
                     f"{d['distance_between_locations_m']:>8.2f} {d['matches_threshold']!s:>6} "
                     f"{d['steps']:>6} {d['sim_minutes']:>8.2f} {d['wall_seconds']:>8.1f}  "
                     f"{d['failure'] or ''}")
    s = result["summary"]
    lines += [f"trained objects {s['trained_objects']}, vector field locations "
              f"{s['vector_field_locations']} ({s['density_locations_per_m2']} locations/m2)",
              f"convergence to target {result['successes']}/{result['runs']} = "
              f"{result['rate']:.2f}, Clopper-Pearson limits at alpha {result['alpha']}: "
              f"[{result['ci_low']:.3f}, {result['ci_high']:.3f}]"]
    lines += [f"baseline {name}: {b['successes']}/{b['runs']} = {b['rate']:.2f} "
              f"[{b['ci_low']:.3f}, {b['ci_high']:.3f}], mean steps {b['mean_steps_successful']}"
              for name, b in result.get("baselines", {}).items()]
    return "\n".join(lines)


def running_limits(successes: list[bool], alpha: float = ALPHA
                   ) -> tuple[list[int], list[float], list[float], list[float]]:
    """Rate and Clopper-Pearson limits after each of the first n runs, n = 1..N."""
    ns, rates, lows, highs = [], [], [], []
    for n in range(1, len(successes) + 1):
        k = sum(successes[:n])
        low, high = clopper_pearson(k, n, alpha)
        ns.append(n)
        rates.append(k / n)
        lows.append(low)
        highs.append(high)
    return ns, rates, lows, highs


def method_label(baseline: str) -> str:
    """The legend name of the thesis' method ("") or of a baseline."""
    return BASELINE_LABELS.get(baseline, baseline) if baseline else METHOD_LABEL


def method_color(baseline: str) -> str:
    """A fixed colour per method, the same in every figure."""
    from vtm_bt.drawing.charts import COLORS

    return COLORS[METHOD_COLORS.get(baseline, len(METHOD_COLORS)) % len(COLORS)]


def plot(result: dict[str, Any]) -> Figure:
    """Figures 5.7 / 5.9: the convergence rate after N runs, N = 1..runs, with its
    Clopper-Pearson band, one curve per method (the thesis' and each baseline)."""
    from matplotlib.ticker import MaxNLocator

    from vtm_bt.drawing.charts import Series, legend_outside, line_plot, new_figure

    alpha = result["alpha"]
    methods = [("", result), *result.get("baselines", {}).items()]
    series = []
    for name, r in methods:
        ns, rates, lows, highs = running_limits([d["success"] for d in r["runs_detail"]], alpha)
        # markers only for one short curve (or a single point): where methods' rates meet,
        # one's markers would hide another's
        marker = "o" if len(ns) == 1 or (len(ns) <= 20 and len(methods) == 1) else None
        series.append(Series(f"{method_label(name)}: {r['successes']}/{r['runs']}", ns, rates,
                             lows, highs, color=method_color(name), dashed=bool(name),
                             marker=marker, marker_size=9.0 - 1.5 * len(series),
                             width=1.5 if name else 2.4, fill=not name))
    fig, axes = new_figure(7.5, 4.2)
    ax = axes[0, 0]
    fig.suptitle(f"Convergence to the target: {setting(result)}, "
                 f"{count(result['runs'], 'run')}")
    handles = line_plot(ax, series, "runs N", "convergence rate after N runs\n"
                        "(fraction of runs reaching the target)")
    shaded = "shaded" if len(series) == 1 else f"dotted, shaded for {METHOD_LABEL}"
    ax.set_title(f"Clopper-Pearson limits, {confidence(alpha)}: {shaded}", fontsize="medium")
    if result["runs"] <= 20:
        ax.set_xticks(range(1, result["runs"] + 1))
    else:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlim(0.5, result["runs"] + 0.5)
    legend_outside(fig, handles, where="bottom", columns=min(len(handles), 4),
                   title="method: successes/runs after all runs")
    return fig
