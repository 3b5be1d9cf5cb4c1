"""The ``vtm-bt`` command line (FORMATS.md "Command line").

Exit codes: 0 success (for ``run``: the target was reached), 1 a run that did not reach the
target, 2 bad input (one line on stderr naming the file, the place and what was expected).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from vtm_bt.errors import InputError, VtmError
from vtm_bt.geometry import Pose
from vtm_bt.images import write_image

SHIPPED = Path(__file__).resolve().parent.parent
"""The checkout holding worlds/ and trees/ (the package is installed in place, pip -e)."""


def parse_floats(text: str, n: tuple[int, ...], what: str, option: str) -> list[float]:
    """Comma-separated numbers, e.g. "1.0,2.0,90"; InputError naming the option otherwise."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) not in n or not all(math.isfinite(v) for v in values):
        raise InputError(option, None, f"expected {what}, got {text!r}")
    return values


def parse_pose(text: str, option: str) -> Pose:
    x, y, deg = parse_floats(text, (3,), "X,Y,DEG (metres, metres, degrees)", option)
    return Pose.from_degrees(x, y, deg)


def lookup(mapping_fn, name: str, option: str):  # noqa: ANN001, ANN201 - tiny adapter
    """Call a name lookup that raises KeyError and turn it into an InputError."""
    try:
        return mapping_fn(name)
    except KeyError as exc:
        raise InputError(option, None, str(exc.args[0])) from None


# -- world ------------------------------------------------------------------------------------

def cmd_world_show(args: argparse.Namespace) -> int:
    from vtm_bt.world.loader import load_world
    from vtm_bt.world.topview import draw_top_view

    world = load_world(args.world)
    image = draw_top_view(world, args.path)
    write_image(args.output, image)
    print(f"top view of {world.name} written to {args.output}")
    return 0


def cmd_world_view(args: argparse.Namespace) -> int:
    from vtm_bt.embodiment.robots import robot_spec
    from vtm_bt.world.camera import Renderer, camera_view
    from vtm_bt.world.loader import load_world

    world = load_world(args.world)
    robot = lookup(robot_spec, args.embodiment, "--embodiment")
    pose = parse_pose(args.pose, "--pose")
    yaw, pitch = (math.radians(v) for v in parse_floats(args.head, (2,), "YAW,PITCH (degrees)",
                                                        "--head"))
    renderer = Renderer(world)
    mounts = [m for m in robot.cameras if args.camera in (None, m.name)]
    if not mounts:
        raise InputError("--camera", None, f"one of {[m.name for m in robot.cameras]}")
    out = Path(args.output)
    for mount in mounts:
        target = out if len(mounts) == 1 else out.with_name(f"{out.stem}_{mount.name}{out.suffix}")
        write_image(target, renderer.render(camera_view(pose, mount, yaw, pitch)))
        print(f"{mount.name} camera view written to {target}")
    return 0


# -- teach ------------------------------------------------------------------------------------

def teach_map(world_file: str | Path, path_name: str | None, embodiment_name: str,
              features: str, output: str | Path, seed: int = 0, quiet: bool = False) -> Path:
    """Teach ``path_name`` of the world with the simulated robot and write the map file."""
    from vtm_bt.drivers.sim import SimDriver
    from vtm_bt.embodiment.profiles import embodiment
    from vtm_bt.mapping.field import training_locations
    from vtm_bt.mapping.mapfile import save_map
    from vtm_bt.mapping.teach import route_poses, teach
    from vtm_bt.progress import Progress
    from vtm_bt.vision.features import make_backend
    from vtm_bt.world.free_space import free_space
    from vtm_bt.world.loader import load_world

    world = load_world(world_file)
    path = lookup(world.path, path_name, "--path") if path_name else lookup(
        lambda _: world.path(None), "", "--path")
    emb = lookup(embodiment, embodiment_name, "--embodiment")
    backend = lookup(lambda n: make_backend(n), features, "--features")
    margin = emb.robot.radius + 0.05
    locations = training_locations(path, keep=free_space(world, margin))
    driver = SimDriver(world, emb.robot, seed=seed)
    stops = len(route_poses(path.route, 2 * emb.step))
    progress = Progress(stops + len(locations), f"teach {world.name}/{path.name}",
                        stream=None if not quiet else _Null())
    try:
        taught = teach(driver, world=world.name, path=path.name, embodiment=emb.name,
                       route=path.route, step=emb.step, views=emb.views, locations=locations,
                       backend=backend, tick=progress.advance)
    finally:
        progress.close()
        driver.close()
    save_map(taught, output)
    return Path(output)


class _Null:
    def isatty(self) -> bool:
        return False

    def write(self, _: str) -> None:
        pass

    def flush(self) -> None:
        pass


def cmd_teach(args: argparse.Namespace) -> int:
    from vtm_bt.mapping.mapfile import load_map, map_summary

    started = time.monotonic()
    out = teach_map(args.world, args.path, args.embodiment, args.features, args.output, args.seed)
    info = map_summary(load_map(out))
    print(f"taught {info['world']}/{info['path']} with {info['embodiment']} "
          f"({info['features']['name']}): {info['models']} models, {info['locations']} locations "
          f"({info['targets']} targets) in {time.monotonic() - started:.1f} s -> {out}")
    return 0


# -- run --------------------------------------------------------------------------------------

def run_tree(tree_file: str | Path, world_file: str | Path, map_file: str | Path, *,
             embodiment_name: str | None = None, start: Pose | None = None, seed: int = 0,
             max_steps: int = 200, report_file: str | Path | None = None,
             plot_file: str | Path | None = None, trace_file: str | Path | None = None,
             display: bool = False) -> dict:
    """Run a tree file against a simulated world with a taught map; returns the report."""
    from vtm_bt.drivers.sim import SimDriver
    from vtm_bt.embodiment.profiles import REGISTRIES, embodiment
    from vtm_bt.mapping.mapfile import load_map
    from vtm_bt.navigation import Navigation
    from vtm_bt.plot import plot_run
    from vtm_bt.report import build_report
    from vtm_bt.runner import Session
    from vtm_bt.trees.loader import load_tree
    from vtm_bt.world.loader import load_world

    world = load_world(world_file)
    taught = load_map(map_file)
    loaded = load_tree(tree_file, REGISTRIES, embodiment_name)
    emb = lookup(embodiment, loaded.embodiment, "--embodiment")
    path = lookup(world.path, taught.path, map_file)
    start = start or world.start
    driver = SimDriver(world, emb.robot, seed=seed, start=start)
    navigation = Navigation.from_map(taught)
    trace = open(trace_file, "w") if trace_file else None  # noqa: SIM115 - closed below
    wall = time.monotonic()
    try:
        session = Session(loaded, driver, navigation, trace=trace)
        if display:
            session.tree.add_post_tick_handler(_display_tick)
        outcome = session.run(max_steps=max_steps)
        report = build_report(outcome, driver, path, start, embodiment=emb.name, tree=tree_file,
                              world=world_file, map_file=map_file, seed=seed,
                              sim_time=driver.now(), wall_time=time.monotonic() - wall)
    finally:
        if trace:
            trace.close()
        driver.close()
    if report_file:
        Path(report_file).parent.mkdir(parents=True, exist_ok=True)
        Path(report_file).write_text(json.dumps(report, indent=2) + "\n")
    if plot_file:
        write_image(plot_file, plot_run(world, path, taught, session.recorder))
    return report


def _display_tick(tree) -> None:  # noqa: ANN001 - py_trees.trees.BehaviourTree
    import py_trees

    print(py_trees.display.unicode_tree(tree.root, show_status=True))


def cmd_run(args: argparse.Namespace) -> int:
    from vtm_bt.report import result_line

    world = args.world
    if args.driver:
        if not args.driver.startswith("sim:"):
            raise InputError("--driver", None, f"a sim:WORLD driver URL (naoqi:// and arcos:// "
                                               f"drivers are not available yet), got "
                                               f"{args.driver!r}")
        world = args.driver[len("sim:"):]
    report = run_tree(args.tree, world, args.map, embodiment_name=args.embodiment,
                      start=parse_pose(args.start, "--start") if args.start else None,
                      seed=args.seed, max_steps=args.max_steps, report_file=args.report,
                      plot_file=args.plot, trace_file=args.trace, display=args.display)
    print(result_line(report))
    return 0 if report["reached"] else 1


# -- map --------------------------------------------------------------------------------------

def cmd_map_info(args: argparse.Namespace) -> int:
    from vtm_bt.mapping.mapfile import load_map, map_summary

    info = map_summary(load_map(args.map))
    if args.json:
        print(json.dumps(info, indent=2))
    else:
        for key, value in info.items():
            print(f"{key:>22}: {value}")
    return 0


# -- debug ------------------------------------------------------------------------------------

def cmd_debug(args: argparse.Namespace) -> int:
    from vtm_bt.debugger import Debugger

    return Debugger.from_files(args.tree, args.world, args.map, embodiment_name=args.embodiment,
                               seed=args.seed).repl(sys.stdin, sys.stdout)


# -- demo -------------------------------------------------------------------------------------

def cmd_demo(args: argparse.Namespace) -> int:
    from vtm_bt.report import result_line

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    world = SHIPPED / "worlds" / "lounge.yaml"
    tree = SHIPPED / "trees" / "nao_navigate.yaml"
    map_file = out / "lounge_nao.vtm"
    print(f"teaching {world.name} with the Nao ...", flush=True)
    teach_map(world, None, "nao", args.features, map_file, seed=args.seed)
    print(f"running {tree.name} ...", flush=True)
    report = run_tree(tree, world, map_file, seed=args.seed, report_file=out / "report.json",
                      plot_file=out / "run.png", trace_file=out / "trace.jsonl")
    print(result_line(report))
    print(f"picture: {out / 'run.png'}  (report: {out / 'report.json'}, "
          f"trace: {out / 'trace.jsonl'})")
    return 0 if report["reached"] else 1


# -- parser -----------------------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="vtm-bt", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="verb", required=True)

    t = sub.add_parser("teach", help="teach a world's path with the simulated robot")
    t.add_argument("world")
    t.add_argument("--path")
    t.add_argument("--embodiment", default="nao")
    t.add_argument("--features", default="sift")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("-o", "--output", required=True)
    t.set_defaults(func=cmd_teach)

    r = sub.add_parser("run", help="run a tree file against a world or a robot")
    r.add_argument("tree")
    src = r.add_mutually_exclusive_group(required=True)
    src.add_argument("--world")
    src.add_argument("--driver")
    r.add_argument("--map", required=True)
    r.add_argument("--embodiment")
    r.add_argument("--start")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--max-steps", type=int, default=200)
    r.add_argument("--report")
    r.add_argument("--plot")
    r.add_argument("--trace")
    r.add_argument("--display", action="store_true")
    r.set_defaults(func=cmd_run)

    d = sub.add_parser("debug", help="step a tree tick by tick in the terminal")
    d.add_argument("tree")
    d.add_argument("--world", required=True)
    d.add_argument("--map", required=True)
    d.add_argument("--embodiment")
    d.add_argument("--seed", type=int, default=0)
    d.set_defaults(func=cmd_debug)

    m = sub.add_parser("map", help="map files").add_subparsers(dest="map_verb", required=True)
    mi = m.add_parser("info", help="what a map holds")
    mi.add_argument("map")
    mi.add_argument("--json", action="store_true")
    mi.set_defaults(func=cmd_map_info)

    w = sub.add_parser("world", help="world files").add_subparsers(dest="world_verb",
                                                                  required=True)
    ws = w.add_parser("show", help="top view of a world")
    ws.add_argument("world")
    ws.add_argument("--path")
    ws.add_argument("-o", "--output", default="top.png")
    ws.set_defaults(func=cmd_world_show)
    wv = w.add_parser("view", help="what a robot camera sees from a pose")
    wv.add_argument("world")
    wv.add_argument("--pose", required=True)
    wv.add_argument("--head", default="0,0")
    wv.add_argument("--embodiment", default="nao")
    wv.add_argument("--camera")
    wv.add_argument("-o", "--output", default="view.png")
    wv.set_defaults(func=cmd_world_view)

    dm = sub.add_parser("demo", help="teach the lounge with the Nao and run it")
    dm.add_argument("-o", "--output", default="vtm-bt-demo")
    dm.add_argument("--features", default="sift")
    dm.add_argument("--seed", type=int, default=1)
    dm.set_defaults(func=cmd_demo)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except VtmError as exc:
        print(f"vtm-bt: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("vtm-bt: interrupted", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
