"""ArcosDriver over loopback against the served simulator (ArcosServer), and the fault cases."""

from __future__ import annotations

import math
import socket
import threading
import time

import cv2
import numpy as np
import pytest

from vtm_bt.drivers.arcos import ArcosDriver
from vtm_bt.drivers.base import Driver, wait_until_idle
from vtm_bt.errors import DriverError, InputError
from vtm_bt.jobs import run_tree, teach_map
from vtm_bt.protocols import arcos as codec
from vtm_bt.serve.arcos_server import ArcosServer, parse_listen
from vtm_bt.world.loader import load_world
from vtm_bt.world.motion import STILL
from vtm_bt.world.physics import WALL_RADIUS

# A 3 x 1.8 m corridor with posters at the Pioneer's camera height (1 m) and a 1.3 m path;
# the robot starts at (0.7, 0.9) facing east (+x).
CORRIDOR = """
world: {name: corridor, size: [3.0, 1.8], wall_height: 2.0, seed: 3, lighting: 1.0}
walls:
  - points: [[0, 0], [3, 0], [3, 1.8], [0, 1.8], [0, 0]]
    texture: {kind: plain, shade: 215}
landmarks:
%s
start: [0.7, 0.9, 0]
paths:
  short:
    route: [[0.7, 0.9], [2.0, 0.9]]
    field: {spacing: 0.25, width: 0.25, lookahead: 0.4}
    target: {center: [1.8, 0.9], radius: 0.35}
    starts: {center: [0.7, 0.9], radius: 0.1}
"""
POSTERS = [((0.4, 1.79), (0.9, 1.79)), ((1.0, 1.79), (1.5, 1.79)), ((1.6, 1.79), (2.1, 1.79)),
           ((2.2, 1.79), (2.7, 1.79)), ((2.99, 1.5), (2.99, 1.0)), ((2.99, 0.8), (2.99, 0.3)),
           ((2.6, 0.01), (2.1, 0.01)), ((2.0, 0.01), (1.5, 0.01)), ((1.4, 0.01), (0.9, 0.01))]
TREE = "trees/pioneer_navigate.yaml"
SPEED = 20.0


@pytest.fixture(scope="module")
def corridor(tmp_path_factory):
    folder = tmp_path_factory.mktemp("corridor")
    lines = [f"  - {{name: p{i}, segment: [{list(a)}, {list(b)}], bottom: 0.6, top: 1.4, "
             f"texture: {{kind: procedural, seed: {11 + i}}}}}" for i, (a, b) in
             enumerate(POSTERS)]
    path = folder / "corridor.yaml"
    path.write_text(CORRIDOR % "\n".join(lines))
    return load_world(path)


@pytest.fixture(scope="module")
def taught(corridor):
    return teach_map(corridor, None, "pioneer", "orb", None, quiet=True)


@pytest.fixture
def server(corridor):
    srv = ArcosServer(corridor, "127.0.0.1:0", speed=SPEED)
    srv.start()
    yield srv
    srv.close()


@pytest.fixture
def driver(server):
    drv = ArcosDriver(server.url, server.camera_urls)
    yield drv
    drv.close()


def test_handshake_opens_enables_and_reports_the_start_pose(server, driver):
    assert isinstance(driver, Driver)
    assert driver.robot_name == "vtm-bt-sim"
    assert server.commands[codec.OPEN] == 1
    assert server.commands[codec.ENABLE] == 1 and server.commands[codec.SETV] == 1
    odo = driver.odometry()
    assert (odo.x, odo.y) == (0.7, 0.9) and abs(odo.theta) < 1e-9
    assert server.url.startswith("arcos://127.0.0.1:") and parse_listen("127.0.0.1:0")[1] == 0
    with pytest.raises(InputError, match="--listen"):
        parse_listen("localhost")


def test_sips_arrive_every_100_ms_and_pulses_keep_the_link(server, driver):
    start = driver.sips
    time.sleep(1.3)
    assert 11 <= driver.sips - start <= 15
    assert server.commands[codec.PULSE] >= 2  # every 0.5 s
    assert driver.bad_packets == 0 and server.bad_packets == 0


@pytest.mark.parametrize("distance", [0.05, 0.25])
def test_walk_moves_the_simulated_robot(server, driver, distance):
    before = server.sim.true_pose()
    driver.walk(distance)
    assert driver.busy()
    wait_until_idle(driver, timeout=5.0, period=0.01)
    after = server.sim.true_pose()
    # the Pioneer's walk noise is 1 % of the distance (1 sigma): 5 sigma
    assert after.x - before.x == pytest.approx(distance, abs=0.05 * distance + 0.002)
    assert abs(after.y - before.y) < 0.05 * distance + 0.002
    odo = driver.odometry()
    # MOVE ends within 1 mm of the distance on the encoders; the SIP has 1 mm resolution
    assert odo.x == pytest.approx(0.7 + distance, abs=0.0025)
    wheels = server.encoders.pose
    assert (odo.x, odo.y) == pytest.approx((wheels.x, wheels.y), abs=0.0015)


def test_turn_5_degrees_by_head(server, driver):
    driver.turn(math.radians(5.0))
    wait_until_idle(driver, timeout=5.0, period=0.01)
    assert math.degrees(driver.odometry().theta) == pytest.approx(5.0, abs=0.1)
    # 1 % turn noise
    assert math.degrees(server.sim.true_pose().theta) == pytest.approx(5.0, abs=0.3)
    assert server.commands[codec.HEAD] == 1


def test_ranges_read_the_walls_through_the_sonars(server, driver):
    deadline = time.monotonic() + 2.0
    while len(driver._sonars) < 16 and time.monotonic() < deadline:
        time.sleep(0.05)
    ranges = driver.ranges()
    # rangefinder_left = the nearer of sonars 2 (30 deg) and 3 (10 deg) of the P3-DX ring.
    # Sonar 2 sits at (148, 78) mm: from (0.848, 0.978) its cone's outer ray (45 deg) meets the
    # north wall (1 cm half-thick) after (1.79 - 0.978) / sin 45 = 1.148 m; the echo lies on
    # the sonar's axis (30 deg), 1.1457 m from the range sensor's origin (0.2, 0) in the body.
    echo = (1.8 - WALL_RADIUS - 0.978) / math.sin(math.radians(45.0))
    point = (0.148 + echo * math.cos(math.radians(30.0)) - 0.2,
             0.078 + echo * math.sin(math.radians(30.0)))
    expected = math.hypot(*point)
    assert ranges["rangefinder_left"] == pytest.approx(expected, abs=0.002)
    assert ranges["rangefinder_right"] == pytest.approx(expected, abs=0.002)  # symmetric
    assert set(ranges) == {"rangefinder_left", "rangefinder_right"}


def test_driving_into_the_wall_reports_a_bump(server, driver):
    driver.set_velocity(0.3, 0.0)
    assert not driver.busy()  # continuous motion is not a goal
    deadline = time.monotonic() + 3.0
    hit = False
    while not hit and time.monotonic() < deadline:
        hit = driver.bumped()
        time.sleep(0.05)
    driver.stop()
    time.sleep(0.1)
    assert hit
    assert server.sim.true_pose().x > 3.0 - 0.26 - 0.05  # at the east wall
    assert server.commands[codec.STOP] >= 1


def test_cameras_from_the_served_mjpeg_streams(server, driver):
    frames = driver.capture()
    assert [f.camera for f in frames] == ["left", "right"]
    assert all(f.image.shape == (480, 640, 3) for f in frames)
    assert frames[0].yaw == pytest.approx(math.radians(25.0))
    with server._lock:
        truth = {f.camera: f.image for f in server.sim.capture()}
    for frame in frames:
        grey = cv2.cvtColor(frame.image, cv2.COLOR_BGR2GRAY).astype(float)
        assert np.abs(grey - truth[frame.camera]).mean() < 3.0  # JPEG error only
    started = time.monotonic()
    for _ in range(5):
        driver.capture()
    assert (time.monotonic() - started) / 5 < 0.35  # a fresh frame at 10 fps


def test_cameras_from_mjpg_avi_files(server, tmp_path):
    with server._lock:
        views = [server.sim.capture()]
        server.sim.teleport(server.sim.true_pose().compose(0.2, 0.0))
        views.append(server.sim.capture())
    files = []
    for k, name in enumerate(["left", "right"]):
        path = tmp_path / f"{name}.avi"
        writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (640, 480))
        for frames in views:
            writer.write(cv2.cvtColor(frames[k].image, cv2.COLOR_GRAY2BGR))
        writer.release()
        files.append(str(path))
    drv = ArcosDriver(server.url, files)
    try:
        for frames in views:
            got = drv.capture()
            for frame, truth in zip(got, frames, strict=True):
                assert frame.image.shape == (480, 640, 3)
                grey = cv2.cvtColor(frame.image, cv2.COLOR_BGR2GRAY).astype(float)
                assert np.abs(grey - truth.image).mean() < 3.0
        with pytest.raises(DriverError, match="left.avi"):
            drv.capture()
    finally:
        drv.close()


def test_wrong_number_of_cameras_and_unopenable_camera(server):
    with pytest.raises(InputError, match="one source per camera"):
        ArcosDriver(server.url, ["a.avi"])
    with pytest.raises(DriverError, match="nothing.avi"):
        ArcosDriver(server.url, ["nothing.avi", "nothing.avi"])


def test_unreachable_robot_fails_fast():
    with socket.socket() as probe:  # a free port with nobody listening
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    started = time.monotonic()
    with pytest.raises(DriverError, match="cannot reach"):
        ArcosDriver(f"arcos://127.0.0.1:{port}", [])
    assert time.monotonic() - started < 0.5


class _FakeRobot:
    """A TCP peer speaking just enough ARCOS: it can stay mute, send SIPs, garbage, or stop."""

    def __init__(self, answer: bool = True, subclass: str = "p3dx-sh") -> None:
        self.subclass = subclass
        self._listener = socket.create_server(("127.0.0.1", 0))
        self.url = f"arcos://127.0.0.1:{self._listener.getsockname()[1]}"
        self.answer = answer
        self.received: list[codec.Command] = []
        self.conn: socket.socket | None = None
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        self.conn, _ = self._listener.accept()
        reader = codec.PacketReader()
        self.conn.settimeout(0.05)
        while True:
            try:
                chunk = self.conn.recv(4096)
            except TimeoutError:
                continue
            except OSError:
                return
            if not chunk:
                return
            for data in reader.feed(chunk):
                cmd = codec.decode_command(data)
                self.received.append(cmd)
                if self.answer and len(self.received) <= 3:  # echo SYNC0-2
                    self.conn.sendall(codec.sync2_reply("fake", "Pioneer", self.subclass)
                                      if cmd.number == 2 else codec.command(cmd.number))

    def send(self, data: bytes) -> None:
        assert self.conn is not None
        self.conn.sendall(data)

    def close(self) -> None:
        if self.conn is not None:
            self.conn.close()
        self._listener.close()


def _connect(fake: _FakeRobot, **kw) -> ArcosDriver:
    done: list[ArcosDriver] = []
    thread = threading.Thread(target=lambda: done.append(ArcosDriver(fake.url, [], **kw)))
    thread.start()
    deadline = time.monotonic() + 3.0  # handshake, CONFIG unanswered (1 s), then OPEN
    while codec.OPEN not in [c.number for c in fake.received[3:]] and time.monotonic() < deadline:
        time.sleep(0.01)
    fake.send(codec.encode_sip(codec.Sip(False, x=100, y=0, theta=0)))
    thread.join(5.0)
    return done[0]


def test_a_robot_that_never_answers_the_handshake():
    fake = _FakeRobot(answer=False)
    started = time.monotonic()
    with pytest.raises(DriverError, match="no ARCOS handshake"):
        ArcosDriver(fake.url, [], timeout=0.5)
    assert time.monotonic() - started < 1.0
    fake.close()


def test_garbage_and_bad_packets_on_the_link_are_survived():
    fake = _FakeRobot()
    drv = _connect(fake)
    rng = np.random.default_rng(3)
    sip = codec.encode_sip(codec.Sip(True, x=600, y=200, theta=512))
    fake.send(rng.integers(0, 256, 300).astype(np.uint8).tobytes())
    fake.send(sip[:-1] + bytes([sip[-1] ^ 1]))  # bad checksum
    fake.send(codec.frame(bytes([0x32, 1, 2])))  # valid frame, SIP cut short
    fake.send(b"\xfa\xfb\xf0" + sip)  # a header with a count running over the next SIP
    time.sleep(0.3)
    odo = drv.odometry()
    assert (odo.x, odo.y) == (0.6, 0.2)
    assert odo.theta == pytest.approx(512 * 0.00153)  # p3dx-sh.p: AngleConvFactor 0.00153
    assert drv.bad_packets >= 3
    drv.close()
    fake.close()


def test_a_robot_that_stops_answering_raises_within_the_timeout_and_stop_is_sent():
    fake = _FakeRobot()
    drv = _connect(fake)
    last_sip = time.monotonic()
    drv.walk(0.5)
    failed_at = None
    while time.monotonic() - last_sip < 3.0:
        try:
            drv.busy()
        except DriverError as exc:
            failed_at = time.monotonic() - last_sip
            assert "no SIP for 2.0 s" in str(exc)
            break
        time.sleep(0.02)
    assert failed_at is not None and 1.9 <= failed_at <= 2.2
    drv.stop()  # never raises, but is sent
    assert drv.odometry().x == pytest.approx(0.1)  # the last known pose stays readable
    time.sleep(0.2)
    assert codec.STOP in [c.number for c in fake.received]
    assert codec.PULSE in [c.number for c in fake.received[3:]]
    drv.close()
    fake.close()


class _Proxy:
    """A TCP relay in front of the server that can freeze (hold every byte, both ways)."""

    def __init__(self, target: str) -> None:
        self._target = parse_listen(target.removeprefix("arcos://"))
        self._listener = socket.create_server(("127.0.0.1", 0))
        self.url = f"arcos://127.0.0.1:{self._listener.getsockname()[1]}"
        self.frozen = threading.Event()
        self.after_freeze = bytearray()  # what the client sent once frozen
        threading.Thread(target=self._run, daemon=True).start()

    def _run(self) -> None:
        client, _ = self._listener.accept()
        upstream = socket.create_connection(self._target)
        threading.Thread(target=self._pump, args=(client, upstream, True), daemon=True).start()
        self._pump(upstream, client, False)

    def _pump(self, src: socket.socket, dst: socket.socket, from_client: bool) -> None:
        while True:
            try:
                data = src.recv(4096)
            except OSError:
                return
            if not data:
                return
            if self.frozen.is_set():
                if from_client:
                    self.after_freeze += data
                continue
            dst.sendall(data)


def _run_until(taught, corridor, driver, fault_at_tick, fault) -> tuple[dict, float]:
    """Run the Pioneer tree; at tick ``fault_at_tick`` call ``fault``; the report and the
    wall seconds from the fault to the end of the run."""
    when: list[float] = []

    def on_tick(session) -> None:
        if session.tree.count == fault_at_tick:
            when.append(time.monotonic())
            fault()

    report = run_tree(TREE, corridor, taught, driver=driver, on_tick=on_tick, max_steps=60)
    return report, time.monotonic() - when[0]


def test_server_killed_mid_run_ends_the_run_with_failure(corridor, taught, server):
    drv = ArcosDriver(server.url, server.camera_urls)
    report, took = _run_until(taught, corridor, drv, 5, server.close)
    assert report["failure"] and "arcos" in report["failure"]
    assert not report["reached"] and took < 2.0


def test_frozen_link_mid_run_ends_within_2_s_with_stop_attempted(corridor, taught, server):
    proxy = _Proxy(server.url)
    drv = ArcosDriver(proxy.url, server.camera_urls)
    report, took = _run_until(taught, corridor, drv, 5, proxy.frozen.set)
    assert "no SIP for 2.0 s" in report["failure"] and not report["reached"]
    assert took < 2.5  # 2 s after the last SIP (<= 0.1 s before the freeze), plus a tick
    sent = [codec.decode_command(d).number for d in codec.PacketReader().feed(
        bytes(proxy.after_freeze))]
    assert codec.STOP in sent and codec.CLOSE in sent


def test_ctrl_c_sends_stop(corridor, taught, server):
    drv = ArcosDriver(server.url, server.camera_urls)

    def interrupt() -> None:
        raise KeyboardInterrupt

    report, _ = _run_until(taught, corridor, drv, 3, interrupt)
    assert report["failure"] == "interrupted"
    assert server.commands[codec.STOP] >= 1


@pytest.mark.slow
def test_the_pioneer_tree_reaches_the_target_against_the_served_simulator(corridor, taught,
                                                                         server):
    drv = ArcosDriver(server.url, server.camera_urls)
    started = time.monotonic()
    report = run_tree(TREE, corridor, taught, driver=drv, max_steps=60)
    assert report["stopped"] and report["failure"] is None, report
    truth = server.sim.true_pose()
    assert math.hypot(truth.x - 1.8, truth.y - 0.9) <= 0.35  # inside the target circle
    assert time.monotonic() - started < 45.0


def test_server_watchdog_stops_a_silent_client(server):
    with socket.create_connection(parse_listen(server.url.removeprefix("arcos://"))) as sock:
        sock.settimeout(1.0)
        reader = codec.PacketReader()
        for number in (codec.SYNC0, codec.SYNC1, codec.SYNC2):
            sock.sendall(codec.command(number))
            replies: list[bytes] = []
            while not replies:
                replies = reader.feed(sock.recv(4096))
            assert replies[0][0] == number
        for packet in (codec.command(codec.OPEN), codec.command(codec.ENABLE, 1),
                       codec.command(codec.VEL, 200)):
            sock.sendall(packet)
        time.sleep(1.5)
        assert server.sim.motion.velocity().forward > 0.0  # still driving after 1.5 s
        time.sleep(1.0)
        assert server.sim.motion.velocity() == STILL  # stopped after 2 s of silence
        assert server.sips_sent >= 20
