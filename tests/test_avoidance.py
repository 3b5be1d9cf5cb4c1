"""The avoidance state machine on plain data: commands step by step (vtm_bt.control)."""

from __future__ import annotations

import math

import pytest

from vtm_bt.control.avoidance import Avoidance, AvoidParams, Command, Senses

P = AvoidParams(range=0.4, turn=math.radians(45), clearance=0.15, back_off=0.1, wait=1.0)
TURN = math.radians(45)
CLEAR = {"left": 2.0, "right": 2.0}
LEFT_NEAR = {"left": 0.3, "right": 2.0}
ALL_NEAR = {"left": 0.2, "right": 0.3}


class Robot:
    """Feeds the machine: a position that advances when 'walking', a clock, idle motions."""

    def __init__(self) -> None:
        self.machine = Avoidance(P, left={"left"}, position=(0.0, 0.0))
        self.x = 0.0
        self.now = 0.0

    def step(self, readings, bumped=False, moving=False, idle=True):
        self.now += 0.25  # seconds, exact in binary
        if moving:
            self.x += 0.01
        return self.machine.step(Senses(readings, bumped, (self.x, 0.0), idle, self.now))


def test_clear_or_standing_still_is_no_evasion() -> None:
    r = Robot()
    assert r.step(CLEAR, moving=True).state == "clear"
    assert r.step(LEFT_NEAR).state == "clear"  # something near, but the robot stands
    step = r.step(CLEAR, moving=False)
    assert step.state == "clear" and step.commands == ()


def test_blocked_while_moving_waits_then_turns_away_from_the_nearer_side() -> None:
    r = Robot()
    first = r.step(LEFT_NEAR, moving=True)
    assert first.state == "evading" and first.commands == (Command("stop"),)
    waits = [r.step(LEFT_NEAR) for _ in range(3)]  # waiting up to 1 s: no commands
    assert {s.state for s in waits} == {"evading"} and all(not s.commands for s in waits)
    # 1 s after the stop: turn clockwise (the left is nearer)
    assert r.step(LEFT_NEAR).commands == (Command("turn", -TURN),)
    assert r.step(LEFT_NEAR, idle=False).commands == ()  # turning
    # clear after one turn: walk the clearance, then done
    assert r.step(CLEAR).commands == (Command("walk", 0.15),)
    done = r.step(CLEAR)
    assert done.state == "evaded" and done.message == "evaded" and r.machine.phase == "clear"


def test_the_way_clearing_while_waiting_ends_the_evasion() -> None:
    r = Robot()
    r.step(LEFT_NEAR, moving=True)
    end = r.step(CLEAR)
    assert end.state == "evaded" and end.message == "the way cleared" and end.commands == ()


def test_a_bump_backs_off_and_turns_once_though_the_sensors_read_clear() -> None:
    r = Robot()
    first = r.step(CLEAR, bumped=True)
    assert first.commands == (Command("stop"), Command("walk", -0.1))
    assert r.step(CLEAR, idle=False).commands == ()
    assert r.step(CLEAR).commands == (Command("turn", TURN),)  # nothing nearer: CCW
    assert r.step(CLEAR).commands == (Command("walk", 0.15),)
    assert r.step(CLEAR).state == "evaded"


def test_a_bump_on_the_clearance_walk_backs_off_and_turns_again() -> None:
    r = Robot()
    r.step(CLEAR, bumped=True)
    r.step(CLEAR)  # turn
    r.step(CLEAR)  # walk clear
    again = r.step(CLEAR, bumped=True, idle=False)
    assert again.commands == (Command("stop"), Command("walk", -0.1))
    assert again.message == "bumped while walking clear"
    assert r.step(CLEAR).commands == (Command("turn", TURN),)
    assert r.step(CLEAR).commands == (Command("walk", 0.15),)


def test_boxed_in_after_a_full_circle() -> None:
    r = Robot()
    r.step(ALL_NEAR, moving=True)
    while r.machine.phase == "wait":
        r.step(ALL_NEAR)
    turns = 1  # the step that left the wait turned
    while True:
        step = r.step(ALL_NEAR)
        if step.state != "evading":
            break
        assert step.commands == (Command("turn", -TURN),)
        turns += 1
    assert turns == 8 and step.state == "boxed_in"
    assert step.message == "boxed in: blocked after 8 turns of 45 deg"
    assert r.machine.phase == "clear"


def test_bad_parameters_are_refused() -> None:
    with pytest.raises(ValueError, match="avoidance parameters"):
        AvoidParams(range=0.0)
