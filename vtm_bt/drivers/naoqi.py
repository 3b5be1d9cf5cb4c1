"""The Nao over NAOqi (libqi-python ``qi``): a Driver on ALMotion, ALRobotPosture, ALVideoDevice,
ALSonar and ALMemory, for a real robot or the simulator served by ``vtm-bt serve nao``.

URL: ``naoqi://HOST[:PORT][?settle=SECONDS]`` (``tcp://`` is accepted too); PORT defaults to
9559. ``settle`` is the pause after a head move before ``busy()`` turns false, wall seconds
(default 0.2): a real head shakes a moment after ``angleInterpolation`` returns; the served
simulator keeps its head move active through its own settling pause, so use ``settle=0``.

Every remote call waits at most ``timeout`` seconds (wakeUp and the posture change, which take
seconds on a robot, ``STARTUP_TIMEOUT``). A timed-out call raises DriverError and marks the
robot as not answering: later calls fail at once with the same message, and ``stop()`` only
sends its commands without waiting. Walks and turns use ALMotion.moveTo and head moves
ALMotion.angleInterpolation, both blocking on a robot, so they are sent asynchronously and
``busy()`` watches their futures and ALMotion.moveIsActive (which doubles as a heartbeat).

Frames: NAOqi's HeadPitch is nose-down positive; vtm-bt's pitch is nose-up positive, so the
sign flips here. Images come from the top camera at VGA in kYuvColorSpace (the luma plane, one
byte a pixel), as grey arrays.
"""

from __future__ import annotations

import logging
import time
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
)
from vtm_bt.robots import NAO, RobotSpec
from vtm_bt.vision.model import Frame

try:
    import qi
except ImportError:  # pragma: no cover - depends on the optional extra
    qi = None

log = logging.getLogger(__name__)

CAMERA_FPS = 15
SERVICES = ("ALMotion", "ALRobotPosture", "ALVideoDevice", "ALSonar", "ALMemory")
SUBSCRIBER = "vtm_bt"
STARTUP_TIMEOUT = 30.0  # seconds: wakeUp and goToPosture on a real robot
POSTURE_SPEED = 0.5  # fraction of the maximum joint speed for goToPosture
MIN_HEAD_TIME = 0.05  # seconds: angleInterpolation needs a positive duration
DEFAULT_SETTLE = 0.2  # seconds of wall time after a head move
_POLL = 0.05  # seconds: how often a wait checks for Ctrl-C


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


class NaoqiDriver:
    """A Nao (or the served simulator) over NAOqi; implements ``Driver``.

    Args:
        url: ``naoqi://HOST[:PORT][?settle=SECONDS]`` (see the module docstring).
        robot: the robot spec: head limits and speed, camera mount, sonar names.
        timeout: the longest wait for any one remote call, seconds.

    Raises:
        DriverError: when ``qi`` is not installed, the robot cannot be reached within
            ``timeout``, or it refuses to wake up, stand or open its camera.
        InputError: for a bad URL.
    """

    def __init__(self, url: str, robot: RobotSpec = NAO, timeout: float = 2.0) -> None:
        self.endpoint, self.settle = parse_naoqi_url(url)
        if qi is None:
            raise DriverError("the NAOqi driver needs the qi package: pip install 'vtm-bt[naoqi]'")
        unknown = [r.name for r in robot.ranges if r.name not in SONAR_KEYS]
        if unknown or not robot.cameras:
            raise DriverError(f"naoqi: robot {robot.name!r} is not a Nao (sonars {unknown}, "
                              f"cameras {len(robot.cameras)})")
        self.robot = robot
        self.timeout = timeout
        self._mount = robot.cameras[0]
        self._broken: str | None = None  # why the robot counts as not answering
        self._failed = False  # some call has raised DriverError
        self._last_odometry: Pose | None = None
        self._move: Any = None  # the future of the last moveTo
        self._driving = False  # moveToward at a non-zero velocity
        self._head_move: Any = None  # the future of the last angleInterpolation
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
            self._head_target = self.head()
        except DriverError:
            self.close()
            raise

    # --- Driver --------------------------------------------------------------------------

    def capture(self) -> list[Frame]:
        """One grey 640x480 frame from the top camera, with the head angles read beside it."""
        angles = self._send("ALMotion", "getAngles", list(HEAD_JOINTS), True)
        image = self._send("ALVideoDevice", "getImageRemote", self._camera)
        yaw, pitch = self._head_angles(self._result(angles, "ALMotion.getAngles"))
        reply = self._result(image, "ALVideoDevice.getImageRemote")
        mount = self._mount
        return [Frame(image=self._decode(reply), camera=mount.name, yaw=mount.yaw + yaw,
                      pitch=mount.pitch + pitch, focal_px=mount.focal_px, time=self.now())]

    def set_head(self, yaw: float, pitch: float) -> None:
        """Start moving the head to (yaw, pitch) radians, clamped to the robot's limits, at the
        robot's head speed (ALMotion.angleInterpolation, sent without waiting)."""
        target = (float(np.clip(yaw, *self.robot.head_yaw_limits)),
                  float(np.clip(pitch, *self.robot.head_pitch_limits)))
        start = self._head_target if self._head_target is not None else self.head()
        travel = max(abs(target[0] - start[0]), abs(target[1] - start[1]))
        if travel == 0.0:
            return
        speed = self.robot.head_speed
        duration = max(travel / speed if speed > 0.0 else 0.0, MIN_HEAD_TIME)
        self._head_move = self._send("ALMotion", "angleInterpolation", list(HEAD_JOINTS),
                                     [[target[0]], [-target[1]]], [[duration], [duration]], True)
        self._head_target = target

    def head(self) -> tuple[float, float]:
        """The head's measured (yaw, pitch), radians (ALMotion.getAngles with sensors)."""
        return self._head_angles(self._call("ALMotion", "getAngles", list(HEAD_JOINTS), True))

    def walk(self, distance: float) -> None:
        """Start walking ``distance`` metres straight ahead (ALMotion.moveTo(d, 0, 0))."""
        self._driving = False
        self._move = self._send("ALMotion", "moveTo", float(distance), 0.0, 0.0)

    def turn(self, angle: float) -> None:
        """Start turning in place by ``angle`` radians, CCW (ALMotion.moveTo(0, 0, a))."""
        self._driving = False
        self._move = self._send("ALMotion", "moveTo", 0.0, 0.0, float(angle))

    def set_velocity(self, forward: float, angular: float) -> None:
        """Walk at ``forward`` m/s and ``angular`` rad/s (ALMotion.moveToward, normalised by the
        robot's walk and turn speeds and clipped to [-1, 1])."""
        self._move = None
        vx = float(np.clip(forward / self.robot.walk_speed, -1.0, 1.0))
        omega = float(np.clip(angular / self.robot.turn_speed, -1.0, 1.0))
        self._call("ALMotion", "moveToward", vx, 0.0, omega)
        self._driving = vx != 0.0 or omega != 0.0

    def busy(self) -> bool:
        """True while a walk or turn runs (its moveTo has not returned, or moveIsActive), the
        head moves, or the settle pause after it has not passed. Driving at a velocity is not
        "busy" (it lasts until told otherwise), as in the simulator.

        Raises:
            DriverError: when the robot does not answer, or a motion command failed.
        """
        active = bool(self._call("ALMotion", "moveIsActive"))
        move_pending = self._pending("_move", "ALMotion.moveTo")
        head_pending = self._pending("_head_move", "ALMotion.angleInterpolation")
        walking = active and not self._driving
        return walking or move_pending or head_pending or self.now() < self._settle_until

    def ranges(self) -> dict[str, float]:
        """The sonars (ALMemory), metres, clipped to each sensor's range."""
        values = self._call("ALMemory", "getListData", [SONAR_KEYS[r.name]
                                                         for r in self.robot.ranges])
        return {r.name: float(np.clip(float(v), r.min_range, r.max_range))
                for r, v in zip(self.robot.ranges, values, strict=True)}

    def bumped(self) -> bool:
        """True when a foot bumper is pressed now (ALMemory keeps the current state only, so a
        press that ended between two calls is missed)."""
        values = self._call("ALMemory", "getListData", list(BUMPER_KEYS))
        return any(float(v) > 0.5 for v in values)

    def odometry(self) -> Pose:
        """The robot's world odometry, ALMotion.getRobotPosition(False): metres and radians in
        the frame NAOqi started in.

        Once a call has failed (the run is ending), a robot that no longer answers gives its
        last reading instead of raising, so the failed run's report still has a final pose.
        """
        try:
            x, y, theta = self._call("ALMotion", "getRobotPosition", False)
        except DriverError as exc:
            if self._last_odometry is None or not self._failed:
                raise
            log.warning("%s; reporting the last odometry", exc)
            return self._last_odometry
        self._last_odometry = Pose(float(x), float(y), float(theta))
        return self._last_odometry

    def now(self) -> float:
        """Wall seconds since the driver connected."""
        return time.monotonic() - self._t0

    def stop(self) -> None:
        """Stop walking (ALMotion.stopMove) and the head (killTasksUsingResources).

        Never raises: a robot that does not answer is sent the commands without waiting, and a
        stop that is not confirmed is logged; the run reports the failure that led here.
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
                if self._broken is None:
                    self._wait(future, self.timeout)
            except TimeoutError:
                self._failed = True
                self._broken = f"naoqi: ALMotion.{method} timed out after {self.timeout:.1f} s"
                log.warning("%s: stop not confirmed", self._broken)
            except RuntimeError as exc:
                log.warning("naoqi: ALMotion.%s not confirmed: %s", method, exc)

    def close(self) -> None:
        """Stop, release the camera and the sonars, and close the session."""
        if self._services is not None:
            self.stop()
            if self._broken is None:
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

    # --- remote calls --------------------------------------------------------------------

    def _send(self, service: str, method: str, *args: Any) -> Any:
        """Start a remote call and return its future."""
        if self._broken is not None:
            raise DriverError(self._broken)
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
            self._broken = f"naoqi: {name} timed out after {wait:.1f} s"
            raise DriverError(self._broken) from None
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
        while future.wait(int(_POLL * 1000)) == qi.FutureState.Running:
            if time.monotonic() >= deadline:
                raise TimeoutError(f"no answer within {timeout:.1f} s")
        return future.value()

    def _pending(self, attr: str, name: str) -> bool:
        """Whether the motion future in ``attr`` is still running; a finished head move starts
        the settle pause. A failed one raises DriverError."""
        future = getattr(self, attr)
        if future is None:
            return False
        if future.isRunning():
            return True
        setattr(self, attr, None)
        if future.hasError():
            self._failed = True
            raise DriverError(f"naoqi: {name} failed: {future.error()}")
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
