"""How far the location estimate lands from the true pose, per property set and scale.

Random poses within ``--offset`` metres of the route (uniform) and +-``--turn`` degrees of its
direction; at each the robot looks around, detects, and every configuration estimates from the
same detections. Prints the median and 90th percentile of the distance from the true position
to the estimated location (metres), and of its component across the route.

    python benchmarks/localisation_accuracy.py worlds/lounge.yaml lounge.vtm --poses 40
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from vtm_bt.drivers.sim import SimDriver
from vtm_bt.embodiment.profiles import embodiment
from vtm_bt.geometry import Pose
from vtm_bt.localisation.estimate import estimate_location
from vtm_bt.localisation.indexed_map import IndexedMap
from vtm_bt.mapping.mapfile import load_map
from vtm_bt.teaching import look_around, route_poses
from vtm_bt.vision.detector import Detector
from vtm_bt.world.loader import load_world

COV = ("cov_x", "cov_y", "cov_xy")
CONFIGS = {
    "raw": {"properties": COV, "scale": "raw"},
    "log": {"properties": COV, "scale": "log"},
    "log+bearing": {"properties": (*COV, "bearing"), "scale": "log"},
    "all five, log": {"properties": ("body_x", "body_y", *COV), "scale": "log"},
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("world")
    ap.add_argument("map")
    ap.add_argument("--poses", type=int, default=40)
    ap.add_argument("--offset", type=float, default=0.4)
    ap.add_argument("--turn", type=float, default=30.0)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--json")
    args = ap.parse_args()
    world, taught = load_world(args.world), load_map(args.map)
    emb = embodiment(taught.embodiment)
    indexed = IndexedMap.from_map(taught)
    detector = Detector(indexed.backend, indexed.bank, min_matches=taught.min_matches)
    driver = SimDriver(world, emb.robot, seed=args.seed)
    stations = route_poses(world.path(taught.path).route, 0.1)
    rng = np.random.default_rng(args.seed)
    errors = {k: [] for k in CONFIGS}
    across = {k: [] for k in CONFIGS}
    started = time.perf_counter()
    for _ in range(args.poses):
        p = stations[rng.integers(len(stations))]
        off = rng.uniform(-args.offset, args.offset)
        x, y = p.x - math.sin(p.theta) * off, p.y + math.cos(p.theta) * off
        driver.teleport(Pose(x, y, p.theta + math.radians(rng.uniform(-args.turn, args.turn))))
        detections = detector.detect(look_around(driver, emb.views))
        for name, config in CONFIGS.items():
            e = estimate_location(detections, taught.locations, **config)
            if e.location is None:
                errors[name].append(math.inf)
                across[name].append(math.inf)
                continue
            at = taught.locations[e.location].pose
            errors[name].append(math.hypot(at.x - x, at.y - y))
            across[name].append(abs(-(at.x - x) * math.sin(p.theta)
                                    + (at.y - y) * math.cos(p.theta)))
    rows = {name: {"median_m": float(np.median(errors[name])),
                   "p90_m": float(np.percentile(errors[name], 90)),
                   "across_median_m": float(np.median(across[name])),
                   "across_p90_m": float(np.percentile(across[name], 90))} for name in CONFIGS}
    print(f"{taught.world}/{taught.path}, {taught.embodiment}, {taught.features.name}: "
          f"{args.poses} poses in {time.perf_counter() - started:.0f} s")
    print(f"{'configuration':>16} {'median':>8} {'p90':>8} {'across':>8} {'p90':>8}")
    for name, r in rows.items():
        print(f"{name:>16} {r['median_m']:8.2f} {r['p90_m']:8.2f} {r['across_median_m']:8.2f} "
              f"{r['across_p90_m']:8.2f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"world": taught.world, "features": taught.features.name,
                       "poses": args.poses, "results": rows}, f, indent=2)


if __name__ == "__main__":
    main()
