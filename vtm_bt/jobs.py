"""The two jobs every front end runs: teach a path in simulation, run a tree against a world.

Used by the command line, the demo, the experiments and the tests; plain functions that take
file names (or already loaded specs) and return what they made.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import py_trees

from vtm_bt import keys
from vtm_bt.drawing.run_plot import plot_run
from vtm_bt.drivers.base import Driver
from vtm_bt.drivers.sim import SimDriver
from vtm_bt.embodiment.profiles import embodiment, with_leaf_options
from vtm_bt.errors import InputError
from vtm_bt.geometry import Pose
from vtm_bt.images import IMAGE_SUFFIXES, write_image
from vtm_bt.localisation.indexed_map import IndexedMap
from vtm_bt.mapping.field import training_locations
from vtm_bt.mapping.mapfile import load_map, save_map
from vtm_bt.mapping.model import ALL_PATHS, Place, TaughtMap
from vtm_bt.outputs import OutputError, check_output, write_or_keep, write_text_or_keep
from vtm_bt.progress import Progress
from vtm_bt.report import build_report, route_length
from vtm_bt.robots import RobotSpec
from vtm_bt.runner import Session
from vtm_bt.teaching import PathToTeach, route_poses, teach
from vtm_bt.trace import RunContext
from vtm_bt.trees.loader import load_tree
from vtm_bt.vision.features import parse_backend
from vtm_bt.world.free_space import clearance, free_space
from vtm_bt.world.loader import load_world
from vtm_bt.world.spec import PathSpec, WorldSpec


def lookup(fn: Callable[[Any], Any], name: Any, option: str) -> Any:
    """Call a lookup that raises KeyError and turn the error into an InputError."""
    try:
        return fn(name)
    except KeyError as exc:
        raise InputError(option, None, str(exc.args[0])) from None


def _argument(text: str, kind: Callable[[str], Any], ok: Callable[[Any], bool],
              expected: str) -> Any:
    """``kind(text)`` when it converts and passes ``ok``; else argparse's one-line error."""
    try:
        value = kind(text)
    except ValueError:
        value = None
    if value is None or not ok(value):
        raise argparse.ArgumentTypeError(f"{expected}, not {text!r}")
    return value


def seed_argument(text: str) -> int:
    """A command-line seed: an integer >= 0 (numpy's generators refuse negative ones)."""
    return _argument(text, int, lambda v: v >= 0, "an integer >= 0")


def positive_int(text: str) -> int:
    """A command-line count of at least 1 (runs, steps, workers)."""
    return _argument(text, int, lambda v: v >= 1, "an integer >= 1")


def positive_float(text: str) -> float:
    """A command-line number above 0 and finite (a speed, a duration)."""
    return _argument(text, float, lambda v: math.isfinite(v) and v > 0.0,
                     "a finite number above 0")


def teach_map(world_file: str | Path | WorldSpec, path_name: str | None,
              embodiment_name: str, features: str, output: str | Path | None, seed: int = 0,
              quiet: bool = False, all_paths: bool = False) -> TaughtMap:
    """Teach a path of the world (or, with ``all_paths``, every path into one map of places,
    docs/maps.md) with the simulated robot; write the map file if ``output``.

    Training locations closer than the robot's radius + 5 cm to anything solid are dropped.
    The output path is checked before teaching; when writing it fails all the same (a full
    disk), the map is saved in the system's temporary folder and OutputError says where.
    """
    if output is not None:
        check_output(output, "-o")
    world = world_file if isinstance(world_file, WorldSpec) else load_world(world_file)
    if all_paths and path_name is not None:
        raise InputError("--path", None, "either --path or --all-paths, not both")
    if all_paths and not world.paths:
        lookup(world.path, None, "--all-paths")  # the world's own "has no paths" message
    specs = list(world.paths.values()) if all_paths else \
        [lookup(world.path, path_name, "--path")]
    emb = lookup(embodiment, embodiment_name, "--embodiment")
    backend = parse_backend(features)
    keep = free_space(world, emb.robot.radius + 0.05)
    paths = [PathToTeach(p.name, p.route, training_locations(p, keep=keep), p.target)
             for p in specs]
    driver = SimDriver(world, emb.robot, seed=seed)
    stops = sum(len(route_poses(p.route, 2 * emb.step)) for p in paths)
    what = f"{world.name}/{specs[0].name}" if len(specs) == 1 else \
        f"{world.name} ({len(specs)} paths)"
    progress = Progress(stops + sum(len(p.locations) for p in paths), f"teach {what}",
                        enabled=False if quiet else None)
    try:
        taught = teach(driver, world=world.name, paths=paths, embodiment=emb.name,
                       step=emb.step, views=emb.views, backend=backend,
                       places=world.places if all_paths else None,
                       room_at=world.room_at if world.rooms else None, tick=progress.advance)
    finally:
        progress.close()
        driver.close()
    if output is not None:
        write_or_keep(output, lambda target: save_map(taught, target), taught)
    return taught


def run_tree(tree_file: str | Path, world_file: str | Path | WorldSpec | None,
             map_file: str | Path | TaughtMap | IndexedMap, *, driver: Driver | None = None,
             embodiment_name: str | None = None,
             start: Pose | None = None, seed: int = 0, max_steps: int | None = None,
             max_time: float = 3600.0,
             report_file: str | Path | None = None, plot_file: str | Path | None = None,
             trace_file: str | Path | None = None, record_file: str | Path | None = None,
             display: bool = False,
             driver_options: dict[str, Any] | None = None,
             on_tick: Callable[[Session], None] | None = None,
             leaf_options: Mapping[str, Mapping[str, Any]] | None = None,
             tree_id: str | None = None, tick_while_running: bool = False,
             driver_url: str | None = None,
             connect: Callable[[RobotSpec], Driver] | None = None,
             goal: str | None = None) -> dict[str, Any]:
    """Run a tree file against a simulated world with a taught map; returns the report.

    Args:
        world_file: the world (needed for the simulator; for a robot driver it only gives the
            target circle of the report, and may be None).
        map_file: a map file, a loaded map, or one already indexed (experiments reuse it
            run after run).
        driver: a robot driver (NAOqi, ARCOS); None runs the simulator on ``world_file``.
        connect: opens the robot driver for the tree's robot, called once the tree, the map,
            the world and the outputs were checked (a robot is woken only for a run that can
            start); instead of ``driver``.
        max_steps: visual steps before giving up; None: three times the steps of the route.
        max_time: seconds on the driver's clock (simulated seconds) before giving up.
        driver_options: extra SimDriver arguments (``lighting``, ``camera_noise``).
        on_tick: called after every tick with the session (experiments use it to kidnap the
            robot or change the world mid-run).
        leaf_options: leaf name -> changed defaults (``with_leaf_options``), e.g. a baseline's
            estimator.
        tree_id: the BehaviorTree of an XML file to run (default: its main tree).
        tick_while_running: also end the run when the root returns SUCCESS or FAILURE
            (``Session.run``).
        driver_url: the URL ``driver`` was opened from, for the trace's header.
        record_file: write a Rerun recording of the run there (the ``viz`` extra;
            docs/recordings.md); closed when the run ends, also when it fails.
        goal: go to this named place of the map (its graph, docs/maps.md): the tree reads it
            from /nav/goal; needed for a map of several paths.
    """
    if world_file is None or isinstance(world_file, WorldSpec):
        world = world_file
    else:
        world = load_world(world_file)
    if isinstance(map_file, IndexedMap):
        taught = map_file.taught
    else:
        taught = map_file if isinstance(map_file, TaughtMap) else load_map(map_file)
    registries = lookup(with_leaf_options, leaf_options, "leaf options")
    loaded = load_tree(tree_file, registries, embodiment_name, tree_id=tree_id)
    emb = lookup(embodiment, loaded.embodiment, "--embodiment")
    _check_map_fits(taught, map_file, world, emb.name)
    place = goal_place(taught, map_file, goal)
    if place is not None:
        loaded.blackboard[keys.GOAL] = place.name
    path = lookup(world.path, taught.path, "map path") \
        if world is not None and place is None else None
    for option, output in (("--report", report_file), ("--plot", plot_file),
                           ("--trace", trace_file), ("--record", record_file)):
        if output:
            check_output(output, option)
    if record_file:
        from vtm_bt.recording.sdk import rerun

        rerun("--record")  # without the extra: one line now, not after the run
    if plot_file and Path(plot_file).suffix.lower() not in IMAGE_SUFFIXES:
        raise InputError(plot_file, None, f"a {' or '.join(IMAGE_SUFFIXES)} file for --plot")
    if connect is not None:  # every file read and checked: only now is the robot woken
        driver = connect(emb.robot)
    driver_name = driver_url if driver is not None else "sim"
    if driver is None:
        if world is None:
            raise InputError("--world", None, "a world file to simulate (or a --driver URL)")
        _check_start(world, start, emb.robot.radius)
        start = start or world.start
        driver = SimDriver(world, emb.robot, seed=seed, start=start,
                           **(driver_options or {}))
    else:
        start = driver.odometry()
    indexed_map = map_file if isinstance(map_file, IndexedMap) else IndexedMap.from_map(taught)
    trace = open(trace_file, "w") if trace_file else None  # noqa: SIM115 - closed below
    wall = time.monotonic()
    session: Session | None = None
    recording = None
    try:
        context = RunContext(world, taught, str(map_file) if isinstance(map_file, str | Path)
                             else None, driver_name, seed, start,
                             place.name if place is not None else None)
        session = Session(loaded, driver, indexed_map, trace=trace, context=context)
        routes: list[Any] = [None]  # the last route step, read while the tree runs: closing
        # the session releases its keys (a worker process then has none left to read)
        session.observers.append(lambda s: routes.__setitem__(0, s.blackboard(keys.ROUTE)))
        if record_file:
            from vtm_bt.recording.live import LiveRecorder

            recording = LiveRecorder(record_file, session, world, taught)
            session.observers.append(recording)
        if display:
            session.tree.add_post_tick_handler(_display_tick)
        if on_tick:
            session.tree.add_post_tick_handler(lambda _tree: on_tick(session))
        budget = max_steps or (step_budget(path, emb.step) if place is None else
                               goal_budget(indexed_map, place.name, start, emb.step))
        outcome = session.run(max_steps=budget, max_time=max_time,
                              tick_while_running=tick_while_running)
        report = build_report(outcome, driver, path, taught, start, embodiment=emb.name,
                              tree=tree_file,
                              world=(world.source or world.name) if world else "-",
                              map_file=map_file if isinstance(map_file, str | Path) else "-",
                              seed=seed, sim_time=driver.now(),
                              wall_time=time.monotonic() - wall, goal=place,
                              route=routes[0])
        if leaf_options:
            report["leaf_options"] = {leaf: dict(v) for leaf, v in leaf_options.items()}
    finally:
        if recording is not None:
            recording.close()
        trace_error = session.recorder.write_error if session is not None else None
        if trace:
            try:
                trace.close()
            except OSError as error:
                trace_error = trace_error or error
        driver.close()
    failures: list[OutputError] = []
    if trace_error is not None:
        failures.append(OutputError(trace_file or "trace", str(trace_error.strerror), report))
    if report_file:
        try:
            write_text_or_keep(report_file, json.dumps(report, indent=2) + "\n", report)
        except OutputError as error:
            failures.append(error)
    if plot_file and world is not None and session is not None:
        try:
            write_image(plot_file, plot_run(world, path, taught, session.recorder, goal=place))
        except InputError:
            failures.append(OutputError(plot_file, "the image could not be written", report))
    if failures:
        raise failures[0]
    return report


def _check_map_fits(taught: TaughtMap, map_file: object, world: WorldSpec | None,
                    embodiment_name: str) -> None:
    """Refuse a map taught on another world, or with another embodiment than the tree's."""
    source = str(map_file) if isinstance(map_file, str | Path) else "the map"
    if world is not None and taught.world != world.name:
        raise InputError(source, "header.world", f"a map of world '{world.name}'; this one was "
                         f"taught on '{taught.world}' (teach this world first)")
    if taught.embodiment != embodiment_name:
        raise InputError(source, "header.embodiment", f"a map taught with the "
                         f"{embodiment_name}, as the tree runs; this one was taught with the "
                         f"{taught.embodiment} (teach with --embodiment {embodiment_name})")


def goal_place(taught: TaughtMap, map_file: object, goal: str | None) -> Place | None:
    """The goal's place; refuses an unknown or empty one, and a map of several paths without
    a goal."""
    if goal is None:
        if taught.path == ALL_PATHS:
            raise InputError("--goal", None, f"a place to go to: this map holds "
                             f"{len(taught.paths)} paths; its places are "
                             f"{', '.join(sorted(taught.places))}")
        return None
    place = lookup(taught.place, goal, "--goal")
    if not place.locations:
        source = str(map_file) if isinstance(map_file, str | Path) else "the map"
        raise InputError(source, f"places.{goal}", "a place holding at least one location")
    return place


def goal_budget(indexed: IndexedMap, goal: str, start: Pose, step: float) -> int:
    """Default step budget to a goal: three times the steps of the route from the location
    nearest ``start`` (its cost in metres), plus 20; 400 when no route leads there."""
    planner = indexed.planner(goal)
    nearest = min(indexed.taught.locations,
                  key=lambda loc: (loc.pose.x - start.x) ** 2 + (loc.pose.y - start.y) ** 2)
    cost = planner.cost(nearest.index)
    return int(3 * cost / step) + 20 if math.isfinite(cost) else 400


def _check_start(world: WorldSpec, start: Pose | None, radius: float) -> None:
    """Refuse a start the robot cannot stand on: outside the world or overlapping something
    solid (its centre nearer than ``radius`` metres to a wall, box or obstacle)."""
    pose = start or world.start
    source, place = ("--start", None) if start else (world.source or world.name, "start")
    width, height = world.size
    if not (0.0 <= pose.x <= width and 0.0 <= pose.y <= height):
        raise InputError(source, place, f"a start inside the {width:g} x {height:g} m world, "
                         f"got ({pose.x:g}, {pose.y:g})")
    gap = clearance(world, pose.x, pose.y)
    if gap < radius:
        raise InputError(source, place, f"a start at least {radius:g} m (the robot's radius) "
                         f"from walls and obstacles; ({pose.x:g}, {pose.y:g}) is {gap:.2f} m")


def step_budget(path: PathSpec | None, step: float) -> int:
    """Default step budget: three times the steps the route takes (400 without a path)."""
    return int(3 * route_length(path) / step) + 20 if path is not None else 400


def _display_tick(tree: py_trees.trees.BehaviourTree) -> None:
    print(py_trees.display.unicode_tree(tree.root, show_status=True))
