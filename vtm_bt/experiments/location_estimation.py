"""Experiment 2 (thesis section 5.2): nearest-neighbour location estimation on a 9-location path.

The path is taught once; then ``passes`` seeded passes run along it as in experiment 1 (the robot
given its true location, correcting against it and walking on with walk noise), and at every
location the look-around's detections are stored. Offline, every observation is classified by
eq. 4.7 with each property subset, and by the baselines (most matches, and a bag of visual words
over the views taught at each location);
a classification counts as a success within n when it is at most n locations from the true
one. The random baseline is a uniform guess among the L locations.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from vtm_bt.experiments.common import cached_map, count, resolve_world, setting
from vtm_bt.experiments.parallel import Pool, run_jobs
from vtm_bt.experiments.path_formation import PassJob, repeat_pass
from vtm_bt.experiments.payload import pack
from vtm_bt.experiments.stats import random_within_rates, within_rates
from vtm_bt.localisation.bag_of_words import BagOfWords
from vtm_bt.localisation.estimate import estimate_location, most_matches
from vtm_bt.mapping.mapfile import load_map
from vtm_bt.vision.detection import PROPERTY_NAMES
from vtm_bt.world.loader import load_world

if TYPE_CHECKING:
    from matplotlib.figure import Figure

SUBSETS: dict[str, tuple[str, ...]] = {
    "all five": PROPERTY_NAMES,
    "without angles": ("cov_x", "cov_y", "cov_xy"),
    "without cov_xy": ("body_x", "body_y", "cov_x", "cov_y"),
    "variances only": ("cov_x", "cov_y"),
}
"""Figure 5.4's curves: which properties eq. 4.6 compares (every curve keeps the variances)."""

NEIGHBOURS = (0, 1, 2, 3, 4)
SUBSET_COLORS = {"all five": 0, "without angles": 4, "without cov_xy": 5, "variances only": 6}
BASELINE_COLORS = {"random": 7, "most matches": 1, "bag of words": 2}
"""Indices into ``charts.COLORS``; the baselines share navigation's colours."""


def location_estimation(world: str = "maze9", path: str | None = "maze9", passes: int = 30,
                        seed: int = 0, embodiment_name: str = "nao", features: str = "orb",
                        subsets: tuple[str, ...] = tuple(SUBSETS), scale: str = "log",
                        words: int = 200, neighbours: tuple[int, ...] = NEIGHBOURS,
                        cache: str | None = None, workers: int | None = None,
                        quiet: bool = False,
                        executor: str | Pool = "processes") -> dict[str, Any]:
    """Experiment 2: success rate within n locations per property subset, with baselines.

    Args:
        passes: seeded passes (pass r has seed ``seed + r``).
        subsets: names from ``SUBSETS``.
        scale: the property scale eq. 4.7 uses ("log" or "raw").
        words: visual words of the bag-of-words baseline.
        executor, workers: where the passes go (``parallel.open_pool``).

    Returns:
        {"experiment", "world", "path", "passes", "locations", "observations", "neighbours",
        "rates": {subset: [rate per n]}, "baselines": {"random", "most matches",
        "bag of words"}: [rate per n], "best_subset", "failed_estimates": {subset: count}}.
    """
    unknown = [s for s in subsets if s not in SUBSETS]
    if unknown:
        raise ValueError(f"unknown subsets {unknown}; known: {list(SUBSETS)}")
    world_file = str(resolve_world(world))
    map_file = str(cached_map(world_file, path, embodiment_name, features, cache, quiet))
    taught = load_map(map_file)
    locations = sorted(taught.locations, key=lambda loc: loc.index)
    bow = BagOfWords.fit(np.concatenate([m.descriptors for m in taught.models]), locations,
                         words, seed)
    spec = load_world(world_file)
    jobs = [PassJob(spec, embodiment_name, "eq4.9", seed + r, vocabulary=bow.vocabulary.centres)
            for r in range(passes)]
    runs = run_jobs(repeat_pass, jobs, workers, "location estimation", quiet,
                    executor=executor, shared=pack(map_file, spec))
    stops = [s for run in runs for s in run["stops"]]
    true = [s["location"] for s in stops]
    rates, failed = {}, {}
    for name in subsets:
        guesses = [estimate_location(s["detections"], locations, properties=SUBSETS[name],
                                     scale=scale).location for s in stops]
        rates[name] = [round(r, 4) for r in within_rates(true, guesses, neighbours)]
        failed[name] = sum(g is None for g in guesses)
    matched = [most_matches(s["detections"], locations).location for s in stops]
    worded = [bow.estimate_counts(np.array(s["words"])).location for s in stops]
    baselines = {"random": [round(r, 4) for r in random_within_rates(len(locations),
                                                                     neighbours)],
                 "most matches": [round(r, 4) for r in within_rates(true, matched, neighbours)],
                 "bag of words": [round(r, 4) for r in within_rates(true, worded, neighbours)]}
    best = max(rates, key=lambda k: (rates[k][0], rates[k][min(1, len(neighbours) - 1)]))
    return {"experiment": "location-estimation", "world": world_file, "path": taught.path,
            "embodiment": embodiment_name, "seed": seed, "passes": passes, "scale": scale,
            "locations": len(locations), "observations": len(stops),
            "neighbours": list(neighbours), "rates": rates, "baselines": baselines,
            "best_subset": best, "failed_estimates": failed,
            "mean_deviation_m": round(float(np.mean([s["distance"] for s in stops])), 4)}


def table(result: dict[str, Any]) -> str:
    """Success rate per n, one row per subset and baseline."""
    head = "".join(f"{'n=' + str(n):>8}" for n in result["neighbours"])
    lines = [f"{result['observations']} observations at {result['locations']} locations "
             f"({result['passes']} passes)", f"{'':<18}{head}"]
    for name, rates in [*result["rates"].items(), *result["baselines"].items()]:
        lines.append(f"{name:<18}" + "".join(f"{r:>8.3f}" for r in rates))
    lines.append(f"best subset: {result['best_subset']}")
    return "\n".join(lines)


def plot(result: dict[str, Any]) -> Figure:
    """Figure 5.4: success rate within n locations against n, one curve per property subset
    of eq. 4.7, the baselines dashed."""
    from vtm_bt.drawing.charts import (
        COLORS,
        MARKERS,
        Series,
        legend_outside,
        line_plot,
        new_figure,
    )

    xs = [float(n) for n in result["neighbours"]]
    subsets = [(f"eq. 4.7, {name}", rates, COLORS[SUBSET_COLORS.get(name, 8)])
               for name, rates in result["rates"].items()]
    # the subsets' curves meet (at 1 above all): discs, each smaller than the one before, so
    # a point shared by several shows as rings; the baselines small, dashed, other shapes
    series = [Series(label, xs, rates, color=color, marker="o", width=1.8,
                     marker_size=13.0 - 7.5 * i / max(len(subsets) - 1, 1))
              for i, (label, rates, color) in enumerate(subsets)]
    series += [Series(f"{name} (baseline)", xs, rates, color=COLORS[BASELINE_COLORS.get(name, 9)],
                      dashed=True, marker=MARKERS[1 + i % (len(MARKERS) - 1)], marker_size=4.5,
                      width=1.3) for i, (name, rates) in enumerate(result["baselines"].items())]
    fig, axes = new_figure(7.5, 4.6)
    fig.suptitle(f"Location estimation: {setting(result)}, {count(result['passes'], 'pass')}")
    handles = line_plot(
        axes[0, 0], series, "n: locations between the estimate and the true location",
        "success rate within n locations\n(fraction of observations)",
        title=f"{count(result['observations'], 'observation')} at "
              f"{count(result['locations'], 'location')}",
        xticks=xs, xticklabels=[f"{n:g}" for n in xs])
    axes[0, 0].title.set_fontsize("medium")
    legend_outside(fig, handles, where="bottom", columns=min(len(handles), 4))
    return fig
