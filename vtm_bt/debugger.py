"""``vtm-bt debug``: step a tree tick by tick in the terminal.

After every tick it prints the tree with statuses and the blackboard keys that changed.
Commands (one per line): ``s``/``step`` (or an empty line) ticks once; ``c [N]``/``continue [N]``
ticks N times (default: until a breakpoint or arrival); ``b NAME`` breaks after a tick in which
the node NAME (name or path) ran, ``b NAME:STATUS`` when it ended in STATUS, ``b STATUS`` when
the root ended in STATUS; ``d`` deletes breakpoints; ``v FILE`` saves the current camera
view(s); ``bb`` prints the blackboard; ``t`` prints the tree; ``q``/``quit`` stops the robot and
leaves.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import IO

import py_trees
from py_trees.common import Status

from vtm_bt.images import write_image
from vtm_bt.testing import TreeHarness

STATUSES = {s.value: s for s in Status}


class Debugger:
    """An interactive loop over a TreeHarness."""

    def __init__(self, harness: TreeHarness) -> None:
        self.h = harness
        self.breaks: list[tuple[str | None, Status | None]] = []

    @classmethod
    def from_files(cls, tree: str | Path, world: str | Path, map_file: str | Path, *,
                   embodiment_name: str | None = None, seed: int = 0) -> Debugger:
        return cls(TreeHarness(tree, world, taught=map_file, embodiment_name=embodiment_name,
                               seed=seed))

    def _hit(self) -> str | None:
        visited = self.h.session.recorder.last.get("statuses", {})
        for name, status in self.breaks:
            if name is None:
                if self.h.root.status == status:
                    return f"root is {status.value}"
                continue
            ran = {p: s for p, s in visited.items() if p == name or p.split("/")[-1] == name}
            for path, value in ran.items():
                if status is None or STATUSES[value] == status:
                    return f"{path} is {value}"
        return None

    def _tick(self, out: IO[str], quiet: bool = False) -> None:
        self.h.tick()
        if not quiet:
            self._show(out)

    def _show(self, out: IO[str]) -> None:
        rec = self.h.session.recorder.last
        out.write(f"--- tick {rec.get('tick')}  t={rec.get('time')} s  "
                  f"pose={rec.get('true_pose')}  odometry={rec.get('odometry')}\n")
        out.write(py_trees.display.unicode_tree(self.h.root, show_status=True) + "\n")
        for key, value in rec.get("changed", {}).items():
            out.write(f"  {key} = {json.dumps(value)}\n")

    def command(self, line: str, out: IO[str]) -> bool:
        """Run one command; False when the session should end."""
        words = line.split()
        verb, rest = (words[0], words[1:]) if words else ("s", [])
        if verb in ("q", "quit", "exit"):
            self.h.session.halt()
            out.write("stopped.\n")
            return False
        if verb in ("s", "step"):
            self._tick(out)
        elif verb in ("c", "continue"):
            limit = int(rest[0]) if rest else None
            n = 0
            while limit is None or n < limit:
                self._tick(out, quiet=True)
                n += 1
                hit = self._hit()
                if hit or self.h.session.arrived:
                    out.write(f"break: {hit or 'arrived'}\n")
                    break
            self._show(out)
        elif verb in ("b", "break") and rest:
            name, _, status = rest[0].partition(":")
            if name.upper() in STATUSES and not status:
                self.breaks.append((None, STATUSES[name.upper()]))
            elif status and status.upper() not in STATUSES:
                out.write(f"unknown status {status!r}; expected one of {sorted(STATUSES)}\n")
            else:
                self.h.node(name)  # KeyError (reported below) for an unknown node
                self.breaks.append((name, STATUSES[status.upper()] if status else None))
            out.write(f"breakpoints: {self.breaks}\n")
        elif verb == "d":
            self.breaks.clear()
        elif verb in ("v", "view") and rest:
            for frame in self.h.driver.sim.capture():
                target = Path(rest[0])
                if len(self.h.driver.robot.cameras) > 1:
                    target = target.with_name(f"{target.stem}_{frame.camera}{target.suffix}")
                write_image(target, frame.image)
                out.write(f"saved {target}\n")
        elif verb == "bb":
            out.write(py_trees.display.unicode_blackboard() + "\n")
        elif verb in ("t", "tree"):
            out.write(py_trees.display.unicode_tree(self.h.root, show_status=True) + "\n")
        else:
            out.write(__doc__.split("\n\n", 1)[1])
        return True

    def repl(self, stdin: IO[str], out: IO[str]) -> int:
        """Read commands until quit or end of input; the robot is stopped on leaving."""
        out.write("vtm-bt debug: s=step, c [N]=continue, b NAME[:STATUS]|STATUS=break, "
                  "v FILE=save view, bb=blackboard, q=quit\n")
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
            self.h.session.halt()
        return 0
