"""``convert_trace``: a trace file (JSON lines: a header record, then tick records) into a
recording.

A trace holds summaries only: the recording has the node statuses, the blackboard changes,
the poses and trajectories, the estimated locations and their distances, and the heading
corrections, but no camera images, keypoints or feedback messages. The top view's scene is
drawn when the header's world file loads, the field and the estimates' places when its map
file does.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from vtm_bt.errors import InputError, VtmError
from vtm_bt.mapping.mapfile import load_map
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.outputs import check_output
from vtm_bt.recording.sdk import rerun
from vtm_bt.recording.writer import RunWriter
from vtm_bt.world.loader import load_world
from vtm_bt.world.spec import WorldSpec

TICK_FIELDS = ("tick", "time", "odometry", "statuses")


def read_trace(trace_file: str | Path) -> tuple[dict[str, Any], Iterator[dict[str, Any]]]:
    """The header record and an iterator over the tick records, each checked.

    Raises:
        InputError: naming the file and the line: not readable, not JSON, no header first, a
            tick record without its fields.
    """
    source = Path(trace_file)
    try:
        lines = source.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(source, None, f"a readable trace file ({error})") from None

    def record(number: int, line: str) -> dict[str, Any]:
        try:
            value = json.loads(line)
        except json.JSONDecodeError as error:
            raise InputError(source, f"line {number}", f"a JSON record ({error.msg})") from None
        if not isinstance(value, dict):
            raise InputError(source, f"line {number}", "a JSON object")
        return value

    header = record(1, lines[0]) if lines else {}
    if header.get("kind") != "header" or not isinstance(header.get("tree"), dict) or \
            not isinstance(header["tree"].get("nodes"), list):
        raise InputError(source, "line 1", "the trace's header record (kind: header, with "
                         "tree.nodes; traces of vtm-bt 0.1 before the header cannot be "
                         "converted)")

    def ticks() -> Iterator[dict[str, Any]]:
        for number, line in enumerate(lines[1:], start=2):
            if not line.strip():
                continue
            tick = record(number, line)
            missing = [f for f in TICK_FIELDS if f not in tick]
            if tick.get("kind", "tick") != "tick" or missing:
                raise InputError(source, f"line {number}", "a tick record with "
                                 + ", ".join(TICK_FIELDS))
            yield tick

    return header, ticks()


def _loads(part: dict[str, Any] | None, load: Any) -> Any:
    """``load(part["file"])``, or None when there is no file or it does not load."""
    file = (part or {}).get("file")
    if not file:
        return None
    try:
        return load(file)
    except (VtmError, OSError, ValueError):
        return None


def convert_trace(trace_file: str | Path, rrd_file: str | Path) -> int:
    """Write the recording of a trace; returns the tick records converted.

    The whole trace is checked before the recording is written: a bad trace leaves no file.

    Raises:
        InputError: rerun-sdk missing, the output not writable, or a bad trace (file, line).
    """
    rerun("--record")
    check_output(rrd_file, "--record")
    header, ticks = read_trace(trace_file)
    records = list(ticks)
    world: WorldSpec | None = _loads(header.get("world"), load_world)
    taught: TaughtMap | None = _loads(header.get("map"), load_map)
    writer = RunWriter(str(rrd_file), header, world, taught)
    try:
        for tick in records:
            writer.tick(tick)
    finally:
        writer.close()
    return len(records)
