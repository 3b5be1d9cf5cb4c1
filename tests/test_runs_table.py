"""The per-run CSV beside an experiment's JSON: one row per run, baselines and study values
included, readable by csv (and pandas)."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from vtm_bt.experiments.runs_table import COLUMNS, RUN_EXPERIMENTS, runs_csv, runs_rows

RESULTS = Path(__file__).resolve().parent.parent / "benchmarks" / "results"


def test_navigation_rows_with_baselines_and_seeds() -> None:
    result = json.loads((RESULTS / "nav_lounge_nao_baselines.json").read_text())
    rows = runs_rows(result)
    assert len(rows) == result["runs"] * (1 + len(result["baselines"]))
    first = rows[0]
    detail = result["runs_detail"][0]
    assert first["method"] == "vtm-bt" and first["value"] == ""
    assert first["seed"] == result["seed"] and first["steps"] == detail["steps"]
    assert (first["start_x"], first["start_y"], first["start_deg"]) == tuple(detail["start_pose"])
    assert {r["method"] for r in rows} == {"vtm-bt", *result["baselines"]}
    assert sum(r["success"] for r in rows if r["method"] == "vtm-bt") == result["successes"]


def test_study_rows_carry_their_value_and_the_csv_reads_back() -> None:
    result = json.loads((RESULTS / "occlusion.json").read_text())
    table = list(csv.DictReader(io.StringIO(runs_csv(result))))
    assert tuple(table[0]) == COLUMNS
    assert {r["value"] for r in table} == {str(v) for v in result["runs_detail"]}
    failed = [r for r in table if r["success"] == "False"]
    assert len(failed) == sum(result["runs"] - s for s in result["successes"])
    assert all(r["failure"] for r in failed)


def test_experiments_without_runs_give_no_rows() -> None:
    for name in ("path_formation.json", "location_estimation.json"):
        assert runs_rows(json.loads((RESULTS / name).read_text())) == []


def test_the_run_experiments_are_navigation_and_every_study() -> None:
    from vtm_bt.experiments.studies import STUDIES

    assert set(RUN_EXPERIMENTS) == {"navigation", *STUDIES}
