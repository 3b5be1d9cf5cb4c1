"""Benchmark: wall time of every tree tick of the Nao tree run through NAOqi on loopback.

    python benchmarks/naoqi_tick.py [--runs 2] [--max-steps 8] [--rtt 0,10] [--json OUT]

Serves the lounge world (worlds/lounge.yaml) as a Nao on 127.0.0.1 (NaoqiServer in this
process, ``--speed`` simulated seconds per wall second), teaches its path once (ORB, about
20 s), then runs the shipped tree (trees/nao_navigate.yaml) through NaoqiDriver, each run
against a fresh server with the same seed. Every ``BehaviourTree.tick`` is timed (the leaves'
updates and the trace recorder's post-tick handler, not the runner's sleep to the next tick),
and every driver call the run makes, by name. With ``--rtt`` above 0 the driver talks to the
server through a TCP relay that delays each direction by half that many milliseconds (a Nao
on Wi-Fi answers in a few to tens of ms; loopback in well under one).

Two drivers, alternated run by run in the same process:

- ``blocking``: vtm_bt/drivers/naoqi.py as of ``--baseline`` (git show; the last commit whose
  busy(), ranges(), bumped(), odometry() and head() made a remote call each), loaded as a
  module under another name;
- ``cached``: the working copy's driver (sensor reads from the poller's cache).

Writes {"config": ..., "results": [{"driver", "rtt_ms", "runs", "ticks", "tick_median_ms",
"tick_p90_ms", "tick_max_ms", "run_median_ms", "by_tip": {leaf: {"count", "median_ms",
"max_ms"}}, "calls": {method: {...}}, "reports": [...]}, ...]} (default
benchmarks/results/naoqi_tick.json) and prints a table. Tick times are pooled over the runs;
``run_median_ms`` is the median of each run's median tick; ``by_tip`` splits the ticks by the
tree's tip after the tick (ObstacleAvoid: nothing else ran; StepForward: a walk under way;
Detect, LookAround: the vision leaves' own work).
"""

from __future__ import annotations

import argparse
import functools
import json
import socket
import statistics
import subprocess
import sys
import threading
import time
import types
from collections import deque
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any

import py_trees

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vtm_bt.drivers import naoqi  # noqa: E402
from vtm_bt.jobs import run_tree, teach_map  # noqa: E402
from vtm_bt.localisation.indexed_map import IndexedMap  # noqa: E402
from vtm_bt.serve.naoqi_server import NaoqiServer  # noqa: E402
from vtm_bt.world.loader import load_world  # noqa: E402

DRIVER_FILE = "vtm_bt/drivers/naoqi.py"
BASELINE = "55fb71c"  # the last commit with the blocking driver
CALLS = ("busy", "ranges", "bumped", "odometry", "head", "capture", "walk", "turn",
         "set_head", "stop")


class DelayRelay:
    """A TCP relay on 127.0.0.1 to ``port`` that delays each direction by ``delay`` wall s."""

    def __init__(self, port: int, delay: float) -> None:
        self.port, self.delay = port, delay
        self._listener = socket.create_server(("127.0.0.1", 0))
        self.url = f"tcp://127.0.0.1:{self._listener.getsockname()[1]}"
        self._sockets: list[socket.socket] = [self._listener]
        threading.Thread(target=self._accept, daemon=True, name="relay").start()

    def _accept(self) -> None:
        while True:
            try:
                client, _ = self._listener.accept()
            except OSError:
                return  # closed
            upstream = socket.create_connection(("127.0.0.1", self.port))
            for end in (client, upstream):
                end.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
                self._sockets.append(end)
            self._pump(client, upstream)
            self._pump(upstream, client)

    def _pump(self, source: socket.socket, sink: socket.socket) -> None:
        """Forward ``source`` to ``sink``, each chunk ``delay`` after it arrived."""
        queue: deque[tuple[float, bytes]] = deque()
        ready = threading.Condition()

        def read() -> None:
            while True:
                try:
                    data = source.recv(65536)
                except OSError:
                    data = b""
                with ready:
                    queue.append((time.monotonic() + self.delay, data))
                    ready.notify()
                if not data:
                    return

        def write() -> None:
            while True:
                with ready:
                    ready.wait_for(lambda: bool(queue))
                    due, data = queue.popleft()
                time.sleep(max(0.0, due - time.monotonic()))
                try:
                    if not data:
                        sink.shutdown(socket.SHUT_WR)
                        return
                    sink.sendall(data)
                except OSError:
                    return

        for target in (read, write):
            threading.Thread(target=target, daemon=True, name="relay").start()

    def close(self) -> None:
        for end in self._sockets:
            with suppress(OSError):
                end.shutdown(socket.SHUT_RDWR)
            end.close()


def baseline_driver(ref: str) -> type:
    """NaoqiDriver from ``ref:vtm_bt/drivers/naoqi.py``, as module ``naoqi_at_<ref>``."""
    try:
        source = subprocess.run(["git", "show", f"{ref}:{DRIVER_FILE}"], cwd=ROOT, check=True,
                                capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as exc:
        raise SystemExit(f"cannot read {DRIVER_FILE} at {ref!r} ({exc}); pass --baseline REF "
                         "or --no-baseline") from None
    if source == (ROOT / DRIVER_FILE).read_text():
        print(f"warning: {DRIVER_FILE} at {ref} is the working copy's", file=sys.stderr)
    name = f"naoqi_at_{ref.replace('/', '_').replace('~', '_')}"
    module = types.ModuleType(name)
    module.__file__ = f"{ref}:{DRIVER_FILE}"
    sys.modules[name] = module  # dataclasses look their module up
    exec(compile(source, module.__file__, "exec"), module.__dict__)  # noqa: S102
    return module.NaoqiDriver


@contextmanager
def timed_ticks(into: list[tuple[float, str]]) -> Iterator[None]:
    """Append (wall seconds, the tip's name) of every BehaviourTree.tick in the block to
    ``into``; the tip is the deepest behaviour ticked last (e.g. the leaf left RUNNING)."""
    tick = py_trees.trees.BehaviourTree.tick

    @functools.wraps(tick)
    def timed(self: py_trees.trees.BehaviourTree, *args: Any, **kwargs: Any) -> None:
        started = time.perf_counter()
        try:
            tick(self, *args, **kwargs)
        finally:
            seconds = time.perf_counter() - started
            tip = self.tip()
            into.append((seconds, tip.name if tip is not None else "-"))

    py_trees.trees.BehaviourTree.tick = timed
    try:
        yield
    finally:
        py_trees.trees.BehaviourTree.tick = tick


def time_calls(driver: Any, into: dict[str, list[float]]) -> None:
    """Wrap the driver's Driver methods (on the instance) to append their wall seconds."""
    for name in CALLS:
        method = getattr(driver, name)

        def timed(*args: Any, _method: Callable = method, _name: str = name) -> Any:
            started = time.perf_counter()
            try:
                return _method(*args)
            finally:
                into.setdefault(_name, []).append(time.perf_counter() - started)

        setattr(driver, name, timed)


def one_run(driver_class: type, world: Any, indexed: IndexedMap, rtt: float,
            args: argparse.Namespace
            ) -> tuple[list[tuple[float, str]], dict[str, list[float]], dict[str, Any]]:
    """One run of the tree on a fresh served world, ``rtt`` wall s away: ((tick seconds, tip)
    per tick, seconds per driver call by name, the run's summary)."""
    server = NaoqiServer(world, "tcp://127.0.0.1:0", seed=args.seed, speed=args.speed)
    server.sim.capture()  # the renderer is built on the first frame (0.5 s): not a tick's
    server.start()
    relay = DelayRelay(int(server.url.rsplit(":", 1)[1]), rtt / 2.0) if rtt > 0 else None
    url = relay.url if relay is not None else server.url
    ticks: list[tuple[float, str]] = []
    calls: dict[str, list[float]] = {}
    try:
        driver = driver_class(url.replace("tcp://", "naoqi://") + "?settle=0")
        time_calls(driver, calls)
        with timed_ticks(ticks):
            report = run_tree(args.tree, world, indexed, driver=driver,
                              max_steps=args.max_steps)
        pose = server.sim.true_pose()
    finally:
        server.close()
        if relay is not None:
            relay.close()
    summary = {"ticks": report["ticks"], "steps": report["steps"],
               "stopped": report["stopped"], "failure": report["failure"],
               "reached": bool(world.path().target.contains(pose.x, pose.y)),
               "wall_s": report["wall_time_s"]}
    return ticks, calls, summary


def ms(values: list[float], q: float | None = None) -> float:
    """The median (or the ``q`` quantile) of seconds, in milliseconds."""
    if q is None:
        return round(1000.0 * statistics.median(values), 3)
    return round(1000.0 * statistics.quantiles(values, n=100)[round(100 * q) - 1], 3)


def stats(values: list[float]) -> dict[str, Any]:
    return {"count": len(values), "median_ms": ms(values),
            "max_ms": round(1000.0 * max(values), 3)}


def summarise(label: str, rtt_ms: float,
              runs: list[tuple[list[tuple[float, str]], dict[str, list[float]], dict]]
              ) -> dict[str, Any]:
    ticks = [t for run in runs for t, _ in run[0]]
    by_tip: dict[str, list[float]] = {}
    calls: dict[str, list[float]] = {}
    for run in runs:
        for seconds, tip in run[0]:
            by_tip.setdefault(tip, []).append(seconds)
        for name, values in run[1].items():
            calls.setdefault(name, []).extend(values)
    return {
        "driver": label, "rtt_ms": rtt_ms, "runs": len(runs), "ticks": len(ticks),
        "tick_median_ms": ms(ticks), "tick_p90_ms": ms(ticks, 0.9),
        "tick_max_ms": round(1000.0 * max(ticks), 3),
        "run_median_ms": ms([statistics.median(t for t, _ in run[0]) for run in runs]),
        "by_tip": {tip: stats(v) for tip, v in sorted(by_tip.items())},
        "calls": {name: stats(v) for name, v in sorted(calls.items())},
        "reports": [run[2] for run in runs],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default=str(ROOT / "worlds" / "lounge.yaml"))
    parser.add_argument("--tree", default=str(ROOT / "trees" / "nao_navigate.yaml"))
    parser.add_argument("--features", default="orb", help="the map's features (default orb)")
    parser.add_argument("--runs", type=int, default=2, help="runs per driver (default 2)")
    parser.add_argument("--max-steps", type=int, default=8,
                        help="visual steps per run (default 8: about 30 s a run)")
    parser.add_argument("--speed", type=float, default=30.0,
                        help="simulated seconds per wall second of the served world")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rtt", default="0,10",
                        help="comma-separated round-trip times to emulate, wall ms (default "
                             "0,10; 0 is plain loopback)")
    parser.add_argument("--baseline", default=BASELINE,
                        help=f"git ref of the blocking driver (default {BASELINE})")
    parser.add_argument("--no-baseline", action="store_true", help="time the cached driver only")
    parser.add_argument("--json", type=Path, default=ROOT / "benchmarks" / "results" /
                        "naoqi_tick.json", help="write the results here")
    args = parser.parse_args(argv)
    drivers: dict[str, type] = {}
    if not args.no_baseline:
        drivers["blocking"] = baseline_driver(args.baseline)
    drivers["cached"] = naoqi.NaoqiDriver
    world = load_world(args.world)
    started = time.perf_counter()
    indexed = IndexedMap.from_map(teach_map(world, None, "nao", args.features, None,
                                            quiet=True))
    print(f"taught {world.name} ({args.features}) in {time.perf_counter() - started:.1f} s",
          file=sys.stderr)
    rtts = [float(v) for v in args.rtt.split(",")]
    runs: dict[tuple[str, float], list] = {(label, rtt): [] for rtt in rtts for label in drivers}
    for rtt in rtts:
        for k in range(args.runs):
            for label, driver_class in drivers.items():  # alternated: drift hits both
                runs[label, rtt].append(one_run(driver_class, world, indexed, rtt / 1000.0,
                                                args))
                seconds = [t for t, _ in runs[label, rtt][-1][0]]
                print(f"[{label}, rtt {rtt:g} ms, run {k + 1}] {len(seconds)} ticks, median "
                      f"{ms(seconds):.2f} ms, max {1000 * max(seconds):.1f} ms; "
                      f"{runs[label, rtt][-1][2]}", file=sys.stderr)
    results = [summarise(label, rtt, r) for (label, rtt), r in runs.items()]
    print(f"{'driver':<9} {'rtt ms':>6} {'ticks':>6} {'median ms':>10} {'p90 ms':>8} "
          f"{'max ms':>8}   median ms per call (busy ranges bumped odometry head capture)")
    for r in results:
        per_call = " ".join(f"{r['calls'].get(n, {}).get('median_ms', float('nan')):.3f}"
                            for n in ("busy", "ranges", "bumped", "odometry", "head",
                                      "capture"))
        print(f"{r['driver']:<9} {r['rtt_ms']:>6g} {r['ticks']:>6} {r['tick_median_ms']:>10.3f} "
              f"{r['tick_p90_ms']:>8.2f} {r['tick_max_ms']:>8.1f}   {per_call}")
    print("median / max ms (ticks) by the tick's tip, the leaf ticked last; columns as above:")
    for tip in sorted({tip for r in results for tip in r["by_tip"]}):
        cells = [f"{r['by_tip'][tip]['median_ms']:7.2f} / {r['by_tip'][tip]['max_ms']:6.1f} "
                 f"({r['by_tip'][tip]['count']:>3})" if tip in r["by_tip"] else " " * 22
                 for r in results]
        print(f"  {tip:<19}" + "  ".join(cells))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        config = {"world": Path(args.world).name, "tree": Path(args.tree).name,
                  "features": args.features, "runs": args.runs, "max_steps": args.max_steps,
                  "speed": args.speed, "seed": args.seed, "rtt_ms": rtts,
                  "baseline": None if args.no_baseline else args.baseline,
                  "poll_period_s": naoqi.POLL_PERIOD, "endpoint": "tcp://127.0.0.1 (loopback)"}
        args.json.write_text(json.dumps({"config": config, "results": results}, indent=1)
                             + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
