"""One owner per motion (vtm_bt.drivers.ownership) against a recording driver."""

from __future__ import annotations

from vtm_bt.drivers.ownership import Actuators


class Recorder:
    """The motion half of a driver: records commands, busy until told otherwise."""

    def __init__(self) -> None:
        self.calls: list[str] = []
        self.moving = False

    def walk(self, distance: float) -> None:
        self.calls.append(f"walk {distance}")
        self.moving = True

    def turn(self, angle: float) -> None:
        self.calls.append(f"turn {angle}")
        self.moving = True

    def set_velocity(self, forward: float, angular: float) -> None:
        self.calls.append(f"velocity {forward} {angular}")
        self.moving = True

    def set_head(self, yaw: float, pitch: float) -> None:
        self.calls.append(f"head {yaw} {pitch}")
        self.moving = True

    def busy(self) -> bool:
        return self.moving

    def stop(self) -> None:
        self.calls.append("stop")
        self.moving = False


def test_a_replaced_motion_is_not_stopped_by_its_old_owner() -> None:
    driver = Recorder()
    act = Actuators(driver)  # type: ignore[arg-type]
    step = act.walk("StepForward", 0.25)
    assert act.running(step) and act.owns(step)
    back = act.walk("ObstacleAvoid", -0.1)  # the evasion takes the body over
    assert not act.owns(step) and not act.running(step) and act.running(back)
    assert act.release(step) is False  # the preempted step's terminate(): no stop
    assert driver.calls == ["walk 0.25", "walk -0.1"]
    assert act.release(back) is True and driver.calls[-1] == "stop"
    assert act.latest("body") is None and not act.running(back)


def test_head_and_body_are_separate_channels() -> None:
    driver = Recorder()
    act = Actuators(driver)  # type: ignore[arg-type]
    look = act.set_head("LookAround", 0.5, 0.1)
    turn = act.turn("Explore", 0.3)
    assert act.owns(look) and act.owns(turn)
    assert act.latest("head").command == "head +0.5000 +0.1000"
    act.stop()  # Stop, or the runner: everything, whoever owns it
    assert not act.owns(look) and not act.owns(turn) and driver.calls[-1] == "stop"
    assert act.release(None) is False
