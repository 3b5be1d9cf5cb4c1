"""``vtm-bt experiment NAME``: parse the options, run the experiment, print its table, write
``--json`` and ``--plot``. ``--quick`` shrinks every experiment to a smoke test on the U maze.

Hooked into the main parser by ``add_experiment_parser(subparsers)``.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path
from typing import Any

from vtm_bt.images import write_image

NAMES = ("path-formation", "location-estimation", "navigation", "occlusion", "lighting",
         "moving-obstacles", "kidnapped")
QUICK_WORLD, QUICK_PATH = "u_maze", "u6"


def add_experiment_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``experiment`` verb to the ``vtm-bt`` sub-command parsers."""
    e = subparsers.add_parser("experiment", help="run a thesis experiment or a robustness "
                              "study over many seeded simulated runs")
    e.add_argument("name", choices=NAMES)
    e.add_argument("--world", help="world file or shipped name (default: the experiment's)")
    e.add_argument("--path", help="path of the world (default: the experiment's / the only)")
    e.add_argument("--embodiment", default="nao")
    e.add_argument("--features", default="orb")
    e.add_argument("--tree", help="tree file (default: trees/<embodiment>_navigate.yaml)")
    e.add_argument("--runs", type=int, help="runs (passes for experiments 1-2; per value "
                   "for studies)")
    e.add_argument("--seed", type=int, default=0)
    e.add_argument("--values", help="comma-separated study values")
    e.add_argument("--mode", choices=("remove", "move"), default="remove",
                   help="occlusion: remove or move the chosen landmarks")
    e.add_argument("--baselines", default="none",
                   help="navigation and studies: comma-separated peers run on the same seeds "
                   "(most-matches, bag-of-words, bearnav), 'all' or 'none' (default: none; "
                   "'all' takes four times as long or more)")
    e.add_argument("--max-steps", type=int)
    e.add_argument("--workers", type=int, help="processes (default: one per core)")
    e.add_argument("--cache", help="taught-map cache folder (default ~/.cache/vtm-bt)")
    e.add_argument("--json", help="write the result here")
    e.add_argument("--plot", help="write the figure here (.png)")
    e.add_argument("--quick", action="store_true", help="a smoke test: tiny runs, U maze")
    e.add_argument("--quiet", action="store_true", help="no progress bars")
    e.set_defaults(func=cmd_experiment)
    return e


def _values(text: str | None) -> tuple[float, ...] | None:
    if text is None:
        return None
    from vtm_bt.errors import InputError

    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if not values or not all(math.isfinite(v) for v in values):
        raise InputError("--values", None, f"comma-separated numbers, got {text!r}")
    return values


def parse_baselines(text: str) -> tuple[str, ...]:
    """The ``--baselines`` names: "all", "none" or a comma-separated list."""
    from vtm_bt.errors import InputError
    from vtm_bt.experiments.navigation import BASELINES, check_baselines

    if text == "all":
        return tuple(BASELINES)
    if text == "none":
        return ()
    try:
        return check_baselines(tuple(n.strip() for n in text.split(",")))
    except ValueError:
        raise InputError("--baselines", None, f"'all', 'none' or some of "
                         f"{', '.join(BASELINES)}, got {text!r}") from None


def run_experiment(args: argparse.Namespace) -> tuple[dict[str, Any], Any, Any]:
    """(result, table function, plot function) of the experiment the arguments name."""
    common = {"seed": args.seed, "cache": args.cache, "workers": args.workers,
              "quiet": args.quiet, "embodiment_name": args.embodiment,
              "features": args.features}
    quick = args.quick
    world = args.world or (QUICK_WORLD if quick else None)
    path = args.path or (QUICK_PATH if quick and not args.world else None)
    if args.name == "path-formation":
        from vtm_bt.experiments import path_formation as m

        paths = (path,) if path else ("u6", "u11")
        return m.path_formation(world or "u_maze", paths, runs=args.runs or (1 if quick else 10),
                                **common), m.table, m.plot
    if args.name == "location-estimation":
        from vtm_bt.experiments import location_estimation as m

        extra = {"subsets": ("variances only",), "words": 32} if quick else {}
        return m.location_estimation(world or "maze9", path if world else "maze9",
                                     passes=args.runs or (1 if quick else 30), **extra,
                                     **common), m.table, m.plot
    steps = args.max_steps or (3 if quick else None)
    runs = args.runs or (2 if quick else 20)
    nav = {"world": world or "lounge", "path": path, "tree": args.tree, "max_steps": steps,
           "runs": runs, "baselines": parse_baselines(args.baselines), **common}
    if args.name == "navigation":
        from vtm_bt.experiments import navigation as m

        return m.navigation(**nav), m.table, m.plot
    from vtm_bt.experiments import studies as m

    values = _values(args.values)
    if values is None and quick:
        values = (m.STUDIES[args.name][1][2],)
    return m.study(args.name, values=values, mode=args.mode, **nav), m.table, m.plot


def cmd_experiment(args: argparse.Namespace) -> int:
    """Run ``vtm-bt experiment``; exit 0 (the numbers are the result, not a verdict)."""
    started = time.monotonic()
    result, table, plot = run_experiment(args)
    result["wall_time_s"] = round(time.monotonic() - started, 1)
    print(table(result))
    print(f"{args.name} took {result['wall_time_s']:.1f} s")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
        print(f"results written to {args.json}")
    if args.plot:
        write_image(args.plot, plot(result))
        print(f"figure written to {args.plot}")
    return 0
