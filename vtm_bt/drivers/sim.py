"""The simulator as a robot: a Driver over a world file's physics, camera and range sensors.

SimDriver also implements GroundTruth (the true pose, teleporting) and Clocked: simulated time
only moves in ``advance(dt)``, which runs the motion commands, the physics (collisions, moving
obstacles) and the clock in substeps of at most ``PhysicsWorld.substep``. Odometry starts at the
start pose, so its drift from ``true_pose()`` is the odometric error.
"""

from __future__ import annotations

import numpy as np

from vtm_bt.geometry import Pose
from vtm_bt.robots import RobotSpec, robot_spec
from vtm_bt.vision.model import Frame
from vtm_bt.world.camera import Renderer, camera_view
from vtm_bt.world.motion import Motion, SimClock
from vtm_bt.world.physics import PhysicsWorld
from vtm_bt.world.ranges import read_ranges
from vtm_bt.world.spec import WorldSpec

_EPS = 1e-12  # seconds: a rest of an advance shorter than this is rounding


class SimDriver:
    """A simulated Nao or Pioneer in a world.

    Args:
        world: the validated world.
        robot: the robot spec, or its name ("nao", "pioneer").
        seed: run seed; with ``world.seed`` it seeds the motion noise and the camera noise.
        start: the starting pose; None takes ``world.start``.
        lighting: rendering brightness factor; None takes ``world.lighting``.
        camera_noise: standard deviation of Gaussian pixel noise, grey levels.
        tick: the simulated seconds ``advance()`` moves on when called without ``dt``.
    """

    def __init__(self, world: WorldSpec, robot: RobotSpec | str, seed: int = 0,
                 start: Pose | None = None, lighting: float | None = None,
                 camera_noise: float = 0.0, tick: float = 0.05) -> None:
        self.world = world
        self.robot = robot_spec(robot) if isinstance(robot, str) else robot
        self.tick = tick
        self._lighting = lighting
        self._camera_noise = camera_noise
        motion_seed, camera_seed = np.random.SeedSequence([world.seed, seed]).spawn(2)
        self._camera_seed = int(camera_seed.generate_state(1)[0])
        self._renderer: Renderer | None = None  # built on the first capture (textures cost)
        start = world.start if start is None else start
        self.physics = PhysicsWorld(world, self.robot)
        self.physics.set_robot_pose(start)
        self.motion = Motion(self.robot, np.random.default_rng(motion_seed), start)
        self.clock = SimClock()

    @property
    def sim_time(self) -> float:
        """Simulated seconds since the driver was made."""
        return self.clock.now

    # --- Driver --------------------------------------------------------------------------

    def capture(self) -> list[Frame]:
        """One rendered frame per camera at the current true pose and head angles."""
        if self._renderer is None:
            self._renderer = Renderer(self.world, self._lighting, self._camera_noise,
                                      self._camera_seed)
        pose = self.true_pose()
        head_yaw, head_pitch = self.motion.head()
        movers = self.physics.obstacle_states_moving()
        frames = []
        for mount in self.robot.cameras:
            yaw = mount.yaw + (head_yaw if mount.on_head else 0.0)
            pitch = mount.pitch + (head_pitch if mount.on_head else 0.0)
            image = self._renderer.render(camera_view(pose, mount, head_yaw, head_pitch), movers)
            frames.append(Frame(image=image, camera=mount.name, yaw=yaw, pitch=pitch,
                                focal_px=mount.focal_px, time=self.clock.now))
        return frames

    def set_head(self, yaw: float, pitch: float) -> None:
        """Start moving the head to (yaw, pitch) radians, clamped to the robot's limits."""
        self.motion.set_head(yaw, pitch)

    def head(self) -> tuple[float, float]:
        """The current head (yaw, pitch), radians."""
        return self.motion.head()

    def walk(self, distance: float) -> None:
        """Start walking ``distance`` metres ahead; replaces any body motion under way."""
        self.motion.walk(distance)

    def turn(self, angle: float) -> None:
        """Start turning by ``angle`` radians (CCW); replaces any body motion under way."""
        self.motion.turn(angle)

    def set_velocity(self, forward: float, angular: float) -> None:
        """Drive at ``forward`` m/s and ``angular`` rad/s until told otherwise."""
        self.motion.set_velocity(forward, angular)

    def busy(self) -> bool:
        """True while a walk, a turn or a head move (with its settling pause) is under way."""
        return self.motion.busy()

    def ranges(self) -> dict[str, float]:
        """Every range sensor's reading at the true pose, metres."""
        return read_ranges(self.physics, self.true_pose(), self.robot.ranges)

    def bumped(self) -> bool:
        """True when, since the last call, the body started touching something (a bumper) or
        was driven into a contact (a stall); resting against something is not a bump."""
        started = self.physics.contacts_since_last()
        pushed = self.physics.pushes_since_last()
        return started > 0 or pushed > 0

    def odometry(self) -> Pose:
        """Dead reckoning of the commanded motion from the start pose."""
        return self.motion.odometry

    def now(self) -> float:
        """The simulated clock, seconds."""
        return self.clock.now

    def stop(self) -> None:
        """Stop the body and the head now."""
        self.motion.stop()

    def close(self) -> None:
        """Stop; the simulator holds nothing else to release."""
        self.stop()

    # --- GroundTruth ---------------------------------------------------------------------

    def true_pose(self) -> Pose:
        """The robot's real pose in the world frame."""
        return self.physics.robot_pose()

    def teleport(self, pose: Pose, reset_odometry: bool = False) -> None:
        """Put the robot at ``pose``, motion stopped; odometry jumps there too when asked."""
        self.motion.stop()
        self.physics.set_robot_pose(pose)
        if reset_odometry:
            self.motion.odometry = pose

    # --- Clocked -------------------------------------------------------------------------

    def advance(self, dt: float | None = None) -> None:
        """Run the world for ``dt`` simulated seconds (``tick`` when None): motion commands,
        collisions and moving obstacles, in substeps that end exactly where a command does."""
        left = self.tick if dt is None else dt
        while left > _EPS:
            step = min(left, self.physics.substep, self.motion.time_to_change())
            velocity = self.motion.velocity()
            self.physics.set_robot_velocity(velocity.forward, velocity.angular, velocity.lateral)
            self.physics.step(step)
            self.motion.advance(step)
            self.clock.advance(step)
            left -= step
