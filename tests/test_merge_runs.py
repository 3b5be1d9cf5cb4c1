"""benchmarks/merge_runs.py: chunks of consecutive seeds joined as one experiment or study."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from vtm_bt.experiments.stats import rate_with_limits

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("merge_runs", ROOT / "benchmarks" / "merge_runs.py")
merge_runs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(merge_runs)

ENVIRONMENT = {"python": "3.11", "vtm-bt": "0.1.0"}


def run(number: int, success: bool, replans: int) -> dict:
    return {"run": number, "success": success, "steps": 10 * number, "sim_minutes": 1.0,
            "wall_seconds": 2.0, "start_pose": [1.0, 2.0, 90.0], "final_pose": [3.0, 4.0, 0.0],
            "distance_to_target_m": 0.2, "failure": "" if success else "gave up",
            "goal": "kitchen", "replans": replans}


def study_chunk(seed: int, outcomes: list[bool], replans: list[int]) -> dict:
    """A kidnapped study chunk of one value (10), as ``experiment kidnapped --goals random``
    writes it."""
    rows = [run(i + 1, s, r) for i, (s, r) in enumerate(zip(outcomes, replans, strict=True))]
    stats = rate_with_limits(outcomes, 0.01)
    return {"experiment": "kidnapped", "study": "kidnapped", "goals": "random",
            "x": "kidnapped to a junction after k steps (0: never)",
            "world": "worlds/building.yaml", "embodiment": "pioneer", "seed": seed,
            "runs": len(rows), "alpha": 0.01, "values": [10.0], "rates": [stats["rate"]],
            "ci_low": [stats["ci_low"]], "ci_high": [stats["ci_high"]],
            "successes": [stats["successes"]], "runs_detail": {"10": rows},
            "mean_replans": [sum(replans) / len(replans)], "baselines": {},
            "wall_time_s": 100.0, "environment": ENVIRONMENT}


def test_study_chunks_merge_into_one_study() -> None:
    merged = merge_runs.merge([study_chunk(3, [True, False, True], [1, 6, 2]),
                               study_chunk(0, [True, True, True], [0, 3, 0])])
    assert merged["seed"] == 0 and merged["runs"] == 6
    rows = merged["runs_detail"]["10"]
    assert [r["run"] for r in rows] == [1, 2, 3, 4, 5, 6]
    assert [r["replans"] for r in rows] == [0, 3, 0, 1, 6, 2]  # seed order: chunk 0 first
    assert merged["successes"] == [5] and merged["rates"] == [pytest.approx(5 / 6)]
    expected = rate_with_limits([True] * 4 + [False, True], 0.01)
    assert (merged["ci_low"], merged["ci_high"]) == ([expected["ci_low"]],
                                                     [expected["ci_high"]])
    assert merged["mean_replans"] == [2.0]  # (0 + 3 + 0 + 1 + 6 + 2) / 6
    assert merged["wall_time_s"] == 200.0
    assert merged["chunks"] == [{"seed": 0, "runs": 3, "successes": [3]},
                                {"seed": 3, "runs": 3, "successes": [2]}]


def test_the_command_writes_the_study_its_table_and_figure(tmp_path: Path,
                                                          capsys: pytest.CaptureFixture) -> None:
    paths = []
    for seed, outcomes in ((0, [True, True]), (2, [False, True])):
        paths.append(tmp_path / f"s{seed}.json")
        paths[-1].write_text(json.dumps(study_chunk(seed, outcomes, [1, 2])))
    out = tmp_path / "merged.json"
    assert merge_runs.main([str(out), *map(str, paths), "--plot", str(tmp_path / "m.png")]) == 0
    assert json.loads(out.read_text())["successes"] == [3]
    table = out.with_suffix(".runs.csv").read_text().splitlines()
    assert table[0].startswith("method,value,run,seed,success")
    assert [line.split(",")[:5] for line in table[1:]] == [
        ["vtm-bt", "10", str(r), str(r - 1), str(r != 3)] for r in (1, 2, 3, 4)]
    assert (tmp_path / "m.png").stat().st_size > 0
    assert "kidnapped: 10: 3/4" in capsys.readouterr().out


@pytest.mark.parametrize("edit,message", [
    (lambda c: c.update(seed=4), "does not follow seed 2"),
    (lambda c: c.update(values=[15.0], runs_detail={"15": c["runs_detail"]["10"]}),
     "differ in ['values']"),
    (lambda c: c.update(embodiment="nao"), "differ in ['embodiment']"),
])
def test_chunks_that_are_not_one_study_are_refused(edit, message: str) -> None:
    second = study_chunk(3, [True, True], [0, 0])
    second["seed"] = 3
    edit(second)
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        merge_runs.merge([study_chunk(0, [True, True, True], [0, 0, 0]), second])


def navigation_chunk(seed: int, outcomes: list[bool]) -> dict:
    rows = [run(i + 1, s, 2) for i, s in enumerate(outcomes)]
    return {"experiment": "navigation", "goals": "random", "world": "worlds/building.yaml",
            "embodiment": "nao", "tree": "trees/go_to.yaml", "seed": seed, "runs": len(rows),
            "successes": sum(outcomes), "runs_detail": rows, "baselines": {},
            "summary": {"convergence": 0.0, "trained_objects": 1724}, "wall_time_s": 10.0,
            "environment": ENVIRONMENT}


def test_navigation_chunks_merge_into_one_experiment() -> None:
    merged = merge_runs.merge([navigation_chunk(0, [True, False]),
                               navigation_chunk(2, [True, True])])
    assert (merged["runs"], merged["successes"], merged["rate"]) == (4, 3, 0.75)
    assert [r["run"] for r in merged["runs_detail"]] == [1, 2, 3, 4]
    # Steps 10 * run within each chunk: the successful runs had 10, 10 and 20 steps.
    assert merged["summary"] == {"convergence": 0.75, "trained_objects": 1724,
                                 "mean_steps_successful": pytest.approx(40 / 3, abs=0.01),
                                 "mean_sim_minutes_successful": 1.0,
                                 "mean_wall_seconds": 2.0, "mean_replans": 2.0}
    assert merged["wall_time_s"] == 20.0
