"""Whole `run` commands on hostile input, and what hostile files cost in memory.

Property (hypothesis, seeded): a `run` given a damaged tree, world or map file, an impossible
start or a bad output place either runs (exit 0 or 1: the result line is printed and every
output is written) or is one clear error (exit 2: one line on stderr, no traceback) that wrote
nothing - the output folder holds exactly what it held before, byte for byte.
Memory: each hostile file (a YAML alias bomb, a zip bomb map, nesting thousands deep) is refused
by a fresh process whose peak resident memory stays within 100 MB of the same command on a
good file.
"""

from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from vtm_bt.cli import main

ROOT = Path(__file__).resolve().parent.parent
TREE = (ROOT / "trees" / "nao_navigate.yaml").read_text(encoding="utf-8")


def _damaged(text: str, data: st.DataObject, what: str) -> str:
    """``text`` with one span replaced by junk (hypothesis draws where and what)."""
    start = data.draw(st.integers(0, len(text) - 1), label=f"{what} at")
    length = data.draw(st.integers(0, 12), label=f"{what} length")
    junk = data.draw(st.text(st.characters(codec="utf-8"), max_size=6), label=f"{what} junk")
    return text[:start] + junk + text[start + length:]


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


@pytest.mark.parametrize("damaged", ["tree", "world", "map", "start", "output"])
@settings(max_examples=6, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_a_run_on_hostile_input_runs_or_writes_nothing(capsys, tmp_path_factory, small_world_file,
                                                        small_map_file, damaged, data) -> None:
    work = tmp_path_factory.mktemp("fuzzed_run")
    out = work / "out"
    out.mkdir()
    (out / "report.json").write_text("an earlier report\n")
    tree, world, map_file = work / "tree.yaml", work / "world.yaml", work / "map.vtm"
    tree.write_text(_damaged(TREE, data, "tree") if damaged == "tree" else TREE,
                    encoding="utf-8")
    world_text = small_world_file.read_text(encoding="utf-8")
    world.write_text(_damaged(world_text, data, "world") if damaged == "world" else world_text,
                     encoding="utf-8")
    map_bytes = bytearray(small_map_file.read_bytes())
    if damaged == "map":
        for _ in range(data.draw(st.integers(1, 3), label="flips")):
            at = data.draw(st.integers(0, len(map_bytes) - 1), label="flip at")
            map_bytes[at] ^= data.draw(st.integers(1, 255), label="flip bits")
    map_file.write_bytes(bytes(map_bytes))
    argv = ["run", str(tree), "--world", str(world), "--map", str(map_file), "--max-time", "0.5",
            "--report", str(out / "report.json"), "--trace", str(out / "trace.jsonl")]
    if damaged == "start":
        x, y = (data.draw(st.floats(-2.0, 6.0), label=axis) for axis in "xy")
        argv += ["--start", f"{x:.3f},{y:.3f},0"]
    if damaged == "output":
        argv += ["--plot", str(data.draw(st.sampled_from([
            out / "plot.txt", out / "missing" / "plot.png", out / "report.json" / "plot.png",
            out]), label="plot"))]
    before = _snapshot(out)
    capsys.readouterr()
    try:
        code = main(argv)
    except SystemExit as exit_:
        code = exit_.code
    stdout, stderr = capsys.readouterr()
    event(f"{damaged}: exit {code}")
    assert "Traceback" not in stderr
    if code == 2:
        assert stderr.count("\n") == 1 and stderr.startswith("vtm-bt: error: "), stderr
        assert _snapshot(out) == before, f"{stderr} - but the outputs changed"
        assert stdout == ""
    else:
        assert code in (0, 1), (code, stderr)
        assert stdout.startswith(("REACHED", "NOT REACHED")), stdout
        report = json.loads((out / "report.json").read_text())
        assert report["reached"] == (code == 0)
        header, first = map(json.loads, (out / "trace.jsonl").read_text().splitlines()[:2])
        assert header["kind"] == "header" and first["tick"] == 1


# --- memory ----------------------------------------------------------------------------------

LAUGHS = "".join(f"{name}: &{name} [{','.join([f'*{prev}' if prev else 'lol'] * 9)}]\n"
                 for prev, name in zip([None, *"abcdefgh"], "abcdefghi", strict=True))
"""Nine levels of nine aliases: 9**9 (387 million) strings once expanded."""


def _zip_bomb(good: Path, bomb: Path) -> None:
    """``good`` with its keypoints replaced by 1 GB of zeros declared (about 10 MB deflated)."""
    with np.load(good, allow_pickle=False) as npz:
        content = {k: npz[k] for k in npz.files}
    with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, array in content.items():
            with archive.open(f"{name}.npy", "w", force_zip64=True) as member:
                if name != "keypoints":
                    np.lib.format.write_array(member, array)
                    continue
                rows = 125_000_000  # (rows, 2) float32
                np.lib.format.write_array_header_1_0(
                    member, {"descr": "<f4", "fortran_order": False, "shape": (rows, 2)})
                zeros = bytes(1 << 24)
                for _ in range(rows * 8 // len(zeros)):
                    member.write(zeros)


@functools.cache
def _peak_rss_mb(argv: tuple[str, ...]) -> tuple[int, str, float]:
    """Run ``vtm-bt ARGV`` in a fresh process: (exit code, stderr, peak resident MB)."""
    process = subprocess.Popen([sys.executable, "-m", "vtm_bt.cli", *argv], cwd=ROOT,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    stderr = process.stderr.read()
    _pid, status, usage = os.wait4(process.pid, 0)
    process.returncode = os.waitstatus_to_exitcode(status)
    return process.returncode, stderr, usage.ru_maxrss / 1024  # kB on Linux


@pytest.fixture(scope="module")
def hostile(tmp_path_factory, small_map_file, small_world_file) -> dict[str, list[str]]:
    """Command lines reading one hostile file each, with the same command on a good file."""
    folder = tmp_path_factory.mktemp("hostile")
    (folder / "laughs_tree.yaml").write_text("root:\n  Stop: {}\n" + LAUGHS)
    world = small_world_file.read_text(encoding="utf-8")
    (folder / "laughs_world.yaml").write_text(world + LAUGHS)
    (folder / "deep_tree.yaml").write_text("root:\n" + "".join(
        "  " * (i + 1) + "sequence:\n" + "  " * (i + 2) + "children:\n" + "  " * (i + 2) + "-\n"
        for i in range(2000)))
    depth = 50_000
    (folder / "deep_tree.xml").write_text('<root BTCPP_format="4"><BehaviorTree ID="t">'
                                          + "<Sequence>" * depth + "</Sequence>" * depth
                                          + "</BehaviorTree></root>")
    _zip_bomb(small_map_file, folder / "bomb.vtm")
    good_tree = str(ROOT / "trees" / "nao_navigate.yaml")
    return {
        "good tree": ["tree", "check", good_tree],
        "laughs tree": ["tree", "check", str(folder / "laughs_tree.yaml"), "--embodiment", "nao"],
        "deep YAML tree": ["tree", "check", str(folder / "deep_tree.yaml"), "--embodiment", "nao"],
        "deep XML tree": ["tree", "check", str(folder / "deep_tree.xml"), "--embodiment", "nao"],
        "good map": ["map", "info", str(small_map_file)],
        "zip bomb map": ["map", "info", str(folder / "bomb.vtm")],
        "good world": ["world", "show", str(small_world_file), "-o", str(folder / "w.png")],
        "laughs world": ["world", "show", str(folder / "laughs_world.yaml"), "-o",
                         str(folder / "l.png")],
    }


@pytest.mark.parametrize(("case", "baseline"), [
    ("laughs tree", "good tree"), ("deep YAML tree", "good tree"), ("deep XML tree", "good tree"),
    ("zip bomb map", "good map"), ("laughs world", "good world")])
def test_a_hostile_file_is_refused_in_bounded_memory(hostile, case: str, baseline: str) -> None:
    code, stderr, peak = _peak_rss_mb(tuple(hostile[case]))
    good_code, good_stderr, good_peak = _peak_rss_mb(tuple(hostile[baseline]))
    assert good_code == 0, good_stderr
    assert code == 2 and stderr.count("\n") == 1 and "Traceback" not in stderr, stderr
    assert peak < good_peak + 100, f"{case}: {peak:.0f} MB against {good_peak:.0f} MB"


def test_the_zip_bomb_is_a_bomb(hostile) -> None:
    """The bomb declares 1 GB in a file of about 10 MB: what the memory bound is measured on."""
    bomb = Path(hostile["zip bomb map"][-1])
    with zipfile.ZipFile(bomb) as archive:
        declared = sum(info.file_size for info in archive.infolist())
    assert declared > 1e9 and bomb.stat().st_size < 2e7
