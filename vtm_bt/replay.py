"""``vtm-bt replay``: a recorded trace (docs/reports.md) read back as the debugger's tick source.

:func:`read_trace` checks the whole file before anything is shown (one InputError naming the
file, the line and what was expected) and holds it compactly for long runs (tens of thousands
of ticks): per tick its number, time and poses, the statuses as one byte per node, and the
blackboard changes as compact JSON text. :class:`ReplaySource` steps through it with the
debugger's commands, without a world or a simulator: the blackboard is rebuilt from the
changes up to the current tick (values summarised as the trace holds them), the tree is drawn
from the header with each tick's statuses, and camera views are not there.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from py_trees.common import Status
from py_trees.display import unicode_symbols

from vtm_bt import keys
from vtm_bt.errors import InputError
from vtm_bt.trace import FORMAT, VERSION, Named, find_node

#: Status codes of the compact statuses: 0 = the node did not run in the tick.
CODES = ("", *(s.value for s in Status))
_CODE = {name: code for code, name in enumerate(CODES) if name}
NOT_RUN = "not run"
"""A node's status in a tick it did not run in."""
TICK_FIELDS = ("tick", "time", "true_pose", "odometry", "statuses", "changed")


@dataclass(frozen=True)
class RecordedNode:
    """One node of a trace's header (docs/reports.md): id, path, type, origin."""

    uid: int
    path: str
    name: str
    parent: int | None
    type: str
    parameters: dict[str, Any]
    file: str | None
    line: int | None

    @property
    def label(self) -> str:
        """The node as messages name it: ``Navigate/Visual step/Detect (#8)``."""
        return f"{self.path} (#{self.uid})"


@dataclass(frozen=True, slots=True)
class Tick:
    """One tick record, compact: ``statuses`` holds one code of :data:`CODES` per node, in uid
    order; ``changed`` the blackboard changes as compact JSON text, "" when no key was
    written."""

    tick: int
    time: float
    true_pose: tuple[float, float, float] | None
    odometry: tuple[float, float, float]
    statuses: bytes
    changed: str


@dataclass(frozen=True)
class Trace:
    """A trace file read back: its header, its nodes and its ticks."""

    source: str
    header: dict[str, Any]
    nodes: tuple[RecordedNode, ...]
    ticks: tuple[Tick, ...]

    def record(self, index: int) -> dict[str, Any]:
        """Tick ``index`` (0-based) as the file holds it (statuses by path, uid order)."""
        tick = self.ticks[index]
        return {"kind": "tick", "tick": tick.tick, "time": tick.time,
                "true_pose": list(tick.true_pose) if tick.true_pose is not None else None,
                "odometry": list(tick.odometry),
                "statuses": {node.path: CODES[code] for node, code
                             in zip(self.nodes, tick.statuses, strict=True) if code},
                "changed": json.loads(tick.changed) if tick.changed else {}}


def read_trace(path: str | Path) -> Trace:
    """Read and check a trace file written by ``vtm-bt run --trace``.

    Raises:
        InputError: naming the file, the line and what was expected: an unreadable file,
            a line that is not JSON, no vtm-bt header on line 1, another format version, a
            bad node in the header, a tick record with a field missing or wrong.
    """
    source = str(path)
    try:
        with open(path, encoding="utf-8") as stream:
            lines = _records(stream, source)
            first = next(lines, None)
            if first is None:
                raise InputError(source, None, "a vtm-bt trace (its header on line 1), got an "
                                 "empty file")
            header = first[1]
            nodes = _header_nodes(header, source)
            index = {node.path: i for i, node in enumerate(nodes)}
            ticks = tuple(_tick(number, record, index, source) for number, record in lines)
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(source, None, f"a readable trace file ({error})") from error
    return Trace(source, header, nodes, ticks)


def _records(stream: IO[str], source: str) -> Iterator[tuple[int, dict[str, Any]]]:
    """(line number, JSON object) of every line."""
    for number, line in enumerate(stream, 1):
        try:
            record = json.loads(line)
        except json.JSONDecodeError as error:
            raise InputError(source, f"line {number}", f"one JSON object per line ({error.msg} "
                             f"at column {error.colno})") from None
        if not isinstance(record, dict):
            raise InputError(source, f"line {number}", f"a JSON object, got {line.strip()[:40]}")
        yield number, record


def _header_nodes(header: dict[str, Any], source: str) -> tuple[RecordedNode, ...]:
    """The header's nodes, checked (the header is line 1)."""
    where = "line 1"
    if header.get("kind") != "header" or header.get("format") != FORMAT:
        raise InputError(source, where, f'a vtm-bt trace: a header {{"kind": "header", '
                         f'"format": "{FORMAT}", ...}} on line 1 (traces written before '
                         "version 1 have none: record the run again)")
    if header.get("version") != VERSION:
        raise InputError(source, where, f"a trace of format version {VERSION}, got version "
                         f"{header.get('version')!r} (vtm-bt {header.get('vtm_bt', '?')})")
    tree = header.get("tree")
    listed = tree.get("nodes") if isinstance(tree, dict) else None
    if not isinstance(listed, list) or not listed:
        raise InputError(source, f"{where} (tree.nodes)", "a non-empty list of the tree's nodes")
    nodes = []
    for i, item in enumerate(listed):
        try:
            node = RecordedNode(**item)
        except TypeError:
            node = None
        if node is None or node.uid != i + 1 or not isinstance(node.path, str):
            raise InputError(source, f"{where} (tree.nodes[{i}])", f"a node with uid {i + 1}, "
                             "path, name, parent, type, parameters, file and line")
        nodes.append(node)
    return tuple(nodes)


def _tick(number: int, record: dict[str, Any], index: Mapping[str, int], source: str) -> Tick:
    """One tick record, checked; ``index``: node path -> its position (uid - 1)."""
    where = f"line {number}"
    if record.get("kind") != "tick":
        raise InputError(source, where, 'a tick record ("kind": "tick"), got "kind": '
                         + json.dumps(record.get("kind")))
    missing = [name for name in TICK_FIELDS if name not in record]
    if missing:
        raise InputError(source, where, f"a tick record with {', '.join(TICK_FIELDS)}, missing "
                         + ", ".join(missing))
    statuses, changed = record["statuses"], record["changed"]
    if not isinstance(statuses, dict) or not isinstance(changed, dict):
        raise InputError(source, where, "objects for statuses and changed")
    codes = bytearray(len(index))
    for path, status in statuses.items():
        if path not in index or status not in _CODE:
            raise InputError(source, f"{where} (statuses)", f"a node of the header with one of "
                             f"{', '.join(_CODE)}, got {path!r}: {status!r}")
        codes[index[path]] = _CODE[status]
    truth = record["true_pose"]
    try:
        return Tick(int(record["tick"]), float(record["time"]),
                    _pose(truth) if truth is not None else None, _pose(record["odometry"]),
                    bytes(codes), json.dumps(changed, separators=(",", ":")) if changed else "")
    except (TypeError, ValueError):
        raise InputError(source, where, "numbers for tick and time, [x, y, heading] for "
                         "odometry and true_pose (or null)") from None


def _pose(value: Any) -> tuple[float, float, float]:
    """A trace's ``[x, y, heading]`` (metres, metres, degrees); ValueError otherwise."""
    x, y, heading = (float(v) for v in value)
    return x, y, heading


class ReplaySource:
    """A recorded trace as the debugger's tick source (vtm_bt.debugger.TickSource)."""

    verb = "replay"

    def __init__(self, trace: Trace) -> None:
        self.trace = trace
        self.index = -1  # the current tick's position; -1 before the first
        self.board: dict[str, Any] = {}
        self._last: dict[str, Any] = {}

    @property
    def last(self) -> Mapping[str, Any]:
        return self._last

    @property
    def arrived(self) -> bool:
        return self.board.get(keys.ARRIVED) is True

    def nodes(self) -> tuple[RecordedNode, ...]:
        return self.trace.nodes

    def find(self, spec: str) -> RecordedNode:
        return find_node(self.trace.nodes, spec)

    def tick(self) -> bool:
        if self.index + 1 >= len(self.trace.ticks):
            return False
        self.index += 1
        self._last = self.trace.record(self.index)
        self.board.update(self._last["changed"])
        return True

    def tree(self) -> str:
        """The header's tree, indented by depth, each node with its status symbol in this
        tick (``-`` when it did not run) and its type."""
        depth: dict[int, int] = {}
        lines = []
        for node in self.trace.nodes:
            depth[node.uid] = depth[node.parent] + 1 if node.parent is not None else 0
            value = self.status(node)
            symbol = unicode_symbols[Status(value)] if value != NOT_RUN else "-"
            lines.append(f"{'    ' * depth[node.uid]}{node.name} [{symbol}]  ({node.type})")
        return "\n".join(lines)

    def status(self, node: Named) -> str:
        return self._last.get("statuses", {}).get(node.path, NOT_RUN)

    def describe(self, node: Named) -> str:
        known = self.find(node.path)
        place = f"{known.file}:{known.line}" if known.file else "no file"
        return (f"{known.label}: {known.type} {self.status(known)} -- {place}, parameters "
                f"{json.dumps(known.parameters)}")

    def blackboard(self) -> str:
        if not self.board:
            return "(no key written yet)"
        return "\n".join(f"  {key} = {json.dumps(self.board[key])}" for key in sorted(self.board))

    def save_view(self, target: Path, out: IO[str]) -> None:
        out.write("views are not in a trace: a replay has no camera (save them in "
                  "`vtm-bt debug` with `v FILE`)\n")

    def halt(self) -> None:
        """Nothing moves in a replay."""

    def close(self) -> None:
        """Nothing is held open: the file was read whole."""


def summary(trace: Trace) -> str:
    """One line naming what the trace recorded: tree, world, map, driver, seed, goal, ticks."""
    header = trace.header
    tree, world, taught = header.get("tree", {}), header.get("world"), header.get("map")
    parts = [f"tree {tree.get('name')} ({len(trace.nodes)} nodes, {tree.get('embodiment')})",
             f"world {world['name']}" if world else "no world",
             f"map {taught.get('file') or taught.get('world')}" if taught else "no map",
             f"driver {header.get('driver')}", f"seed {header.get('seed')}",
             *([f"goal {header['goal']}"] if header.get("goal") else []),
             f"{len(trace.ticks)} ticks"]
    return f"replaying {trace.source}: " + ", ".join(parts)
