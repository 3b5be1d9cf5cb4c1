"""Rerun recordings (docs/recordings.md): a short seeded U-maze run recorded and read back with
rerun's own reader (``rerun.chunk.RrdReader``), counted against the run's trace; a robot-like
run without a true pose; the trace conversion; the refusals before a run; experiments' runs."""

from __future__ import annotations

import csv
import json
import sys
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

import pytest

rr = pytest.importorskip("rerun")
pytest.importorskip("rerun.chunk")

from vtm_bt import shipped  # noqa: E402
from vtm_bt.cli import main  # noqa: E402
from vtm_bt.drivers.sim import SimDriver  # noqa: E402
from vtm_bt.embodiment.profiles import REGISTRIES, embodiment  # noqa: E402
from vtm_bt.errors import InputError  # noqa: E402
from vtm_bt.experiments.common import cached_map  # noqa: E402
from vtm_bt.geometry import Pose  # noqa: E402
from vtm_bt.jobs import run_tree  # noqa: E402
from vtm_bt.recording.convert import convert_trace  # noqa: E402
from vtm_bt.trace import NodeIndex  # noqa: E402
from vtm_bt.trees.loader import load_tree  # noqa: E402
from vtm_bt.world.loader import load_world  # noqa: E402

TREE = shipped.path("trees", "nao_navigate")
WORLD = shipped.path("worlds", "u_maze")
START = Pose(0.75, 1.5, 1.5707963)
SCENE = {"/world/walls", "/world/landmarks", "/world/path/route", "/world/path/field",
         "/world/path/field/locations", "/world/path/target"}


@pytest.fixture(scope="module")
def cache(tmp_path_factory: pytest.TempPathFactory) -> str:
    return str(tmp_path_factory.mktemp("maps"))


@pytest.fixture(scope="module")
def u6_map(cache: str) -> Path:
    return cached_map("u_maze", "u6", "nao", "orb", cache, quiet=True)  # about 3 s


class Recording:
    """A recording read back: rows per entity (static and not), the timelines of each entity's
    chunks and the values of each timeline per entity."""

    def __init__(self, path: Path) -> None:
        self.rows: Counter[str] = Counter()
        self.static: set[str] = set()
        self.timelines: dict[str, set[str]] = defaultdict(set)
        self.times: dict[str, dict[str, list[Any]]] = defaultdict(lambda: defaultdict(list))
        for chunk in rr.chunk.RrdReader(path).stream().to_chunks():
            entity = chunk.entity_path
            if chunk.is_static:
                self.static.add(entity)
                continue
            self.rows[entity] += chunk.num_rows
            self.timelines[entity].update(chunk.timeline_names)
            batch = chunk.to_record_batch()
            for timeline in ("tick", "robot_time"):
                if timeline in batch.schema.names:
                    values = batch.column(timeline).to_pylist()  # robot_time: timedeltas
                    self.times[entity][timeline] += [getattr(v, "total_seconds", lambda v=v: v)()
                                                     for v in values]

    @property
    def entities(self) -> set[str]:
        return set(self.rows) | self.static


def read_ticks(path: Path) -> list[dict[str, Any]]:
    """The tick records of a trace (its header on line 1 left out)."""
    return [json.loads(line) for line in path.read_text().splitlines()[1:]]


@pytest.fixture(scope="module")
def recorded(u6_map: Path, tmp_path_factory: pytest.TempPathFactory
             ) -> tuple[Recording, list[dict[str, Any]], dict[str, Any], Path]:
    """A seeded 3-step U-maze run with --trace and --record (about 3 s): the recording, the
    trace's tick records, the report and the trace file."""
    out = tmp_path_factory.mktemp("run")
    report = run_tree(TREE, WORLD, u6_map, seed=1, max_steps=3, start=START,
                      trace_file=out / "run.jsonl", record_file=out / "run.rrd")
    return Recording(out / "run.rrd"), read_ticks(out / "run.jsonl"), report, out / "run.jsonl"


def test_the_recording_holds_every_image_status_and_change_on_both_timelines(recorded):
    recording, ticks, report, _ = recorded
    assert report["steps"] == 3 and len(ticks) == report["ticks"]
    frames_taken = sum(t["changed"]["/perception/frames"]["count"] for t in ticks
                       if "/perception/frames" in t["changed"])
    assert frames_taken == 30  # three look-arounds of ten views
    assert recording.rows["/camera/top"] == frames_taken  # each image once, when new
    assert recording.rows["/camera/top/keypoints"] == frames_taken
    assert recording.rows["/camera/top/detections"] == frames_taken  # boxes or a clear
    assert recording.static >= SCENE
    nodes = NodeIndex(load_tree(TREE, REGISTRIES, "nao").root)
    for info in nodes:  # one status row per node per tick it ran, at that tick
        ran = [t["tick"] for t in ticks if info.path in t["statuses"]]
        assert recording.times[f"/tree/nodes/{info.uid}"]["tick"] == ran, info.label
        assert f"/tree/nodes/{info.uid}" in recording.static  # its path, name and type
    assert recording.times["/tree/nodes/1"]["robot_time"] == pytest.approx(
        [t["time"] for t in ticks])
    for key in ("/nav/steps", "/perception/frames", "/localisation/estimate"):
        written = [t["tick"] for t in ticks if key in t["changed"]]
        assert recording.times[f"/tree/blackboard{key}"]["tick"] == written, key
    estimates = sum("/localisation/estimate" in t["changed"] for t in ticks)
    assert estimates == 3
    assert recording.rows["/world/estimate"] == estimates
    assert recording.rows["/plots/estimate_distance/rank1"] == estimates
    assert recording.rows["/plots/correction_deg"] == sum(
        isinstance(t["changed"].get("/motion/correction"), float) for t in ticks)
    assert recording.rows["/tree/feedback"] > 0
    assert {"/world/robot/true", "/world/trajectory/true", "/world/robot/odometry",
            "/world/trajectory/odometry"} <= set(recording.rows)
    for entity in recording.rows:  # every logged row sits on both timelines
        assert {"tick", "robot_time"} <= recording.timelines[entity], entity


class BlindSim:
    """The simulator as a robot driver: the Driver and Clocked methods and the robot spec only,
    no true pose."""

    def __init__(self, sim: SimDriver) -> None:
        self.sim = sim
        for name in ("capture", "set_head", "head", "walk", "turn", "set_velocity", "busy",
                     "ranges", "bumped", "odometry", "now", "stop", "close", "advance", "robot"):
            setattr(self, name, getattr(sim, name))


def test_a_robot_run_without_true_pose_records_the_odometry_only(u6_map, tmp_path):
    world = load_world(WORLD)
    driver = BlindSim(SimDriver(world, embodiment("nao").robot, seed=2, start=START))
    report = run_tree(TREE, world, u6_map, driver=driver, max_steps=1,
                      record_file=tmp_path / "robot.rrd")
    recording = Recording(tmp_path / "robot.rrd")
    assert report["steps"] == 1
    assert not {e for e in recording.entities if "/true" in e}
    assert recording.rows["/world/robot/odometry"] > 0 and recording.rows["/camera/top"] == 10


def test_a_converted_trace_has_the_live_recordings_tree_and_poses_but_no_images(
        recorded, tmp_path, capsys):
    live, ticks, _, trace = recorded
    assert main(["replay", str(trace), "--record", str(tmp_path / "trace.rrd")]) == 0
    assert capsys.readouterr().out == (f"recorded {len(ticks)} ticks of {trace} -> "
                                       f"{tmp_path / 'trace.rrd'}\n")
    converted = Recording(tmp_path / "trace.rrd")
    for entity in [e for e in live.rows if e.startswith(("/tree/nodes", "/tree/blackboard",
                                                         "/world/robot", "/world/traj"))]:
        assert converted.times[entity] == live.times[entity], entity
    assert converted.static >= SCENE
    assert converted.rows["/world/estimate"] == live.rows["/world/estimate"]
    assert not {e for e in converted.entities if e.startswith(("/camera", "/tree/feedback"))}


def test_a_bad_trace_names_its_line_and_writes_nothing(recorded, tmp_path):
    lines = recorded[3].read_text().splitlines()[:4]
    trace = tmp_path / "trace.jsonl"
    trace.write_text("\n".join([*lines[:2], '{"kind": "tick", "tick": 2}', *lines[3:]]) + "\n")
    with pytest.raises(InputError) as error:
        convert_trace(trace, tmp_path / "bad.rrd")
    assert str(error.value).startswith(f"{trace}:line 3: a tick record with tick, time")
    trace.write_text("\n".join(lines[1:]) + "\n")  # no header: a trace from before it
    with pytest.raises(InputError, match='line 1: a vtm-bt trace: a header {"kind": "header"'):
        convert_trace(trace, tmp_path / "bad.rrd")
    assert not (tmp_path / "bad.rrd").exists()


def one_error_line(capsys: pytest.CaptureFixture[str]) -> str:
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


def test_record_without_rerun_exits_2_before_the_run(u6_map, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "rerun", None)  # import rerun raises ImportError
    code = main(["run", str(TREE), "--world", str(WORLD), "--map", str(u6_map),
                 "--record", str(tmp_path / "run.rrd"), "--trace", str(tmp_path / "t.jsonl")])
    assert code == 2
    assert one_error_line(capsys) == ("vtm-bt: error: --record: rerun-sdk >= 0.46 for "
                                      "recordings (pip install 'vtm-bt[viz]')")
    assert not list(tmp_path.iterdir())  # nothing ran: no trace either


def test_record_to_an_unwritable_path_is_refused_before_the_run(u6_map, tmp_path, capsys):
    target = tmp_path / "missing" / "run.rrd"
    code = main(["run", str(TREE), "--world", str(WORLD), "--map", str(u6_map),
                 "--record", str(target), "--trace", str(tmp_path / "t.jsonl")])
    assert code == 2
    line = one_error_line(capsys)
    assert str(target) in line and "--record" in line and "does not exist" in line
    assert not list(tmp_path.iterdir())


def test_an_experiment_keeps_its_failed_runs_recordings_in_the_runs_table(cache, u6_map,
                                                                         tmp_path, capsys):
    folder = tmp_path / "recordings"
    code = main(["experiment", "navigation", "--quick", "--runs", "1", "--cache", cache,
                 "--quiet", "--executor", "local", "--record-dir", str(folder),
                 "--record-failures", "--json", str(tmp_path / "r.json")])
    assert code == 0
    rows = list(csv.DictReader((tmp_path / "r.runs.csv").open()))
    assert [r["success"] for r in rows] == ["False"]  # 3 steps cannot reach the target
    assert rows[0]["recording"] == str((folder / "run001-seed0.rrd").resolve())
    assert Recording(Path(rows[0]["recording"])).rows["/tree/nodes/1"] > 0
    assert sorted(p.name for p in folder.iterdir()) == ["run001-seed0.rrd"]
    capsys.readouterr()
    assert main(["experiment", "path-formation", "--quick", "--record-dir", str(folder)]) == 2
    assert "--record-dir: navigation or a study" in one_error_line(capsys)
