"""``vtm-bt replay`` (vtm_bt.replay): a recorded U-maze run read back reproduces the live
session's statuses and blackboard tick by tick, breaks where the live debugger breaks, and bad
trace files fail with one error naming the file and the line."""

from __future__ import annotations

import io
import json
import re
from pathlib import Path

import pytest

from vtm_bt import shipped
from vtm_bt.cli import main
from vtm_bt.debugger import Debugger
from vtm_bt.errors import InputError
from vtm_bt.jobs import run_tree, teach_map
from vtm_bt.mapping.mapfile import load_map
from vtm_bt.replay import ReplaySource, read_trace
from vtm_bt.runner import Session
from vtm_bt.world.loader import load_world

NAO_NAVIGATE = Path(__file__).resolve().parents[1] / "trees" / "nao_navigate.yaml"
SEED = 2
BREAKS = "b Detect:SUCCESS\nc\nc\n"  # the first two ticks in which Detect succeeded


@pytest.fixture(scope="module")
def u6(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The U-maze's short path u6 (6 locations) taught with the Nao: about 4 s."""
    path = tmp_path_factory.mktemp("u6") / "u6.vtm"
    teach_map(shipped.path("worlds", "u_maze"), "u6", "nao", "orb", path, quiet=True)
    return path


@pytest.fixture(scope="module")
def recorded(u6: Path, tmp_path_factory: pytest.TempPathFactory) -> dict:
    """A three-step seeded run with a trace, and what the live session showed at every tick:
    its snapshot's statuses by path and its /nav/steps."""
    trace = tmp_path_factory.mktemp("trace") / "run.jsonl"
    live: dict[str, list] = {"statuses": [], "steps": [], "nodes": []}

    def observe(session: Session) -> None:
        nodes = session.nodes
        live["statuses"].append({nodes.of(uid).path: status.value
                                 for uid, status in session.recorder.snapshot.visited.items()})
        live["steps"].append(session.blackboard("/nav/steps"))
        live["nodes"] = [(n.uid, n.path, type(n.behaviour).__name__) for n in nodes]

    report = run_tree(NAO_NAVIGATE, shipped.path("worlds", "u_maze"), u6, seed=SEED,
                      max_steps=3, trace_file=trace, on_tick=observe)
    return {"trace": trace, "report": report, **live}


def replay(trace: Path, script: str) -> tuple[ReplaySource, str]:
    source = ReplaySource(read_trace(trace))
    out = io.StringIO()
    assert Debugger(source).repl(io.StringIO(script), out) == 0
    return source, out.getvalue()


def test_the_header_names_the_tree_world_map_and_seed(recorded: dict, u6: Path) -> None:
    trace = read_trace(recorded["trace"])
    header = trace.header
    assert [(n.uid, n.path, n.type) for n in trace.nodes] == recorded["nodes"]
    assert (header["kind"], header["format"], header["version"]) == ("header", "vtm-bt trace", 1)
    assert header["tree"]["file"] == str(NAO_NAVIGATE) and header["tree"]["embodiment"] == "nao"
    assert header["world"] == {"name": "u_maze", "file": str(shipped.path("worlds", "u_maze")),
                               "size": [3.0, 3.6]}
    assert header["map"] == {"file": str(u6), "world": "u_maze", "path": "u6",
                             "embodiment": "nao", "features": "orb", "locations": 6,
                             "models": len(load_map(u6).models)}
    start = load_world(shipped.path("worlds", "u_maze")).start
    assert (header["driver"], header["seed"], header["tick_period"]) == ("sim", SEED, 0.1)
    assert header["start"] == pytest.approx(start.to_file())
    assert len(trace.ticks) == recorded["report"]["ticks"] == len(recorded["statuses"])


def test_replay_reproduces_the_live_statuses_and_blackboard_tick_by_tick(recorded) -> None:
    source = ReplaySource(read_trace(recorded["trace"]))
    statuses, steps = [], []
    while source.tick():
        statuses.append(dict(source.last["statuses"]))
        steps.append(source.board.get("/nav/steps"))
    assert statuses == recorded["statuses"]
    assert steps == recorded["steps"]
    assert steps[-1] == 3 and not source.arrived  # the step budget ended the run
    assert source.tick() is False and source.last["tick"] == len(statuses)  # stays at the end


def test_a_breakpoint_stops_at_the_same_ticks_as_live_debug(recorded, u6: Path) -> None:
    live = Debugger.from_files(NAO_NAVIGATE, shipped.path("worlds", "u_maze"), u6, seed=SEED)
    out = io.StringIO()
    live.repl(io.StringIO(BREAKS + "q\n"), out)
    _, replayed = replay(recorded["trace"], BREAKS + "q\n")
    hits = [re.findall(r"is SUCCESS\n--- tick (\d+) ", text) for text in (out.getvalue(),
                                                                          replayed)]
    assert hits[0] == hits[1] and len(hits[0]) == 2, hits
    assert hits[1] == [str(i + 1) for i, s in enumerate(recorded["statuses"])
                       if s.get("Navigate/Visual step/Detect") == "SUCCESS"][:2]


def test_replay_commands_tree_blackboard_view_and_the_end(recorded, tmp_path: Path) -> None:
    view = tmp_path / "x.png"
    source, text = replay(recorded["trace"], f"show\nc 87\nt\nbb\nshow Detect\nv {view}\n"
                                             "c\ns\nq\n")
    parts = text.split("(vtm-bt) ")
    assert "  #8   Navigate/Visual step/Detect [not run]" in parts[1]  # before the first tick
    assert parts[2].startswith("--- tick 87 ")
    tree = parts[3].splitlines()  # t: the header's tree with tick 87's statuses
    assert tree[0] == "Navigate [*]  (Selector)" and "        Detect [✓]  (Detect)" in tree
    assert "        LookAround [-]  (LookAround)" in tree  # not run in this tick
    assert "  /perception/frames = {\"count\": 10}" in parts[4]  # written at an earlier tick
    assert parts[5] == (f"Navigate/Visual step/Detect (#8): Detect SUCCESS -- {NAO_NAVIGATE}"
                        ":22, parameters {}\n")
    assert "views are not in a trace" in parts[6] and not view.exists()
    last = recorded["report"]["ticks"]
    assert parts[7].startswith(f"the trace ended at tick {last}\n--- tick {last} ")
    assert parts[8] == f"the trace ended at tick {last}\n"
    assert source.index == last - 1


def write(tmp_path: Path, lines: list[str]) -> Path:
    path = tmp_path / "bad.jsonl"
    path.write_text("".join(line + "\n" for line in lines), encoding="utf-8")
    return path


@pytest.mark.parametrize(("edit", "where", "wanted"), [
    (lambda lines: [], None, "empty file"),
    (lambda lines: lines[1:], "line 1", "a vtm-bt trace: a header"),  # a trace before v1
    (lambda lines: [lines[0].replace('"version": 1', '"version": 2'), *lines[1:]], "line 1",
     "format version 1, got version 2"),
    (lambda lines: [*lines[:3], lines[3][:-9], *lines[4:]], "line 4", "one JSON object per line"),
    (lambda lines: [*lines[:2], lines[2].replace('"statuses"', '"status"')], "line 3",
     "missing statuses"),
    (lambda lines: [*lines[:2], lines[0]], "line 3", 'a tick record ("kind": "tick"), got '
     '"kind": "header"'),  # two traces written into one file
    (lambda lines: [*lines[:2], lines[2].replace('"Navigate"', '"Navigator"')],
     "line 3 (statuses)", "a node of the header"),
    (lambda lines: [*lines[:2], lines[2].replace('"odometry": [', '"odometry": ["x", ')],
     "line 3", "[x, y, heading]"),
])
def test_a_bad_trace_names_the_file_and_the_line(recorded, tmp_path, edit, where,
                                                 wanted) -> None:
    lines = recorded["trace"].read_text(encoding="utf-8").splitlines()
    path = write(tmp_path, edit(lines[:5]))
    with pytest.raises(InputError) as caught:
        read_trace(path)
    assert (caught.value.source, caught.value.where) == (str(path), where)
    assert wanted in caught.value.expected, caught.value.expected


def test_vtm_bt_replay_exit_codes(recorded, tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.setattr("sys.stdin", io.StringIO("s\nq\n"))
    assert main(["replay", str(recorded["trace"])]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"replaying {recorded['trace']}: tree nao-navigate (12 nodes, nao), "
                          "world u_maze")
    assert "--- tick 1 " in out and out.rstrip().endswith("stopped.")
    bad = write(tmp_path, [json.dumps({"tick": 1})])
    assert main(["replay", str(bad)]) == 2
    _, err = capsys.readouterr()
    assert err.count("\n") == 1 and err.startswith(f"vtm-bt: error: {bad}:line 1: a vtm-bt trace")
