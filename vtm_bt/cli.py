"""The ``vtm-bt`` command line (docs/cli.md).

Exit codes: 0 success (for ``run``: the target was reached, or with ``--tick-while-running``
the tree returned SUCCESS), 1 a run that did not reach the target, 2 bad input (one line on
stderr naming the file, the place and what was expected; ``tree check``: one such line per
error of the tree).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

from vtm_bt import __version__, shipped
from vtm_bt.drivers.base import Driver
from vtm_bt.errors import InputError, VtmError
from vtm_bt.experiments.cli import add_experiment_parser
from vtm_bt.geometry import Pose
from vtm_bt.images import write_image
from vtm_bt.jobs import lookup, positive_float, positive_int, run_tree, seed_argument, teach_map
from vtm_bt.outputs import OutputError, check_output, write_or_keep, write_text_or_keep
from vtm_bt.protocols.pioneer_models import DEFAULT_MODEL, MODELS
from vtm_bt.robots import RobotSpec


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


# -- world ------------------------------------------------------------------------------------

def cmd_world_show(args: argparse.Namespace) -> int:
    from vtm_bt.drawing.topview import draw_top_view
    from vtm_bt.world.loader import load_world

    check_output(args.output, "-o")
    world = load_world(args.world)
    if args.path is not None:
        lookup(world.path, args.path, "--path")
    image = draw_top_view(world, args.path)
    write_image(args.output, image)
    print(f"top view of {world.name} written to {args.output}")
    return 0


def cmd_world_view(args: argparse.Namespace) -> int:
    from vtm_bt.robots import robot_spec
    from vtm_bt.world.camera import Renderer, camera_view
    from vtm_bt.world.loader import load_world

    check_output(args.output, "-o")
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

def cmd_teach(args: argparse.Namespace) -> int:
    from vtm_bt.mapping.mapfile import map_summary
    from vtm_bt.report import route_length
    from vtm_bt.world.loader import load_world

    started = time.monotonic()
    taught = teach_map(args.world, args.path, args.embodiment, args.features, args.output,
                       args.seed, all_paths=args.all_paths)
    seconds = time.monotonic() - started
    world = load_world(args.world)
    metres = sum(route_length(world.path(p)) for p in taught.paths)
    info = map_summary(taught)
    out = args.output
    what = info["path"] or f"{len(taught.paths)} paths, {len(taught.places)} places"
    print(f"taught {info['world']}/{what} with {info['embodiment']} "
          f"({info['features']['name']}): {info['models']} models, {info['locations']} locations "
          f"({info['targets']} targets) in {seconds:.1f} s "
          f"({metres:.1f} m of path, {seconds / metres:.1f} s per metre) -> {out}")
    return 0


# -- run --------------------------------------------------------------------------------------

def cmd_run(args: argparse.Namespace) -> int:
    from vtm_bt.report import result_line

    world, connect = args.world, None
    if args.driver and args.driver.startswith("sim:"):
        world = args.driver[len("sim:"):]
    elif args.driver:
        from vtm_bt.drivers.connect import open_driver

        def connect(robot: RobotSpec) -> Driver:
            if args.driver.startswith("arcos://") and robot.cameras and not args.camera:
                raise InputError("--camera", None, f"one --camera per camera of the "
                                 f"{robot.name} ({', '.join(m.name for m in robot.cameras)}) "
                                 "for an arcos:// driver")
            driver = open_driver(args.driver, robot, args.camera or [])
            if getattr(driver, "description", None):
                print(driver.description, file=sys.stderr)
            return driver
    try:
        report = run_tree(args.tree, world, args.map, connect=connect,
                          embodiment_name=args.embodiment,
                          start=parse_pose(args.start, "--start") if args.start else None,
                          seed=args.seed, max_steps=args.max_steps, max_time=args.max_time,
                          report_file=args.report,
                          plot_file=args.plot, trace_file=args.trace,
                          record_file=args.record, display=args.display,
                          tree_id=args.tree_id, tick_while_running=args.tick_while_running,
                          driver_url=args.driver, goal=args.goal)
    except OutputError as error:  # the run is done: its result line first, then the error
        print(result_line(error.result), flush=True)
        raise
    print(result_line(report))
    return 0 if report["reached"] or report["tree_status"] == "SUCCESS" else 1


# -- serve ------------------------------------------------------------------------------------

def cmd_serve(args: argparse.Namespace) -> int:
    from vtm_bt.world.loader import load_world

    world = load_world(args.world)
    if args.robot == "nao":
        from vtm_bt.serve.naoqi_server import NaoqiServer

        if args.model:
            raise InputError("--model", None, "--model only with 'serve pioneer'")
        server = NaoqiServer(world, args.listen or "tcp://127.0.0.1:9559", seed=args.seed,
                             speed=args.speed)
    else:
        from vtm_bt.serve.arcos_server import ArcosServer

        server = ArcosServer(world, args.listen or "127.0.0.1:8101", seed=args.seed,
                             speed=args.speed, model=args.model or DEFAULT_MODEL)
    server.start()
    print(f"serving {world.name} as a {args.robot} on {server.url}"
          + "".join(f"\n  camera: {u}" for u in getattr(server, "camera_urls", [])), flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.close()
    return 0


# -- map --------------------------------------------------------------------------------------

def cmd_map_info(args: argparse.Namespace) -> int:
    from vtm_bt.mapping.graph import build_graph, graph_summary
    from vtm_bt.mapping.mapfile import load_map, map_summary

    taught = load_map(args.map)
    info = map_summary(taught)
    info["graph"] = graph_summary(taught, build_graph(taught))
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    for key, value in info.items():
        if key != "graph":
            print(f"{key:>22}: {value}")
    for key, value in info["graph"].items():
        if isinstance(value, dict) and value:
            print(f"{key:>22}:")
            for name, entry in value.items():
                print(f"{'':>24}{name}: {entry}")
        else:
            print(f"{key:>22}: {'-' if value == {} else value}")
    return 0


# -- debug ------------------------------------------------------------------------------------

def cmd_debug(args: argparse.Namespace) -> int:
    from vtm_bt.debugger import Debugger

    return Debugger.from_files(args.tree, args.world, args.map, embodiment_name=args.embodiment,
                               tree_id=args.tree_id, seed=args.seed,
                               goal=args.goal).repl(sys.stdin, sys.stdout)


def cmd_replay(args: argparse.Namespace) -> int:
    from vtm_bt.debugger import Debugger
    from vtm_bt.replay import ReplaySource, read_trace, summary

    if args.record:
        from vtm_bt.recording.convert import convert_trace

        ticks = convert_trace(args.trace, args.record)
        print(f"recorded {ticks} ticks of {args.trace} -> {args.record}")
        return 0
    trace = read_trace(args.trace)
    print(summary(trace))
    return Debugger(ReplaySource(trace)).repl(sys.stdin, sys.stdout)


# -- tree -------------------------------------------------------------------------------------

SHOW_SUFFIXES = (".txt", ".dot", ".svg", ".png")
EXPORT_SUFFIXES = (".xml", ".yaml", ".yml")


def _suffix(output: str, suffixes: tuple[str, ...]) -> str:
    """The output's suffix, checked against those the verb writes."""
    suffix = Path(output).suffix.lower()
    if suffix not in suffixes:
        raise InputError(output, None, f"a {', '.join(suffixes)} file for -o")
    check_output(output, "-o")
    return suffix


def cmd_tree_check(args: argparse.Namespace) -> int:
    from vtm_bt.embodiment.profiles import REGISTRIES
    from vtm_bt.trees.check import check_tree

    errors, nodes = check_tree(args.tree, REGISTRIES, args.embodiment, args.tree_id)
    for error in errors:
        print(error, file=sys.stderr)
    if errors:
        return 2
    print(f"ok: {nodes} node{'' if nodes == 1 else 's'}")
    return 0


def cmd_tree_show(args: argparse.Namespace) -> int:
    import shutil

    import py_trees

    from vtm_bt.embodiment.profiles import REGISTRIES
    from vtm_bt.trees.loader import load_tree

    suffix = _suffix(args.output, SHOW_SUFFIXES)
    root = load_tree(args.tree, REGISTRIES, args.embodiment, tree_id=args.tree_id).root
    if suffix == ".txt":
        write_text_or_keep(args.output, py_trees.display.unicode_tree(root))
    elif suffix == ".dot":
        write_text_or_keep(args.output, py_trees.display.dot_tree(root).to_string())
    elif shutil.which("dot") is None:
        raise InputError(args.output, None, f"Graphviz's 'dot' program to draw {suffix} "
                         "(install Graphviz, e.g. 'apt install graphviz'; .dot and .txt need "
                         "nothing)")
    else:
        write_or_keep(args.output, lambda target: py_trees.display.dot_tree(root).write(
            target, format=suffix[1:]))
    print(f"{args.tree}: drawn to {args.output}")
    return 0


def cmd_tree_nodes(args: argparse.Namespace) -> int:
    from vtm_bt.embodiment.profiles import REGISTRIES, embodiment
    from vtm_bt.trees.palette import PLUGIN_TAGS, palette_xml
    from vtm_bt.trees.registry import Leaves

    lookup(embodiment, args.embodiment, "--embodiment")
    _suffix(args.output, (".xml",))
    leaves = Leaves(REGISTRIES, args.embodiment)
    write_text_or_keep(args.output, palette_xml(leaves))
    print(f"palette of the {args.embodiment}'s {len(leaves.known())} leaves and "
          f"{len(PLUGIN_TAGS)} Nav2 control nodes written to {args.output}")
    return 0


def cmd_tree_export(args: argparse.Namespace) -> int:
    from vtm_bt.embodiment.profiles import REGISTRIES
    from vtm_bt.trees.export import export_tree

    suffix = _suffix(args.output, EXPORT_SUFFIXES)
    text = export_tree(args.tree, REGISTRIES, args.embodiment, args.tree_id,
                       xml=suffix == ".xml", out_dir=Path(args.output).parent)
    write_text_or_keep(args.output, text)
    print(f"{args.tree} exported to {args.output}")
    return 0


# -- demo -------------------------------------------------------------------------------------

def cmd_demo(args: argparse.Namespace) -> int:
    from vtm_bt.report import result_line

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    world = shipped.resolve("worlds", "lounge", "demo")
    tree = shipped.resolve("trees", "nao_navigate", "demo")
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

WORLD_HELP = "a world file, or a shipped world's name: " + ", ".join(shipped.names("worlds"))
TREE_HELP = "a tree file (.yaml or BehaviorTree.CPP .xml), or a shipped tree's name: " + \
    ", ".join(shipped.names("trees"))
EMBODIMENT_HELP = "nao or pioneer: binds the tree's leaves and picks the robot"


def _tree_id_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--tree-id", metavar="ID",
                        help="the BehaviorTree of an XML file to use (default: its "
                             "main_tree_to_execute, or its only tree)")


class _Parser(argparse.ArgumentParser):
    """argparse, with its errors on one line (no usage block) like every other error."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"vtm-bt: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="vtm-bt", description=__doc__.splitlines()[0])
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = p.add_subparsers(dest="verb", required=True)

    t = sub.add_parser("teach", help="teach a world's path with the simulated robot")
    t.add_argument("world", help=WORLD_HELP)
    t.add_argument("--path", help="the path to teach (default: the world's only path)")
    t.add_argument("--all-paths", action="store_true",
                   help="teach every path of the world into one map of places (run it with "
                        "--goal)")
    t.add_argument("--embodiment", default="nao", help=EMBODIMENT_HELP + " (default nao)")
    t.add_argument("--features", default="orb",
                   help="feature backend NAME or NAME:KEY=VALUE,... (orb, sift, kaze, surf; "
                        "default orb)")
    t.add_argument("--seed", type=seed_argument, default=0,
                   help="seeds the walk's noise (default 0)")
    t.add_argument("-o", "--output", required=True, help="the map file to write (.vtm)")
    t.set_defaults(func=cmd_teach)

    r = sub.add_parser("run", help="run a tree file against a world or a robot")
    r.add_argument("tree", help=TREE_HELP)
    src = r.add_mutually_exclusive_group(required=True)
    src.add_argument("--world", help="simulate this world: " + WORLD_HELP)
    src.add_argument("--driver", help="drive a robot: naoqi://HOST[:PORT][?settle=SECONDS], "
                     "arcos://HOST:PORT or arcos:///dev/SERIAL, or sim:WORLD")
    r.add_argument("--map", required=True, help="the taught map file (.vtm)")
    r.add_argument("--goal", metavar="PLACE", help="go to this place of the map (trees/"
                   "go_to.yaml; needed for a map of several paths, see map info)")
    r.add_argument("--embodiment", help=EMBODIMENT_HELP + " (default: the tree's)")
    r.add_argument("--start", metavar="X,Y,DEG",
                   help="start pose in the world: metres, metres, degrees counter-clockwise "
                        "from +x (default: the world's start)")
    r.add_argument("--seed", type=seed_argument, default=0,
                   help="seeds the simulated motion and camera noise (default 0)")
    r.add_argument("--max-steps", type=positive_int,
                   help="visual steps before giving up (default: three times the route's, plus 20)")
    r.add_argument("--max-time", type=positive_float, default=3600.0, metavar="SECONDS",
                   help="seconds on the robot's clock (simulated seconds in the simulator) "
                        "before giving up (default 3600)")
    r.add_argument("--report", metavar="FILE", help="write the run report (JSON)")
    r.add_argument("--plot", metavar="FILE",
                   help="draw the run over the world's top view (PNG; needs --world)")
    r.add_argument("--trace", metavar="FILE", help="write one JSON record per tick (JSON lines)")
    r.add_argument("--record", metavar="FILE", help="write a Rerun recording of the run (.rrd; "
                   "the viz extra; open it with `rerun FILE`, docs/recordings.md)")
    r.add_argument("--display", action="store_true", help="print the tree after every tick")
    r.add_argument("--camera", action="append", metavar="SOURCE",
                   help="a Pioneer camera as an OpenCV capture source (device index, file or "
                        "URL); once per camera, left first")
    r.add_argument("--tick-while-running", action="store_true",
                   help="also end the run when the root is not RUNNING after a tick (SUCCESS, "
                        "FAILURE or SKIPPED), as BehaviorTree.CPP's tickWhileRunning; exit 0 "
                        "when it returned SUCCESS (default: tick until arrival or a budget)")
    _tree_id_argument(r)
    r.set_defaults(func=cmd_run)

    sv = sub.add_parser("serve", help="serve the simulator as a robot (NAOqi or ARCOS)")
    sv.add_argument("robot", choices=["nao", "pioneer"], help="which robot to serve")
    sv.add_argument("world", help=WORLD_HELP)
    sv.add_argument("--listen", metavar="ADDRESS",
                    help="nao: tcp://HOST:PORT (default tcp://127.0.0.1:9559); pioneer: "
                         "HOST:PORT (default 127.0.0.1:8101)")
    sv.add_argument("--seed", type=seed_argument, default=0,
                    help="seeds the simulator (default 0)")
    sv.add_argument("--speed", type=positive_float, default=1.0,
                    help="simulated seconds per wall second, above 0 (default 1)")
    sv.add_argument("--model", choices=sorted(MODELS),
                    help="pioneer: the Pioneer model announced and spoken, with its units and "
                         f"sonar ring (default {DEFAULT_MODEL})")
    sv.set_defaults(func=cmd_serve)

    d = sub.add_parser("debug", help="step a tree tick by tick in the terminal")
    d.add_argument("tree", help=TREE_HELP)
    d.add_argument("--world", required=True, help=WORLD_HELP)
    d.add_argument("--map", required=True, help="the taught map file (.vtm)")
    d.add_argument("--goal", metavar="PLACE", help="go to this place of the map (as run)")
    d.add_argument("--embodiment", help=EMBODIMENT_HELP + " (default: the tree's)")
    d.add_argument("--seed", type=seed_argument, default=0,
                   help="seeds the simulator (default 0)")
    _tree_id_argument(d)
    d.set_defaults(func=cmd_debug)

    rp = sub.add_parser("replay", help="step through a recorded trace with debug's commands "
                        "(no world, no simulator)")
    rp.add_argument("trace", help="a trace file written by run --trace (JSON lines)")
    rp.add_argument("--record", metavar="FILE", help="instead of stepping, convert the trace "
                    "into a Rerun recording (.rrd; the viz extra)")
    rp.set_defaults(func=cmd_replay)

    tr = sub.add_parser("tree", help="tree files: check, draw, export; the leaves' palette "
                        "(no map, no world)").add_subparsers(dest="tree_verb", required=True)
    tc = tr.add_parser("check", help="check a tree file: every error, in file order")
    ts = tr.add_parser("show", help="draw a tree")
    tx = tr.add_parser("export", help="write a tree in the other dialect (YAML <-> XML)")
    for verb in (tc, ts, tx):
        verb.add_argument("tree", help=TREE_HELP)
        verb.add_argument("--embodiment", help=EMBODIMENT_HELP + " (default: the tree's)")
        _tree_id_argument(verb)
    tc.set_defaults(func=cmd_tree_check)
    ts.add_argument("-o", "--output", required=True,
                    help="the drawing: .txt (text), .dot (Graphviz source), .svg or .png "
                         "(these two need Graphviz's dot)")
    ts.set_defaults(func=cmd_tree_show)
    tx.add_argument("-o", "--output", required=True,
                    help="the tree file to write: .xml (BehaviorTree.CPP 4, with the palette "
                         "of its leaves) or .yaml/.yml")
    tx.set_defaults(func=cmd_tree_export)
    tn = tr.add_parser("nodes", help="a Groot2 palette (TreeNodesModel) of an embodiment's "
                       "leaves")
    tn.add_argument("--embodiment", required=True, help=EMBODIMENT_HELP)
    tn.add_argument("-o", "--output", required=True, help="the palette to write (.xml)")
    tn.set_defaults(func=cmd_tree_nodes)

    m = sub.add_parser("map", help="map files").add_subparsers(dest="map_verb", required=True)
    mi = m.add_parser("info", help="what a map holds")
    mi.add_argument("map", help="a map file (.vtm)")
    mi.add_argument("--json", action="store_true", help="print JSON instead of a table")
    mi.set_defaults(func=cmd_map_info)

    w = sub.add_parser("world", help="world files").add_subparsers(dest="world_verb",
                                                                  required=True)
    ws = w.add_parser("show", help="top view of a world")
    ws.add_argument("world", help=WORLD_HELP)
    ws.add_argument("--path", help="draw this path's field (default: every path)")
    ws.add_argument("-o", "--output", default="top.png", help="image to write (default top.png)")
    ws.set_defaults(func=cmd_world_show)
    wv = w.add_parser("view", help="what a robot camera sees from a pose")
    wv.add_argument("world", help=WORLD_HELP)
    wv.add_argument("--pose", required=True, metavar="X,Y,DEG",
                    help="robot pose: metres, metres, degrees counter-clockwise from +x")
    wv.add_argument("--head", default="0,0", metavar="YAW,PITCH",
                    help="head angles in degrees, yaw left and pitch up positive (default 0,0)")
    wv.add_argument("--embodiment", default="nao", help=EMBODIMENT_HELP + " (default nao)")
    wv.add_argument("--camera", help="one camera by name (default: every camera)")
    wv.add_argument("-o", "--output", default="view.png",
                    help="image to write; with several cameras NAME is added (default view.png)")
    wv.set_defaults(func=cmd_world_view)

    add_experiment_parser(sub)

    dm = sub.add_parser("demo", help="teach the lounge with the Nao and run it",
                        description="Teach the shipped lounge with the simulated Nao, run the "
                        "shipped nao_navigate tree on it, print the result line and write the "
                        "picture of the run.")
    dm.add_argument("-o", "--output", default="vtm-bt-demo",
                    help="folder for the map, report, trace and picture (default vtm-bt-demo)")
    dm.add_argument("--features", default="orb", help="feature backend (default orb)")
    dm.add_argument("--seed", type=seed_argument, default=1,
                    help="seeds the simulator (default 1)")
    dm.set_defaults(func=cmd_demo)
    return p


SHIPPED_ARGUMENTS = {"world": "worlds", "tree": "trees"}
"""Arguments that take a file or a shipped name."""


def resolve_shipped(args: argparse.Namespace) -> None:
    """Replace world and tree names by the shipped files (paths are kept)."""
    for attr, kind in SHIPPED_ARGUMENTS.items():
        value = getattr(args, attr, None)
        if isinstance(value, str):
            setattr(args, attr, shipped.resolve(kind, value, attr))
    driver = getattr(args, "driver", None)
    if isinstance(driver, str) and driver.startswith("sim:"):
        args.driver = "sim:" + str(shipped.resolve("worlds", driver[len("sim:"):], "--driver"))


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        resolve_shipped(args)
        return args.func(args)
    except VtmError as exc:
        print(f"vtm-bt: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("vtm-bt: interrupted", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
