"""``vtm-bt experiment NAME``: parse the options, run the experiment, print its table, write
``--json`` and ``--plot``. ``--quick`` shrinks every experiment to a smoke test on the U maze.

``vtm-bt experiment replot RESULT.json [-o FIG.png]`` redraws the figure of saved results
without running anything. Every experiment's ``plot(result)`` returns a matplotlib Figure;
``charts.save_figure`` writes it as .png, .svg or .pdf by the file's extension.

Hooked into the main parser by ``add_experiment_parser(subparsers)``.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from vtm_bt.experiments.parallel import Pool, open_pool, parse_executor
from vtm_bt.experiments.runs_table import runs_csv, runs_rows
from vtm_bt.jobs import positive_int, seed_argument
from vtm_bt.outputs import check_output, write_text_or_keep

if TYPE_CHECKING:
    from matplotlib.figure import Figure

NAMES = ("path-formation", "location-estimation", "navigation", "occlusion", "lighting",
         "moving-obstacles", "kidnapped")
QUICK_WORLD, QUICK_PATH = "u_maze", "u6"

HELP = {"path-formation": "experiment 1: trained vs reached poses along the U maze's paths",
        "location-estimation": "experiment 2: location estimation within n locations",
        "navigation": "experiment 3: convergence to the target from random starts",
        "occlusion": "study: landmarks removed or moved after teaching",
        "lighting": "study: scene brightness against the taught brightness",
        "moving-obstacles": "study: people walking across the route",
        "kidnapped": "study: the robot teleported once on the way"}
"""The one-line help of each experiment's sub-command."""


def add_experiment_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``experiment`` verb to the ``vtm-bt`` sub-command parsers: one sub-command per
    experiment (``NAMES``), sharing the options, and ``replot``."""
    e = subparsers.add_parser("experiment", help="run a thesis experiment or a robustness "
                              "study over many seeded simulated runs, or redraw the figure of "
                              "a saved result")
    names = e.add_subparsers(dest="name", required=True, metavar="NAME",
                             title="experiments (and replot)")
    shared = _experiment_options()
    for name in NAMES:
        n = names.add_parser(name, parents=[shared], help=HELP[name])
        n.set_defaults(func=cmd_experiment)
    r = names.add_parser("replot", help="redraw the figure of saved experiment results "
                         "(--json files) without running anything")
    r.add_argument("results", nargs="+", metavar="RESULT.json",
                   help="experiment result files written by --json")
    r.add_argument("-o", "--output", metavar="FIG",
                   help="the figure (.png, .svg or .pdf by its extension; default: the "
                   "result's name with .png); only with one result")
    r.set_defaults(func=cmd_replot)
    return e


def _experiment_options() -> argparse.ArgumentParser:
    """The options every experiment takes (a parent parser)."""
    e = argparse.ArgumentParser(add_help=False)
    e.add_argument("--world", help="world file or shipped name (default: the experiment's)")
    e.add_argument("--path", help="path of the world (default: the experiment's / the only)")
    e.add_argument("--embodiment", default="nao",
                   help="nao or pioneer: the robot and its leaf bindings (default nao)")
    e.add_argument("--features", default="orb",
                   help="feature backend of the taught maps, NAME or NAME:KEY=VALUE,... "
                        "(default orb)")
    e.add_argument("--tree", help="tree file or shipped tree name (default: "
                   "<embodiment>_navigate)")
    e.add_argument("--runs", type=positive_int, help="runs (passes for experiments 1-2; per value "
                   "for studies)")
    e.add_argument("--seed", type=seed_argument, default=0,
                   help="seeds the start poses, and run r (from 1) the simulator with SEED + r - 1 "
                        "(default 0)")
    e.add_argument("--values", help="comma-separated study values: occlusion the fraction of "
                   "landmarks changed (0-1), lighting brightness over the taught (e.g. 0.6), "
                   "moving-obstacles people crossing (count), kidnapped steps before the "
                   "kidnapping (0: never)")
    e.add_argument("--mode", choices=("remove", "move"), default="remove",
                   help="occlusion: remove or move the chosen landmarks")
    e.add_argument("--baselines", default="none",
                   help="navigation and studies: comma-separated peers run on the same seeds "
                   "(most-matches, bag-of-words, bearnav), 'all' or 'none' (default: none; "
                   "'all' takes four times as long or more)")
    e.add_argument("--max-steps", type=positive_int,
                   help="visual steps per run before giving up (default: three times the "
                        "route's, plus 20)")
    e.add_argument("--executor", type=parse_executor, default="processes",
                   metavar="local|processes|dask://HOST:PORT",
                   help="where the runs go: this process, local processes (the default) or the "
                   "workers of a Dask scheduler (the dask extra; docs/scaling.md)")
    e.add_argument("--workers", type=positive_int, help="processes of --executor processes "
                   "(default: one per core)")
    e.add_argument("--cache", help="taught-map cache folder (default ~/.cache/vtm-bt)")
    e.add_argument("--record-dir", metavar="DIR", help="navigation and studies: a Rerun "
                   "recording of every run in DIR (the viz extra; run003-seed2.rrd, named in "
                   "the runs table's recording column); workers write them, so a Dask "
                   "cluster's workers need DIR too")
    e.add_argument("--record-failures", action="store_true",
                   help="with --record-dir: keep only the recordings of the runs that failed")
    e.add_argument("--goals", choices=("random",), help="navigation over a map of every path "
                   "(teach --all-paths): start anywhere on its graph, go to a random other "
                   "place (default world: building)")
    e.add_argument("--kidnap-after", type=positive_int, default=0, metavar="K",
                   help="with --goals: teleport the robot to a random junction after K steps")
    e.add_argument("--json", help="write the result here")
    e.add_argument("--plot", help="write the figure here (.png, .svg or .pdf by the "
                   "extension); `experiment replot` redraws it from --json later")
    e.add_argument("--quick", action="store_true", help="a smoke test: tiny runs, U maze")
    e.add_argument("--quiet", action="store_true", help="no progress bars")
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


def check_record_options(args: argparse.Namespace) -> None:
    """Refuse, before any run, recording options an experiment cannot honour: recordings
    without rerun-sdk, for experiments without tree runs, into a folder that cannot be made or
    written, or --record-failures without --record-dir."""
    from vtm_bt.errors import InputError

    if args.record_failures and not args.record_dir:
        raise InputError("--record-failures", None, "--record-dir DIR as well")
    if not args.record_dir:
        return
    if args.name in ("path-formation", "location-estimation"):
        raise InputError("--record-dir", None, "navigation or a study (experiments 1 and 2 "
                         "run no tree)")
    from vtm_bt.recording.sdk import rerun

    rerun("--record-dir")
    check_output(Path(args.record_dir) / "run001-seed0.rrd", "--record-dir", make_folder=True)


def run_experiment(args: argparse.Namespace, pool: Pool) -> tuple[dict[str, Any], Any, Any]:
    """(result, table function, plot function) of the experiment the arguments name, its runs
    in ``pool``."""
    common = {"seed": args.seed, "cache": args.cache, "executor": pool,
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
           "runs": runs, "baselines": parse_baselines(args.baselines),
           "record_dir": args.record_dir, "record_failures": args.record_failures, **common}
    from vtm_bt.errors import InputError

    if args.name == "navigation" and args.goals:
        from vtm_bt.experiments import goals
        from vtm_bt.experiments import navigation as m

        if args.path or args.baselines != "none":
            raise InputError("--goals", None, "no --path or --baselines with --goals (every "
                             "path is taught; the baselines run on one path)")
        return goals.goal_navigation(
            world or "building", runs=runs, tree=args.tree, max_steps=args.max_steps,
            record_dir=args.record_dir, record_failures=args.record_failures,
            kidnap_after=args.kidnap_after, **common), m.table, m.plot
    if args.kidnap_after and not (args.name == "navigation" and args.goals):
        raise InputError("--kidnap-after", None, "with navigation --goals only (the kidnapped "
                         "study sets its own)")
    if args.goals:
        from vtm_bt.experiments import goals
        from vtm_bt.experiments import studies as m

        if args.name not in goals.GOAL_STUDIES or args.path or args.baselines != "none":
            raise InputError("--goals", None, f"navigation or a study of "
                             f"{', '.join(goals.GOAL_STUDIES)}, without --path or --baselines")
        return goals.goal_study(args.name, world or "building", runs=runs, tree=args.tree,
                                values=_values(args.values), max_steps=args.max_steps,
                                mode=args.mode, record_dir=args.record_dir,
                                record_failures=args.record_failures, **common), \
            m.table, m.plot
    if args.name == "navigation":
        from vtm_bt.experiments import navigation as m

        return m.navigation(**nav), m.table, m.plot
    from vtm_bt.experiments import studies as m

    values = _values(args.values)
    if values is None and quick:
        values = (m.STUDIES[args.name][1][2],)
    return m.study(args.name, values=values, mode=args.mode, **nav), m.table, m.plot


def plotter(name: str) -> Callable[[dict[str, Any]], Figure]:
    """The ``plot`` function (result -> matplotlib Figure) of an experiment's result, by the
    result's "experiment" name.

    Raises:
        KeyError: not an experiment name.
    """
    if name == "path-formation":
        from vtm_bt.experiments.path_formation import plot
    elif name == "location-estimation":
        from vtm_bt.experiments.location_estimation import plot
    elif name == "navigation":
        from vtm_bt.experiments.navigation import plot
    elif name in NAMES:
        from vtm_bt.experiments.studies import plot
    else:
        raise KeyError(name)
    return plot


def write_figure(plot: Callable[[dict[str, Any]], Figure], result: dict[str, Any],
                 path: str | Path) -> Path:
    """Draw a result's figure and save it by the file's extension (``charts.save_figure``)."""
    from vtm_bt.drawing.charts import save_figure

    return save_figure(plot(result), path)


def load_result(path: str | Path) -> dict[str, Any]:
    """A result written by ``--json``.

    Raises:
        InputError: missing, not JSON, or not the result of an experiment.
    """
    from vtm_bt.errors import InputError

    try:
        result = json.loads(Path(path).read_text())
    except OSError as exc:
        raise InputError(path, None, f"a readable result file ({exc.strerror or exc})") from None
    except json.JSONDecodeError as exc:
        raise InputError(path, f"line {exc.lineno}", f"JSON ({exc.msg})") from None
    if not isinstance(result, dict) or result.get("experiment") not in NAMES:
        raise InputError(path, "experiment", f"the result of one of {', '.join(NAMES)}")
    return result


def cmd_replot(args: argparse.Namespace) -> int:
    """Run ``vtm-bt experiment replot``: each result's figure, redrawn; exit 0."""
    from vtm_bt.errors import InputError

    if args.output and len(args.results) > 1:
        raise InputError("--output", None, "one result file with -o (without it each figure "
                         "goes beside its result)")
    for name in args.results:
        result = load_result(name)
        target = args.output or Path(name).with_suffix(".png")
        written = write_figure(plotter(result["experiment"]), result, target)
        print(f"figure of {name} written to {written}")
    return 0


ENVIRONMENT_PACKAGES = ("vtm-bt", "opencv-contrib-python-headless", "numpy", "pymunk",
                        "py_trees", "scipy", "networkx")
"""The packages whose versions a result records: the numbers depend on them (OpenCV's ORB
and FLANN above all)."""


def environment() -> dict[str, str | None]:
    """Python's version and those of ``ENVIRONMENT_PACKAGES`` in this process (None: not
    installed)."""
    from importlib.metadata import PackageNotFoundError, version
    from platform import python_version

    found: dict[str, str | None] = {"python": python_version()}
    for name in ENVIRONMENT_PACKAGES:
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            found[name] = None
    return found


def cmd_experiment(args: argparse.Namespace) -> int:
    """Run ``vtm-bt experiment``; exit 0 (the numbers are the result, not a verdict)."""
    from vtm_bt.errors import InputError

    if args.workers is not None and args.executor != "processes":
        raise InputError("--workers", None, "only with --executor processes (local runs in "
                         "this process, a Dask cluster has its own workers)")
    figure = None
    check_record_options(args)
    if args.json:  # a bad path fails now, not after the runs
        check_output(args.json, "--json", make_folder=True)
    if args.plot:
        from vtm_bt.drawing.charts import figure_path

        figure = figure_path(args.plot)
        check_output(figure, "--plot", make_folder=True)
    started = time.monotonic()
    with open_pool(args.executor, args.workers) as pool:  # no scheduler fails now, too
        result, table, plot = run_experiment(args, pool)
    result["wall_time_s"] = round(time.monotonic() - started, 1)
    result["environment"] = environment()
    print(table(result))
    print(f"{args.name} took {result['wall_time_s']:.1f} s")
    if args.json:
        write_text_or_keep(args.json, json.dumps(result, indent=2) + "\n", result)
        print(f"results written to {args.json}")
        if runs_rows(result):
            table_file = Path(args.json).with_suffix(".runs.csv")
            write_text_or_keep(table_file, runs_csv(result), result)
            print(f"one row per run written to {table_file}")
    if figure is not None:
        written = write_figure(plot, result, figure)
        print(f"figure written to {written}")
    return 0
