"""The served Pioneer as ARIA reads it: facts from ARIA's sources (ArRobot::processMotorPacket,
ArRobot::stateReflector, ArRobotConfigPacketReader, params/p3dx*.p), checked with raw ARCOS
clients written with the project's own codec, and the port's availability under bad clients."""

from __future__ import annotations

import socket
import time
from collections.abc import Callable

import pytest

from vtm_bt.drivers.arcos import ArcosDriver
from vtm_bt.drivers.base import wait_until_idle
from vtm_bt.errors import InputError
from vtm_bt.protocols import arcos as codec
from vtm_bt.serve.arcos_server import ArcosServer
from vtm_bt.world.loader import load_world

# A 4 x 2 m room; the robot at (1, 1) facing east (+x).
ROOM = """
world: {name: room, size: [4.0, 2.0], wall_height: 2.0, seed: 1}
walls:
  - points: [[0, 0], [4, 0], [4, 2], [0, 2], [0, 0]]
landmarks:
  - {name: poster, segment: [[1, 1.99], [2, 1.99]], bottom: 0.6, top: 1.4,
     texture: {kind: procedural, seed: 5}}
start: [1.0, 1.0, 0]
paths:
  p:
    route: [[1.0, 1.0], [3.0, 1.0]]
    target: {center: [3.0, 1.0], radius: 0.3}
"""


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    path = tmp_path_factory.mktemp("room") / "room.yaml"
    path.write_text(ROOM)
    return load_world(path)


def serve(room, **kw) -> ArcosServer:
    server = ArcosServer(room, "127.0.0.1:0", **kw)
    server.start()
    return server


class Client:
    """A bare ARCOS client: syncs, opens, sends commands, collects SIPs and other packets."""

    def __init__(self, server: ArcosServer, open_: bool = True) -> None:
        host, port = server.url.removeprefix("arcos://").rsplit(":", 1)
        self.sock = socket.create_connection((host, int(port)), timeout=2.0)
        self.reader = codec.PacketReader()
        self.packets: list[bytes] = []
        for number in (codec.SYNC0, codec.SYNC1, codec.SYNC2):
            self.send(number)
            self.sync2 = self.wait(lambda p, n=number: p[0] == n)
        if open_:
            self.send(codec.OPEN)
            self.send(codec.ENABLE, 1)

    def send(self, number: int, arg: int | None = None) -> None:
        self.sock.sendall(codec.command(number, arg))

    def wait(self, match, timeout: float = 2.0) -> bytes:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for packet in self.packets:
                if match(packet):
                    self.packets.remove(packet)
                    return packet
            self.packets += self.reader.feed(self.sock.recv(4096))
        raise AssertionError("no such packet")

    def sip(self) -> codec.Sip:
        return codec.decode_sip(self.wait(codec.is_sip))

    def sips_until(self, condition: Callable[[codec.Sip], bool], timeout: float
                   ) -> list[codec.Sip]:
        """SIPs (each followed by a PULSE) up to the first that meets ``condition``; fails the
        test when none has within ``timeout`` seconds of wall time."""
        out = []
        deadline = time.monotonic() + timeout
        while not out or not condition(out[-1]):
            assert time.monotonic() < deadline, f"no such SIP within {timeout} s"
            out.append(self.sip())
            self.send(codec.PULSE)
        return out

    def sips_for(self, seconds: float, resend: tuple[int, int] | None = None) -> list[codec.Sip]:
        """SIPs for ``seconds`` of wall time, sending ``resend`` (command, arg) after each one
        as ARIA's state reflector re-sends HEAD or RVEL every cycle."""
        out = []
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            out.append(self.sip())
            if resend:
                self.send(*resend)
            else:
                self.send(codec.PULSE)
        return out

    def close(self) -> None:
        self.sock.close()


def test_the_announced_model_has_millimetre_units_and_config_is_answered(room):
    server = serve(room)
    client = Client(server, open_=False)
    assert codec.decode_sync2(client.sync2) == ("vtm-bt-sim", "Pioneer", "p3dx-sh")
    client.send(codec.CONFIG, 1)
    config = codec.decode_config(client.wait(lambda p: p[0] == codec.CONFIG_PACKET))
    assert config["type"] == "Pioneer" and config["subtype"] == "p3dx-sh"
    # the simulated Pioneer's top speeds (0.3 m/s, 60 deg/s), as the robot spec has them
    assert (config["trans_vel_top"], config["rot_vel_top"]) == (300, 60)
    assert config["sip_cycle"] == 100 and config["watchdog"] == 2000
    assert config["front_sonar"] == 1 and config["rear_sonar"] == 1
    client.send(codec.OPEN)
    sip = client.sip()
    # the first SIP holds the start pose in mm (p3dx-sh: DistConvFactor 1) ...
    assert (sip.x, sip.y, sip.theta) == (1000, 1000, 0)
    # ... and two battery fields that ARIA reads as tenths of a volt: 12.5 V, not 125 V
    assert sip.battery == 125 and sip.real_battery == 125
    client.close()
    server.close()


def test_a_p3dx_counts_in_its_own_units_and_the_driver_reads_them_as_aria(room):
    server = serve(room, model="p3dx", speed=10.0)
    client = Client(server)
    sip = client.sip()
    assert (sip.x, sip.y) == (round(1000 / 0.485), round(1000 / 0.485))  # p3dx.p: 0.485 mm
    client.close()
    driver = ArcosDriver(server.url, [])
    assert driver.model.name == "p3dx" and "handshake" not in driver.description
    assert (driver.odometry().x, driver.odometry().y) == pytest.approx((1.0, 1.0), abs=0.001)
    driver.walk(0.3)
    wait_until_idle(driver, timeout=5.0, period=0.01)
    # The SIP that ends the move may precede the encoders' last update: wait for the next one.
    deadline = time.monotonic() + 2.0
    while (abs(driver.odometry().x - server.encoders.pose.x) > 0.001
           and time.monotonic() < deadline):
        time.sleep(0.02)
    wheels = server.encoders.pose
    assert driver.odometry().x == pytest.approx(wheels.x, abs=0.001)  # 0.485 mm resolution
    assert driver.odometry().x == pytest.approx(1.3, abs=0.003)
    driver.close()
    server.close()


def test_head_resent_every_cycle_does_not_stop_vel(room):
    server = serve(room, speed=4.0)
    client = Client(server)
    client.send(codec.VEL, 200)
    sips = client.sips_for(1.0, resend=(codec.HEAD, 0))  # 4 s simulated
    travelled = sips[-1].x - sips[0].x
    # 200 mm/s after a 0.67 s ramp at 300 mm/s^2: about 0.7 m in the ~3.6 s between the SIPs
    assert travelled > 600
    assert all(s.left_vel > 0 for s in sips[-5:])  # never stop-go
    client.close()
    server.close()


def test_move_completes_while_head_is_resent_and_stop_stops_both_channels(room):
    server = serve(room, speed=10.0)
    client = Client(server)
    start = client.sip().x
    client.send(codec.MOVE, 500)
    sips = client.sips_for(1.5, resend=(codec.HEAD, 0))
    assert sips[-1].x - start == pytest.approx(500, abs=2)
    assert not sips[-1].moving
    client.send(codec.VEL, 200)
    client.send(codec.RVEL, 20)
    moving = client.sips_for(0.5)
    assert moving[-1].left_vel != moving[-1].right_vel  # driving and turning at once
    client.send(codec.STOP)
    stopped = client.sips_for(1.0)[-1]
    assert not stopped.moving and stopped.left_vel == stopped.right_vel == 0
    client.close()
    server.close()


def test_the_sonar_ring_is_the_p3dx_one_and_cycles(room):
    server = serve(room, speed=1.0)
    client = Client(server)
    sips = client.sips_for(1.5)
    seen = {n: r for s in sips for n, r in s.sonars}
    assert set(seen) == set(range(16))  # front ring 0-7 and rear ring 8-15
    # at 1 simulated s per wall s, a bank fires every 40 ms: 2 or 3 per bank per SIP
    assert max(len(s.sonars) for s in sips[1:]) <= 6
    # sonar 0 sits at (69, 136) mm facing +90 deg (left): the north wall (1 cm half-thick)
    # is 2 - 0.01 - 1.136 = 0.854 m away along it (its cone's edges reach further)
    assert seen[0] == pytest.approx(854, abs=3)
    # sonar 11 faces -170 deg from (-255, -27) mm: the west wall at 1 - 0.255 - 0.01 = 0.735 m
    # along x, so 0.735 / cos(10 deg) = 0.746 m along its axis, the cone's nearest ray 0.735 m
    assert seen[11] == pytest.approx(735, abs=5)
    client.close()
    server.close()


def test_a_blocked_robot_stalls_and_its_odometry_stops(room):
    server = serve(room, speed=10.0)
    client = Client(server)
    client.send(codec.VEL, 300)
    # The east wall is 2.74 m ahead: about 9 s simulated, under a second of wall time at 10x
    # (more when the machine is busy): wait for the stall, then compare the last of ten more.
    sips = client.sips_until(lambda sip: sip.stall, timeout=30.0)
    for _ in range(10):
        sips.append(client.sip())
        client.send(codec.PULSE)
    blocked = [s.x for s in sips[-5:]]
    assert max(blocked) - min(blocked) <= 2  # mm: the wheels do not turn, odometry stays
    # it stopped with its 0.26 m radius against the east wall (x = 4 m, 1 cm half-thick):
    # 2.73 m from the start, as the wheels count it (their calibration error included)
    travelled = (4.0 - 0.01 - 0.26 - 1.0) * 1000.0 * server.encoders.distance_scale
    assert blocked[-1] == pytest.approx(1000 + travelled, abs=10)
    client.close()
    server.close()


def test_a_client_that_never_syncs_is_dropped_and_the_next_is_served(room):
    server = serve(room, handshake_timeout=0.5)
    idle = socket.create_connection(("127.0.0.1", int(server.url.rsplit(":", 1)[1])))
    idle.sendall(b"\x01\x02junk")  # a few junk bytes, then nothing
    started = time.monotonic()
    client = Client(server)  # waits in the queue until the idle one is dropped
    assert 0.4 < time.monotonic() - started < 2.0
    assert client.sip() is not None and server.clients_dropped == 1
    client.close()
    idle.close()
    server.close()


def test_the_port_survives_a_queued_client_that_dies(room):
    server = serve(room)
    port = int(server.url.rsplit(":", 1)[1])
    holder = Client(server)  # holds the port and then hangs (reads nothing)
    queued = socket.create_connection(("127.0.0.1", port))
    queued.sendall(codec.command(codec.SYNC0))
    queued.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\x00\x00\x00\x00\x00\x00\x00")
    queued.close()  # dies with a reset while it waits
    holder.close()  # the holder dies too
    driver = ArcosDriver(server.url, [])  # and the next robot program still gets the robot
    assert driver.odometry().x == pytest.approx(1.0, abs=0.001)
    driver.close()
    server.close()


def test_driver_model_override_and_unknown_models(room):
    server = serve(room)
    driver = ArcosDriver(server.url + "?model=p3at-sh", [])
    assert driver.model.name == "p3at-sh" and "?model=" in driver.description
    driver.close()
    server.close()
    with pytest.raises(InputError, match="model"):
        ArcosDriver("arcos://127.0.0.1:1?model=roomba", [])
    with pytest.raises(InputError, match="65535|HOST:PORT"):
        ArcosDriver("arcos://127.0.0.1:99999", [])
    with pytest.raises(InputError, match="--model"):
        ArcosServer(room, "127.0.0.1:0", model="roomba")
