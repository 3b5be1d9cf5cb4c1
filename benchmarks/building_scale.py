"""Benchmark: what a map of a whole building costs against the lounge's one path.

    python benchmarks/building_scale.py --embodiment nao --json OUT

Both maps come from the experiments' cache (taught first when missing: the building's every
path, ``teach --all-paths``). In one process, as medians:

- ``load_s``: reading and checking the map file (``load_map``); ``ready_s``: indexing it
  until ``IndexedMap.from_map`` returns (the graph, the neighbourhoods; the merged matcher
  index goes on building in the background) and ``index_s`` until that index is built too;
  medians of ``--repeats``;
- ``detect_ms``: Detect of one frame as a run does it after an estimate at a location: the
  frame rendered at ``--locations`` seeded random locations of the map (the robot at the
  location facing its view heading, every view of the embodiment's look-around), matched
  against the models the pruned search keeps after an estimate there (the lounge: section
  5.3.2's L/4 nearest locations in the map's one index; the building: the neighbourhood's
  models in the neighbourhood's own index); median over frames of the median of
  ``--repeats`` timings, the two maps' frames timed in turn (so that other load on the
  machine falls on both alike); and ``ratio`` building / lounge (target: at most 1.5);
- ``detect_full_ms``: the same frames against every model (the first, global search);
- ``runs``: peak resident memory of whole ``vtm-bt run trees/go_to.yaml --goal`` runs on the
  building, each in a fresh process (``os.wait4``), and their wall times; ``peak_rss_mb`` the
  highest (target: under 1 GB).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vtm_bt.drivers.sim import SimDriver  # noqa: E402
from vtm_bt.embodiment.profiles import embodiment  # noqa: E402
from vtm_bt.experiments.common import cached_map  # noqa: E402
from vtm_bt.localisation.estimate import Estimate  # noqa: E402
from vtm_bt.localisation.indexed_map import IndexedMap  # noqa: E402
from vtm_bt.mapping.mapfile import load_map  # noqa: E402
from vtm_bt.teaching import go_to, look_around  # noqa: E402
from vtm_bt.vision.detector import Detector  # noqa: E402
from vtm_bt.world.loader import load_world  # noqa: E402


def median_s(run, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def interleaved(jobs: list[list[Callable[[], object]]], repeats: int) -> list[list[float]]:
    """The median of ``repeats`` timings (seconds) of every job, the lists' jobs taken in turn
    (a1 b1 a2 b2 ..., then again), so that other load on the machine falls on all alike."""
    times: list[list[list[float]]] = [[[] for _ in batch] for batch in jobs]
    for _ in range(repeats):
        for i in range(max(map(len, jobs))):
            for batch, spent in zip(jobs, times, strict=True):
                if i < len(batch):
                    start = time.perf_counter()
                    batch[i]()
                    spent[i].append(time.perf_counter() - start)
    return [[statistics.median(t) for t in spent] for spent in times]


def prepared(world_name: str, map_file: Path, emb_name: str, locations: int, repeats: int,
             seed: int) -> tuple[dict, list[Callable[[], object]], list[Callable[[], object]]]:
    """The map's load and index times, and one Detect job per frame: pruned (the models the
    search keeps after an estimate at the frame's location, in the index a run uses) and
    full (every model)."""
    world = load_world(ROOT / "worlds" / f"{world_name}.yaml")
    load = median_s(lambda: load_map(map_file), repeats)
    taught = load_map(map_file)
    ready = median_s(lambda: IndexedMap.from_map(taught), repeats)
    index = median_s(lambda: IndexedMap.from_map(taught).bank.index, repeats)
    indexed = IndexedMap.from_map(taught)
    emb = embodiment(emb_name)
    driver = SimDriver(world, emb.robot, seed=seed)
    rng = np.random.default_rng(seed)
    chosen = rng.choice(len(indexed.taught.locations), size=locations, replace=False)
    full_detector = Detector(indexed.backend, indexed.bank)
    pruned, full = [], []
    for at in sorted(int(i) for i in chosen):
        loc = indexed.taught.locations[at]
        go_to(driver, loc.view_pose)
        estimate = Estimate(at, 0.0, loc.is_target, len(loc.detections), 0, "ok")
        subset = indexed.search.objects(indexed.search.candidates(estimate))
        detector = Detector(indexed.backend, indexed.bank_for(subset))
        for frame in look_around(driver, emb.views):
            pruned.append(lambda d=detector, f=frame, s=subset: d.detect_and_describe(f, s))
            full.append(lambda f=frame: full_detector.detect_and_describe(f))
    driver.close()
    facts = {"map": str(map_file), "models": len(indexed.taught.models),
             "locations": len(indexed.taught.locations), "load_s": round(load, 3),
             "ready_s": round(ready, 3), "index_s": round(index, 3), "frames": len(pruned)}
    return facts, pruned, full


def run_rss(map_file: Path, emb_name: str, goal: str, start: str) -> dict:
    """Peak RSS (MB) and wall time of one whole run in a fresh process, and what this process
    held when it started it (``parent_rss_mb``: the peak is only the run's when above it)."""
    parent = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    with tempfile.TemporaryDirectory() as folder:
        command = [sys.executable, "-m", "vtm_bt.cli", "run", str(ROOT / "trees" / "go_to.yaml"),
                   "--world", str(ROOT / "worlds" / "building.yaml"), "--map", str(map_file),
                   "--embodiment", emb_name, "--goal", goal, "--start", start,
                   "--report", str(Path(folder) / "r.json")]
        started = time.perf_counter()
        process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, text=True,
                                   env={**os.environ, "PYTHONPATH": str(ROOT)})
        out = process.stdout.read()
        _, _, usage = os.wait4(process.pid, 0)  # the child's own peak, kB on Linux
        wall = time.perf_counter() - started
        report = json.loads((Path(folder) / "r.json").read_text())
    return {"goal": goal, "start": start, "result": out.strip().splitlines()[-1],
            "reached": report["reached"], "wall_s": round(wall, 1),
            "peak_rss_mb": round(usage.ru_maxrss / 1024, 1), "parent_rss_mb": round(parent, 1)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--embodiment", default="nao", choices=("nao", "pioneer"))
    parser.add_argument("--locations", type=int, default=12,
                        help="random locations of each map whose frames are timed")
    parser.add_argument("--repeats", type=int, default=5, help="timings per frame and load")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--run", action="append", metavar="GOAL@X,Y,DEG",
                        help="a whole building run whose peak memory is measured (repeatable; "
                             "default: kitchen@1.0,5.2,0 and library@3.5,2.2,131)")
    parser.add_argument("--json", type=Path, help="write the results here")
    args = parser.parse_args(argv)
    lounge_map = cached_map("lounge", None, args.embodiment, "orb")
    building_map = cached_map("building", None, args.embodiment, "orb", all_paths=True)
    # The runs first: a child's peak (ru_maxrss) starts at what this process holds when it
    # forks, and after the maps and their indexes are loaded that is more than a run's.
    runs = [run_rss(building_map, args.embodiment, *spec.split("@"))
            for spec in args.run or ["kitchen@1.0,5.2,0", "library@3.5,2.2,131"]]
    lounge, lounge_pruned, lounge_full = prepared(
        "lounge", lounge_map, args.embodiment, args.locations, args.repeats, args.seed)
    building, building_pruned, building_full = prepared(
        "building", building_map, args.embodiment, args.locations, args.repeats, args.seed)
    timed = interleaved([lounge_pruned, building_pruned, lounge_full, building_full],
                        args.repeats)
    for facts, pruned, full in ((lounge, timed[0], timed[2]), (building, timed[1], timed[3])):
        facts["detect_ms"] = round(1000 * statistics.median(pruned), 2)
        facts["detect_full_ms"] = round(1000 * statistics.median(full), 2)
    result = {"embodiment": args.embodiment, "lounge": lounge, "building": building,
              "ratio": round(building["detect_ms"] / lounge["detect_ms"], 2),
              "ratio_full": round(building["detect_full_ms"] / lounge["detect_full_ms"], 2),
              "runs": runs, "peak_rss_mb": max(r["peak_rss_mb"] for r in runs)}
    print(json.dumps(result, indent=1))
    if args.json:
        args.json.write_text(json.dumps(result, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
