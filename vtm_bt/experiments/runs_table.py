"""One row per run of a navigation experiment or study, as CSV beside its JSON result.

The columns a notebook needs to pick runs (``pandas.read_csv``): the method ("vtm-bt" or a
baseline's name), the study value (empty for navigation), the run number and its seed (the
result's seed + run - 1, as the experiments seed them), success, steps, simulated minutes and
wall seconds, the start and final poses (x, y in metres, heading in degrees), the distance to
the target centre (m), the failure reason and the run's Rerun recording (the .rrd file, empty
when none was kept: ``--record-dir``, ``--record-failures``), and going between places
(``--goals``) the run's goal and re-plans (empty otherwise).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterator
from typing import Any

#: The experiments whose results are runs: navigation and the robustness studies.
RUN_EXPERIMENTS = ("navigation", "occlusion", "lighting", "moving-obstacles", "kidnapped")

COLUMNS = ("method", "value", "run", "seed", "success", "steps", "sim_minutes", "wall_seconds",
           "start_x", "start_y", "start_deg", "final_x", "final_y", "final_deg",
           "distance_to_target_m", "failure", "recording", "goal", "replans")


def _groups(result: dict[str, Any]) -> Iterator[tuple[str, str, list[dict[str, Any]]]]:
    """(method, value, runs) of every batch of runs in a navigation or study result (other
    experiments, whose results are not runs, have none)."""
    if result.get("experiment") not in RUN_EXPERIMENTS:
        return
    methods = [("vtm-bt", result)] + list((result.get("baselines") or {}).items())
    for method, part in methods:
        detail = part.get("runs_detail") or []
        if isinstance(detail, dict):  # a study: runs per value
            for value, runs in detail.items():
                yield method, str(value), runs
        else:
            yield method, "", detail


def runs_rows(result: dict[str, Any]) -> list[dict[str, Any]]:
    """The table's rows (see the module docstring); empty for experiments without runs."""
    rows = []
    for method, value, runs in _groups(result):
        for run in runs:
            start = run.get("start_pose") or [None] * 3
            final = run.get("final_pose") or [None] * 3
            rows.append({
                "method": method, "value": value, "run": run["run"],
                "seed": result.get("seed", 0) + run["run"] - 1, "success": run["success"],
                "steps": run.get("steps"), "sim_minutes": run.get("sim_minutes"),
                "wall_seconds": run.get("wall_seconds"),
                "start_x": start[0], "start_y": start[1], "start_deg": start[2],
                "final_x": final[0], "final_y": final[1], "final_deg": final[2],
                "distance_to_target_m": run.get("distance_to_target_m"),
                "failure": run.get("failure") or "", "recording": run.get("recording") or "",
                "goal": run.get("goal") or "", "replans": run.get("replans", "")})
    return rows


def runs_csv(result: dict[str, Any]) -> str:
    """The table as CSV text, a header line first."""
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(runs_rows(result))
    return out.getvalue()
