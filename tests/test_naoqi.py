"""NaoqiDriver against the simulator served over NAOqi on loopback (qi sessions in the test),
and the faults: an unreachable port, a server that closes, hangs or is killed mid-run."""

from __future__ import annotations

import math
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest
from py_trees.common import Status

qi = pytest.importorskip("qi")

from vtm_bt.drivers.base import wait_until_idle  # noqa: E402
from vtm_bt.drivers.naoqi import NaoqiDriver, parse_naoqi_url  # noqa: E402
from vtm_bt.drivers.sim import SimDriver  # noqa: E402
from vtm_bt.errors import DriverError, InputError  # noqa: E402
from vtm_bt.jobs import run_tree, teach_map  # noqa: E402
from vtm_bt.mapping.model import TaughtMap  # noqa: E402
from vtm_bt.robots import NAO  # noqa: E402
from vtm_bt.serve.naoqi_server import NaoqiServer  # noqa: E402
from vtm_bt.world.spec import WorldSpec  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
TREE = ROOT / "trees" / "nao_navigate.yaml"
SPEED = 30.0  # simulated seconds per wall second in the served simulator
TIMEOUT = 2.0  # the driver's call timeout, wall seconds (NaoqiDriver's default)
MARGIN = 0.5  # wall seconds allowed past a timeout: the driver's 50 ms wait slices and the rest
POLL = 0.002  # wall seconds between two polls of a condition


def driver_url(server: NaoqiServer) -> str:
    return server.url.replace("tcp://", "naoqi://") + "?settle=0"


@pytest.fixture
def server(small_world: WorldSpec) -> Iterator[NaoqiServer]:
    served = NaoqiServer(small_world, "tcp://127.0.0.1:0", speed=SPEED)
    served.start()
    yield served
    served.close()


@pytest.fixture
def driver(server: NaoqiServer) -> Iterator[NaoqiDriver]:
    connected = NaoqiDriver(driver_url(server), timeout=TIMEOUT)
    yield connected
    connected.close()


@pytest.fixture(scope="module")
def orb_map(small_world: WorldSpec) -> TaughtMap:
    """The small world's path taught with ORB (about 5 s, where SIFT takes 25 s or more)."""
    return teach_map(small_world, None, "nao", "orb", None, quiet=True)


def serve_process(world_file: Path) -> tuple[subprocess.Popen, str]:
    """``vtm-bt serve nao`` in a child process on a free port; (process, driver URL)."""
    process = subprocess.Popen(
        [sys.executable, "-m", "vtm_bt.cli", "serve", "nao", str(world_file), "--listen",
         "tcp://127.0.0.1:0", "--speed", str(SPEED)],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    line = ""
    while not line.startswith("serving"):  # qi logs to stdout too
        line = process.stdout.readline()
        assert line, "vtm-bt serve ended before serving"
    # "serving small as a nao on tcp://127.0.0.1:PORT"
    return process, line.split(" on ")[-1].strip().replace("tcp://", "naoqi://") + "?settle=0"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until(condition: Callable[[], bool], timeout: float, what: str) -> None:
    """Poll ``condition`` every POLL until it holds; fail the test after ``timeout`` wall s."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            pytest.fail(f"{what}: not within {timeout:.2f} s")
        time.sleep(POLL)


def let_simulated_time_pass(server: NaoqiServer, seconds: float) -> None:
    """Return once the served simulator's clock has advanced ``seconds`` (simulated), so a check
    after it has really seen that much simulated time, however slow the machine."""
    until = server.sim.now() + seconds
    wait_until(lambda: server.sim.now() >= until, seconds / SPEED + TIMEOUT,
               f"{seconds} simulated seconds passing")


def wait_stopped(process: subprocess.Popen, timeout: float) -> None:
    """Return once every thread of the child ``process`` has stopped (after SIGSTOP)."""
    deadline = time.monotonic() + timeout
    while True:
        pid, status = os.waitpid(process.pid, os.WUNTRACED | os.WNOHANG)
        if pid == process.pid and os.WIFSTOPPED(status):
            return
        if time.monotonic() > deadline:
            pytest.fail(f"vtm-bt serve did not stop within {timeout:.2f} s")
        time.sleep(POLL)


# --- the URL ---------------------------------------------------------------------------------

def test_url_gives_endpoint_default_port_and_settle() -> None:
    assert parse_naoqi_url("naoqi://nao.local") == ("tcp://nao.local:9559", 0.2)
    assert parse_naoqi_url("naoqi://10.0.0.5:9600?settle=0") == ("tcp://10.0.0.5:9600", 0.0)
    assert parse_naoqi_url("tcp://127.0.0.1:41000") == ("tcp://127.0.0.1:41000", 0.2)
    for bad in ("arcos://host:1", "naoqi://", "naoqi://h:99999", "naoqi://h?speed=2",
                "naoqi://h?settle=-1"):
        with pytest.raises(InputError):
            parse_naoqi_url(bad)


# --- the driver over loopback ----------------------------------------------------------------

def test_head_clamps_to_limits_and_capture_equals_the_simulator_render(
        server: NaoqiServer, driver: NaoqiDriver, small_world: WorldSpec) -> None:
    driver.set_head(3.0, 1.0)
    assert driver.busy()
    wait_until_idle(driver, timeout=5.0)
    yaw, pitch = driver.head()
    assert yaw == pytest.approx(NAO.head_yaw_limits[1])  # 119.5 deg
    assert pitch == pytest.approx(NAO.head_pitch_limits[1])  # 29.5 deg, nose up

    driver.set_head(0.3, 0.1)
    wait_until_idle(driver, timeout=5.0)
    raw = qi.Session()
    raw.connect(server.url)
    # On the wire NAOqi's HeadPitch is nose-down positive.
    assert raw.service("ALMotion").getAngles(["HeadPitch"], True) == pytest.approx([-0.1])
    raw.close()
    (frame,) = driver.capture()
    assert frame.image.shape == (480, 640) and frame.image.dtype == np.uint8
    assert (frame.camera, frame.yaw, frame.pitch) == ("top", pytest.approx(0.3),
                                                      pytest.approx(0.1))
    assert frame.focal_px == pytest.approx(NAO.cameras[0].focal_px)
    local = SimDriver(small_world, NAO)
    local.teleport(server.sim.true_pose())
    local.set_head(0.3, 0.1)
    local.advance(5.0)
    assert np.array_equal(frame.image, local.capture()[0].image)


def test_busy_lasts_the_head_move_and_its_settling_in_simulated_time(
        server: NaoqiServer, driver: NaoqiDriver) -> None:
    started = server.sim.now()
    driver.set_head(math.radians(60), 0.0)
    wait_until_idle(driver, timeout=TIMEOUT, period=POLL)  # DriverError if busy never ends
    elapsed = server.sim.now() - started
    expected = math.radians(60) / NAO.head_speed + NAO.settle_s  # 0.5 + 0.5 s
    assert expected - 0.01 <= elapsed <= expected + 0.2 * SPEED  # a poll's worth late at most


def test_walk_moves_about_a_quarter_metre_and_turn_turns(server: NaoqiServer,
                                                         driver: NaoqiDriver) -> None:
    before, odo_before = server.sim.true_pose(), driver.odometry()
    driver.walk(0.25)
    assert driver.busy()
    wait_until_idle(driver, timeout=5.0)
    after, odo_after = server.sim.true_pose(), driver.odometry()
    assert math.hypot(after.x - before.x, after.y - before.y) == pytest.approx(0.25, abs=0.08)
    assert odo_after.x - odo_before.x == pytest.approx(0.25, abs=1e-6)  # commanded: noiseless
    driver.turn(math.pi / 2)
    wait_until_idle(driver, timeout=5.0)
    assert driver.odometry().theta == pytest.approx(odo_after.theta + math.pi / 2, abs=1e-6)
    assert server.sim.true_pose().theta - after.theta == pytest.approx(math.pi / 2, abs=0.3)


def test_ranges_read_the_sonar_keys_and_bumpers_start_released(server: NaoqiServer,
                                                                driver: NaoqiDriver) -> None:
    ranges = driver.ranges()
    assert set(ranges) == {"sonar_left", "sonar_right"}
    assert ranges == pytest.approx(server.sim.ranges())
    assert all(0.25 <= r <= 2.55 for r in ranges.values())
    assert driver.bumped() is False


def test_set_velocity_drives_until_stop(server: NaoqiServer, driver: NaoqiDriver) -> None:
    start = server.sim.true_pose()
    driver.set_velocity(0.1, 0.0)
    assert not driver.busy()  # driving at a velocity lasts until told otherwise
    let_simulated_time_pass(server, 3.0)  # about 0.3 m
    driver.stop()
    stopped = server.sim.true_pose()
    assert math.hypot(stopped.x - start.x, stopped.y - start.y) > 0.1
    let_simulated_time_pass(server, 3.0)
    assert server.sim.true_pose() == stopped


# --- faults ----------------------------------------------------------------------------------

def test_unreachable_port_is_one_clear_error_quickly() -> None:
    port = free_port()
    started = time.monotonic()
    with pytest.raises(DriverError, match=f"cannot reach NAOqi at tcp://127.0.0.1:{port}") as err:
        NaoqiDriver(f"naoqi://127.0.0.1:{port}", timeout=TIMEOUT)
    # Refused at once: a connect that waited out its timeout takes TIMEOUT or more.
    assert time.monotonic() - started < TIMEOUT
    assert "no answer within" not in str(err.value)


def test_server_closed_mid_walk_fails_the_next_call_within_two_seconds(
        server: NaoqiServer, driver: NaoqiDriver) -> None:
    driver.walk(1.0)  # 10 simulated s
    assert driver.busy()
    server.close()
    started = time.monotonic()
    # The closed connection fails the call; it is not waited out (that takes TIMEOUT or more).
    with pytest.raises(DriverError, match=r"naoqi: ALMotion\.\w+ failed"):
        driver.busy()
    assert time.monotonic() - started < TIMEOUT


def test_a_hung_robot_times_out_once_then_fails_at_once(small_world_file: Path) -> None:
    timeout = 1.0
    process, url = serve_process(small_world_file)
    try:
        driver = NaoqiDriver(url, timeout=timeout)
        driver.walk(0.5)
        os.kill(process.pid, signal.SIGSTOP)  # the robot stops answering, the socket stays up
        wait_stopped(process, TIMEOUT)
        started = time.monotonic()
        with pytest.raises(DriverError, match=r"naoqi: ALMotion.moveIsActive timed out after 1.0"):
            driver.busy()
        assert timeout <= time.monotonic() - started < timeout + MARGIN
        started = time.monotonic()
        with pytest.raises(DriverError, match="timed out"):
            driver.capture()
        driver.close()  # stop sent without waiting, nothing released
        assert time.monotonic() - started < timeout  # no call waited (that takes timeout)
    finally:
        os.kill(process.pid, signal.SIGCONT)
        process.kill()
        process.wait()


def test_a_killed_server_process_fails_the_next_call_within_two_seconds(
        small_world_file: Path) -> None:
    process, url = serve_process(small_world_file)
    try:
        driver = NaoqiDriver(url, timeout=TIMEOUT)
        assert driver.capture()[0].image.shape == (480, 640)
        process.kill()
        process.wait()
        started = time.monotonic()
        # The dead peer fails the call; it is not waited out (that takes TIMEOUT or more).
        with pytest.raises(DriverError, match=r"naoqi: \w+\.\w+ failed"):
            driver.capture()
        assert time.monotonic() - started < TIMEOUT
        driver.close()
    finally:
        process.kill()


# --- whole runs ------------------------------------------------------------------------------

@pytest.mark.slow
def test_the_shipped_tree_reaches_the_target_through_naoqi(
        server: NaoqiServer, small_world: WorldSpec, orb_map: TaughtMap) -> None:
    driver = NaoqiDriver(driver_url(server))
    report = run_tree(TREE, small_world, orb_map, driver=driver, max_steps=30)
    assert report["failure"] is None and report["stopped"]
    pose = server.sim.true_pose()
    assert small_world.path().target.contains(pose.x, pose.y)
    assert report["steps"] <= 14  # 2 m in 25 cm steps is 8 steps


def test_a_robot_lost_mid_run_fails_the_run_within_two_seconds_after_a_stop(
        server: NaoqiServer, small_world: WorldSpec, orb_map: TaughtMap,
        monkeypatch: pytest.MonkeyPatch) -> None:
    driver = NaoqiDriver(driver_url(server), timeout=TIMEOUT)
    stops: list[float] = []
    real_stop = driver.stop
    monkeypatch.setattr(driver, "stop", lambda: (stops.append(time.monotonic()), real_stop()))
    lost: list[float] = []

    def lose_robot(session) -> None:
        if session.tree.count == 15 and not lost:  # mid look-around
            lost.append(time.monotonic())
            server.close()

    report = run_tree(TREE, small_world, orb_map, driver=driver, on_tick=lose_robot)
    ended = time.monotonic()
    assert lost, "the run ended before the robot was lost"
    assert report["failure"].startswith("DriverError: naoqi:")
    assert not report["stopped"] and not report["reached"]
    # A stop after the loss, and the run over, within one call timeout (the failing call, or
    # the unanswered stop) and a margin.
    stops_after = [t for t in stops if t >= lost[0]]
    assert stops_after and stops_after[0] - lost[0] < TIMEOUT + MARGIN
    assert ended - lost[0] < TIMEOUT + MARGIN


def test_ctrl_c_mid_walk_stops_the_served_robot(server: NaoqiServer, small_world: WorldSpec,
                                                orb_map: TaughtMap) -> None:
    driver = NaoqiDriver(driver_url(server))

    def interrupt_while_walking(session) -> None:
        stepping = [n for n in session.root.iterate() if n.name == "StepForward"]
        if stepping[0].status == Status.RUNNING:  # a walk was commanded this tick
            raise KeyboardInterrupt

    report = run_tree(TREE, small_world, orb_map, driver=driver,
                      on_tick=interrupt_while_walking)
    assert report["failure"] == "interrupted"
    pose = server.sim.true_pose()
    let_simulated_time_pass(server, 3.0)
    assert server.sim.true_pose() == pose
