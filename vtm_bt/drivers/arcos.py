"""A Pioneer over ARCOS (the P2OS/AROS client protocol of ARIA and MobileSim), cameras via OpenCV.

``ArcosDriver("arcos://HOST:PORT", cameras)`` connects over TCP (MobileSim's port 8101, or
``vtm-bt serve pioneer``); ``arcos:///dev/ttyUSB0`` over a serial port (9600 baud, the ARCOS
default; needs the optional ``pyserial``). It syncs (SYNC0-2), sends OPEN, ENABLE 1 and the
maximum speeds (SETV, SETRV from the robot spec), then a reader thread parses every SIP
(resynchronising on garbage, see vtm_bt.protocols.arcos) and a PULSE goes out every 0.5 s.

Motion: ``walk`` sends MOVE (mm) and is done when the odometry has covered the distance (within
3 mm) or the robot reports it stopped after moving (blocked, or a real robot's own position
control ending short); ``turn`` sends HEAD (the absolute odometric heading, integer degrees) and
is done when the SIP heading is within 1 degree of it, or likewise stopped. A robot that never
reports moving is taken as done 0.5 s after the command. ``set_velocity`` sends VEL and RVEL;
``stop`` sends STOP.

Sensors: ``odometry()`` is the SIP pose (mm -> m, angle units -> rad, the 15-bit counters
unwrapped); ``bumped()`` any stall or bumper bit seen since the last call; ``ranges()`` maps
the front sonars onto ``robot.ranges``: the sonars are split into as many consecutive groups as
the robot has range sensors, sonar 0 (the leftmost) first, and each sensor (in order of
decreasing yaw, i.e. left first) reads the nearest sonar of its group, clipped to its
[min_range, max_range]; for the Pioneer, rangefinder_left = min(sonars 0-3), rangefinder_right
= min(sonars 4-7) of the 8 front sonars. A sonar never read counts as max_range.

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
import math
import os
import socket
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import cv2
import numpy as np

from vtm_bt.errors import DriverError, InputError
from vtm_bt.geometry import Pose
from vtm_bt.protocols import arcos as codec
from vtm_bt.robots import PIONEER, RobotSpec
from vtm_bt.vision.model import Frame

PULSE_PERIOD = 0.5  # seconds between PULSEs
WALK_TOLERANCE = 0.003  # metres short of a walk's distance that count as arrived
TURN_TOLERANCE = math.radians(1.0)
NEVER_MOVED = 0.5  # seconds after which a robot that never reported moving is done
SERIAL_BAUD = 9600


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


def _open_link(url: str, timeout: float) -> _Link:
    rest = url.removeprefix("arcos://")
    if rest.startswith("/"):
        return _SerialLink(rest)
    host, _, port = rest.rpartition(":")
    if not host or not port.isdigit():
        raise InputError("--driver", None, f"arcos://HOST:PORT or arcos:///dev/PORT, got {url!r}")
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
        self.timeout = timeout
        self._t0 = time.monotonic()
        self._state = threading.Lock()
        self._send_lock = threading.Lock()
        self._reader = codec.PacketReader()
        self._odometer = codec.Odometer()
        self._sonars: dict[int, int] = {}
        self._sip: codec.Sip | None = None
        self._sip_time = 0.0
        self.sips = 0
        self._bumped = False
        self._goal: _Goal | None = None
        self._dead: str | None = None
        self._closing = threading.Event()
        self._cameras: list[_Camera] = []
        self._link = _open_link(url, timeout)
        try:
            self.robot_name = self._handshake()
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

    def _handshake(self) -> str:
        """SYNC0, SYNC1, SYNC2 until each is echoed (ARIA's sequence); the robot's name."""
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
                    return codec.decode_sync2(data)[0]
                state += 1
                break
        raise DriverError(f"arcos: no ARCOS handshake from {self.url} within "
                          f"{self.timeout:.1f} s")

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
            self._sonars.update(sip.sonars)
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
        """Each range sensor's reading from its group of front sonars, metres."""
        self._check()
        sensors = sorted(self.robot.ranges, key=lambda s: -s.yaw)
        with self._state:
            sonars = dict(self._sonars)
        count = max(len(sensors), max(sonars, default=-1) + 1)
        per = max(1, count // len(sensors)) if sensors else 1
        out = {}
        for k, sensor in enumerate(sensors):
            group = [sonars[i] / 1000.0 for i in range(k * per, (k + 1) * per) if i in sonars]
            reading = min(group, default=sensor.max_range)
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
