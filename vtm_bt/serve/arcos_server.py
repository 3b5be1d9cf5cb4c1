"""The simulator served as a Pioneer speaking ARCOS over TCP, as MobileSim does.

One client at a time (as a robot's serial port): the SYNC0-2 handshake is echoed (the SYNC2 echo
names the robot "vtm-bt-sim", class "Pioneer", subclass "p3dx"), OPEN starts a standard SIP
every 100 ms of wall time, and the motion commands drive a SimDriver that runs in a background
thread in wall time scaled by ``speed`` (simulated seconds per wall second). A client silent for
more than 2 s (no PULSE nor any other command) has its robot stopped, as the ARCOS watchdog
does; a client that disconnects has it stopped too. The robot's cameras are served beside it as
MJPEG streams (vtm_bt.serve.camera_stream).

Command semantics in the simulator (see vtm_bt.protocols.arcos for the bytes):
- ENABLE 1/0 switches the motors; motion commands are ignored while they are off.
- VEL (mm/s) and RVEL (deg/s) set the two velocity set points, clipped to SETV (mm/s) and SETRV
  (deg/s) and the robot's walk and turn speeds; MOVE (mm), HEAD (absolute odometric heading,
  degrees) and DHEAD (relative, degrees) run a SimDriver walk or turn at the robot's speeds and
  zero the set points; STOP stops everything; SONAR 0/1 switches the sonar readings off / on.
- The SIP pose is the simulator's odometry (dead reckoning of the commanded motion, world frame,
  so it starts at the world's start pose), its velocities the body's true ones; the stall word
  has both wheel-stall bits set (0x0101) when the simulator's ``bumped()`` says the body hit
  something or was driven into it since the last SIP (resting against a wall is no stall).
- Sonars: 8 front sonars, numbered 0 (leftmost) to 7 (rightmost), that split the robot's
  range sensors (for the Pioneer the two halves of the range finder's 57-degree fan, left one
  first) into 4 equal sub-fans each; a reading is the nearest hit in mm (max 5000: none).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import select
import socket
import threading
import time
from collections import Counter

import numpy as np

from vtm_bt.drivers.sim import SimDriver
from vtm_bt.errors import InputError
from vtm_bt.protocols import arcos as codec
from vtm_bt.robots import PIONEER, RangeSensor, RobotSpec
from vtm_bt.serve.camera_stream import MjpegServer
from vtm_bt.world.motion import STILL
from vtm_bt.world.ranges import read_ranges
from vtm_bt.world.spec import WorldSpec

SIP_PERIOD = 0.1  # wall seconds between SIPs
WATCHDOG = 2.0  # wall seconds of client silence before the robot is stopped
SONARS = 8
HALF_TRACK_MM = 190.0  # half the wheel track used for the SIP wheel speeds (a P3-DX's ~0.38 m)
NAME, CLASS, SUBCLASS = "vtm-bt-sim", "Pioneer", "p3dx"


def parse_listen(listen: str) -> tuple[str, int]:
    """``HOST:PORT`` (optionally ``tcp://HOST:PORT``) -> (host, port).

    Raises:
        InputError: naming --listen.
    """
    text = listen.removeprefix("tcp://")
    host, _, port = text.rpartition(":")
    if not host or not port.isdigit() or int(port) > 65535:
        raise InputError("--listen", None, f"HOST:PORT such as 127.0.0.1:8101, got {listen!r}")
    return host, int(port)


def front_sonars(robot: RobotSpec, count: int = SONARS) -> tuple[RangeSensor, ...]:
    """``count`` sonar-like sensors that split the robot's range sensors (left first) into
    equal sub-fans, ``count / len(robot.ranges)`` each, numbered left to right."""
    sensors = sorted(robot.ranges, key=lambda s: -s.yaw)
    per = count // len(sensors)
    out = []
    for sensor in sensors:
        width = sensor.fov / per
        for k in range(per):
            yaw = sensor.yaw + sensor.fov / 2 - width * (k + 0.5)
            out.append(dataclasses.replace(sensor, name=f"sonar{len(out)}", yaw=yaw, fov=width,
                                           rays=max(2, math.ceil(sensor.rays / per))))
    return tuple(out)


class ArcosServer:
    """A simulated Pioneer behind an ARCOS TCP port, with its cameras over HTTP.

    Args:
        world: the world to simulate.
        listen: ``HOST:PORT`` to listen on; port 0 picks a free one (see ``url``).
        seed: the SimDriver's run seed.
        speed: simulated seconds per wall second.
        camera_fps: frames per second rendered while a camera stream is read.

    Attributes:
        url: ``arcos://HOST:PORT`` actually listened on.
        camera_urls: one ``http://HOST:PORT/<camera>.mjpg`` per robot camera.
        sim: the simulated robot (tests read ``sim.true_pose()``).
        sips_sent, bad_packets: counters of the traffic so far.
        commands: how many of each command number arrived after the handshake.
    """

    def __init__(self, world: WorldSpec, listen: str = "127.0.0.1:8101", seed: int = 0,
                 speed: float = 1.0, camera_fps: float = 10.0) -> None:
        host, port = parse_listen(listen)
        self.robot = PIONEER
        self.sim = SimDriver(world, self.robot, seed=seed)
        self.speed = speed
        self._lock = threading.RLock()
        self._closed = threading.Event()
        try:
            self._listener = socket.create_server((host, port))
        except OSError as exc:
            raise InputError("--listen", None, f"an address to listen on ({exc})") from None
        self._listener.settimeout(0.2)
        bound_host, bound_port = self._listener.getsockname()[:2]
        self.url = f"arcos://{bound_host}:{bound_port}"
        self.cameras = MjpegServer([m.name for m in self.robot.cameras], self._grab,
                                   bound_host, 0, fps=camera_fps)
        self.camera_urls = self.cameras.urls
        self._sonars = front_sonars(self.robot)
        self._client: socket.socket | None = None
        self._threads: list[threading.Thread] = []
        self.sips_sent = 0
        self.bad_packets = 0
        self.commands: Counter[int] = Counter()
        self._reset_motion()

    # --- life cycle ----------------------------------------------------------------------

    def start(self) -> None:
        """Start the simulation, the ARCOS port and the camera streams (background threads)."""
        self._grab()  # build the renderer's textures now, not while a camera client waits
        self.cameras.start()
        for target, name in ((self._simulate, "arcos-sim"), (self._accept, "arcos-port")):
            thread = threading.Thread(target=target, name=name, daemon=True)
            thread.start()
            self._threads.append(thread)

    def serve_forever(self) -> None:
        """Block until ``close()`` (or Ctrl-C in the caller)."""
        while not self._closed.wait(0.5):
            pass

    def close(self) -> None:
        """Stop the robot, drop the client, stop serving."""
        self._closed.set()
        client = self._client
        if client is not None:
            _shutdown(client)
        self._listener.close()
        self.cameras.close()
        for thread in self._threads:
            thread.join(timeout=2.0)
        with self._lock:
            self.sim.stop()

    # --- simulation ----------------------------------------------------------------------

    def _simulate(self) -> None:
        last = time.monotonic()
        while not self._closed.wait(0.01):
            now = time.monotonic()
            with self._lock:
                self.sim.advance(min(now - last, 0.1) * self.speed)
            last = now

    def _grab(self) -> dict[str, np.ndarray]:
        with self._lock:
            return {frame.camera: frame.image for frame in self.sim.capture()}

    # --- the ARCOS port ------------------------------------------------------------------

    def _accept(self) -> None:
        while not self._closed.is_set():
            try:
                conn, _ = self._listener.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            self._client = conn
            try:
                self._serve_client(conn)
            finally:
                self._client = None
                _shutdown(conn)
                with self._lock:
                    self.sim.stop()
                    self._reset_motion()

    def _serve_client(self, conn: socket.socket) -> None:
        reader = codec.PacketReader()
        session = _Session()
        next_sip = time.monotonic()
        while not self._closed.is_set() and not session.closed:
            wait = max(0.0, next_sip - time.monotonic()) if session.opened else 0.2
            try:
                ready, _, _ = select.select([conn], [], [], wait)
                chunk = conn.recv(4096) if ready else None
            except (OSError, ValueError):
                return
            if chunk == b"":
                return
            now = time.monotonic()
            if chunk:
                before = reader.bad_packets
                for data in reader.feed(chunk):
                    session.heard = now
                    self._handle(conn, session, data)
                self.bad_packets += reader.bad_packets - before
            if session.opened and now - session.heard > WATCHDOG and not session.watchdog:
                session.watchdog = True
                with self._lock:
                    self.sim.stop()
                    self._reset_motion()
            if session.opened and now >= next_sip:
                try:
                    conn.sendall(self._sip())
                except OSError:
                    return
                self.sips_sent += 1
                next_sip = max(next_sip + SIP_PERIOD, now)

    def _handle(self, conn: socket.socket, session: _Session, data: bytes) -> None:
        try:
            cmd = codec.decode_command(data)
        except ValueError:
            self.bad_packets += 1
            return
        session.watchdog = False
        if not session.synced:
            self._sync(conn, session, cmd.number)
            return
        self.commands[cmd.number] += 1
        if cmd.number == codec.OPEN:
            session.opened = True
        elif cmd.number == codec.CLOSE:
            session.closed = True
        elif session.opened:
            with self._lock:
                self._motion_command(cmd)

    def _sync(self, conn: socket.socket, session: _Session, number: int) -> None:
        if number != session.sync_state:  # out of step: start over (a SYNC0 starts it anew)
            session.sync_state = 0
            if number != codec.SYNC0:
                return
        reply = (codec.sync2_reply(NAME, CLASS, SUBCLASS) if number == codec.SYNC2
                 else codec.command(number))
        conn.sendall(reply)
        session.sync_state += 1

    def _reset_motion(self) -> None:
        self._enabled = False
        self._vel = 0.0  # m/s set point
        self._rvel = 0.0  # rad/s set point
        self._max_v = self.robot.walk_speed
        self._max_w = self.robot.turn_speed
        self._sonar_on = True

    def _motion_command(self, cmd: codec.Command) -> None:
        arg = cmd.arg if isinstance(cmd.arg, int) else 0
        number = cmd.number
        if number == codec.ENABLE:
            self._enabled = arg != 0
            if not self._enabled:
                self.sim.stop()
        elif number == codec.SETV:
            self._max_v = min(abs(arg) / 1000.0, self.robot.walk_speed)
        elif number == codec.SETRV:
            self._max_w = min(math.radians(abs(arg)), self.robot.turn_speed)
        elif number == codec.SONAR:
            self._sonar_on = arg != 0
        elif number == codec.STOP:
            self._vel = self._rvel = 0.0
            self.sim.stop()
        elif not self._enabled:
            return
        elif number in (codec.VEL, codec.RVEL):
            if number == codec.VEL:
                self._vel = float(np.clip(arg / 1000.0, -self._max_v, self._max_v))
            else:
                self._rvel = float(np.clip(math.radians(arg), -self._max_w, self._max_w))
            self.sim.set_velocity(self._vel, self._rvel)
        elif number == codec.MOVE:
            self._vel = self._rvel = 0.0
            self.sim.walk(arg / 1000.0)
        elif number in (codec.HEAD, codec.DHEAD):
            self._vel = self._rvel = 0.0
            turn = math.radians(arg)
            if number == codec.HEAD:
                turn = math.remainder(turn - self.sim.odometry().theta, 2.0 * math.pi)
            self.sim.turn(turn)

    def _sip(self) -> bytes:
        with self._lock:
            odo = self.sim.odometry()
            velocity = self.sim.motion.velocity()
            stall = 0x0101 if self.sim.bumped() else 0
            readings = (read_ranges(self.sim.physics, self.sim.true_pose(), self._sonars)
                        if self._sonar_on else {})
        fwd_mm, w = velocity.forward * 1000.0, velocity.angular
        sonars = tuple((i, round(readings[s.name] * 1000.0)) for i, s in enumerate(self._sonars)
                       if s.name in readings)
        sip = codec.Sip(moving=velocity != STILL, x=round(odo.x * 1000.0),
                        y=round(odo.y * 1000.0), theta=codec.angle_units(odo.theta),
                        left_vel=round(fwd_mm - w * HALF_TRACK_MM),
                        right_vel=round(fwd_mm + w * HALF_TRACK_MM), stall=stall,
                        control=codec.angle_units(odo.theta), flags=int(self._enabled),
                        sonars=sonars, rot_vel=round(math.degrees(w) * 10.0))
        return codec.encode_sip(sip)


@dataclasses.dataclass
class _Session:
    """One client connection's protocol state."""

    sync_state: int = 0  # the next SYNC number expected; 3 = synced
    opened: bool = False
    closed: bool = False
    watchdog: bool = False  # the watchdog stopped the robot since the last command
    heard: float = dataclasses.field(default_factory=time.monotonic)

    @property
    def synced(self) -> bool:
        return self.sync_state >= 3


def _shutdown(conn: socket.socket) -> None:
    with contextlib.suppress(OSError):
        conn.shutdown(socket.SHUT_RDWR)
    conn.close()
