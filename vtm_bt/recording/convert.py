"""``convert_trace``: a trace file (JSON lines: a header record, then tick records) into a
recording.

A trace holds summaries only: the recording has the node statuses, the blackboard changes,
the poses and trajectories, the estimated locations and their distances, and the heading
corrections, but no camera images, keypoints or feedback messages. The top view's scene is
drawn when the header's world file loads, the field and the estimates' places when its map
file does.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from vtm_bt.errors import VtmError
from vtm_bt.mapping.mapfile import load_map
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.outputs import check_output
from vtm_bt.recording.sdk import rerun
from vtm_bt.recording.writer import RunWriter
from vtm_bt.replay import read_trace
from vtm_bt.world.loader import load_world
from vtm_bt.world.spec import WorldSpec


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

    The whole trace is read and checked first (``vtm_bt.replay.read_trace``, as ``replay``
    reads it): a bad trace leaves no file.

    Raises:
        InputError: rerun-sdk missing, the output not writable, or a bad trace (file, line).
    """
    rerun("--record")
    check_output(rrd_file, "--record")
    trace = read_trace(trace_file)
    world: WorldSpec | None = _loads(trace.header.get("world"), load_world)
    taught: TaughtMap | None = _loads(trace.header.get("map"), load_map)
    writer = RunWriter(str(rrd_file), trace.header, world, taught)
    try:
        for index in range(len(trace.ticks)):
            writer.tick(trace.record(index))
    finally:
        writer.close()
    return len(trace.ticks)
