"""NaoqiDriver against the simulator served over NAOqi on loopback (qi sessions in the test),
its sensor cache (reads without a remote call, latched bumps, busy() until the final pose is
read), and the faults: an unreachable port, a server that closes, hangs or is killed mid-run."""

from __future__ import annotations

import contextlib
import math
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest
from py_trees.common import Status

qi = pytest.importorskip("qi")

from vtm_bt.drivers.base import wait_until_idle  # noqa: E402
from vtm_bt.drivers.naoqi import POLL_PERIOD, NaoqiDriver, parse_naoqi_url  # noqa: E402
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
READ_BOUND = 0.02  # wall seconds a cached read may take ("a few ms"; on 2 shared cores)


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


def read_until_lost(driver: NaoqiDriver, bound: float) -> tuple[DriverError, float, float]:
    """Call every cached read in turn until one raises DriverError; (the error, wall s until
    it, the slowest read that answered, wall s). Fails the test after ``bound`` wall s."""
    started = time.monotonic()
    slowest = 0.0
    while True:
        for read in (driver.busy, driver.ranges, driver.odometry, driver.head, driver.bumped):
            called = time.monotonic()
            try:
                read()
            except DriverError as error:
                return error, time.monotonic() - started, slowest
            slowest = max(slowest, time.monotonic() - called)
        if time.monotonic() - started > bound:
            pytest.fail(f"no DriverError within {bound:.2f} s")
        time.sleep(POLL)


def pollers() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name == "naoqi-poller"]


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


# --- the sensor cache ------------------------------------------------------------------------

def test_a_bump_between_two_polls_is_latched_until_read(
        server: NaoqiServer, driver: NaoqiDriver, monkeypatch: pytest.MonkeyPatch) -> None:
    hit = threading.Event()

    def bump_once() -> bool:  # the simulator's contacts, read by the served robot's clock
        if hit.is_set():
            return False
        hit.set()
        return True

    assert driver.bumped() is False
    monkeypatch.setattr(server.sim, "bumped", bump_once)
    wait_until(hit.is_set, TIMEOUT, "the bump")
    polls = driver.polls
    # One of these polls reads the bumper pressed (reading it releases the served bumper),
    # the later ones read it released: the driver still reports the bump, once.
    wait_until(lambda: driver.polls >= polls + 3, TIMEOUT, "three more polls")
    assert driver.bumped() is True
    assert driver.bumped() is False


def test_busy_from_the_sent_command_and_the_final_pose_read_once_idle(
        server: NaoqiServer) -> None:
    # No periodic poll during the test: only a motion's end (or a stop) brings a new reading.
    driver = NaoqiDriver(driver_url(server), timeout=TIMEOUT, poll_period=60.0)
    try:
        polls = driver.polls
        start = driver.odometry()
        driver.walk(0.5)  # 5 simulated s
        assert driver.busy()  # from the walk's future: the cached moveIsActive predates it
        assert driver.polls == polls
        wait_until_idle(driver, timeout=5.0, period=POLL)
        assert driver.polls > polls  # the walk's end woke the poller
        assert driver.odometry() == server.sim.odometry()
        assert driver.odometry().x - start.x == pytest.approx(0.5, abs=1e-6)
        driver.turn(-0.3)
        assert driver.busy()
        wait_until_idle(driver, timeout=5.0, period=POLL)
        assert driver.odometry() == server.sim.odometry()
        driver.set_head(0.4, -0.2)
        assert driver.busy()
        wait_until_idle(driver, timeout=5.0, period=POLL)
        assert driver.head() == pytest.approx(server.sim.head())
        assert driver.head() == pytest.approx((0.4, -0.2))
        before = driver.odometry()
        driver.walk(1.0)  # 10 simulated s, stopped on the way
        let_simulated_time_pass(server, 3.0)
        driver.stop()
        wait_until_idle(driver, timeout=5.0, period=POLL)
        after = driver.odometry()
        assert after == server.sim.odometry()
        assert 0.1 < math.hypot(after.x - before.x, after.y - before.y) < 0.9
    finally:
        driver.close()
    assert not pollers()


# --- faults ----------------------------------------------------------------------------------

@pytest.mark.parametrize("listen", ["tcp://127.0.0.1:99999", "127.0.0.1:9559", "tcp://:9559",
                                    "tcp://127.0.0.1:port"])
def test_serving_on_a_bad_address_is_refused(small_world: WorldSpec, listen: str) -> None:
    with pytest.raises(InputError, match="--listen: tcp://HOST:PORT with a port in 0-65535"):
        NaoqiServer(small_world, listen)


def test_unreachable_port_is_one_clear_error_quickly() -> None:
    port = free_port()
    started = time.monotonic()
    with pytest.raises(DriverError, match=f"cannot reach NAOqi at tcp://127.0.0.1:{port}") as err:
        NaoqiDriver(f"naoqi://127.0.0.1:{port}", timeout=TIMEOUT)
    # Refused at once: a connect that waited out its timeout takes TIMEOUT or more.
    assert time.monotonic() - started < TIMEOUT
    assert "no answer within" not in str(err.value)


def test_server_closed_mid_walk_fails_the_calls_within_two_seconds(
        server: NaoqiServer, driver: NaoqiDriver) -> None:
    driver.walk(1.0)  # 10 simulated s
    assert driver.busy()
    server.close()
    # The closed connection fails the poll (or the walk's future); it is not waited out (that
    # takes TIMEOUT or more). Until the driver has seen it, the reads answer from the cache.
    error, elapsed, slowest = read_until_lost(driver, TIMEOUT)
    assert "failed" in str(error) and str(error).startswith("naoqi: ")
    assert elapsed < TIMEOUT and slowest < READ_BOUND
    with pytest.raises(DriverError, match="failed"):
        driver.capture()


def test_a_hung_robot_is_read_from_the_cache_then_fails_within_the_timeout(
        small_world_file: Path) -> None:
    timeout = 1.0
    process, url = serve_process(small_world_file)
    try:
        driver = NaoqiDriver(url, timeout=timeout)
        driver.walk(0.5)
        os.kill(process.pid, signal.SIGSTOP)  # the robot stops answering, the socket stays up
        wait_stopped(process, TIMEOUT)
        # No read waits on the silent robot: they answer from the cache until the poll sent
        # last before the hang has gone unanswered for `timeout`.
        error, elapsed, slowest = read_until_lost(driver, timeout + MARGIN)
        assert slowest < READ_BOUND
        assert timeout - 2 * POLL_PERIOD <= elapsed < timeout + MARGIN
        message = r"naoqi: \w+\.\w+ timed out after 1\.0 s"
        assert re.fullmatch(message, str(error))
        started = time.monotonic()
        for read in (driver.busy, driver.ranges, driver.head, driver.bumped, driver.capture):
            with pytest.raises(DriverError, match=re.escape(str(error))):
                read()
        driver.odometry()  # a call has failed: the last reading, for the report
        driver.close()  # stop sent without waiting, poller ended, nothing released
        assert time.monotonic() - started < timeout  # no call waited (that takes timeout)
        assert not pollers()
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


BAD_ARGS = (None, "x", -1e308, float("nan"), float("inf"), [], [[1.0]], {"a": 1}, 10**30)
SERVED_CALLS = (("ALMotion", "moveTo", 3), ("ALMotion", "moveToward", 3),
                ("ALMotion", "angleInterpolation", 4), ("ALMotion", "setAngles", 3),
                ("ALMotion", "getAngles", 2), ("ALMotion", "getRobotPosition", 1),
                ("ALRobotPosture", "goToPosture", 2), ("ALVideoDevice", "getImageRemote", 1),
                ("ALVideoDevice", "subscribeCamera", 5), ("ALMemory", "getListData", 1),
                ("ALMemory", "getData", 1))


def test_hostile_calls_to_the_served_nao_fail_alone_and_the_robot_still_walks(
        server: NaoqiServer) -> None:
    """Every served method called with wrong types, NaN, infinities and huge values (seeded):
    each call fails or answers, none takes the service down, and a driver then walks."""
    rng = np.random.default_rng(5)
    raw = qi.Session()
    raw.connect(server.url)
    for _ in range(120):
        service, method, arity = SERVED_CALLS[rng.integers(len(SERVED_CALLS))]
        args = [BAD_ARGS[rng.integers(len(BAD_ARGS))] for _ in range(arity)]
        # a refused call is fine; a server that stops answering is not
        with contextlib.suppress(RuntimeError, TypeError, ValueError, OverflowError):
            getattr(raw.service(service), method)(*args)
    raw.close()
    driver = NaoqiDriver(driver_url(server), timeout=TIMEOUT)
    try:
        start = server.sim.true_pose()
        driver.walk(0.1)
        wait_until_idle(driver, timeout=5.0)
        moved = server.sim.true_pose()
        assert math.hypot(moved.x - start.x, moved.y - start.y) == pytest.approx(0.1, abs=0.05)
    finally:
        driver.close()
