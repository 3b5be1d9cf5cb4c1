"""The robustness studies section 6.1 leaves open, each a curve of convergence rate.

- ``occlusion``: a seeded random fraction (0, 0.1, 0.3, 0.5) of the landmarks removed (or
  moved 1-2 m along their wall) from the world *after* teaching;
- ``lighting``: the scene rendered at 0.6 .. 1.4 times the taught brightness;
- ``moving-obstacles``: 0-3 people (circles) walking across the route;
- ``kidnapped``: the robot teleported once, after k steps (0: never), to a random free point
  within 0.5 m of the route; the run must still arrive.

Every value of a study runs the same starts and seeds (run r: seed ``seed + r``), so the curve
compares like with like; so do the baselines (``navigation.BASELINES``), one curve each.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from vtm_bt.embodiment.profiles import embodiment
from vtm_bt.experiments.common import confidence, count, sample_starts, setting
from vtm_bt.experiments.navigation import (
    ALPHA,
    BASELINES,
    RunJob,
    check_baselines,
    location_spacing,
    method_color,
    method_label,
    min_matches,
    navigation_run,
    prepare,
    recording_file,
    run_detail,
)
from vtm_bt.experiments.parallel import Pool, run_jobs
from vtm_bt.experiments.stats import rate_with_limits
from vtm_bt.world.free_space import free_space
from vtm_bt.world.spec import Landmark, Obstacle, PathSpec, WorldSpec

if TYPE_CHECKING:
    from matplotlib.figure import Figure

STUDIES: dict[str, tuple[str, tuple[float, ...]]] = {
    "occlusion": ("fraction of landmarks removed", (0.0, 0.1, 0.3, 0.5)),
    "lighting": ("brightness / taught brightness", (0.6, 0.8, 1.0, 1.2, 1.4)),
    "moving-obstacles": ("people crossing the path", (0, 1, 2, 3)),
    "kidnapped": ("kidnapped after k steps (0: never)", (0, 3, 8, 15)),
}
"""Study name -> (what the x axis is, default values)."""

TITLES = {"occlusion": "Occlusion", "lighting": "Lighting", "moving-obstacles":
          "Moving obstacles", "kidnapped": "Kidnapping"}
AXES = {"lighting": "brightness (multiple of the taught brightness)",
        "moving-obstacles": "people walking across the route (count)",
        "kidnapped": "k: steps before the robot is kidnapped, once (never: not kidnapped)"}
"""The figures' titles and x axes (occlusion's axis depends on the mode: ``axis_label``)."""

PERSON_RADIUS = 0.25
PERSON_SPEED = (0.15, 0.35)  # m/s


def occlude(world: WorldSpec, fraction: float, seed: int, mode: str = "remove") -> WorldSpec:
    """The world with ``round(fraction * landmarks)`` seeded random landmarks removed or moved.

    ``mode="move"`` slides a poster 1-2 m along its own segment (its wall), whichever way keeps
    it inside the world's extent, and removes it when neither does; boxes are removed.

    Raises:
        ValueError: fraction outside [0, 1] or an unknown mode.
    """
    if not 0.0 <= fraction <= 1.0 or mode not in ("remove", "move"):
        raise ValueError("fraction must be in [0, 1] and mode 'remove' or 'move'")
    rng = np.random.default_rng([seed, 11])
    count = int(round(fraction * len(world.landmarks)))
    chosen = set(rng.choice(len(world.landmarks), count, replace=False).tolist())
    kept: list[Landmark] = []
    for i, lm in enumerate(world.landmarks):
        if i not in chosen:
            kept.append(lm)
        elif mode == "move":
            moved = _slide(lm, world.size, float(rng.uniform(1.0, 2.0)), rng)
            if moved is not None:
                kept.append(moved)
    return replace(world, landmarks=tuple(kept))


def _slide(lm: Landmark, size: tuple[float, float], distance: float,
           rng: np.random.Generator) -> Landmark | None:
    if lm.kind != "segment" or lm.segment is None:
        return None
    a, b = np.asarray(lm.segment, float)
    direction = (b - a) / max(float(np.linalg.norm(b - a)), 1e-12)
    for sign in rng.permutation([1.0, -1.0]):
        moved = np.stack([a, b]) + sign * distance * direction
        if np.all(moved >= 0.0) and np.all(moved <= np.asarray(size)):
            return replace(lm, segment=moved)
    return None


def add_people(world: WorldSpec, path: PathSpec, count: int, seed: int,
               margin: float = 0.1, tries: int = 1000) -> WorldSpec:
    """The world with ``count`` moving circles, each placed 0.8-1.5 m to one side of a random
    route point (20-80 % of the route) and walking toward and across it.

    Raises:
        ValueError: no free place for a person.
    """
    rng = np.random.default_rng([seed, 13])
    route = np.asarray(path.route, float)
    seg = np.diff(route, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    free = free_space(world, PERSON_RADIUS + margin)
    people: list[Obstacle] = []
    for _ in range(count):
        for _ in range(tries):
            s = rng.uniform(0.2, 0.8) * cum[-1]
            i = min(int(np.searchsorted(cum, s, side="right")) - 1, len(seg) - 1)
            d = seg[i] / lengths[i]
            normal = np.array([-d[1], d[0]]) * rng.choice([-1.0, 1.0])
            base = route[i] + (s - cum[i]) * d
            centre = base + rng.uniform(0.8, 1.5) * normal
            if free(*centre):
                speed = rng.uniform(*PERSON_SPEED)
                people.append(Obstacle(kind="circle", center=centre, radius=PERSON_RADIUS,
                                       velocity=-normal * speed))
                break
        else:
            raise ValueError(f"no free place for a person near the route of {path.name!r}")
    return replace(world, obstacles=tuple(world.obstacles) + tuple(people))


def study(name: str, world: str = "lounge", embodiment_name: str = "nao", runs: int = 20,
          seed: int = 0, values: tuple[float, ...] | None = None, path: str | None = None,
          features: str = "orb", tree: str | None = None, max_steps: int | None = None,
          mode: str = "remove", baselines: tuple[str, ...] = (), cache: str | None = None,
          workers: int | None = None, quiet: bool = False,
          executor: str | Pool = "processes", record_dir: str | None = None,
          record_failures: bool = False) -> dict[str, Any]:
    """Run one study: ``runs`` runs per value, the convergence rate per value.

    Args:
        name: one of ``STUDIES``.
        values: the x values (default: the study's).
        mode: occlusion only, "remove" or "move".
        baselines: names from ``navigation.BASELINES``, each run on the same worlds and seeds.
        executor, workers: where the runs go (``parallel.open_pool``).
        record_dir, record_failures: recordings of the runs, as ``navigation.navigation``'s
            (their names carry the study's value: ``run001-seed0-lighting0.6.rrd``).

    Returns:
        {"experiment", "study", "x", "values", "rates", "ci_low", "ci_high", "successes",
        "runs", "alpha", "runs_detail": {value: [...]}, "baselines": {name: {"leaf_options",
        "rates", "ci_low", "ci_high", "successes", "runs_detail"}}, ...}.
    """
    if name not in STUDIES:
        raise ValueError(f"unknown study {name!r}; known: {list(STUDIES)}")
    check_baselines(baselines)
    xlabel, defaults = STUDIES[name]
    values = tuple(values) if values is not None else defaults
    setup = prepare(world, path, embodiment_name, features, tree, max_steps, cache, quiet)
    margin = embodiment(embodiment_name).robot.radius + 0.05
    starts = sample_starts(setup.world, setup.path, runs, seed, margin)
    methods = ("", *baselines)
    threshold = min_matches(setup.tree, embodiment_name)  # a bad tree fails before the runs
    jobs = []
    for method in methods:
        for value in values:
            for r in range(runs):
                job = RunJob(r + 1, setup.world, embodiment_name, starts[r], seed + r,
                             setup.max_steps, baseline=method, record=recording_file(
                                 record_dir, r + 1, seed + r, f"{name}{value:g}", method),
                             record_failures=record_failures)
                jobs.append(_vary(name, job, setup.world, setup.path, value, mode))
    reports = run_jobs(navigation_run, jobs, workers, f"{name} {setup.world.name}", quiet,
                       executor=executor, shared=setup.payload)
    spacing = location_spacing(setup.taught, setup.path)
    per_value = len(values) * runs
    curves = {m: study_curve([run_detail(r, spacing, threshold)
                         for r in reports[k * per_value:(k + 1) * per_value]], values, runs)
              for k, m in enumerate(methods)}
    main = curves.pop("")
    return {"experiment": name, "study": name, "x": xlabel, "world": setup.world_file,
            "path": setup.path.name, "embodiment": embodiment_name, "seed": seed,
            "runs": runs, "alpha": ALPHA, "values": list(values),
            **({"mode": mode} if name == "occlusion" else {}), **main,
            "baselines": {m: {"leaf_options": BASELINES[m], **c} for m, c in curves.items()}}


def study_curve(rows: list[dict[str, Any]], values: tuple[float, ...], runs: int
           ) -> dict[str, Any]:
    """Rates, limits and successes per value, and the runs of each value."""
    curve: dict[str, Any] = {"rates": [], "ci_low": [], "ci_high": [], "successes": [],
                             "runs_detail": {}}
    for k, value in enumerate(values):
        chunk = rows[k * runs:(k + 1) * runs]
        curve["runs_detail"][f"{value:g}"] = chunk
        stats = rate_with_limits([d["success"] for d in chunk], ALPHA)
        for key, stat in (("rates", "rate"), ("ci_low", "ci_low"), ("ci_high", "ci_high"),
                          ("successes", "successes")):
            curve[key].append(stats[stat])
    return curve


def _vary(name: str, job: RunJob, world: WorldSpec, path: PathSpec, value: float,
          mode: str) -> RunJob:
    if name == "occlusion":
        return replace(job, world=occlude(world, value, job.seed, mode))
    if name == "lighting":
        return replace(job, driver_options={"lighting": value * world.lighting})
    if name == "moving-obstacles":
        return replace(job, world=add_people(world, path, int(value), job.seed))
    return replace(job, kidnap_after=int(value))


def table(result: dict[str, Any]) -> str:
    """The study's curve as text."""
    lines = [f"{result['study']} ({result['runs']} runs per value): {result['x']}"]
    for v, k, r, lo, hi in zip(result["values"], result["successes"], result["rates"],
                               result["ci_low"], result["ci_high"], strict=True):
        lines.append(f"  {v:>6g}: {k:>3}/{result['runs']} = {r:.2f}  [{lo:.3f}, {hi:.3f}]")
    for baseline, b in result.get("baselines", {}).items():
        lines.append(f"  baseline {baseline}: " + ", ".join(
            f"{v:g}: {k}/{result['runs']}" for v, k in zip(result["values"], b["successes"],
                                                           strict=True)))
    return "\n".join(lines)


def axis_label(result: dict[str, Any]) -> str:
    """The x axis of a study's figure, with its unit."""
    if result["study"] == "occlusion":
        done = "moved 1-2 m along their wall" if result.get("mode") == "move" else "removed"
        return f"landmarks {done} after teaching (fraction of all landmarks)"
    return AXES.get(result["study"], result["x"])


def plot(result: dict[str, Any]) -> Figure:
    """Convergence rate against the study's value, with Clopper-Pearson limits as error bars,
    one curve per method (the thesis' and each baseline)."""
    from vtm_bt.drawing.charts import Series, legend_outside, line_plot, new_figure

    xs = [float(v) for v in result["values"]]
    series = [Series(method_label(name), xs, r["rates"], r["ci_low"], r["ci_high"],
                     color=method_color(name), dashed=bool(name), width=1.4 if name else 2.0)
              for name, r in [("", result), *result.get("baselines", {}).items()]]
    gaps = np.diff(sorted(set(xs)))
    dodge = 0.06 * (float(gaps.min()) if len(gaps) else 1.0) if len(series) > 1 else 0.0
    labels = [f"{v:g}" for v in xs]
    if result["study"] == "kidnapped":
        labels = ["never" if v == 0 else label for v, label in zip(xs, labels, strict=True)]
    fig, axes = new_figure(7.5, 4.2)
    ax = axes[0, 0]
    fig.suptitle(f"{TITLES.get(result['study'], result['study'])}: {setting(result)}, "
                 f"{count(result['runs'], 'run')} per value")
    handles = line_plot(ax, series, axis_label(result), "convergence rate\n"
                        "(fraction of runs reaching the target)",
                        title=f"error bars: Clopper-Pearson limits, {confidence(result['alpha'])}",
                        limits="bars", xticks=xs, xticklabels=labels, dodge=dodge)
    ax.title.set_fontsize("medium")
    if len(xs) == 1:
        ax.set_xlim(xs[0] - 1.0, xs[0] + 1.0)
    legend_outside(fig, handles, where="bottom", columns=min(len(handles), 4), title="method")
    return fig
