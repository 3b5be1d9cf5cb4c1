"""Node identity: every node has a unique id (BT.CPP's UID: depth-first from 1 at the root) and
a unique path (a repeated sibling name gets #2, #3...), used alike by the trace, the harness
and the debugger, so that two siblings of the same name stay two nodes."""

from __future__ import annotations

import io
import json

import py_trees
import pytest
from py_trees.common import Status

from vtm_bt.debugger import Debugger
from vtm_bt.trace import NodeIndex

S, R, INV = Status.SUCCESS, Status.RUNNING, Status.INVALID


def two_steps() -> dict:
    """Walk (sequence with memory) [StepForward, StepForward]: two Nao steps of 0.25 m."""
    return {"embodiment": "nao", "root": {"sequence": {
        "name": "Walk", "memory": True, "children": [{"StepForward": {}}, {"StepForward": {}}]}}}


def test_ids_are_depth_first_from_one_and_paths_unique() -> None:
    def leaf(name: str) -> py_trees.behaviour.Behaviour:
        return py_trees.behaviours.Success(name)

    inner = py_trees.composites.Sequence("A", memory=False, children=[leaf("x"), leaf("x")])
    root = py_trees.composites.Selector("Root", memory=False,
                                        children=[inner, leaf("A#2"), leaf("A"), leaf("y")])
    index = NodeIndex(root)
    assert [(n.uid, n.path) for n in index] == [
        (1, "Root"), (2, "Root/A"), (3, "Root/A/x"), (4, "Root/A/x#2"),
        (5, "Root/A#2"),  # a name that looks like a suffix keeps it ...
        (6, "Root/A#3"),  # ... and the repeated "A" takes the next free one
        (7, "Root/y")]
    assert index.find("Root/A/x#2").uid == 4
    assert index.find(4).path == index.find("4").path == index.find("#4").path == "Root/A/x#2"
    assert index.find("y").uid == 7  # a unique name
    assert index.of(inner.id).label == "Root/A (#2)"
    with pytest.raises(KeyError, match=r"2 nodes named 'x'; give a path or an id, one of: "
                                       r"Root/A/x \(#3\), Root/A/x#2 \(#4\)"):
        index.find("x")
    with pytest.raises(KeyError, match="0 nodes named 'z'"):
        index.find("z")
    with pytest.raises(KeyError, match="0 nodes named '9'"):
        index.find(9)  # past the last id


def test_trace_and_harness_keep_two_siblings_of_one_name_apart(harness) -> None:
    h = harness(two_steps())
    stream = io.StringIO()
    h.session.recorder.stream = stream
    # ticks 1-50: the first StepForward walks; tick 51: it succeeds and the second starts
    h.tick(51)
    assert h.statuses() == {"Walk": R, "Walk/StepForward": S, "Walk/StepForward#2": R}, h.draw()
    assert h.statuses(by="uid") == {1: R, 2: S, 3: R}
    assert h.status("Walk/StepForward#2") == h.status(3) == R
    assert h.node("#2") is h.root.children[0]
    with pytest.raises(KeyError, match="2 nodes named 'StepForward'"):
        h.node("StepForward")
    records = [json.loads(line) for line in stream.getvalue().splitlines()]
    assert records[0]["statuses"] == {"Walk": "RUNNING", "Walk/StepForward": "RUNNING"}
    assert records[-1]["statuses"] == {"Walk": "RUNNING", "Walk/StepForward": "SUCCESS",
                                       "Walk/StepForward#2": "RUNNING"}


def test_debugger_breaks_on_and_shows_one_of_two_siblings(harness) -> None:
    h = harness(two_steps())
    out = io.StringIO()
    script = ("b StepForward\nb Walk/StepForward#2:SUCCESS\nc\nshow\nshow 3\nshow Walk\n"
              "b 2:RUNNING\nd\nb 2:running\nc\nq\n")
    assert Debugger(h.session).repl(io.StringIO(script), out) == 0
    text = out.getvalue()
    # an ambiguous name is refused with the nodes it could be
    assert ("2 nodes named 'StepForward'; give a path or an id, one of: "
            "Walk/StepForward (#2), Walk/StepForward#2 (#3)") in text
    assert "breakpoints: Walk/StepForward#2 (#3):SUCCESS\n" in text
    # the first StepForward succeeding (tick 51) does not stop it; the second's does (tick 101)
    assert "break: Walk/StepForward#2 (#3) is SUCCESS\n--- tick 101 " in text
    assert "  #1   Walk [SUCCESS]\n  #2   Walk/StepForward [SUCCESS]\n" \
           "  #3   Walk/StepForward#2 [SUCCESS]\n" in text
    assert "Walk/StepForward#2 (#3): StepForward SUCCESS" in text
    assert "Walk (#1): Sequence SUCCESS" in text
    assert "breakpoints: Walk/StepForward (#2):RUNNING\n" in text  # after d: only the new one
    # the sequence starts again: the first StepForward runs at tick 102
    assert "break: Walk/StepForward (#2) is RUNNING" in text
    assert h.session.tree.count == 102
