"""A Pioneer over ARCOS (the P2OS/AROS client protocol of ARIA and MobileSim), cameras via OpenCV.

``ArcosDriver("arcos://HOST:PORT[?model=NAME]", cameras)`` connects over TCP (MobileSim's port
8101, or ``vtm-bt serve pioneer``); ``arcos:///dev/ttyUSB0`` over a serial port (9600 baud, the
ARCOS default; needs the optional ``pyserial``). It syncs (SYNC0-2), asks for the configuration
packet (CONFIG, waiting up to 1 s as ARIA does), picks the robot's model (vtm_bt.protocols.
pioneer_models: ``?model=`` first, else the configuration packet's subtype, else the SYNC2
subclass; an unknown model is an error that lists the known ones) and says which in
``description``; then it sends OPEN, ENABLE 1 and the maximum speeds (SETV, SETRV from the robot
spec), a reader thread parses every SIP (resynchronising on garbage, see
vtm_bt.protocols.arcos) and a PULSE goes out every 0.5 s. Every SIP field is read through the
model's conversion factors (a p3dx counts 0.485 mm per position unit, a p3dx-sh 1 mm).

Motion: ``walk`` sends MOVE (mm) and is done when the odometry has covered the distance (within
3 mm) or the robot reports it stopped after moving (blocked, or a real robot's own position
control ending short); ``turn`` sends HEAD (the absolute odometric heading, integer degrees) and
is done when the SIP heading is within 1 degree of it, or likewise stopped. A robot that never
reports moving is taken as done 0.5 s after the command. ``set_velocity`` sends VEL and RVEL;
``stop`` sends STOP.

Sensors: ``odometry()`` is the SIP pose (position units x DistConvFactor -> mm -> m, angle
units x AngleConvFactor -> rad, the 15-bit counters unwrapped); ``bumped()`` any stall or bumper
bit seen since the last call; ``ranges()`` maps the model's sonars onto ``robot.ranges``: each
range sensor reads the nearest echo of the sonars whose 30-degree beam overlaps its fan (for the
Pioneer on a P3-DX ring, rangefinder_left = sonars 2 and 3 at 30 and 10 degrees,
rangefinder_right = sonars 4 and 5), the echo placed on the sonar's axis and measured from the
range sensor's origin, clipped to its [min_range, max_range]. A sonar never read counts as
max_range.

Cameras: one OpenCV capture source per robot camera, in ``robot.cameras`` order: a file path
(read frame by frame: a recorded run), a device index ("0") or a URL (an MJPEG stream); a live
source is read continuously by its own thread and ``capture()`` returns the first frame grabbed
after the call (so it never shows the robot before its last motion).

Faults: once no SIP has arrived for ``timeout`` seconds, or the link closed, every call raises
DriverError ("arcos: no SIP for 2.0 s") except ``odometry()``, ``now()`` (the last known values,
for the report), ``stop()`` (it still tries to send STOP) and ``close()``, which never raise.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import socket
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol
from urllib.parse import parse_qs

import cv2
import numpy as np

from vtm_bt.errors import DriverError, InputError
from vtm_bt.geometry import Pose
from vtm_bt.protocols import arcos as codec
from vtm_bt.protocols.pioneer_models import (
    MODELS,
    SONAR_CONE,
    PioneerModel,
    SonarUnit,
    model_named,
)
from vtm_bt.robots import PIONEER, RangeSensor, RobotSpec
from vtm_bt.vision.model import Frame

PULSE_PERIOD = 0.5  # seconds between PULSEs
WALK_TOLERANCE = 0.003  # metres short of a walk's distance that count as arrived
TURN_TOLERANCE = math.radians(1.0)
NEVER_MOVED = 0.5  # seconds after which a robot that never reported moving is done
SERIAL_BAUD = 9600
CONFIG_WAIT = 1.0  # seconds to wait for the configuration packet, as ARIA does

log = logging.getLogger(__name__)


class _Link(Protocol):
    def read(self) -> bytes | None: ...  # None: nothing yet; b"": closed
    def write(self, data: bytes) -> None: ...
    def close(self) -> None: ...


class _SocketLink:
    def __init__(self, host: str, port: int, timeout: float) -> None:
        self._sock = socket.create_connection((host, port), timeout=timeout)
        self._sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._sock.settimeout(0.05)

    def read(self) -> bytes | None:
        try:
            return self._sock.recv(4096)
        except TimeoutError:
            return None

    def write(self, data: bytes) -> None:
        self._sock.sendall(data)

    def close(self) -> None:
        with contextlib.suppress(OSError):
            self._sock.shutdown(socket.SHUT_RDWR)
        self._sock.close()


class _SerialLink:
    def __init__(self, device: str) -> None:
        try:
            import serial  # pyserial, optional: only serial ports need it
        except ImportError:
            raise DriverError("arcos: serial ports need pyserial (pip install "
                              "'vtm-bt[arcos]')") from None
        try:
            self._port = serial.Serial(device, SERIAL_BAUD, timeout=0.05)
        except (serial.SerialException, OSError) as exc:
            raise DriverError(f"arcos: cannot open {device}: {exc}") from None

    def read(self) -> bytes | None:
        return self._port.read(self._port.in_waiting or 1) or None

    def write(self, data: bytes) -> None:
        self._port.write(data)

    def close(self) -> None:
        self._port.close()


def parse_arcos_url(url: str) -> tuple[str, str | None]:
    """Split a driver URL into its link (``HOST:PORT`` or ``/dev/...``) and the ``?model=``.

    Raises:
        InputError: for a malformed URL, a port outside 1-65535, an unknown option or model.
    """
    expected = "arcos://HOST:PORT[?model=NAME] or arcos:///dev/PORT[?model=NAME]"
    rest, _, query = url.removeprefix("arcos://").partition("?")
    options = parse_qs(query, keep_blank_values=True) if query else {}
    if set(options) - {"model"} or any(len(v) != 1 for v in options.values()):
        raise InputError("--driver", None, f"{expected} (the only option is model), got {url!r}")
    model = options["model"][0] if options else None
    if model is not None and model.strip().lower() not in MODELS:
        raise InputError("--driver", None, f"a model among {', '.join(MODELS)} in ?model=, "
                                           f"got {model!r}")
    if not rest.startswith("/"):
        host, _, port = rest.rpartition(":")
        if not host or not port.isdigit() or not 0 < int(port) < 65536:
            raise InputError("--driver", None, f"{expected}, got {url!r}")
    return rest, model


def _open_link(link: str, timeout: float) -> _Link:
    if link.startswith("/"):
        return _SerialLink(link)
    host, _, port = link.rpartition(":")
    try:
        return _SocketLink(host, int(port), timeout)
    except OSError as exc:
        raise DriverError(f"arcos: cannot reach {host}:{port}: {exc}") from None


@dataclass
class _Goal:
    """A walk or turn under way: where it ends and what the robot reported since."""

    kind: str  # "walk" | "turn"
    start: Pose
    amount: float  # metres (walk) or the absolute target heading, radians (turn)
    sent: float  # monotonic time the command went out
    sips_at_send: int
    seen_moving: bool = False


class _Camera:
    """One OpenCV capture source: files read on demand, live sources by a grabber thread."""

    def __init__(self, source: str, timeout: float) -> None:
        self.source = source
        self.timeout = timeout
        self.live = not os.path.isfile(source)
        target: Any = int(source) if source.isdigit() else source
        params = [cv2.CAP_PROP_OPEN_TIMEOUT_MSEC, int(timeout * 1000),
                  cv2.CAP_PROP_READ_TIMEOUT_MSEC, int(timeout * 1000)]
        self._cap = cv2.VideoCapture(target, cv2.CAP_ANY, params)
        if not self._cap.isOpened():
            raise DriverError(f"arcos: camera source {source!r} cannot be opened")
        self._cond = threading.Condition()
        self._latest: np.ndarray | None = None
        self._count = 0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        if self.live:
            self._thread = threading.Thread(target=self._grab_loop, daemon=True,
                                            name=f"camera {source}")
            self._thread.start()

    def _grab_loop(self) -> None:
        while not self._stop.is_set():
            ok, image = self._cap.read()
            if not ok:
                self._stop.wait(0.05)
                continue
            with self._cond:
                self._latest = image
                self._count += 1
                self._cond.notify_all()

    @property
    def count(self) -> int:
        """How many frames the grabber thread has read so far."""
        with self._cond:
            return self._count

    def read(self, after: int, alive: Any) -> np.ndarray:
        """The next frame (files) or the first frame grabbed after the ``after``-th (live);
        ``alive`` is called while waiting and raises when the robot is gone."""
        if not self.live:
            ok, image = self._cap.read()
            if not ok:
                raise DriverError(f"arcos: camera source {self.source!r} returned no frame")
            return image
        deadline = time.monotonic() + self.timeout
        with self._cond:
            while self._count <= after:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise DriverError(f"arcos: camera source {self.source!r} returned no frame "
                                      f"for {self.timeout:.1f} s")
                self._cond.wait(min(left, 0.1))
                alive()
            assert self._latest is not None
            return self._latest

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=self.timeout + 1.0)
        self._cap.release()


def _choose_model(override: str | None, subclass: str,
                  config: dict[str, int | str] | None) -> tuple[PioneerModel, str]:
    """The robot's model and where it came from: ``?model=`` first, then the configuration
    packet's subtype, then the SYNC2 subclass.

    Raises:
        DriverError: when none of them names a known model.
    """
    if override is not None:
        return model_named(override), "the ?model= option"
    told = str(config.get("subtype", "")) if config else ""
    for name, source in ((told, "the configuration packet"), (subclass, "the handshake")):
        if name.strip().lower() in MODELS:
            return MODELS[name.strip().lower()], source
    said = told or subclass or "nothing"
    raise DriverError(f"arcos: the robot's model is {said!r}, not one the driver knows "
                      f"({', '.join(MODELS)}); give the closest with ?model=NAME")


def sonar_groups(model: PioneerModel, robot: RobotSpec
                 ) -> dict[str, list[tuple[int, SonarUnit]]]:
    """For each range sensor of ``robot``, the model's sonars whose beam (SONAR_CONE wide)
    overlaps the sensor's fan, as (number, unit).

    Raises:
        DriverError: when a range sensor has no sonar looking into its fan.
    """
    groups: dict[str, list[tuple[int, SonarUnit]]] = {}
    for sensor in robot.ranges:
        reach = sensor.fov / 2.0 + SONAR_CONE / 2.0
        groups[sensor.name] = [
            (n, unit) for n, unit in enumerate(model.sonars) if unit is not None
            and abs(math.remainder(math.radians(unit[2]) - sensor.yaw, 2.0 * math.pi)) < reach]
        if not groups[sensor.name]:
            raise DriverError(f"arcos: no sonar of the {model.name} looks into the fan of "
                              f"range sensor '{sensor.name}'")
    return groups


def _distance_from(sensor: RangeSensor, unit: SonarUnit, echo: float) -> float:
    """Metres from the range sensor's origin to the point a sonar (at ``unit``, in mm and
    degrees) heard its echo, ``echo`` metres ahead of it."""
    heading = math.radians(unit[2])
    x = unit[0] / 1000.0 + echo * math.cos(heading)
    y = unit[1] / 1000.0 + echo * math.sin(heading)
    return math.hypot(x - sensor.x, y - sensor.y)


class ArcosDriver:
    """The Driver of a robot speaking ARCOS (see the module docstring).

    Args:
        url: ``arcos://HOST:PORT`` or ``arcos:///dev/ttyUSB0``.
        cameras: OpenCV capture sources, one per camera of ``robot.cameras``, in that order;
            may be empty (then ``capture()`` raises).
        robot: the robot spec (cameras, range sensors, speeds).
        timeout: seconds without a SIP (or a camera frame) before calls raise DriverError;
            also the connection's time limit.

    Raises:
        DriverError: when the robot or a camera cannot be reached.
        InputError: for a malformed URL or a wrong number of camera sources.
    """

    def __init__(self, url: str, cameras: Sequence[str], robot: RobotSpec = PIONEER,
                 timeout: float = 2.0) -> None:
        if cameras and len(cameras) != len(robot.cameras):
            raise InputError("--camera", None, f"one source per camera of the {robot.name} "
                                               f"({', '.join(m.name for m in robot.cameras)}), "
                                               f"got {len(cameras)}")
        self.robot = robot
        self.url = url
        link, override = parse_arcos_url(url)
        self.timeout = timeout
        self._t0 = time.monotonic()
        self._state = threading.Lock()
        self._send_lock = threading.Lock()
        self._reader = codec.PacketReader()
        self._sonars: dict[int, float] = {}
        self._sip: codec.Sip | None = None
        self._sip_time = 0.0
        self.sips = 0
        self._bumped = False
        self._goal: _Goal | None = None
        self._dead: str | None = None
        self._closing = threading.Event()
        self._cameras: list[_Camera] = []
        self._link = _open_link(link, timeout)
        try:
            self.robot_name, _, subclass = self._handshake()
            self.config = self._request_config()
            self.model, source = _choose_model(override, subclass, self.config)
            self._odometer = codec.Odometer(self.model.dist_conv, self.model.angle_conv)
            self._sonar_groups = sonar_groups(self.model, robot)
            self.description = (f"arcos: robot {self.robot_name!r}, model {self.model.name} "
                                f"(from {source})")
            log.info(self.description)
            self._send(codec.command(codec.OPEN, 1))
            self._send(codec.command(codec.ENABLE, 1))
            self._send(codec.command(codec.SETV, round(robot.walk_speed * 1000)))
            self._send(codec.command(codec.SETRV, round(math.degrees(robot.turn_speed))))
            self._thread = threading.Thread(target=self._read_loop, name="arcos-reader",
                                            daemon=True)
            self._thread.start()
            self._wait_first_sip()
            self._cameras = [_Camera(source, timeout) for source in cameras]
        except BaseException:
            self.close()
            raise

    # --- link ----------------------------------------------------------------------------

    def _send(self, packet: bytes) -> None:
        with self._send_lock:
            self._link.write(packet)

    def _packets(self, deadline: float) -> list[bytes]:
        """Packets read until at least one arrives or ``deadline`` passes (handshake only)."""
        while time.monotonic() < deadline:
            chunk = self._link.read()
            if chunk == b"":
                raise DriverError(f"arcos: {self.url} closed the connection while connecting")
            if chunk:
                packets = self._reader.feed(chunk)
                if packets:
                    return packets
        return []

    def _handshake(self) -> tuple[str, ...]:
        """SYNC0, SYNC1, SYNC2 until each is echoed (ARIA's sequence); the SYNC2 echo's
        (name, class, subclass)."""
        deadline = time.monotonic() + self.timeout
        state = codec.SYNC0
        while time.monotonic() < deadline:
            self._send(codec.command(state))
            for data in self._packets(min(deadline, time.monotonic() + 0.5)):
                if codec.is_sip(data):  # an old connection is still open: close it, resync
                    self._send(codec.command(codec.CLOSE, 1))
                    state = codec.SYNC0
                    break
                if data[0] != state:
                    state = codec.SYNC0
                    break
                if state == codec.SYNC2:
                    return codec.decode_sync2(data)
                state += 1
                break
        raise DriverError(f"arcos: no ARCOS handshake from {self.url} within "
                          f"{self.timeout:.1f} s")

    def _request_config(self) -> dict[str, int | str] | None:
        """CONFIG, and the configuration packet if it comes within CONFIG_WAIT (as ARIA
        waits); None from a robot that sends none."""
        self._send(codec.command(codec.CONFIG, 1))
        deadline = time.monotonic() + min(CONFIG_WAIT, self.timeout)
        while time.monotonic() < deadline:
            for data in self._packets(deadline):
                if data[:1] == bytes([codec.CONFIG_PACKET]):
                    with contextlib.suppress(ValueError):
                        return codec.decode_config(data)
        return None

    def _wait_first_sip(self) -> None:
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            with self._state:
                if self._sip is not None or self._dead:
                    break
            time.sleep(0.01)
        self._check()

    def _read_loop(self) -> None:
        last_pulse = time.monotonic()
        while not self._closing.is_set():
            try:
                chunk = self._link.read()
                if time.monotonic() - last_pulse >= PULSE_PERIOD:
                    self._send(codec.command(codec.PULSE))
                    last_pulse = time.monotonic()
            except (OSError, ValueError) as exc:
                self._die(f"arcos: link to {self.url} failed: {exc}")
                return
            if chunk == b"":
                self._die(f"arcos: {self.url} closed the connection")
                return
            if chunk:
                for data in self._reader.feed(chunk):
                    if codec.is_sip(data):
                        self._on_sip(data)

    def _on_sip(self, data: bytes) -> None:
        try:
            sip = codec.decode_sip(data)
        except ValueError:
            self._reader.bad_packets += 1
            return
        with self._state:
            self._odometer.update(sip)
            self._sip = sip
            self._sip_time = time.monotonic()
            self.sips += 1
            self._sonars.update((n, r * self.model.range_conv) for n, r in sip.sonars)
            self._bumped = self._bumped or sip.stalled
            if self._goal is not None and sip.moving and self.sips > self._goal.sips_at_send:
                self._goal.seen_moving = True

    def _die(self, reason: str) -> None:
        with self._state:
            if self._dead is None:
                self._dead = reason

    def _check(self) -> None:
        """Raise DriverError when the link is gone or no SIP came for ``timeout`` seconds."""
        with self._state:
            if self._dead:
                raise DriverError(self._dead)
            if self._sip is None or time.monotonic() - self._sip_time > self.timeout:
                raise DriverError(f"arcos: no SIP for {self.timeout:.1f} s")

    @property
    def bad_packets(self) -> int:
        """Packets dropped by the resynchronising reader (bad count or checksum, bad SIP)."""
        return self._reader.bad_packets

    def _command(self, number: int, arg: int | None = None) -> None:
        self._check()
        try:
            self._send(codec.command(number, arg))
        except OSError as exc:
            self._die(f"arcos: link to {self.url} failed: {exc}")
            raise DriverError(self._dead or str(exc)) from None

    # --- Driver --------------------------------------------------------------------------

    def capture(self) -> list[Frame]:
        """One frame per robot camera from its capture source."""
        self._check()
        if not self._cameras:
            raise DriverError("arcos: no camera sources (give one --camera per camera: "
                              f"{', '.join(m.name for m in self.robot.cameras)})")
        frames = []
        seen = [camera.count for camera in self._cameras]
        for mount, camera, after in zip(self.robot.cameras, self._cameras, seen, strict=True):
            image = camera.read(after, self._check)
            focal = mount.focal_px * image.shape[1] / mount.width
            frames.append(Frame(image=image, camera=mount.name, yaw=mount.yaw,
                                pitch=mount.pitch, focal_px=focal, time=self.now()))
        return frames

    def set_head(self, yaw: float, pitch: float) -> None:
        """The Pioneer's cameras are fixed: nothing to move."""
        self._check()

    def head(self) -> tuple[float, float]:
        """Always (0, 0): fixed cameras."""
        self._check()
        return (0.0, 0.0)

    def walk(self, distance: float) -> None:
        """MOVE ``distance`` metres (rounded to mm)."""
        self._start_goal("walk", distance, codec.MOVE, round(distance * 1000.0))

    def turn(self, angle: float) -> None:
        """HEAD to the current odometric heading + ``angle`` radians (integer degrees)."""
        target = math.remainder(self._odometer.theta + angle, 2.0 * math.pi)
        degrees = round(math.degrees(target)) % 360
        self._start_goal("turn", math.radians(degrees), codec.HEAD, degrees)

    def _start_goal(self, kind: str, amount: float, number: int, arg: int) -> None:
        self._check()
        with self._state:
            self._goal = _Goal(kind, self.odometry(), amount, time.monotonic(), self.sips)
        self._command(number, arg)

    def set_velocity(self, forward: float, angular: float) -> None:
        """VEL ``forward`` m/s and RVEL ``angular`` rad/s until told otherwise."""
        with self._state:
            self._goal = None
        self._command(codec.VEL, round(forward * 1000.0))
        self._command(codec.RVEL, round(math.degrees(angular)))

    def busy(self) -> bool:
        """True while a walk or turn has not ended (see the module docstring)."""
        self._check()
        with self._state:
            goal, sip = self._goal, self._sip
            if goal is None or sip is None:
                return False
            if self._goal_reached(goal) or (self.sips > goal.sips_at_send and not sip.moving
                                            and (goal.seen_moving or time.monotonic()
                                                 - goal.sent > NEVER_MOVED)):
                self._goal = None
                return False
            return True

    def _goal_reached(self, goal: _Goal) -> bool:
        if goal.kind == "turn":
            return abs(math.remainder(self._odometer.theta - goal.amount,
                                      2.0 * math.pi)) <= TURN_TOLERANCE
        pose = self.odometry()
        along = ((pose.x - goal.start.x) * math.cos(goal.start.theta)
                 + (pose.y - goal.start.y) * math.sin(goal.start.theta))
        return math.copysign(along, goal.amount) >= abs(goal.amount) - WALK_TOLERANCE

    def ranges(self) -> dict[str, float]:
        """Each range sensor's reading from the sonars that look into its fan, metres (see
        the module docstring)."""
        self._check()
        with self._state:
            sonars = dict(self._sonars)
        out = {}
        for sensor in self.robot.ranges:
            echoes = [_distance_from(sensor, unit, sonars[n] / 1000.0)
                      for n, unit in self._sonar_groups[sensor.name] if n in sonars]
            reading = min(echoes, default=sensor.max_range)
            out[sensor.name] = float(np.clip(reading, sensor.min_range, sensor.max_range))
        return out

    def bumped(self) -> bool:
        """True when a stall or bumper bit was set in a SIP since the last call."""
        self._check()
        with self._state:
            hit, self._bumped = self._bumped, False
            return hit

    def odometry(self) -> Pose:
        """The last SIP's pose: metres and radians in the robot's odometric frame."""
        return Pose(self._odometer.x_mm / 1000.0, self._odometer.y_mm / 1000.0,
                    self._odometer.theta)

    def now(self) -> float:
        """Wall seconds since the driver was made."""
        return time.monotonic() - self._t0

    def stop(self) -> None:
        """Send STOP; never raises (the link may be gone already)."""
        with self._state:
            self._goal = None
        with contextlib.suppress(OSError, ValueError):
            self._send(codec.command(codec.STOP))

    def close(self) -> None:
        """Stop, CLOSE, drop the link and release the cameras; never raises."""
        if self._closing.is_set():
            return
        self.stop()
        with contextlib.suppress(OSError, ValueError):
            self._send(codec.command(codec.CLOSE, 1))
        self._closing.set()
        thread = getattr(self, "_thread", None)
        if thread is not None:
            thread.join(timeout=1.0)
        self._link.close()
        for camera in self._cameras:
            camera.close()
