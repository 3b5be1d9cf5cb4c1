"""Benchmark: what a Rerun recording costs a run - wall time and file size.

    python benchmarks/recording.py [--repeats 3] [--seed 3] [--start 1.2,2.9,10]
                                   [--json OUT]

The lounge (worlds/lounge.yaml, path kitchen) with the Nao and its navigation tree, the map
taught once (the experiments' cache) and indexed once, runs ``--repeats`` times without and
with ``--record`` (``run_tree(record_file=...)``), alternated so that a change in the
machine's load hits both. rerun is imported once before the timing (it costs a first
recording about 0.7 s, measured apart as ``rerun_import_s``). Each time is the wall time of
the whole ``run_tree`` call, the recording's closing included; the ratio is the median with
over the median without (the fastest of each is kept too: on a shared machine the load of
others' work moves single runs by a factor of two). The size is the .rrd's megabytes per
simulated minute of the run. The runs with and without a recording must end the same (the
recording only observes).

Writes {"config", "results": {"without", "with": {"seconds", "median_s", "min_s"}, "ratio",
"rerun_import_s", "rrd_mb", "sim_minutes", "ticks", "images", "mb_per_sim_minute",
"identical_runs"}} (default benchmarks/results/recording.json) and prints a summary.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import vtm_bt  # noqa: E402
from vtm_bt import shipped  # noqa: E402
from vtm_bt.experiments.common import cached_map  # noqa: E402
from vtm_bt.geometry import Pose  # noqa: E402
from vtm_bt.jobs import run_tree  # noqa: E402
from vtm_bt.localisation.indexed_map import IndexedMap  # noqa: E402
from vtm_bt.mapping.mapfile import load_map  # noqa: E402
from vtm_bt.world.loader import load_world  # noqa: E402

WORLD, TREE = "lounge", "nao_navigate"


def outcome(report: dict[str, Any]) -> dict[str, Any]:
    """A report without its wall time (the only part recording may change)."""
    return {k: v for k, v in report.items() if "wall" not in k}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs each way (default 3)")
    parser.add_argument("--seed", type=int, default=3, help="the run's seed (default 3)")
    parser.add_argument("--start", default="1.2,2.9,10", help="X,Y,DEG (default 1.2,2.9,10)")
    parser.add_argument("--cache", help="taught-map cache (default ~/.cache/vtm-bt)")
    parser.add_argument("--json", type=Path, default=ROOT / "benchmarks" / "results" /
                        "recording.json", help="write the results here")
    args = parser.parse_args(argv)
    x, y, deg = (float(v) for v in args.start.split(","))
    start = Pose.from_degrees(x, y, deg)
    world_file = shipped.path("worlds", WORLD)
    world = load_world(world_file)
    map_file = cached_map(WORLD, None, "nao", "orb", args.cache, quiet=True)
    indexed = IndexedMap.from_map(load_map(map_file))
    tree = shipped.path("trees", TREE)
    started = time.perf_counter()
    import rerun  # noqa: F401 - once, before the timing

    import_s = time.perf_counter() - started
    times: dict[str, list[float]] = {"without": [], "with": []}
    reports: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as folder:
        rrd = Path(folder) / "run.rrd"
        for k in range(args.repeats):
            for way in times:  # alternated: drift hits both
                started = time.perf_counter()
                report = run_tree(tree, world, indexed, start=start, seed=args.seed,
                                  record_file=rrd if way == "with" else None)
                times[way].append(time.perf_counter() - started)
                reports.append(outcome(report))
                print(f"[{way}, repeat {k + 1}] {times[way][-1]:.2f} s, {report['ticks']} "
                      f"ticks, {report['sim_time_s']:.0f} simulated s", file=sys.stderr)
        size_mb = rrd.stat().st_size / 1e6
        images = count_images(rrd)
    last = reports[-1]
    minutes = last["sim_time_s"] / 60.0
    medians = {way: statistics.median(t) for way, t in times.items()}
    result = {
        "config": {"world": WORLD, "tree": TREE, "embodiment": "nao", "features": "orb",
                   "seed": args.seed, "start": [x, y, deg], "repeats": args.repeats,
                   "vtm_bt": vtm_bt.__version__, "rerun_sdk": rerun.__version__,
                   "python": platform.python_version(), "cpus": os.cpu_count()},
        "results": {**{way: {"seconds": [round(t, 2) for t in times[way]],
                             "median_s": round(medians[way], 2),
                             "min_s": round(min(times[way]), 2)} for way in times},
                    "ratio": round(medians["with"] / medians["without"], 3),
                    "rerun_import_s": round(import_s, 2),
                    "rrd_mb": round(size_mb, 2), "sim_minutes": round(minutes, 2),
                    "ticks": last["ticks"], "reached": last["reached"], "images": images,
                    "mb_per_sim_minute": round(size_mb / minutes, 2),
                    "identical_runs": all(r == reports[0] for r in reports)}}
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=1) + "\n")
    r = result["results"]
    print(f"lounge run ({r['ticks']} ticks, {r['sim_minutes']} simulated min): without "
          f"{r['without']['median_s']} s, with --record {r['with']['median_s']} s "
          f"(x{r['ratio']}); {r['rrd_mb']} MB = {r['mb_per_sim_minute']} MB per simulated "
          f"minute, {images} images; identical runs: {r['identical_runs']}")
    return 0


def count_images(rrd: Path) -> int:
    """Camera image rows in a recording (rerun's own reader)."""
    import rerun as rr

    return sum(chunk.num_rows for chunk in rr.chunk.RrdReader(rrd).stream().to_chunks()
               if chunk.entity_path.count("/") == 2 and chunk.entity_path.startswith("/camera/")
               and not chunk.is_static)


if __name__ == "__main__":
    raise SystemExit(main())
