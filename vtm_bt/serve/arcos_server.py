"""The simulator served as a Pioneer speaking ARCOS over TCP, as MobileSim does, to ARIA's reading.

The served robot is a Pioneer of the model it announces (``model``, default ``p3dx-sh``; see
vtm_bt.protocols.pioneer_models): the SYNC2 echo names it ("vtm-bt-sim", class "Pioneer",
subclass = the model), CONFIG is answered with the configuration packet (0x20: the model, the
simulated robot's top speeds, the present limits), and every SIP is in that model's units (its
DistConvFactor, AngleConvFactor, VelConvFactor and RangeConvFactor), so that ARIA, loading the
model's parameter file, reads true millimetres and degrees.

One client at a time, as a robot's serial port: others wait in the listen queue. A client that
has not synced and sent OPEN within ``handshake_timeout`` (5 s) is dropped, and a client that
hangs up, resets or dies at any point only ends its own session: the port goes on to the next.
OPEN starts a standard SIP every 100 ms of wall time. A client silent for more than 2 s (no
PULSE nor any other command) has its robot stopped, as the ARCOS watchdog does; a client that
disconnects has it stopped too. The cameras are served beside it as MJPEG streams
(vtm_bt.serve.camera_stream).

Motion (vtm_bt.serve.pioneer_firmware): ARCOS' independent translation (VEL, MOVE) and rotation
(RVEL, HEAD, DHEAD) channels, SETV / SETRV / SETA / SETRA limits, STOP (both channels, at the
deceleration), ESTOP and ENABLE, run in steps of 10 ms of simulated time against the SimDriver's
physics, which runs in wall time scaled by ``speed`` (simulated seconds per wall second). SETO
zeroes the odometry; SONAR 0/1 switches the sonars off / on.

Sensors: the SIP pose is the wheel encoders' odometry (the body's true forward travel and
rotation, with a calibration error drawn from the seed: a blocked robot's odometry stops), in
the world frame (it starts at the world's start pose); the wheel velocities are the encoders';
the stall word has both wheel-stall bits set (0x0101) when the simulator's ``bumped()`` says the
body hit something or was driven into it since the last SIP (resting against a wall is no
stall). The sonars are the model's ring (SonarUnit positions), fired one per bank every 40 ms
of simulated time; a SIP carries those fired since the last, each the nearest hit in its 30-degree
cone (5000 mm: no echo).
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

from vtm_bt import __version__
from vtm_bt.drivers.sim import SimDriver
from vtm_bt.errors import InputError
from vtm_bt.geometry import Pose
from vtm_bt.protocols import arcos as codec
from vtm_bt.protocols.pioneer_models import DEFAULT_MODEL, MODELS, SONAR_CONE, PioneerModel
from vtm_bt.robots import PIONEER, RangeSensor
from vtm_bt.serve.camera_stream import MjpegServer
from vtm_bt.serve.pioneer_firmware import (
    ROT_ACCEL,
    TRANS_ACCEL,
    Encoders,
    MotionControl,
    SonarCycle,
)
from vtm_bt.world.ranges import read_ranges
from vtm_bt.world.spec import WorldSpec

SIP_PERIOD = 0.1  # wall seconds between SIPs
WATCHDOG = 2.0  # wall seconds of client silence before the robot is stopped
HANDSHAKE_TIMEOUT = 5.0  # wall seconds a new client has to complete SYNC0-2 and OPEN
CONTROL_PERIOD = 0.01  # simulated seconds per step of the motion control
SONAR_MAX_MM = 5000  # the reading of a sonar that heard no echo
NAME, CLASS = "vtm-bt-sim", "Pioneer"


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


def sonar_ring(model: PioneerModel) -> dict[int, RangeSensor]:
    """The model's sonars as range sensors (body frame, metres), by sonar number."""
    return {number: RangeSensor(f"sonar{number}", x=unit[0] / 1000.0, y=unit[1] / 1000.0,
                                yaw=math.radians(unit[2]), fov=SONAR_CONE, rays=5,
                                min_range=0.1, max_range=SONAR_MAX_MM / 1000.0)
            for number, unit in enumerate(model.sonars) if unit is not None}


class ArcosServer:
    """A simulated Pioneer behind an ARCOS TCP port, with its cameras over HTTP.

    Args:
        world: the world to simulate.
        listen: ``HOST:PORT`` to listen on; port 0 picks a free one (see ``url``).
        seed: the run seed (the simulator's, and the wheels' calibration error).
        speed: simulated seconds per wall second.
        camera_fps: frames per second rendered while a camera stream is read.
        model: the Pioneer model announced and spoken (a key of ``pioneer_models.MODELS``).
        handshake_timeout: wall seconds a new client has to sync and OPEN before it is dropped.

    Attributes:
        url: ``arcos://HOST:PORT`` actually listened on.
        camera_urls: one ``http://HOST:PORT/<camera>.mjpg`` per robot camera.
        sim: the simulated robot (tests read ``sim.true_pose()``).
        encoders: the wheel odometry the SIPs report.
        sips_sent, bad_packets, clients_dropped: counters of the traffic so far.
        commands: how many of each command number arrived after the handshake.
    """

    def __init__(self, world: WorldSpec, listen: str = "127.0.0.1:8101", seed: int = 0,
                 speed: float = 1.0, camera_fps: float = 10.0, model: str = DEFAULT_MODEL,
                 handshake_timeout: float = HANDSHAKE_TIMEOUT) -> None:
        if model not in MODELS:
            raise InputError("--model", None, f"one of {', '.join(MODELS)}, got {model!r}")
        host, port = parse_listen(listen)
        self.robot = PIONEER
        self.model = MODELS[model]
        self.sim = SimDriver(world, self.robot, seed=seed)
        self.speed = speed
        self.handshake_timeout = handshake_timeout
        rng = np.random.default_rng([world.seed, seed, 0xA4C05])
        noise = self.robot.noise
        self.encoders = Encoders(self.sim.true_pose(),
                                 1.0 + float(rng.normal(0.0, noise.distance_frac)),
                                 1.0 + float(rng.normal(0.0, noise.turn_frac)))
        self._measured = (0.0, 0.0)  # the encoders' last forward and turning speeds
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
        self._sonars = sonar_ring(self.model)
        self._client: socket.socket | None = None
        self._threads: list[threading.Thread] = []
        self.sips_sent = 0
        self.bad_packets = 0
        self.clients_dropped = 0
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
            left = min(now - last, 0.1) * self.speed
            last = now
            with self._lock:
                while left > 1e-9:
                    self._control_step(min(left, CONTROL_PERIOD))
                    left -= CONTROL_PERIOD

    def _control_step(self, dt: float) -> None:
        """One step of the firmware: wheel speeds from the channels, the physics, the wheels'
        odometry and the sonar banks."""
        forward, turning = self.control.step(dt, self.encoders.pose)
        self.sim.set_velocity(forward, turning)
        before = self.sim.true_pose()
        self.sim.advance(dt)
        odo_before = self.encoders.pose
        self.encoders.update(before, self.sim.true_pose())
        odo = self.encoders.pose
        travelled = math.hypot(odo.x - odo_before.x, odo.y - odo_before.y)
        self._measured = (math.copysign(travelled, forward) / dt,
                          math.remainder(odo.theta - odo_before.theta, 2.0 * math.pi) / dt)
        self.sonar_cycle.advance(dt)

    def _grab(self) -> dict[str, np.ndarray]:
        with self._lock:
            return {frame.camera: frame.image for frame in self.sim.capture()}

    # --- the ARCOS port ------------------------------------------------------------------

    def _accept(self) -> None:
        """Serve one client at a time; others wait in the listen queue. Whatever a client
        does (hang up mid-handshake, die, send junk), the port goes on to the next one."""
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
            except OSError:
                self.clients_dropped += 1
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
            now = time.monotonic()
            if not session.opened and now - session.accepted > self.handshake_timeout:
                self.clients_dropped += 1
                return
            wait = max(0.0, next_sip - now) if session.opened else 0.2
            ready, _, _ = select.select([conn], [], [], wait)
            chunk = conn.recv(4096) if ready else None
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
                    self.control.emergency_stop()
            if session.opened and now >= next_sip:
                conn.sendall(self._sip())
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
        elif cmd.number == codec.CONFIG:
            conn.sendall(self._config())
        elif session.opened:
            with self._lock:
                self._motion_command(cmd)

    def _sync(self, conn: socket.socket, session: _Session, number: int) -> None:
        if number != session.sync_state:  # out of step: start over (a SYNC0 starts it anew)
            session.sync_state = 0
            if number != codec.SYNC0:
                return
        reply = (codec.sync2_reply(NAME, CLASS, self.model.name) if number == codec.SYNC2
                 else codec.command(number))
        conn.sendall(reply)
        session.sync_state += 1

    def _reset_motion(self) -> None:
        self.control = MotionControl(self.robot.walk_speed, self.robot.turn_speed)
        self.sonar_cycle = SonarCycle(sorted(self._sonars))
        self._sonar_on = True

    def _motion_command(self, cmd: codec.Command) -> None:
        """Commands in ARCOS units (mm, mm/s, degrees, deg/s) into the motion control."""
        arg = cmd.arg if isinstance(cmd.arg, int) else 0
        number, control = cmd.number, self.control
        if number == codec.ENABLE:
            control.enable(arg != 0)
        elif number in (codec.SETV, codec.SETRV):
            control.set_max("trans" if number == codec.SETV else "rot",
                            arg / 1000.0 if number == codec.SETV else math.radians(arg))
        elif number == codec.SETA:
            control.set_accel("trans", arg / 1000.0)
        elif number == codec.SETRA:
            control.set_accel("rot", math.radians(arg))
        elif number == codec.SETO:
            self.encoders.pose = Pose(0.0, 0.0, 0.0)
        elif number == codec.SONAR:
            self._sonar_on = arg != 0
        elif number == codec.STOP:
            control.stop()
        elif number == codec.ESTOP:
            control.emergency_stop()
        elif number == codec.VEL:
            control.velocity("trans", arg / 1000.0)
        elif number == codec.RVEL:
            control.velocity("rot", math.radians(arg))
        elif number == codec.MOVE:
            control.move(arg / 1000.0, self.encoders.pose)
        elif number == codec.HEAD:
            control.heading(math.radians(arg))
        elif number == codec.DHEAD:
            control.heading(self.encoders.pose.theta + math.radians(arg))

    def _config(self) -> bytes:
        """The configuration packet: the model, the simulated robot's speeds and the motion
        control's present limits, in ARCOS units."""
        with self._lock:
            trans, rot = self.control.trans, self.control.rot
            values: dict[str, int | str] = {
                "type": CLASS, "subtype": self.model.name, "serial": NAME, "name": NAME,
                "rot_vel_top": round(math.degrees(rot.top)),
                "trans_vel_top": round(trans.top * 1000.0),
                "rot_accel_top": round(math.degrees(ROT_ACCEL)),
                "trans_accel_top": round(TRANS_ACCEL * 1000.0),
                "sip_cycle": round(SIP_PERIOD * 1000.0), "watchdog": round(WATCHDOG * 1000.0),
                "front_sonar": int(any(n < 8 for n in self._sonars)),
                "rear_sonar": int(any(n >= 8 for n in self._sonars)),
                "rot_vel_max": round(math.degrees(rot.max_speed)),
                "trans_vel_max": round(trans.max_speed * 1000.0),
                "rot_accel": round(math.degrees(rot.accel)),
                "rot_decel": round(math.degrees(rot.decel)),
                "trans_accel": round(trans.accel * 1000.0),
                "trans_decel": round(trans.decel * 1000.0),
                "sonar_cycle": round(self.sonar_cycle.period * 1000.0),
                "low_battery": 110, "shutdown_volts": 105,
                "firmware": f"vtm-bt {__version__}",
            }
        return codec.encode_config(values)

    def _sip(self) -> bytes:
        """The standard SIP in the model's units (see pioneer_models)."""
        model = self.model
        with self._lock:
            odo = self.encoders.pose
            forward, turning = self._measured
            moving = self.control.moving
            stall = 0x0101 if self.sim.bumped() else 0
            fired = self.sonar_cycle.take() if self._sonar_on else []
            sensors = [self._sonars[n] for n in fired]
            readings = read_ranges(self.sim.physics, self.sim.true_pose(), sensors)
        sonars = tuple((n, round(min(readings[s.name] * 1000.0, SONAR_MAX_MM) / model.range_conv))
                       for n, s in zip(fired, sensors, strict=True))
        fwd_mm, half_track = forward * 1000.0, 1.0 / model.diff_conv
        theta = codec.angle_units(odo.theta, model.angle_conv)
        sip = codec.Sip(moving=moving, x=round(odo.x * 1000.0 / model.dist_conv),
                        y=round(odo.y * 1000.0 / model.dist_conv), theta=theta,
                        left_vel=round((fwd_mm - turning * half_track) / model.vel_conv),
                        right_vel=round((fwd_mm + turning * half_track) / model.vel_conv),
                        stall=stall, control=theta, flags=int(self.control.enabled),
                        sonars=sonars, rot_vel=round(math.degrees(turning) * 10.0))
        return codec.encode_sip(sip)


@dataclasses.dataclass
class _Session:
    """One client connection's protocol state."""

    sync_state: int = 0  # the next SYNC number expected; 3 = synced
    opened: bool = False
    closed: bool = False
    watchdog: bool = False  # the watchdog stopped the robot since the last command
    heard: float = dataclasses.field(default_factory=time.monotonic)
    accepted: float = dataclasses.field(default_factory=time.monotonic)

    @property
    def synced(self) -> bool:
        return self.sync_state >= 3


def _shutdown(conn: socket.socket) -> None:
    with contextlib.suppress(OSError):
        conn.shutdown(socket.SHUT_RDWR)
    conn.close()
