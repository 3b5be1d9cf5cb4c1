"""``vtm-bt debug``: the Debugger's command loop driven with scripted input."""

from __future__ import annotations

import io
import re
from pathlib import Path

import cv2

from vtm_bt.debugger import Debugger

NAO_NAVIGATE = Path(__file__).resolve().parents[1] / "trees" / "nao_navigate.yaml"


def session(harness, small_map, script: str):
    """The harness (for its InjectingDriver's call log) and what the debugger printed."""
    h = harness(NAO_NAVIGATE, taught=small_map)
    out = io.StringIO()
    assert Debugger(h.session).repl(io.StringIO(script), out) == 0
    return h, out.getvalue()


def test_step_break_continue_view_quit(harness, small_map, tmp_path) -> None:
    view = tmp_path / "x.png"
    h, text = session(harness, small_map, f"s\nb Detect\nc\nv {view}\nq\n")
    # s: one tick, the tree with statuses: LookAround running ([*]), Explore not ticked ([-])
    first = text.split("(vtm-bt) ")[1]
    assert first.startswith("--- tick ")
    assert re.search(r"Navigate \[\*\]", first) and re.search(r"LookAround \[\*\]", first)
    assert re.search(r"AtTarget \[[x✕]\]", first) and re.search(r"Explore \[-\]", first)
    # b Detect, c: ticks until Detect ran - in the tick LookAround succeeded (151 ticks of
    # head scan, see test_leaves.py)
    assert "breakpoints: Navigate/Visual step/Detect (#8)\n" in text
    assert "break: Navigate/Visual step/Detect (#8) is RUNNING" in text
    assert h.status("Navigate/Visual step/Detect").value == "INVALID"  # quit stopped the tree
    assert h.session.tree.count == 151
    # v FILE: the current camera view is saved
    assert f"saved {view}" in text
    assert cv2.imread(str(view), cv2.IMREAD_UNCHANGED).shape[:2] == (480, 640)
    # q: the robot is stopped
    assert text.rstrip().endswith("stopped.")
    assert h.driver.calls[-1] == "stop" and not h.driver.sim.busy()


def test_bb_prints_the_blackboard(harness, small_map) -> None:
    _, text = session(harness, small_map, "s\nbb\nq\n")
    board = text.split("Blackboard Data", 1)[1]
    assert "/nav/steps" in board and "/perception/frames" in board


def test_break_on_status_and_bad_commands(harness, small_map) -> None:
    h, text = session(harness, small_map,
                      "b Detekt\nb Detect:DONE\nb FAILURE\nb LookAround:SUCCESS\nc\n")
    # An unknown node or status is reported and the loop goes on.
    assert "0 nodes named 'Detekt'" in text
    assert "unknown status 'DONE'" in text
    # The first breakpoint to hit: LookAround ended SUCCESS (the root never failed before).
    assert "break: Navigate/Visual step/LookAround (#7) is SUCCESS" in text
    assert h.session.tree.count == 151
    # End of input without q: the robot is stopped too, and the session closed.
    assert h.driver.calls[-1] == "stop" and h.session.closed


def test_continue_n_ticks(harness, small_map) -> None:
    h, text = session(harness, small_map, "c 5\nt\nq\n")
    assert h.session.tree.count == 5
    assert "LookAround [*]" in text.split("(vtm-bt) ")[2]  # the tree after `t`


def test_from_files_runs_the_session_of_vtm_bt_debug(small_world_file, small_map_file) -> None:
    debugger = Debugger.from_files(NAO_NAVIGATE, small_world_file, small_map_file, seed=3)
    out = io.StringIO()
    assert debugger.repl(io.StringIO("s\ns\nq\n"), out) == 0
    text = out.getvalue()
    assert "--- tick 2 " in text and text.rstrip().endswith("stopped.")
    assert debugger.source.session.closed and not debugger.source.session.driver.busy()


def test_continue_with_a_bad_count_says_so(harness, small_map) -> None:
    h, text = session(harness, small_map, "c x\nq\n")
    assert "c takes a number of ticks, got 'x'" in text and h.session.tree.count == 0


def test_ctrl_c_during_continue_stops_the_robot_and_returns_to_the_prompt(harness, small_map,
                                                                         monkeypatch) -> None:
    h = harness(NAO_NAVIGATE, taught=small_map)
    debugger = Debugger(h.session)
    ticks = 0
    tick = debugger.source.tick

    def interrupted_on_the_fifth() -> bool:
        nonlocal ticks
        ticks += 1
        if ticks == 5:
            raise KeyboardInterrupt
        return tick()

    monkeypatch.setattr(debugger.source, "tick", interrupted_on_the_fifth)
    out = io.StringIO()
    assert debugger.repl(io.StringIO("c\nshow LookAround\nq\n"), out) == 0
    text = out.getvalue()
    assert "interrupted after 4 ticks: the robot is stopped\n" in text
    # the prompt came back: the next command ran, on the halted tree
    assert "Navigate/Visual step/LookAround (#7): LookAround INVALID" in text
    assert h.session.tree.count == 4 and h.driver.calls[-1] == "stop"
