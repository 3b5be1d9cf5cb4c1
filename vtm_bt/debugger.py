"""``vtm-bt debug`` and ``vtm-bt replay``: step a tree tick by tick in the terminal.

The command loop runs over a :class:`TickSource`: a live runner ``Session`` (:class:`LiveSource`,
any driver: the simulator or a robot) or a recorded trace (``vtm_bt.replay.ReplaySource``).
After every tick it prints the tick's poses, the tree with statuses and the blackboard keys
that changed.

Commands (one per line): ``s``/``step`` (or an empty line) ticks once; ``c [N]``/``continue [N]``
ticks N times (default: until a breakpoint, arrival or the trace's end); ``b NODE`` breaks after
a tick in which the node NODE ran, ``b NODE:STATUS`` when it ended in STATUS, ``b STATUS`` when
the root ended in STATUS; ``d`` deletes breakpoints; ``show [NODE]`` lists every node with its
id, path and status, or shows one; ``v FILE`` saves the current camera view(s) (live only);
``bb`` prints the blackboard; ``t`` prints the tree; ``q``/``quit`` stops the robot and leaves.
NODE is a path (``Navigate/Visual step/Detect``; a repeated sibling name
``Walk/StepForward#2``), an id (the depth-first number from 1 at the root, ``9`` or ``#9``) or
a name no other node has.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import IO, Any, Protocol

import py_trees
from py_trees.common import Status

from vtm_bt import keys
from vtm_bt.drivers.sim import SimDriver
from vtm_bt.embodiment.profiles import REGISTRIES, embodiment
from vtm_bt.images import write_image
from vtm_bt.jobs import goal_place
from vtm_bt.localisation.indexed_map import IndexedMap
from vtm_bt.mapping.mapfile import load_map
from vtm_bt.runner import Session
from vtm_bt.trace import Named, NodeInfo, RunContext
from vtm_bt.trees.loader import load_tree
from vtm_bt.world.loader import load_world

STATUSES = {s.value: s for s in Status}


class TickSource(Protocol):
    """What the debugger steps through: a live session or a recorded trace.

    Attributes:
        verb: the command that runs it (``debug``, ``replay``), for the banner.
        last: the last tick's record, as the trace holds it (``{}`` before the first tick).
        arrived: the tree wrote /nav/arrived.
    """

    verb: str

    @property
    def last(self) -> Mapping[str, Any]: ...

    @property
    def arrived(self) -> bool: ...

    def nodes(self) -> Iterable[Named]:
        """Every node, in uid order."""

    def find(self, spec: str) -> Named:
        """A node by path, uid or unique name (KeyError with the choices otherwise)."""

    def tick(self) -> bool:
        """Tick once; False when there is nothing more to tick (a trace's end)."""

    def tree(self) -> str:
        """The tree drawn with the last tick's statuses."""

    def status(self, node: Named) -> str:
        """One node's status after the last tick."""

    def describe(self, node: Named) -> str:
        """One node in detail: its type, status and what else the source knows."""

    def blackboard(self) -> str:
        """The blackboard after the last tick."""

    def save_view(self, target: Path, out: IO[str]) -> None:
        """Save the current camera view(s) at ``target``, or say why not."""

    def halt(self) -> None:
        """Stop the robot (nothing to do in a trace)."""

    def close(self) -> None:
        """Release what the source holds."""


class LiveSource:
    """A runner Session as a tick source (any driver: the simulator or a robot)."""

    verb = "debug"

    def __init__(self, session: Session) -> None:
        self.session = session

    @property
    def last(self) -> Mapping[str, Any]:
        return self.session.recorder.last

    @property
    def arrived(self) -> bool:
        return self.session.arrived

    def nodes(self) -> Iterable[NodeInfo]:
        return self.session.nodes

    def find(self, spec: str) -> NodeInfo:
        return self.session.nodes.find(spec)

    def tick(self) -> bool:
        self.session.tick()
        return True

    def tree(self) -> str:
        return py_trees.display.unicode_tree(self.session.root, show_status=True)

    def status(self, node: Named) -> str:
        return self.find(node.path).behaviour.status.value

    def describe(self, node: Named) -> str:
        behaviour = self.find(node.path).behaviour
        return (f"{node.label}: {type(behaviour).__name__} {behaviour.status.value}"
                + (f" -- {behaviour.feedback_message}" if behaviour.feedback_message else ""))

    def blackboard(self) -> str:
        return py_trees.display.unicode_blackboard()

    def save_view(self, target: Path, out: IO[str]) -> None:
        driver = self.session.driver
        for frame in driver.capture():
            path = target
            if len(driver.robot.cameras) > 1:
                path = target.with_name(f"{target.stem}_{frame.camera}{target.suffix}")
            write_image(path, frame.image)
            out.write(f"saved {path}\n")

    def halt(self) -> None:
        self.session.halt()

    def close(self) -> None:
        self.session.close()


class Debugger:
    """An interactive loop over a tick source (a runner Session is wrapped as a LiveSource)."""

    def __init__(self, source: TickSource | Session) -> None:
        self.source = LiveSource(source) if isinstance(source, Session) else source
        self.breaks: list[tuple[Named | None, Status | None]] = []

    @classmethod
    def from_files(cls, tree: str | Path, world: str | Path, map_file: str | Path, *,
                   embodiment_name: str | None = None, tree_id: str | None = None,
                   seed: int = 0, goal: str | None = None) -> Debugger:
        """A session of ``tree`` (its BehaviorTree ``tree_id``, default the main one) against
        the simulated ``world`` with the map ``map_file``, going to the place ``goal`` (needed
        for a map of several paths, as for ``run``)."""
        spec = load_world(world)
        taught = load_map(map_file)
        place = goal_place(taught, map_file, goal)
        indexed = IndexedMap.from_map(taught)
        loaded = load_tree(tree, REGISTRIES, embodiment_name, tree_id=tree_id)
        if place is not None:
            loaded.blackboard[keys.GOAL] = place.name
        driver = SimDriver(spec, embodiment(loaded.embodiment).robot, seed=seed)
        context = RunContext(spec, taught, str(map_file), "sim", seed, driver.odometry(),
                             place.name if place is not None else None)
        return cls(Session(loaded, driver, indexed, context=context))

    def _hit(self) -> str | None:
        visited = self.source.last.get("statuses", {})
        root = next(iter(self.source.nodes()))
        for node, status in self.breaks:
            value = visited.get((node or root).path)
            if value is None or status not in (None, STATUSES[value]):
                continue
            return f"{node.label} is {value}" if node else f"root is {value}"
        return None

    def _tick(self, out: IO[str], quiet: bool = False) -> bool:
        """Tick once (and show it unless ``quiet``); False, said, when the trace ended."""
        if not self.source.tick():
            out.write(f"the trace ended at tick {self.source.last.get('tick', 0)}\n")
            return False
        if not quiet:
            self._show(out)
        return True

    def _show(self, out: IO[str]) -> None:
        rec = self.source.last
        out.write(f"--- tick {rec.get('tick')}  t={rec.get('time')} s  "
                  f"pose={rec.get('true_pose')}  odometry={rec.get('odometry')}\n")
        out.write(self.source.tree() + "\n")
        for key, value in rec.get("changed", {}).items():
            out.write(f"  {key} = {json.dumps(value)}\n")

    def command(self, line: str, out: IO[str]) -> bool:
        """Run one command; False when the session should end."""
        words = line.split()
        verb, rest = (words[0], words[1:]) if words else ("s", [])
        if verb in ("q", "quit", "exit"):
            self.source.halt()
            out.write("stopped.\n")
            return False
        if verb in ("s", "step"):
            self._tick(out)
        elif verb in ("c", "continue"):
            if rest and not rest[0].isdigit():
                out.write(f"c takes a number of ticks, got {rest[0]!r}\n")
            else:
                self._continue(int(rest[0]) if rest else None, out)
        elif verb in ("b", "break") and rest:
            self._break(" ".join(rest), out)
        elif verb == "d":
            self.breaks.clear()
        elif verb == "show":
            self._show_nodes(" ".join(rest), out)
        elif verb in ("v", "view") and rest:
            self.source.save_view(Path(rest[0]), out)
        elif verb == "bb":
            out.write(self.source.blackboard() + "\n")
        elif verb in ("t", "tree"):
            out.write(self.source.tree() + "\n")
        else:
            out.write(__doc__[__doc__.index("Commands"):])
        return True

    def _continue(self, limit: int | None, out: IO[str]) -> None:
        """Tick until ``limit`` ticks, a breakpoint, the arrival or the trace's end; Ctrl-C
        stops the robot and comes back to the prompt (as a debugger's interrupt does)."""
        n = 0
        try:
            while limit is None or n < limit:
                if not self._tick(out, quiet=True):
                    break
                n += 1
                hit = self._hit()
                if hit or self.source.arrived:
                    out.write(f"break: {hit or 'arrived'}\n")
                    break
        except KeyboardInterrupt:
            self.source.halt()
            out.write(f"interrupted after {n} ticks: the robot is stopped\n")
        if self.source.last:
            self._show(out)

    def _break(self, spec: str, out: IO[str]) -> None:
        name, colon, status = spec.rpartition(":")
        if not colon:
            name, status = spec, ""
        if name.upper() in STATUSES and not status:
            self.breaks.append((None, STATUSES[name.upper()]))
        elif status and status.upper() not in STATUSES:
            out.write(f"unknown status {status!r}; expected one of {sorted(STATUSES)}\n")
        else:  # KeyError (reported by repl) for an unknown node
            self.breaks.append((self.source.find(name),
                                STATUSES[status.upper()] if status else None))
        shown = [f"{node.label if node else 'root'}{':' + when.value if when else ''}"
                 for node, when in self.breaks]
        out.write(f"breakpoints: {', '.join(shown) or 'none'}\n")

    def _show_nodes(self, spec: str, out: IO[str]) -> None:
        """Every node (id, path, status), or one node in detail."""
        if spec:
            out.write(self.source.describe(self.source.find(spec)) + "\n")
            return
        for node in self.source.nodes():
            out.write(f"  #{node.uid:<3} {node.path} [{self.source.status(node)}]\n")

    def repl(self, stdin: IO[str], out: IO[str]) -> int:
        """Read commands until quit or end of input; the robot is stopped and the source
        closed on leaving."""
        out.write(f"vtm-bt {self.source.verb}: s=step, c [N]=continue, "
                  "b NODE[:STATUS]|STATUS=break, show [NODE], v FILE=save view, bb=blackboard, "
                  "q=quit\n")
        try:
            while True:
                out.write("(vtm-bt) ")
                out.flush()
                line = stdin.readline()
                if not line:
                    break
                try:
                    if not self.command(line, out):
                        break
                except KeyError as exc:
                    out.write(f"{exc.args[0]}\n")
        finally:
            self.source.halt()
            self.source.close()
        return 0
