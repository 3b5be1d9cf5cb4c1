"""The viewer's default layout of a recording (a Rerun blueprint, sent with the recording):
the top view and the plots on the left, one view per camera and the tree's logs on the right;
the blueprint and selection panels folded away, the time panel open."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from vtm_bt.recording import entities as ent


def blueprint(rr: Any, cameras: Sequence[str]) -> Any:
    """The layout for a robot with these cameras (their names in the robot spec)."""
    rrb = rr.blueprint
    views = [rrb.Spatial2DView(name=f"camera {name}", origin=ent.camera(name))
             for name in cameras]
    logs = rrb.Tabs(rrb.TextLogView(name="feedback", origin=ent.FEEDBACK),
                    rrb.TextLogView(name="blackboard", origin=ent.BLACKBOARD),
                    rrb.TimeSeriesView(name="node statuses", origin=ent.NODES),
                    rrb.TextDocumentView(name="run", origin="run"))
    return rrb.Blueprint(rrb.Horizontal(
        rrb.Vertical(rrb.Spatial2DView(name="top view (y up)", origin="world"),
                     rrb.TimeSeriesView(name="estimate distances, heading correction (deg)",
                                        origin="plots"), row_shares=[3, 2]),
        rrb.Vertical(*views, logs, row_shares=[*([2] * len(views)), 2]),
        column_shares=[3, 2]), rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"))
