"""The command line (docs/cli.md): exit codes, one-line errors, written files."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import pytest

from vtm_bt.cli import main
from vtm_bt.drawing.topview import MARGIN_PX

DATA = Path(__file__).parent / "data"
TREES = DATA / "trees"
NAO_NAVIGATE = Path(__file__).resolve().parents[1] / "trees" / "nao_navigate.yaml"
TRACE_FIELDS = {"kind", "tick", "time", "true_pose", "odometry", "statuses", "changed"}


def one_error_line(capsys: pytest.CaptureFixture[str]) -> str:
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("vtm-bt: error: ")
    return lines[0]


@pytest.mark.parametrize(("name", "wanted"), [
    ("bad_unknown_leaf.yaml", ["bad_unknown_leaf.yaml:", "line 5", "unknown leaf 'Detekt'",
                               "did you mean 'Detect'"]),
    ("bad_param.yaml", ["bad_param.yaml:", "line 5", "'rang'", "did you mean 'range'"]),
    ("bad_type.yaml", ["bad_type.yaml:", "line 7", "'range'", "'far'"]),
    ("bad_method.yaml", ["bad_method.yaml:", "line 7", "'method'", "'nearest'", "bag-of-words"]),
    ("bad_scale.yaml", ["bad_scale.yaml:", "line 6", "scale must be one of", "'lin'"]),
    ("bad_syntax.yaml", ["bad_syntax.yaml:", "line "]),
    ("cycle_a.yaml", ["cycle_b.yaml:", "cycle", "cycle_a.yaml -> cycle_b.yaml -> cycle_a.yaml"]),
])
def test_bad_tree_exits_2_with_one_line(capsys, small_world_file, small_map_file, name: str,
                                        wanted: list[str]) -> None:
    code = main(["run", str(TREES / name), "--world", str(small_world_file), "--map",
                 str(small_map_file)])
    line = one_error_line(capsys)
    assert code == 2
    for text in wanted:
        assert text in line


@pytest.mark.parametrize("name", ["syntax_error.yaml", "missing_key.yaml", "wrong_type.yaml"])
def test_bad_world_exits_2(capsys, tmp_path, name: str) -> None:
    code = main(["world", "show", str(DATA / "bad_worlds" / name), "-o",
                 str(tmp_path / "top.png")])
    assert code == 2
    assert f"{name}:" in one_error_line(capsys)
    assert not (tmp_path / "top.png").exists()


def test_bad_world_for_run_exits_2(capsys, small_map_file) -> None:
    code = main(["run", str(NAO_NAVIGATE), "--world", str(DATA / "bad_worlds" / "empty.yaml"),
                 "--map", str(small_map_file)])
    assert code == 2
    assert "empty.yaml" in one_error_line(capsys)


def test_bad_map_exits_2_for_map_info(capsys, tmp_path, small_map_file) -> None:
    garbage = tmp_path / "garbage.vtm"
    garbage.write_bytes(b"this is not a map\n")
    truncated = tmp_path / "truncated.vtm"
    truncated.write_bytes(small_map_file.read_bytes()[:2000])
    for path in (garbage, truncated, tmp_path / "missing.vtm"):
        assert main(["map", "info", str(path)]) == 2
        assert path.name in one_error_line(capsys)


def test_map_info_describes_the_small_map(capsys, small_map_file) -> None:
    assert main(["map", "info", "--json", str(small_map_file)]) == 0
    info = json.loads(capsys.readouterr().out)
    assert (info["world"], info["path"], info["embodiment"]) == ("small", "straight", "nao")
    assert (info["models"], info["locations"], info["targets"]) == (50, 19, 5)


def test_world_show_writes_the_top_view(capsys, tmp_path, small_world_file) -> None:
    out = tmp_path / "top.png"
    assert main(["world", "show", str(small_world_file), "-o", str(out)]) == 0
    image = cv2.imread(str(out), cv2.IMREAD_UNCHANGED)
    # 4 x 3 m at 80 px/m plus the margin on each side
    assert image.shape == (3 * 80 + 2 * MARGIN_PX, 4 * 80 + 2 * MARGIN_PX, 3)
    assert str(out) in capsys.readouterr().out


@pytest.mark.parametrize(("robot", "files"), [
    ("nao", ["view.png"]),
    ("pioneer", ["view_left.png", "view_right.png"]),
])
def test_world_view_writes_camera_images(tmp_path, small_world_file, robot: str,
                                         files: list[str]) -> None:
    out = tmp_path / "view.png"
    assert main(["world", "view", str(small_world_file), "--pose", "1.6,1.5,0", "--head",
                 "30,-10", "--embodiment", robot, "-o", str(out)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == files
    for name in files:
        image = cv2.imread(str(tmp_path / name), cv2.IMREAD_UNCHANGED)
        assert image.shape[:2] == (480, 640)
        assert image.std() > 10  # posters in view, not a blank wall


@pytest.mark.parametrize("start", ["1,2", "a,b,c", "1,2,nan"])
def test_run_with_a_bad_start_exits_2(capsys, small_world_file, small_map_file,
                                      start: str) -> None:
    code = main(["run", str(NAO_NAVIGATE), "--world", str(small_world_file), "--map",
                 str(small_map_file), "--start", start])
    assert code == 2
    line = one_error_line(capsys)
    assert "--start" in line and repr(start) in line


def test_run_exit_code_0_when_reached(capsys, tmp_path, small_world_file,
                                      small_map_file) -> None:
    report, trace = tmp_path / "report.json", tmp_path / "trace.jsonl"
    # One step before the target circle (centre 2.8, 1.5; radius 0.52).
    code = main(["run", str(NAO_NAVIGATE), "--world", str(small_world_file), "--map",
                 str(small_map_file), "--start", "2.1,1.5,0", "--report", str(report),
                 "--trace", str(trace)])
    out = capsys.readouterr().out
    assert code == 0, out
    assert out.startswith("REACHED")
    result = json.loads(report.read_text())
    assert result["reached"] is True and result["stopped"] is True
    assert result["failure"] is None
    assert result["distance_to_target"] <= 0.52
    header, *records = [json.loads(line) for line in trace.read_text().splitlines()]
    assert header["kind"] == "header" and header["seed"] == 0
    assert len(records) == result["ticks"]
    assert all(set(r) == TRACE_FIELDS for r in records)
    assert records[-1]["statuses"]["Navigate/Arrived/Stop"] == "SUCCESS"
    assert records[-1]["changed"]["/nav/arrived"] is True


def test_run_exit_code_1_when_not_reached(capsys, tmp_path, small_world_file,
                                          small_map_file) -> None:
    report = tmp_path / "report.json"
    code = main(["run", str(NAO_NAVIGATE), "--world", str(small_world_file), "--map",
                 str(small_map_file), "--max-steps", "1", "--report", str(report)])
    out = capsys.readouterr().out
    assert code == 1
    assert out.startswith("NOT REACHED (step budget spent (1 steps))")
    result = json.loads(report.read_text())
    assert (result["reached"], result["stopped"], result["steps"]) == (False, False, 1)


def test_every_option_has_help() -> None:
    """Every argument of every verb says what it is (units and defaults are in the texts)."""
    import argparse

    from vtm_bt.cli import build_parser

    missing = []

    def walk(parser: argparse.ArgumentParser, prefix: str) -> None:
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, f"{prefix} {name}")
            elif not isinstance(action, argparse._HelpAction) and not action.help:
                missing.append(f"{prefix} {'/'.join(action.option_strings) or action.dest}")

    walk(build_parser(), "vtm-bt")
    assert not missing, missing


def test_unknown_path_and_negative_seed_are_input_errors(capsys, tmp_path) -> None:
    assert main(["world", "show", "lounge", "--path", "nope", "-o", str(tmp_path / "t.png")]) == 2
    assert "--path: world 'lounge' has no path 'nope'" in one_error_line(capsys)
    assert not (tmp_path / "t.png").exists()
    with pytest.raises(SystemExit) as exited:  # argparse: usage and one error line, exit 2
        main(["teach", "lounge", "--seed", "-1", "-o", str(tmp_path / "m.vtm")])
    assert exited.value.code == 2
    assert "argument --seed: an integer >= 0, not '-1'" in capsys.readouterr().err
    assert not (tmp_path / "m.vtm").exists()
