"""Per-tick rows buffered per entity and sent column-wise (``send_columns``): the node statuses
and the blackboard changes come every tick, and one ``log`` call per row would cost the run
about 0.1 ms each; a column of rows costs about 1 us a row."""

from __future__ import annotations

from collections import defaultdict
from typing import Any

from vtm_bt.recording import entities as ent

FLUSH_ROWS = 5000
"""Rows buffered (all entities together) before they are sent."""


class ColumnBuffer:
    """Rows of node statuses (``status``) or text lines (``text``) per entity, at a tick and a
    robot time (seconds), sent every ``FLUSH_ROWS`` rows and by ``flush()``."""

    def __init__(self, rr: Any, stream: Any) -> None:
        self.rr, self.stream = rr, stream
        self.rows: dict[tuple[str, str], list[tuple[int, float, str]]] = defaultdict(list)
        self.count = 0

    def add(self, entity: str, kind: str, tick: int, time: float, value: str) -> None:
        self.rows[(entity, kind)].append((tick, time, value))
        self.count += 1
        if self.count >= FLUSH_ROWS:
            self.flush()

    def flush(self) -> None:
        rr = self.rr
        for (entity, kind), rows in self.rows.items():
            ticks, times, values = zip(*rows, strict=True)
            if kind == "status":
                columns = [*rr.Scalars.columns(scalars=[ent.STATUS_LEVEL.get(v, -1.0)
                                                        for v in values]),
                           *rr.AnyValues.columns(status=list(values))]
            else:
                columns = [*rr.TextLog.columns(text=list(values), level=["INFO"] * len(values))]
            self.stream.send_columns(entity, indexes=[
                rr.TimeColumn(ent.TICK, sequence=list(ticks)),
                rr.TimeColumn(ent.ROBOT_TIME, duration=list(times))], columns=columns)
        self.rows.clear()
        self.count = 0
