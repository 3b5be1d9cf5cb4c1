"""Output paths: refused before the work when they cannot be written, and work never lost when
writing fails after it (the result line is printed, the output kept in the temporary folder)."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from vtm_bt.cli import main
from vtm_bt.errors import InputError
from vtm_bt.mapping import mapfile
from vtm_bt.mapping.mapfile import load_map, save_map
from vtm_bt.outputs import OutputError, check_output, write_text_or_keep

ROOT = Path(__file__).resolve().parent.parent
NAO_NAVIGATE = ROOT / "trees" / "nao_navigate.yaml"


@pytest.fixture
def places(tmp_path: Path) -> dict[str, Path]:
    (tmp_path / "folder").mkdir()
    (tmp_path / "file").write_text("x")
    return {"missing folder": tmp_path / "nope" / "out.json",
            "onto a folder": tmp_path / "folder",
            "under a file": tmp_path / "file" / "out.json"}


@pytest.mark.parametrize(("place", "words"), [("missing folder", "does not exist"),
                                              ("onto a folder", "not a folder"),
                                              ("under a file", "is a file")])
def test_check_output_refuses_what_cannot_be_written(places, place: str, words: str) -> None:
    with pytest.raises(InputError, match=words) as info:
        check_output(places[place], "--report")
    assert str(info.value).startswith(str(places[place])) and "--report" in str(info.value)


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_check_output_refuses_a_read_only_folder(tmp_path: Path) -> None:
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    with pytest.raises(InputError, match="not writable"):
        check_output(locked / "r.json", "--report")


def test_check_output_makes_a_missing_folder_when_asked(tmp_path: Path) -> None:
    out = check_output(tmp_path / "a" / "b" / "r.json", "--json", make_folder=True)
    assert out.parent.is_dir()
    with pytest.raises(InputError, match="can be made"):
        (tmp_path / "f").write_text("x")
        check_output(tmp_path / "f" / "g" / "r.json", "--json", make_folder=True)


@pytest.mark.parametrize("option", ["--report", "--trace", "--plot"])
def test_run_refuses_a_bad_output_before_running(capsys, places, small_world_file, small_map_file,
                                                 option: str) -> None:
    code = main(["run", str(NAO_NAVIGATE), "--world", str(small_world_file), "--map",
                 str(small_map_file), option, str(places["missing folder"])])
    err = capsys.readouterr()
    assert code == 2 and err.out == ""  # no result line: nothing ran
    assert err.err.count("\n") == 1 and "does not exist" in err.err


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_a_report_that_fails_after_the_run_keeps_the_result(capsys, small_world_file,
                                                            small_map_file) -> None:
    code = main(["run", str(NAO_NAVIGATE), "--world", str(small_world_file), "--map",
                 str(small_map_file), "--report", "/dev/full", "--max-steps", "2"])
    out, err = capsys.readouterr()
    assert code == 2
    assert out.startswith(("REACHED", "NOT REACHED"))  # the result line, whatever happened
    assert err.startswith("vtm-bt: error: /dev/full: a writable file (No space left on device")
    kept = Path(tempfile.gettempdir()) / f"full-{os.getpid()}"
    assert kept.exists() and '"reached"' in kept.read_text()
    kept.unlink()


def test_write_text_or_keep_says_where_it_kept_the_text(tmp_path: Path) -> None:
    with pytest.raises(OutputError) as info:
        write_text_or_keep(tmp_path / "gone" / "result.json", "{}", result={"runs": 1})
    assert info.value.result == {"runs": 1}
    kept = Path(tempfile.gettempdir()) / f"result-{os.getpid()}.json"
    assert f"written to {kept} instead" in str(info.value) and kept.read_text() == "{}"
    kept.unlink()


def test_teach_refuses_a_bad_output_before_teaching(capsys, places, small_world_file) -> None:
    code = main(["teach", str(small_world_file), "-o", str(places["under a file"])])
    assert code == 2 and "is a file" in capsys.readouterr().err


def test_a_map_that_cannot_be_saved_after_teaching_is_kept(monkeypatch, tmp_path, small_map):
    from vtm_bt import jobs

    target = tmp_path / "lounge.vtm"
    real_save = mapfile.save_map

    def full_disk(taught, path):
        if Path(path) == target:
            raise OSError(28, "No space left on device")
        real_save(taught, path)

    monkeypatch.setattr(jobs, "save_map", full_disk)
    monkeypatch.setattr(jobs, "teach", lambda *a, **k: small_map)
    with pytest.raises(OutputError, match="No space left on device") as info:
        jobs.teach_map(ROOT / "worlds" / "lounge.yaml", None, "nao", "orb", target, quiet=True)
    kept = Path(tempfile.gettempdir()) / f"lounge-{os.getpid()}.vtm"
    assert f"written to {kept} instead" in str(info.value)
    assert len(load_map(kept).models) == len(small_map.models) and info.value.result is small_map
    kept.unlink()


def test_saving_a_map_removes_temporaries_of_dead_saves_only(tmp_path, small_map) -> None:
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)
    target = tmp_path / "m.vtm"
    stale = tmp_path / f".m.vtm.{dead.stdout.strip()}.0badc0de.tmp"
    live = tmp_path / f".m.vtm.{os.getpid()}.1badc0de.tmp"  # a save of ours under way
    other = tmp_path / ".n.vtm.1.2badc0de.tmp"  # another map's
    for path in (stale, live, other):
        path.write_bytes(b"partial")
    save_map(small_map, target)
    assert not stale.exists() and live.exists() and other.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [target.name, live.name, other.name])


def test_command_line_counts_below_one_are_refused_on_one_line() -> None:
    for argv in (["experiment", "navigation", "--runs", "0"],
                 ["experiment", "navigation", "--runs", "-1"],
                 ["run", "nao_navigate", "--world", "lounge", "--map", "m.vtm",
                  "--max-steps", "0"],
                 ["serve", "pioneer", "lounge", "--speed", "nan"]):
        done = subprocess.run([sys.executable, "-m", "vtm_bt.cli", *argv], capture_output=True,
                              text=True, cwd=ROOT)
        assert done.returncode == 2, argv
        assert done.stderr.count("\n") == 1 and done.stderr.startswith("vtm-bt: error: argument")
