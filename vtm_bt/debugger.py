"""``vtm-bt debug``: step a tree tick by tick in the terminal, on a runner ``Session``.

After every tick it prints the tree with statuses and the blackboard keys that changed.
Commands (one per line): ``s``/``step`` (or an empty line) ticks once; ``c [N]``/``continue [N]``
ticks N times (default: until a breakpoint or arrival); ``b NODE`` breaks after a tick in which
the node NODE ran, ``b NODE:STATUS`` when it ended in STATUS, ``b STATUS`` when the root ended
in STATUS; ``d`` deletes breakpoints; ``show [NODE]`` lists every node with its id, path and
status, or shows one; ``v FILE`` saves the current camera view(s); ``bb`` prints the
blackboard; ``t`` prints the tree; ``q``/``quit`` stops the robot and leaves. NODE is a path
(``Navigate/Visual step/Detect``; a repeated sibling name ``Walk/StepForward#2``), an id (the
depth-first number from 1 at the root, ``9`` or ``#9``) or a name no other node has.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import IO

import py_trees
from py_trees.common import Status

from vtm_bt.drivers.sim import SimDriver
from vtm_bt.embodiment.profiles import REGISTRIES, embodiment
from vtm_bt.images import write_image
from vtm_bt.localisation.indexed_map import IndexedMap
from vtm_bt.mapping.mapfile import load_map
from vtm_bt.runner import Session
from vtm_bt.trace import NodeInfo
from vtm_bt.trees.loader import load_tree
from vtm_bt.world.loader import load_world

STATUSES = {s.value: s for s in Status}


class Debugger:
    """An interactive loop over a runner Session (any driver: the simulator or a robot)."""

    def __init__(self, session: Session) -> None:
        self.session = session
        self.breaks: list[tuple[NodeInfo | None, Status | None]] = []

    @classmethod
    def from_files(cls, tree: str | Path, world: str | Path, map_file: str | Path, *,
                   embodiment_name: str | None = None, tree_id: str | None = None,
                   seed: int = 0) -> Debugger:
        """A session of ``tree`` (its BehaviorTree ``tree_id``, default the main one) against
        the simulated ``world`` with the map ``map_file``."""
        spec = load_world(world)
        indexed = IndexedMap.from_map(load_map(map_file))
        loaded = load_tree(tree, REGISTRIES, embodiment_name, tree_id=tree_id)
        driver = SimDriver(spec, embodiment(loaded.embodiment).robot, seed=seed)
        return cls(Session(loaded, driver, indexed))

    @property
    def root(self) -> py_trees.behaviour.Behaviour:
        return self.session.root

    def _hit(self) -> str | None:
        visited = self.session.recorder.last.get("statuses", {})
        for node, status in self.breaks:
            if node is None:
                if self.root.status == status:
                    return f"root is {status.value}"
                continue
            value = visited.get(node.path)
            if value is not None and status in (None, STATUSES[value]):
                return f"{node.label} is {value}"
        return None

    def _tick(self, out: IO[str], quiet: bool = False) -> None:
        self.session.tick()
        if not quiet:
            self._show(out)

    def _show(self, out: IO[str]) -> None:
        rec = self.session.recorder.last
        out.write(f"--- tick {rec.get('tick')}  t={rec.get('time')} s  "
                  f"pose={rec.get('true_pose')}  odometry={rec.get('odometry')}\n")
        out.write(py_trees.display.unicode_tree(self.root, show_status=True) + "\n")
        for key, value in rec.get("changed", {}).items():
            out.write(f"  {key} = {json.dumps(value)}\n")

    def command(self, line: str, out: IO[str]) -> bool:
        """Run one command; False when the session should end."""
        words = line.split()
        verb, rest = (words[0], words[1:]) if words else ("s", [])
        if verb in ("q", "quit", "exit"):
            self.session.halt()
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
            self._save_view(Path(rest[0]), out)
        elif verb == "bb":
            out.write(py_trees.display.unicode_blackboard() + "\n")
        elif verb in ("t", "tree"):
            out.write(py_trees.display.unicode_tree(self.root, show_status=True) + "\n")
        else:
            out.write(__doc__.split("\n\n", 1)[1])
        return True

    def _continue(self, limit: int | None, out: IO[str]) -> None:
        n = 0
        while limit is None or n < limit:
            self._tick(out, quiet=True)
            n += 1
            hit = self._hit()
            if hit or self.session.arrived:
                out.write(f"break: {hit or 'arrived'}\n")
                break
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
            self.breaks.append((self.session.nodes.find(name),
                                STATUSES[status.upper()] if status else None))
        shown = [f"{node.label if node else 'root'}{':' + when.value if when else ''}"
                 for node, when in self.breaks]
        out.write(f"breakpoints: {', '.join(shown) or 'none'}\n")

    def _show_nodes(self, spec: str, out: IO[str]) -> None:
        """Every node (id, path, status), or one node in detail."""
        if not spec:
            for node in self.session.nodes:
                out.write(f"  #{node.uid:<3} {node.path} [{node.behaviour.status.value}]\n")
            return
        node = self.session.nodes.find(spec)
        behaviour = node.behaviour
        out.write(f"{node.label}: {type(behaviour).__name__} {behaviour.status.value}"
                  + (f" -- {behaviour.feedback_message}" if behaviour.feedback_message else "")
                  + "\n")

    def _save_view(self, target: Path, out: IO[str]) -> None:
        driver = self.session.driver
        for frame in driver.capture():
            path = target
            if len(driver.robot.cameras) > 1:
                path = target.with_name(f"{target.stem}_{frame.camera}{target.suffix}")
            write_image(path, frame.image)
            out.write(f"saved {path}\n")

    def repl(self, stdin: IO[str], out: IO[str]) -> int:
        """Read commands until quit or end of input; the robot is stopped and the session
        closed on leaving."""
        out.write("vtm-bt debug: s=step, c [N]=continue, b NODE[:STATUS]|STATUS=break, "
                  "show [NODE], v FILE=save view, bb=blackboard, q=quit\n")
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
            self.session.halt()
            self.session.close()
        return 0
