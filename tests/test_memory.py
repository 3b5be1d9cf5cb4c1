"""Forgetting detections not seen again (section 5.2)."""

from __future__ import annotations

import pytest

from vtm_bt.localisation.memory import DetectionMemory
from vtm_bt.vision.detection import Detection


def det(model: int, matches: int = 10) -> Detection:
    return Detection(model=model, matches=matches, centroid=(0.0, 0.0), body_x=0.0,
                     body_y=0.0, cov_x=1.0, cov_y=1.0, cov_xy=0.0, box=(0.0, 0.0, 1.0, 1.0))


def test_newer_replaces_older_and_old_ones_are_forgotten_after_the_boundary() -> None:
    memory = DetectionMemory(forget_after=30.0)
    memory.update([det(1), det(2, matches=10)], now=0.0)
    memory.update([det(2, matches=25), det(3)], now=10.0)
    memory.update([], now=20.0)                         # an empty look-around forgets nothing
    now = memory.current(30.0)                          # model 1 is exactly 30 s old: kept
    assert [d.model for d in now] == [1, 2, 3]
    assert now[1].matches == 25
    assert [d.model for d in memory.current(30.5)] == [2, 3]
    assert [d.model for d in memory.current(40.0)] == [2, 3]
    assert memory.current(40.001) == []                  # nothing left: "needs more information"


def test_an_older_view_does_not_replace_a_newer_one() -> None:
    memory = DetectionMemory(forget_after=30.0)
    memory.update([det(1, matches=40)], now=50.0)
    memory.update([det(1, matches=8)], now=45.0)
    assert [d.matches for d in memory.current(50.0)] == [40]


def test_zero_keeps_only_the_current_look_around() -> None:
    # The Detect leaf asks for what was seen since the look-around began (t = 12).
    memory = DetectionMemory(forget_after=0.0)
    memory.update([det(1), det(2)], now=5.0)
    memory.update([det(2), det(3)], now=14.0)
    assert [d.model for d in memory.current(12.0)] == [2, 3]
    assert [d.model for d in memory.current(14.0)] == [2, 3]
    assert memory.current(14.5) == []


def test_clear_and_bad_input() -> None:
    memory = DetectionMemory(forget_after=5.0)
    memory.update([det(1)], now=100.0)
    memory.clear()
    assert memory.current(100.0) == []
    with pytest.raises(ValueError, match="forget_after"):
        DetectionMemory(forget_after=-1.0)
