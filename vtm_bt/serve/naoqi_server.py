"""The simulator served as a Nao over NAOqi: ``vtm-bt serve nao WORLD --listen tcp://HOST:PORT``.

A qi session listens standalone (it is its own service directory, as a robot's NAOqi is) and
registers ALMotion, ALRobotPosture, ALVideoDevice, ALSonar and ALMemory objects with the method
names and argument layouts of the real API, so ``NaoqiDriver`` cannot tell it from a robot.
A background thread advances the SimDriver in wall time scaled by ``speed`` (simulated seconds
per wall second); every service call takes the same lock.

As on a robot, ALMotion.moveTo and angleInterpolation block until the motion is done; here
angleInterpolation also waits out the simulated head's settling pause (``settle_s``, simulated
time), so a client needs no settle pause of its own. Head moves run at the robot spec's head
speed whatever times the client asks for. Angles follow NAOqi: HeadPitch is nose-down positive.
A head-only stop (killTasksUsingResources) during a walk lets the head finish its move: the
simulator stops head and body together.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from typing import Any
from urllib.parse import urlsplit

import cv2
import numpy as np

from vtm_bt.drivers.sim import SimDriver
from vtm_bt.errors import DriverError, InputError
from vtm_bt.protocols.naoqi import (
    BUMPER_KEYS,
    HEAD_CHAIN,
    HEAD_JOINTS,
    K_BGR_COLORSPACE,
    K_RGB_COLORSPACE,
    K_YUV_COLORSPACE,
    NAOQI_PORT,
    POSTURES,
    RESOLUTIONS,
    SONAR_KEYS,
    qi,
)
from vtm_bt.robots import NAO
from vtm_bt.world.spec import WorldSpec

PERIOD = 0.01  # wall seconds between two advances of the simulator
COLOR_SPACES = (K_YUV_COLORSPACE, K_RGB_COLORSPACE, K_BGR_COLORSPACE)  # luma only, RGB, BGR


def _service(cls: type) -> type:
    """Let qi run a service's calls concurrently: a blocking moveTo must not hold up the rest."""
    return qi.multiThreaded()(cls) if qi is not None else cls


def _image_signature(method: Callable) -> Callable:
    """Declare getImageRemote's return type, so the pixel buffer travels as raw bytes."""
    return qi.bind("(iiiiiiriffff)")(method) if qi is not None else method


class _ServedRobot:
    """The SimDriver behind one condition lock, run in scaled wall time by ``run()``, and the
    state NAOqi's blocking calls wait on.

    ``body_gen`` and ``head_gen`` count body and head commands: a blocking call returns early
    when a newer command (or a stop) supersedes its own.
    """

    def __init__(self, sim: SimDriver, speed: float) -> None:
        self.sim = sim
        self.speed = speed
        self.cond = threading.Condition()
        self.closed = False
        self.awake = False
        self.moving = False  # what ALMotion.moveIsActive reports
        self.body_gen = 0
        self.head_gen = 0
        self.bumped = False  # a contact since the bumpers were last read

    def run(self) -> None:
        """Advance the simulator until closed (the server's thread)."""
        last = time.monotonic()
        with self.cond:
            while not self.closed:
                self.cond.wait(PERIOD)
                now = time.monotonic()
                self.sim.advance((now - last) * self.speed)
                last = now
                self.bumped = self.sim.bumped() or self.bumped
                self.cond.notify_all()

    def wait_for(self, done: Callable[[], bool]) -> None:
        """Wait (holding ``cond``) until ``done()``; raises RuntimeError if the server closes."""
        while not done():
            if self.closed:
                raise RuntimeError("NAOqi server closed")
            self.cond.wait(0.1)

    def require_awake(self, method: str) -> None:
        if not self.awake:
            raise RuntimeError(f"ALMotion.{method}: the robot is not awake (call wakeUp)")

    def body_done(self) -> bool:
        """No walk or turn of the simulator is under way."""
        return math.isinf(self.sim.motion.time_to_change())


def _joint_names(names: Any) -> list[str]:
    """A joint name, a list of names or the "Head" chain -> head joint names; RuntimeError for
    joints the simulator does not have."""
    listed = [names] if isinstance(names, str) else [str(n) for n in names]
    joints = [j for n in listed for j in (HEAD_JOINTS if n == HEAD_CHAIN else (n,))]
    unknown = [j for j in joints if j not in HEAD_JOINTS]
    if unknown:
        raise RuntimeError(f"ALMotion: joint {unknown[0]!r} is not simulated (only "
                           f"{', '.join(HEAD_JOINTS)})")
    return joints


def _last_keyframes(joints: list[str], angles: Any) -> dict[str, float]:
    """NAOqi angle arguments (one value, a list per joint, or a list of keyframe lists) -> the
    final angle of each joint, radians."""
    if not isinstance(angles, list | tuple):
        angles = [angles]
    if len(joints) == 1 and len(angles) != 1:
        angles = [angles]
    if len(angles) != len(joints):
        raise RuntimeError(f"ALMotion: {len(joints)} joints but {len(angles)} angle lists")
    return {j: float(a[-1] if isinstance(a, list | tuple) else a)
            for j, a in zip(joints, angles, strict=True)}


@_service
class ALMotion:
    """The walk, the head and the odometry of the simulated Nao."""

    def __init__(self, robot: _ServedRobot) -> None:
        self._r = robot

    def wakeUp(self) -> None:
        with self._r.cond:
            self._r.awake = True

    def rest(self) -> None:
        with self._r.cond:
            self._stop_body()
            self._r.awake = False

    def robotIsWakeUp(self) -> bool:
        return self._r.awake

    def moveInit(self) -> None:
        self.wakeUp()

    def moveTo(self, x: float, y: float, theta: float) -> None:
        """Walk to (x, y, theta) in the robot frame: turn to face (x, y), walk there, turn to
        theta; returns when done or superseded."""
        x, y, theta = float(x), float(y), float(theta)
        if y == 0.0:
            legs = [("walk", x), ("turn", theta)]
        else:
            bearing = math.atan2(y, x)
            legs = [("turn", bearing), ("walk", math.hypot(x, y)), ("turn", theta - bearing)]
        r = self._r
        with r.cond:
            r.require_awake("moveTo")
            r.body_gen += 1
            gen, r.moving = r.body_gen, True
            try:
                for kind, amount in legs:
                    if amount == 0.0 or r.body_gen != gen:
                        continue
                    (r.sim.walk if kind == "walk" else r.sim.turn)(amount)
                    r.wait_for(lambda: r.body_gen != gen or r.body_done())
            finally:
                if r.body_gen == gen:
                    r.moving = False

    def moveToward(self, x: float, y: float, theta: float) -> None:
        """Walk at normalised velocities (-1..1 of the maximum forward and turn speeds)."""
        if float(y) != 0.0:
            raise RuntimeError("ALMotion.moveToward: sideways walking is not simulated")
        r = self._r
        with r.cond:
            r.require_awake("moveToward")
            r.body_gen += 1
            vx, omega = float(np.clip(x, -1, 1)), float(np.clip(theta, -1, 1))
            r.sim.set_velocity(vx * r.sim.robot.walk_speed, omega * r.sim.robot.turn_speed)
            r.moving = vx != 0.0 or omega != 0.0
            r.cond.notify_all()

    def stopMove(self) -> None:
        with self._r.cond:
            self._stop_body()

    def moveIsActive(self) -> bool:
        return self._r.moving

    def getRobotPosition(self, useSensors: bool) -> list[float]:
        """World odometry [x, y, theta], metres and radians (the same with or without sensors:
        the simulator's odometry integrates the commanded walk)."""
        with self._r.cond:
            pose = self._r.sim.odometry()
        return [pose.x, pose.y, pose.theta]

    def angleInterpolation(self, names: Any, angleLists: Any, timeLists: Any,
                           isAbsolute: bool) -> None:
        """Move head joints to their last keyframe; returns when the head has moved and
        settled (simulated time) or a newer head command superseded this one."""
        r = self._r
        with r.cond:
            r.require_awake("angleInterpolation")
            gen, duration = self._set_head(names, angleLists, bool(isAbsolute))
            end = r.sim.now() + duration
            r.wait_for(lambda: r.head_gen != gen or r.sim.now() >= end - 1e-9)

    def setAngles(self, names: Any, angles: Any, fractionMaxSpeed: float) -> None:
        """Start moving head joints (at the simulated head speed); returns at once."""
        with self._r.cond:
            self._r.require_awake("setAngles")
            self._set_head(names, angles, True)

    def getAngles(self, names: Any, useSensors: bool) -> list[float]:
        """Head joint angles in NAOqi's convention (HeadPitch nose-down), radians."""
        joints = _joint_names(names)
        with self._r.cond:
            yaw, pitch = self._r.sim.head()
        return [yaw if j == "HeadYaw" else -pitch for j in joints]

    def killTasksUsingResources(self, resourceNames: Any) -> None:
        """End head moves (their blocking calls return); the simulated head stops where it is
        unless the body is walking."""
        joints = _joint_names(resourceNames)
        r = self._r
        with r.cond:
            if joints:
                r.head_gen += 1
                if not r.moving:
                    r.sim.stop()
                r.cond.notify_all()

    def _stop_body(self) -> None:
        """Stop the walk, leave the head (lock held)."""
        self._r.body_gen += 1
        self._r.moving = False
        self._r.sim.walk(0.0)
        self._r.cond.notify_all()

    def _set_head(self, names: Any, angles: Any, absolute: bool) -> tuple[int, float]:
        """Start the simulated head towards NAOqi joint angles (lock held).

        Returns:
            The head command's number and the simulated seconds it takes, settling included
            (as the simulator's Motion times it: travel at head_speed, then settle_s).
        """
        r = self._r
        spec = r.sim.robot
        targets = _last_keyframes(_joint_names(names), angles)
        yaw, pitch = r.sim.head()
        if not absolute:
            targets = {j: a + (yaw if j == "HeadYaw" else -pitch) for j, a in targets.items()}
        to_yaw = float(np.clip(targets.get("HeadYaw", yaw), *spec.head_yaw_limits))
        to_pitch = float(np.clip(-targets.get("HeadPitch", -pitch), *spec.head_pitch_limits))
        r.sim.set_head(to_yaw, to_pitch)
        r.head_gen += 1
        r.cond.notify_all()
        travel = max(abs(to_yaw - yaw), abs(to_pitch - pitch))
        if travel == 0.0:
            return r.head_gen, 0.0
        moving = travel / spec.head_speed if spec.head_speed > 0.0 else 0.0
        return r.head_gen, moving + spec.settle_s


@_service
class ALRobotPosture:
    """Postures: the simulated Nao is always standing; asking for one wakes it."""

    def __init__(self, robot: _ServedRobot) -> None:
        self._r = robot

    def goToPosture(self, postureName: str, maxSpeedFraction: float) -> bool:
        if postureName not in POSTURES:
            raise RuntimeError(f"ALRobotPosture.goToPosture: unknown posture {postureName!r}")
        with self._r.cond:
            self._r.awake = True
        return True

    def getPosture(self) -> str:
        return "Stand"

    def getPostureList(self) -> list[str]:
        return list(POSTURES)


@_service
class ALVideoDevice:
    """The simulated camera: rendered frames at the requested resolution and colour space."""

    def __init__(self, robot: _ServedRobot) -> None:
        self._r = robot
        self._subscribers: dict[str, tuple[int, int, int]] = {}  # handle -> index, res, space

    def subscribeCamera(self, name: str, cameraIndex: int, resolution: int, colorSpace: int,
                        fps: int) -> str:
        cameras = len(self._r.sim.robot.cameras)
        if not 0 <= int(cameraIndex) < cameras:
            raise RuntimeError(f"ALVideoDevice: camera {cameraIndex} is not simulated "
                               f"(cameras 0..{cameras - 1})")
        if int(resolution) not in RESOLUTIONS or int(colorSpace) not in COLOR_SPACES:
            raise RuntimeError(f"ALVideoDevice: resolution {resolution} / colour space "
                               f"{colorSpace} not served (resolutions {sorted(RESOLUTIONS)}, "
                               f"colour spaces {', '.join(map(str, COLOR_SPACES))})")
        with self._r.cond:
            handle = f"{name}_{len(self._subscribers)}"
            self._subscribers[handle] = (int(cameraIndex), int(resolution), int(colorSpace))
        return handle

    def unsubscribe(self, nameId: str) -> bool:
        with self._r.cond:
            return self._subscribers.pop(nameId, None) is not None

    @_image_signature
    def getImageRemote(self, nameId: str) -> tuple:
        """[width, height, layers, colour space, seconds, microseconds, pixels, camera index,
        left, top, right, bottom angles (radians)] of a fresh frame."""
        with self._r.cond:
            if nameId not in self._subscribers:
                raise RuntimeError(f"ALVideoDevice.getImageRemote: no subscriber {nameId!r}")
            index, resolution, space = self._subscribers[nameId]
            frame = self._r.sim.capture()[index]
        width, height = RESOLUTIONS[resolution]
        image = frame.image
        if image.shape[:2] != (height, width):
            image = cv2.resize(image, (width, height), interpolation=cv2.INTER_AREA)
        if space != K_YUV_COLORSPACE:
            image = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)  # grey: RGB and BGR are the same
        mount = self._r.sim.robot.cameras[index]
        half_w = math.atan(mount.width / 2.0 / mount.focal_px)
        half_h = math.atan(mount.height / 2.0 / mount.focal_px)
        seconds = int(frame.time)
        return (width, height, 1 if image.ndim == 2 else 3, space, seconds,
                int((frame.time - seconds) * 1e6), bytearray(image.tobytes()), index,
                half_w, half_h, -half_w, -half_h)


@_service
class ALMemory:
    """The sonar and foot-bumper keys of the Nao's memory."""

    def __init__(self, robot: _ServedRobot) -> None:
        self._r = robot
        self._sonar = {key: name for name, key in SONAR_KEYS.items()}

    def getData(self, key: str) -> float:
        return self.getListData([key])[0]

    def getListData(self, keys: Any) -> list[float]:
        keys = [str(k) for k in keys]
        unknown = [k for k in keys if k not in self._sonar and k not in BUMPER_KEYS]
        if unknown:
            raise RuntimeError(f"ALMemory: data {unknown[0]!r} not found")
        r = self._r
        with r.cond:
            ranges = r.sim.ranges() if any(k in self._sonar for k in keys) else {}
            bumped = r.bumped
            if any(k in BUMPER_KEYS for k in keys):
                r.bumped = False
        return [ranges[self._sonar[k]] if k in self._sonar else float(bumped) for k in keys]


@_service
class ALSonar:
    """Sonar subscription: the simulated sonars always run, so subscribing only succeeds."""

    def subscribe(self, name: str) -> None:
        """Accept a subscriber (real NAOqi starts the sonars for the first one)."""

    def unsubscribe(self, name: str) -> None:
        """Accept an unsubscription."""


class NaoqiServer:
    """The simulator served over NAOqi on a standalone qi session.

    Args:
        world: the world to simulate (the robot starts at its start pose).
        listen: the qi endpoint, ``tcp://HOST:PORT`` (port 0: any free port, see ``url``).
        seed: the simulator's run seed.
        speed: simulated seconds per wall second.

    Raises:
        DriverError: when qi is not installed.
        InputError: for a speed that is not positive, or a listen address that is not
            ``tcp://HOST:PORT`` with a port in 0-65535.
    """

    def __init__(self, world: WorldSpec, listen: str = f"tcp://127.0.0.1:{NAOQI_PORT}",
                 seed: int = 0, speed: float = 1.0) -> None:
        parts = urlsplit(listen)
        try:
            port = parts.port
        except ValueError:  # not a number, or outside 0-65535
            port = None
        if parts.scheme != "tcp" or not parts.hostname or port is None:
            raise InputError("--listen", None, f"tcp://HOST:PORT with a port in 0-65535, "
                                               f"got {listen!r}")
        if qi is None:
            raise DriverError("serving NAOqi needs the qi package: pip install 'vtm-bt[naoqi]'")
        if not speed > 0.0:
            raise InputError("--speed", None, f"a positive speed (simulated s per wall s), "
                                              f"got {speed}")
        self.listen = listen
        self.url = listen
        self.sim = SimDriver(world, NAO, seed=seed)
        self._robot = _ServedRobot(self.sim, speed)
        self._session: Any = None
        self._thread: threading.Thread | None = None
        self._closed = threading.Event()

    def start(self) -> None:
        """Listen, register ALMotion, ALRobotPosture, ALVideoDevice, ALSonar and ALMemory, and
        start the simulator's clock.

        Raises:
            DriverError: when the address cannot be listened on.
        """
        session = qi.Session()
        try:
            session.listenStandalone(self.listen)
        except RuntimeError as exc:
            session.close()
            raise DriverError(f"cannot listen on {self.listen}: {exc}") from None
        r = self._robot
        for service in (ALMotion(r), ALRobotPosture(r), ALVideoDevice(r), ALSonar(), ALMemory(r)):
            session.registerService(type(service).__name__, service)
        self._session = session
        self.url = str(session.endpoints()[0])
        self._thread = threading.Thread(target=r.run, name="naoqi-sim", daemon=True)
        self._thread.start()

    def serve_forever(self) -> None:
        """Block until ``close()`` (from another thread) or KeyboardInterrupt."""
        while not self._closed.wait(0.2):
            pass

    def close(self) -> None:
        """Stop the simulator's clock, wake every blocked call and close the session."""
        self._closed.set()
        with self._robot.cond:
            self._robot.closed = True
            self._robot.cond.notify_all()
        if self._thread is not None:
            self._thread.join()
            self._thread = None
        if self._session is not None:
            self._session.close()
            self._session = None
