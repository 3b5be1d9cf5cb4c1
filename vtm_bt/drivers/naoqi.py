"""The Nao over NAOqi (libqi-python ``qi``): a Driver on ALMotion, ALRobotPosture, ALVideoDevice,
ALSonar and ALMemory, for a real robot or the simulator served by ``vtm-bt serve nao``.

URL: ``naoqi://HOST[:PORT][?settle=SECONDS]`` (``tcp://`` is accepted too); PORT defaults to
9559. ``settle`` is the pause after a head move before ``busy()`` turns false, wall seconds
(default 0.2): a real head shakes a moment after ``angleInterpolation`` returns; the served
simulator keeps its head move active through its own settling pause, so use ``settle=0``.

Sensor cache: ``busy()``, ``ranges()``, ``bumped()``, ``odometry()`` and ``head()`` make no
remote call, so a leaf's update() never waits on the network. A poller thread (like the ARCOS
driver's SIP reader) sends ALMotion.moveIsActive, ALMotion.getRobotPosition(False),
ALMotion.getAngles(head, sensors) and one ALMemory.getListData of the sonar and foot-bumper keys
together, every ``poll_period`` wall seconds (default 0.05) and at once when a motion ends or
is stopped; the reads answer from the latest complete poll. A bumper that any poll saw pressed
stays latched until the next ``bumped()`` (a press shorter than a poll period can still be
missed: ALMemory holds only the current state). ``busy()`` turns false only once a poll sent
after the motion ended (its future finished, or ``stop()``) has answered, so the odometry and
head angles read when the robot is idle are the final ones. ``capture()`` stays a blocking
acquisition (two remote calls, up to ``timeout`` each), as do ``set_velocity()`` and a healthy
robot's ``stop()`` (confirmed commands).

Walks and turns use ALMotion.moveTo and head moves ALMotion.angleInterpolation, both blocking
on a robot, so they are sent asynchronously and ``busy()`` watches their futures (true from the
moment the command is sent, whatever the cached moveIsActive says) and moveIsActive.

Faults: every remote call waits at most ``timeout`` seconds (wakeUp and the posture change,
which take seconds on a robot, ``STARTUP_TIMEOUT``); a poll has ``timeout`` from when it was
sent. A poll that times out or fails (a closed connection) marks the robot as lost: from then on
every call raises DriverError with that message ("naoqi: ALMotion.moveIsActive timed out after
2.0 s"), so a robot that falls silent fails the tree ``timeout`` after the first poll it leaves
unanswered (at most ``timeout`` + ``poll_period`` after its last answer), a closed connection
within a round trip. A blocking call that times out marks the robot as lost the same way.
Exceptions: ``odometry()``, once a call has raised, gives the last reading (for the failed
run's report); ``stop()`` sends its commands without waiting; ``close()`` ends the poller and
releases nothing.

Frames: NAOqi's HeadPitch is nose-down positive; vtm-bt's pitch is nose-up positive, so the
sign flips here. Images come from the top camera at VGA in kYuvColorSpace (the luma plane, one
byte a pixel), as grey arrays.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass
from typing import Any
from urllib.parse import parse_qs, urlsplit

import numpy as np

from vtm_bt.errors import DriverError, InputError
from vtm_bt.geometry import Pose
from vtm_bt.protocols.naoqi import (
    BUMPER_KEYS,
    HEAD_JOINTS,
    K_VGA,
    K_YUV_COLORSPACE,
    NAOQI_PORT,
    SONAR_KEYS,
    TOP_CAMERA,
    qi,
)
from vtm_bt.robots import NAO, RobotSpec
from vtm_bt.vision.model import Frame

log = logging.getLogger(__name__)

CAMERA_FPS = 15
SERVICES = ("ALMotion", "ALRobotPosture", "ALVideoDevice", "ALSonar", "ALMemory")
SUBSCRIBER = "vtm_bt"
STARTUP_TIMEOUT = 30.0  # seconds: wakeUp and goToPosture on a real robot
POSTURE_SPEED = 0.5  # fraction of the maximum joint speed for goToPosture
MIN_HEAD_TIME = 0.05  # seconds: angleInterpolation needs a positive duration
DEFAULT_SETTLE = 0.2  # seconds of wall time after a head move
POLL_PERIOD = 0.05  # wall seconds between two sensor polls
_SLICE = 0.05  # seconds: how often a wait checks for Ctrl-C (and the poller for close())


def parse_naoqi_url(url: str) -> tuple[str, float]:
    """Split a driver URL into the qi endpoint and the settle pause.

    Args:
        url: ``naoqi://HOST[:PORT][?settle=SECONDS]`` or ``tcp://HOST:PORT``.

    Returns:
        (``tcp://HOST:PORT``, settle seconds).

    Raises:
        InputError: for another scheme, a missing host, a bad port or an unknown option.
    """
    expected = "naoqi://HOST[:PORT][?settle=SECONDS]"
    parts = urlsplit(url)
    try:
        port = parts.port or NAOQI_PORT
    except ValueError:
        port = None
    if parts.scheme not in ("naoqi", "tcp") or not parts.hostname or port is None:
        raise InputError("--driver", None, f"{expected}, got {url!r}")
    options = parse_qs(parts.query, keep_blank_values=True)
    unknown = sorted(set(options) - {"settle"})
    if unknown:
        raise InputError("--driver", None, f"{expected} (unknown option {unknown[0]!r} in {url!r})")
    settle = DEFAULT_SETTLE
    if "settle" in options:
        try:
            settle = float(options["settle"][-1])
        except ValueError:
            settle = -1.0
        if not settle >= 0.0:
            raise InputError("--driver", None, f"settle=SECONDS >= 0 in {url!r}")
    return f"tcp://{parts.hostname}:{port}", settle


@dataclass(frozen=True)
class _Reading:
    """One answered sensor poll."""

    sent: float  # monotonic wall seconds when the poll was sent
    active: bool  # ALMotion.moveIsActive
    pose: Pose  # world odometry, metres and radians
    head: tuple[float, float]  # measured (yaw, pitch), radians, vtm-bt's nose-up pitch
    ranges: dict[str, float]  # range sensor name -> metres, clipped to its range


@dataclass
class _Command:
    """A walk, turn or head move sent: its qi future, and when it was first seen finished
    (monotonic wall seconds; None while it runs)."""

    future: Any
    ended: float | None = None


class NaoqiDriver:
    """A Nao (or the served simulator) over NAOqi; implements ``Driver``.

    Args:
        url: ``naoqi://HOST[:PORT][?settle=SECONDS]`` (see the module docstring).
        robot: the robot spec: head limits and speed, camera mount, sonar names.
        timeout: the longest wait for any one remote call or sensor poll, wall seconds.
        poll_period: wall seconds between two sensor polls (the cache's age at most, plus one
            round trip).

    Raises:
        DriverError: when ``qi`` is not installed, the robot cannot be reached within
            ``timeout``, or it refuses to wake up, stand, open its camera or answer a poll.
        InputError: for a bad URL.
        ValueError: for a ``poll_period`` that is not positive.
    """

    def __init__(self, url: str, robot: RobotSpec = NAO, timeout: float = 2.0,
                 poll_period: float = POLL_PERIOD) -> None:
        self.endpoint, self.settle = parse_naoqi_url(url)
        if qi is None:
            raise DriverError("the NAOqi driver needs the qi package: pip install 'vtm-bt[naoqi]'")
        unknown = [r.name for r in robot.ranges if r.name not in SONAR_KEYS]
        if unknown or not robot.cameras:
            raise DriverError(f"naoqi: robot {robot.name!r} is not a Nao (sonars {unknown}, "
                              f"cameras {len(robot.cameras)})")
        if not poll_period > 0.0:
            raise ValueError(f"naoqi: poll_period must be positive, got {poll_period}")
        self.robot = robot
        self.timeout = timeout
        self.poll_period = poll_period
        self._mount = robot.cameras[0]
        self._reads: tuple[tuple[str, str, tuple[Any, ...]], ...] = (
            ("ALMotion", "moveIsActive", ()),
            ("ALMotion", "getRobotPosition", (False,)),
            ("ALMotion", "getAngles", (list(HEAD_JOINTS), True)),
            ("ALMemory", "getListData",
             ([SONAR_KEYS[r.name] for r in robot.ranges] + list(BUMPER_KEYS),)))
        self._state = threading.Lock()  # guards the fields the poller and qi callbacks write
        self._reading: _Reading | None = None  # the latest answered poll
        self._bumped = False  # a bumper seen pressed since the last bumped()
        self._changed = 0.0  # monotonic s: the motion last ended or was stopped
        self._dead: str | None = None  # why the robot counts as lost
        self.polls = 0  # answered polls
        self._wake = threading.Event()  # poll now
        self._closing = threading.Event()
        self._thread: threading.Thread | None = None
        self._failed = False  # some call has raised DriverError
        self._move: _Command | None = None  # the last moveTo
        self._driving = False  # moveToward at a non-zero velocity
        self._head_move: _Command | None = None  # the last angleInterpolation
        self._settle_until = 0.0
        self._camera: str | None = None
        self._head_target: tuple[float, float] | None = None  # the last head move's target
        self._services: dict[str, Any] | None = None
        self._session = qi.Session()
        try:
            self._wait(self._session.connect(self.endpoint, _async=True), timeout)
            self._services = {name: self._wait(self._session.service(name, _async=True), timeout)
                              for name in SERVICES}
        except (RuntimeError, TimeoutError) as exc:
            self._session.close()
            raise DriverError(f"cannot reach NAOqi at {self.endpoint}: {exc}") from None
        self._t0 = time.monotonic()
        try:
            self._call("ALMotion", "wakeUp", timeout=STARTUP_TIMEOUT)
            self._call("ALRobotPosture", "goToPosture", "StandInit", POSTURE_SPEED,
                       timeout=STARTUP_TIMEOUT)
            self._call("ALSonar", "subscribe", SUBSCRIBER)
            self._camera = str(self._call("ALVideoDevice", "subscribeCamera", SUBSCRIBER,
                                          TOP_CAMERA, K_VGA, K_YUV_COLORSPACE, CAMERA_FPS))
            if not self._poll():
                raise DriverError(self._dead or "naoqi: the first sensor poll did not answer")
            self._head_target = self.head()
            self._thread = threading.Thread(target=self._poll_loop, name="naoqi-poller",
                                            daemon=True)
            self._thread.start()
        except DriverError:
            self.close()
            raise

    # --- Driver --------------------------------------------------------------------------

    def capture(self) -> list[Frame]:
        """One grey 640x480 frame from the top camera, with the head angles read beside it.

        Blocking, unlike the sensor reads: an explicit acquisition of two remote calls
        (ALMotion.getAngles, ALVideoDevice.getImageRemote) of up to ``timeout`` wall s each.
        """
        angles = self._send("ALMotion", "getAngles", list(HEAD_JOINTS), True)
        image = self._send("ALVideoDevice", "getImageRemote", self._camera)
        yaw, pitch = self._head_angles(self._result(angles, "ALMotion.getAngles"))
        reply = self._result(image, "ALVideoDevice.getImageRemote")
        mount = self._mount
        return [Frame(image=self._decode(reply), camera=mount.name, yaw=mount.yaw + yaw,
                      pitch=mount.pitch + pitch, focal_px=mount.focal_px, time=self.now())]

    def set_head(self, yaw: float, pitch: float) -> None:
        """Start moving the head to (yaw, pitch) radians, clamped to the robot's limits, at the
        robot's head speed (ALMotion.angleInterpolation, sent without waiting). After a stop
        mid-move the duration is timed from the cached head angles."""
        target = (float(np.clip(yaw, *self.robot.head_yaw_limits)),
                  float(np.clip(pitch, *self.robot.head_pitch_limits)))
        start = self._head_target if self._head_target is not None else self.head()
        travel = max(abs(target[0] - start[0]), abs(target[1] - start[1]))
        if travel == 0.0:
            return
        speed = self.robot.head_speed
        duration = max(travel / speed if speed > 0.0 else 0.0, MIN_HEAD_TIME)
        self._head_move = self._track(self._send(
            "ALMotion", "angleInterpolation", list(HEAD_JOINTS), [[target[0]], [-target[1]]],
            [[duration], [duration]], True))
        self._head_target = target

    def head(self) -> tuple[float, float]:
        """The head's measured (yaw, pitch), radians, from the latest poll (ALMotion.getAngles
        with sensors)."""
        return self._check().head

    def walk(self, distance: float) -> None:
        """Start walking ``distance`` metres straight ahead (ALMotion.moveTo(d, 0, 0))."""
        self._driving = False
        self._move = self._track(self._send("ALMotion", "moveTo", float(distance), 0.0, 0.0))

    def turn(self, angle: float) -> None:
        """Start turning in place by ``angle`` radians, CCW (ALMotion.moveTo(0, 0, a))."""
        self._driving = False
        self._move = self._track(self._send("ALMotion", "moveTo", 0.0, 0.0, float(angle)))

    def set_velocity(self, forward: float, angular: float) -> None:
        """Walk at ``forward`` m/s and ``angular`` rad/s (ALMotion.moveToward, normalised by the
        robot's walk and turn speeds and clipped to [-1, 1]); waits for the command's reply."""
        self._move = None
        vx = float(np.clip(forward / self.robot.walk_speed, -1.0, 1.0))
        omega = float(np.clip(angular / self.robot.turn_speed, -1.0, 1.0))
        self._call("ALMotion", "moveToward", vx, 0.0, omega)
        self._driving = vx != 0.0 or omega != 0.0
        self._motion_changed()

    def busy(self) -> bool:
        """True while a walk or turn runs (its moveTo has not returned, or the cached
        moveIsActive), the head moves, the settle pause after it has not passed, or no poll
        sent after the last motion ended has answered yet. Driving at a velocity is not
        "busy" (it lasts until told otherwise), as in the simulator. No remote call.

        Raises:
            DriverError: when the robot is lost, or a motion command failed.
        """
        self._check()
        move_pending = self._pending("_move", "ALMotion.moveTo")
        head_pending = self._pending("_head_move", "ALMotion.angleInterpolation")
        with self._state:
            reading, changed = self._reading, self._changed
        assert reading is not None  # _check() passed
        stale = reading.sent < changed and not self._driving
        walking = reading.active and not self._driving
        return (move_pending or head_pending or stale or walking
                or self.now() < self._settle_until)

    def ranges(self) -> dict[str, float]:
        """The sonars (ALMemory) from the latest poll, metres, clipped to each sensor's range."""
        return dict(self._check().ranges)

    def bumped(self) -> bool:
        """True when a poll since the last call saw a foot bumper pressed (ALMemory)."""
        self._check()
        with self._state:
            hit, self._bumped = self._bumped, False
        return hit

    def odometry(self) -> Pose:
        """The robot's world odometry from the latest poll, ALMotion.getRobotPosition(False):
        metres and radians in the frame NAOqi started in.

        Once a call has failed (the run is ending), a robot that no longer answers gives its
        last reading instead of raising, so the failed run's report still has a final pose.
        """
        failed = self._failed
        try:
            return self._check().pose
        except DriverError as exc:
            if not failed or self._reading is None:
                raise
            log.warning("%s; reporting the last odometry", exc)
            return self._reading.pose

    def now(self) -> float:
        """Wall seconds since the driver connected."""
        return time.monotonic() - self._t0

    def stop(self) -> None:
        """Stop walking (ALMotion.stopMove) and the head (killTasksUsingResources).

        Never raises: a lost robot is sent the commands without waiting, and a stop that is not
        confirmed (within ``timeout``) is logged; the run reports the failure that led here.
        """
        if self._services is None:
            return
        head_moving = self._head_move is not None
        if head_moving:
            self._head_target = None  # stopped somewhere on the way: read it next time
        self._move = self._head_move = None
        self._driving = False
        self._settle_until = 0.0
        commands = [("stopMove", ())]
        if head_moving:
            commands.append(("killTasksUsingResources", (list(HEAD_JOINTS),)))
        for method, args in commands:
            try:
                future = getattr(self._services["ALMotion"], method)(*args, _async=True)
                if self._dead is None:
                    self._wait(future, self.timeout)
            except TimeoutError:
                self._failed = True
                self._die(f"naoqi: ALMotion.{method} timed out after {self.timeout:.1f} s")
                log.warning("%s: stop not confirmed", self._dead)
            except RuntimeError as exc:
                log.warning("naoqi: ALMotion.%s not confirmed: %s", method, exc)
        self._motion_changed()

    def close(self) -> None:
        """Stop, end the poller thread, release the camera and the sonars (unless the robot is
        lost), and close the session. Idempotent."""
        if self._services is not None:
            self.stop()
            self._closing.set()
            self._wake.set()
            if self._thread is not None:
                self._thread.join(timeout=1.0)  # it checks _closing every wait slice
                self._thread = None
            if self._dead is None:
                releases = [("ALSonar", "unsubscribe", SUBSCRIBER)]
                if self._camera is not None:
                    releases.append(("ALVideoDevice", "unsubscribe", self._camera))
                for service, method, arg in releases:
                    try:
                        self._call(service, method, arg)
                    except DriverError as exc:
                        log.warning("%s", exc)
            self._services = None
        self._session.close()

    # --- the sensor cache ----------------------------------------------------------------

    def _poll_loop(self) -> None:
        """The poller thread: a poll every ``poll_period`` (or at once when woken) until the
        driver closes or the robot is lost."""
        try:
            sent = time.monotonic()  # the constructor has just polled
            while True:
                self._wake.wait(max(0.0, sent + self.poll_period - time.monotonic()))
                self._wake.clear()
                sent = time.monotonic()
                if not self._poll():
                    return
        except Exception as exc:  # a bug must not leave the cache silently stale
            self._die(f"naoqi: the sensor poller failed: {exc!r}")

    def _poll(self) -> bool:
        """Send the sensor reads together, wait for them (``timeout`` from the send), store the
        reading and latch the bumpers. False when closing or the robot is lost."""
        services = self._services
        if self._closing.is_set() or self._dead is not None or services is None:
            return False
        sent = time.monotonic()
        futures = []
        for service, method, args in self._reads:
            name = f"{service}.{method}"
            try:
                futures.append((name, getattr(services[service], method)(*args, _async=True)))
            except (RuntimeError, AttributeError) as exc:
                return self._lost(f"naoqi: {name} failed: {exc}")
        deadline = sent + self.timeout
        values = []
        for name, future in futures:
            while future.wait(max(1, int(1000 * min(_SLICE, deadline - time.monotonic())))) \
                    == qi.FutureState.Running:
                if self._closing.is_set():
                    return False
                if time.monotonic() >= deadline:
                    return self._lost(f"naoqi: {name} timed out after {self.timeout:.1f} s")
            if future.hasError():
                return self._lost(f"naoqi: {name} failed: {future.error()}")
            values.append(future.value())
        active, position, angles, memory = values
        sensors = self.robot.ranges
        try:
            x, y, theta = (float(v) for v in position)
            head = self._head_angles(angles)
            memory = [float(v) for v in memory]
            if len(memory) != len(sensors) + len(BUMPER_KEYS):
                raise ValueError(f"{len(memory)} ALMemory values for "
                                 f"{len(sensors) + len(BUMPER_KEYS)} keys")
        except (TypeError, ValueError) as exc:
            return self._lost(f"naoqi: unexpected sensor reply: {exc}")
        ranges = {r.name: float(np.clip(v, r.min_range, r.max_range))
                  for r, v in zip(sensors, memory, strict=False)}
        pressed = any(v > 0.5 for v in memory[len(sensors):])
        reading = _Reading(sent, bool(active), Pose(x, y, theta), head, ranges)
        with self._state:
            self._reading = reading
            self._bumped = self._bumped or pressed
            self.polls += 1
        return True

    def _lost(self, reason: str) -> bool:
        """The poll failed: the robot counts as lost (unless the driver is closing); False."""
        if not self._closing.is_set():
            self._die(reason)
        return False

    def _die(self, reason: str) -> None:
        with self._state:
            if self._dead is None:
                self._dead = reason

    def _check(self) -> _Reading:
        """The latest reading. Raises DriverError when the robot is lost or after close()."""
        with self._state:
            dead, reading = self._dead, self._reading
        if dead is not None:
            self._failed = True
            raise DriverError(dead)
        if reading is None or self._services is None:
            raise DriverError("naoqi: sensors read after close()")
        return reading

    def _track(self, future: Any) -> _Command:
        """A sent motion command; its end stamps the motion change and wakes the poller."""
        command = _Command(future)
        future.addCallback(lambda _future: self._ended(command))
        return command

    def _ended(self, command: _Command) -> None:
        """Record (once) that ``command`` finished (a qi callback, or busy() seeing it first)."""
        with self._state:
            if command.ended is not None:
                return
            command.ended = time.monotonic()
            self._changed = max(self._changed, command.ended)
        self._wake.set()

    def _motion_changed(self) -> None:
        """The body was stopped or its velocity changed: readings sent before are stale."""
        with self._state:
            self._changed = time.monotonic()
        self._wake.set()

    # --- remote calls --------------------------------------------------------------------

    def _send(self, service: str, method: str, *args: Any) -> Any:
        """Start a remote call and return its future."""
        if self._dead is not None:
            self._failed = True
            raise DriverError(self._dead)
        if self._services is None:
            raise DriverError(f"naoqi: {service}.{method} called after close()")
        try:
            return getattr(self._services[service], method)(*args, _async=True)
        except (RuntimeError, AttributeError) as exc:
            self._failed = True
            raise DriverError(f"naoqi: {service}.{method} failed: {exc}") from None

    def _result(self, future: Any, name: str, timeout: float | None = None) -> Any:
        """The value of a call's future, waiting at most ``timeout`` (default self.timeout)."""
        wait = self.timeout if timeout is None else timeout
        try:
            return self._wait(future, wait)
        except TimeoutError:
            self._failed = True
            self._die(f"naoqi: {name} timed out after {wait:.1f} s")
            raise DriverError(f"naoqi: {name} timed out after {wait:.1f} s") from None
        except RuntimeError as exc:
            self._failed = True
            raise DriverError(f"naoqi: {name} failed: {exc}") from None

    def _call(self, service: str, method: str, *args: Any, timeout: float | None = None) -> Any:
        """Call a remote method and wait for its value (see ``_result``)."""
        return self._result(self._send(service, method, *args), f"{service}.{method}", timeout)

    @staticmethod
    def _wait(future: Any, timeout: float) -> Any:
        """Wait for a qi future in short slices (so Ctrl-C gets through); its value.

        Raises:
            TimeoutError: after ``timeout`` seconds.
            RuntimeError: the remote error.
        """
        deadline = time.monotonic() + timeout
        while future.wait(int(_SLICE * 1000)) == qi.FutureState.Running:
            if time.monotonic() >= deadline:
                raise TimeoutError(f"no answer within {timeout:.1f} s")
        return future.value()

    def _pending(self, attr: str, name: str) -> bool:
        """Whether the motion command in ``attr`` is still running; a finished head move starts
        the settle pause. A failed one raises DriverError."""
        command: _Command | None = getattr(self, attr)
        if command is None:
            return False
        if command.future.isRunning():
            return True
        self._ended(command)  # its callback may not have run yet
        setattr(self, attr, None)
        if command.future.hasError():
            self._failed = True
            raise DriverError(f"naoqi: {name} failed: {command.future.error()}")
        if attr == "_head_move":
            self._settle_until = self.now() + self.settle
        return False

    @staticmethod
    def _head_angles(angles: Any) -> tuple[float, float]:
        """NAOqi (HeadYaw, HeadPitch nose-down) -> vtm-bt (yaw, pitch nose-up), radians."""
        yaw, pitch = (float(a) for a in angles)
        return yaw, -pitch

    def _decode(self, reply: Any) -> np.ndarray:
        """An ALVideoDevice image (width, height, layers, colour space, ..., buffer, ...) ->
        (H, W) uint8."""
        mount = self._mount
        if reply is None or len(reply) < 7:
            raise DriverError("naoqi: ALVideoDevice.getImageRemote returned no image")
        width, height, layers, space, data = reply[0], reply[1], reply[2], reply[3], reply[6]
        if (width, height, layers, space) != (mount.width, mount.height, 1, K_YUV_COLORSPACE) \
                or len(data) != width * height:
            raise DriverError(f"naoqi: expected a {mount.width}x{mount.height} grey image, got "
                              f"{width}x{height}x{layers} (colour space {space}, "
                              f"{len(data)} bytes)")
        return np.frombuffer(bytes(data), dtype=np.uint8).reshape(height, width)
