"""What `run` refuses before it starts (a map of another world or embodiment, a start the robot
cannot stand on, an ARCOS robot without cameras, a bad file before a robot is woken), and the
--max-time budget."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from vtm_bt.cli import main
from vtm_bt.errors import InputError
from vtm_bt.geometry import Pose
from vtm_bt.jobs import run_tree
from vtm_bt.mapping.mapfile import save_map

ROOT = Path(__file__).resolve().parent.parent
NAO_NAVIGATE = ROOT / "trees" / "nao_navigate.yaml"


@pytest.mark.parametrize(("field", "value", "words"), [
    ("world", "lounge", "a map of world 'small'; this one was taught on 'lounge'"),
    ("embodiment", "pioneer", "a map taught with the nao, as the tree runs; this one was "
                              "taught with the pioneer"),
])
def test_a_map_of_another_world_or_embodiment_is_refused(tmp_path, small_world, small_map,
                                                         field: str, value: str, words: str):
    other = tmp_path / "other.vtm"
    save_map(dataclasses.replace(small_map, **{field: value}), other)
    with pytest.raises(InputError, match=words) as info:
        run_tree(NAO_NAVIGATE, small_world, other)
    assert str(info.value).startswith(f"{other}:header.{field}:")


@pytest.mark.parametrize(("start", "words"), [
    (Pose(5.0, 1.5, 0.0), "a start inside the 4 x 3 m world, got (5, 1.5)"),
    (Pose(0.1, 1.5, 0.0), "from walls and obstacles; (0.1, 1.5) is 0.10 m"),
])
def test_a_start_the_robot_cannot_stand_on_is_refused(small_world, small_map, start, words):
    with pytest.raises(InputError, match=words.replace("(", r"\(").replace(")", r"\)")):
        run_tree(NAO_NAVIGATE, small_world, small_map, start=start)


def test_max_time_ends_a_run_on_the_robots_clock(small_world, small_map):
    report = run_tree(NAO_NAVIGATE, small_world, small_map, max_time=5.0)
    assert not report["reached"] and report["failure"] == "time budget spent (5 s)"
    assert 5.0 < report["sim_time_s"] < 6.0


def test_an_arcos_robot_without_cameras_is_refused_before_connecting(capsys, tmp_path,
                                                                     small_map):
    pioneer_map = tmp_path / "pioneer.vtm"
    save_map(dataclasses.replace(small_map, embodiment="pioneer"), pioneer_map)
    code = main(["run", "pioneer_navigate", "--driver", "arcos://127.0.0.1:1", "--map",
                 str(pioneer_map)])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("vtm-bt: error: --camera: one --camera per camera of "
                                        "the pioneer (left, right)")


@pytest.mark.parametrize("driver", ["naoqi://127.0.0.1:9", "arcos://127.0.0.1:9"])
def test_a_bad_map_or_output_is_refused_before_the_robot_is_woken(capsys, tmp_path, monkeypatch,
                                                                  driver: str):
    """The robot is connected (and a Nao stood up) only for a run that can start."""
    import vtm_bt.drivers.connect

    opened: list[str] = []
    monkeypatch.setattr(vtm_bt.drivers.connect, "open_driver",
                        lambda url, robot, cameras: opened.append(url))
    missing = tmp_path / "missing.vtm"
    code = main(["run", "nao_navigate", "--driver", driver, "--map", str(missing)])
    assert code == 2 and capsys.readouterr().err.startswith(f"vtm-bt: error: {missing}")
    assert opened == []
