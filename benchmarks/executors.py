"""Benchmark: runs per minute of an experiment with local processes and on a Dask LocalCluster
on this machine, and what the cluster costs per run.

    python benchmarks/executors.py [--runs 8] [--max-steps 3] [--workers 2] [--repeats 5]
                                   [--empty 200] [--json OUT]

The same navigation experiment (the U maze's u6 path: ``--runs`` runs of ``--max-steps`` visual
steps, its map taught once into a temporary cache) runs ``--repeats`` times with each executor,
alternated so that a change in the machine's load hits both:

- ``processes``: the default executor and the baseline, a spawn pool of ``--workers``
  processes started for every experiment;
- ``dask``: a ``distributed.LocalCluster`` of ``--workers`` worker processes with one thread
  each, started once (a cluster outlives experiments); every experiment connects a client to it,
  scatters the payload and submits its runs (``--executor dask://HOST:PORT``).

Each time is the wall time of the whole ``navigation()`` call; runs per minute are ``--runs``
over the median time. A run's own wall seconds (``mean_wall_seconds``, the tree's run alone)
vary with the machine's load, so the overhead per run is measured against them repeat by
repeat: time x workers / runs - a run's wall seconds, the worker time per run spent outside
the runs (the client's preparation, starting the pool or connecting, sending the payload,
unpacking and indexing the map, loading the tree, workers idle at the end), the median over
the repeats. Then
``--empty`` jobs that do nothing (``abs``) go through ``run_jobs`` with each executor,
``--repeats`` times: the median milliseconds per job are what the executor itself costs a job
(with processes, starting the pool included). Every result must be the same but the wall
times.

Writes {"config": ..., "results": {executor: {"seconds", "median_s", "runs_per_min",
"mean_run_wall_s", "overhead_per_run_s", "empty_job_ms"}}, "identical_results",
"dask_over_processes"} (default benchmarks/results/executors.json) and prints a table.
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

import distributed  # noqa: E402

import vtm_bt  # noqa: E402
from vtm_bt.experiments.common import cached_map  # noqa: E402
from vtm_bt.experiments.navigation import navigation  # noqa: E402
from vtm_bt.experiments.parallel import run_jobs  # noqa: E402

WORLD, PATH = "u_maze", "u6"


def without_wall_times(value: Any) -> Any:
    """A result without its wall times (the only part that may differ by executor)."""
    if isinstance(value, dict):
        return {k: without_wall_times(v) for k, v in value.items() if "wall" not in k}
    if isinstance(value, list):
        return [without_wall_times(v) for v in value]
    return value


def timed(executor: str, args: argparse.Namespace, cache: str) -> tuple[float, dict[str, Any]]:
    """Seconds of one navigation experiment with its runs on ``executor``, and its result."""
    workers = args.workers if executor == "processes" else None
    started = time.perf_counter()
    result = navigation(WORLD, runs=args.runs, path=PATH, max_steps=args.max_steps, cache=cache,
                        quiet=True, executor=executor, workers=workers)
    return time.perf_counter() - started, result


def empty_job_ms(executor: str, args: argparse.Namespace) -> float:
    """Median milliseconds per job of ``--empty`` jobs that do nothing, run on ``executor``."""
    workers = args.workers if executor == "processes" else None
    times = []
    for _ in range(args.repeats):
        started = time.perf_counter()
        run_jobs(abs, range(args.empty), workers, quiet=True, executor=executor)
        times.append(time.perf_counter() - started)
    return 1000.0 * statistics.median(times) / args.empty


def summarise(times: list[float], results: list[dict[str, Any]], empty_ms: float,
              args: argparse.Namespace) -> dict[str, Any]:
    """One executor's row: its times, runs per minute, a run's wall seconds and the overhead
    per run, each the median over the repeats."""
    walls = [r["summary"]["mean_wall_seconds"] for r in results]
    overheads = [t * args.workers / args.runs - w for t, w in zip(times, walls, strict=True)]
    median = statistics.median(times)
    return {"seconds": [round(t, 2) for t in times], "median_s": round(median, 2),
            "runs_per_min": round(60.0 * args.runs / median, 1),
            "mean_run_wall_s": round(statistics.median(walls), 2),
            "overhead_per_run_s": round(statistics.median(overheads), 2),
            "empty_job_ms": round(empty_ms, 2)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=8, help="runs per experiment (default 8)")
    parser.add_argument("--max-steps", type=int, default=3,
                        help="visual steps per run (default 3: a few seconds a run)")
    parser.add_argument("--workers", type=int, default=2,
                        help="worker processes of either executor (default 2)")
    parser.add_argument("--repeats", type=int, default=5,
                        help="experiments per executor (default 5)")
    parser.add_argument("--empty", type=int, default=200,
                        help="jobs that do nothing, per executor and repeat (default 200)")
    parser.add_argument("--json", type=Path, default=ROOT / "benchmarks" / "results" /
                        "executors.json", help="write the results here")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as cache, \
            distributed.LocalCluster(n_workers=args.workers, threads_per_worker=1,
                                     processes=True, dashboard_address=":0") as cluster:
        started = time.perf_counter()
        cached_map(WORLD, PATH, "nao", "orb", cache, quiet=True)
        print(f"taught {WORLD}/{PATH} in {time.perf_counter() - started:.1f} s",
              file=sys.stderr)
        executors = {"processes": "processes",
                     "dask": "dask://" + cluster.scheduler_address.removeprefix("tcp://")}
        times: dict[str, list[float]] = {name: [] for name in executors}
        results: dict[str, list[dict[str, Any]]] = {name: [] for name in executors}
        for k in range(args.repeats):
            for name, executor in executors.items():  # alternated: drift hits both
                took, result = timed(executor, args, cache)
                times[name].append(took)
                results[name].append(result)
                print(f"[{name}, repeat {k + 1}] {took:.1f} s, "
                      f"{result['summary']['mean_wall_seconds']:.2f} s a run", file=sys.stderr)
        empty = {name: empty_job_ms(executor, args) for name, executor in executors.items()}
    reference = without_wall_times(results["processes"][0])
    same = all(without_wall_times(r) == reference for rs in results.values() for r in rs)
    table = {name: summarise(times[name], results[name], empty[name], args)
             for name in executors}
    ratio = table["dask"]["median_s"] / table["processes"]["median_s"]
    print(f"{'executor':<10} {'median s':>9} {'runs/min':>9} {'run wall s':>11} "
          f"{'overhead/run s':>15} {'empty job ms':>13}")
    for name, row in table.items():
        print(f"{name:<10} {row['median_s']:>9.2f} {row['runs_per_min']:>9.1f} "
              f"{row['mean_run_wall_s']:>11.2f} {row['overhead_per_run_s']:>15.2f} "
              f"{row['empty_job_ms']:>13.2f}")
    print(f"dask / processes: {ratio:.3f} of the time; results "
          f"{'identical' if same else 'DIFFERENT'} but the wall times")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        config = {"world": WORLD, "path": PATH, "runs": args.runs, "max_steps": args.max_steps,
                  "workers": args.workers, "repeats": args.repeats, "empty": args.empty,
                  "cores": len(os.sched_getaffinity(0)), "python": platform.python_version(),
                  "vtm_bt": vtm_bt.__version__, "distributed": distributed.__version__}
        report = {"config": config, "results": table, "identical_results": same,
                  "dask_over_processes": round(ratio, 3)}
        args.json.write_text(json.dumps(report, indent=1) + "\n")
        print(f"written to {args.json}", file=sys.stderr)
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
