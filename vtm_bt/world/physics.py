"""The physical side of a world: a top-view pymunk space with walls, boxes, obstacles, a robot.

Walls are thin static segments; landmark boxes and static obstacles are static shapes; moving
obstacles are dynamic bodies driven at a constant speed that reflect their velocity off whatever
they touch; the robot is a circle driven by velocity (set every substep), so the solver stops it
at a wall instead of letting it pass. Posters are not physical and do not exist here.
World frame: metres, x right, y up, angles in radians counter-clockwise.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pymunk

from vtm_bt.geometry import Pose, box_corners, wrap_angle
from vtm_bt.robots import RobotSpec
from vtm_bt.world.spec import Obstacle, WorldSpec

WALL_RADIUS = 0.01  # metres: half the thickness of a wall segment
SUBSTEP = 0.01  # seconds: the longest physics step
COLLISION_SLOP = 0.001  # metres of overlap the solver tolerates (pymunk default: 0.1)
PUSH_M_S = 1e-3  # m/s: velocity taken away by a contact that counts as pushing into it
ROBOT_MASS = 10.0  # kg; only its ratio to the obstacles' mass matters
OBSTACLE_MASS = 1000.0  # kg: a walking person shoves the robot, not the other way round

ROBOT_CATEGORY = 0b1
ROBOT_COLLISION_TYPE = 1
SENSOR_FILTER = pymunk.ShapeFilter(mask=pymunk.ShapeFilter.ALL_MASKS() ^ ROBOT_CATEGORY)
"""Query filter for range sensors: everything physical except the robot itself."""


def _obstacle_shape(body: pymunk.Body, obstacle: Obstacle, at_origin: bool) -> pymunk.Shape:
    """The shape of an obstacle on ``body``: relative to the body (moving) or in world frame."""
    center = np.zeros(2) if at_origin else obstacle.center
    angle = 0.0 if at_origin else obstacle.angle
    if obstacle.kind == "circle":
        return pymunk.Circle(body, obstacle.radius, offset=(float(center[0]), float(center[1])))
    corners = box_corners(center, obstacle.size, angle)
    return pymunk.Poly(body, [tuple(map(float, p)) for p in corners])


class PhysicsWorld:
    """The pymunk space of a world with one robot in it.

    Args:
        world: the validated world.
        robot: the robot's spec (its collision radius is used).
        substep: the longest physics step, seconds.
    """

    def __init__(self, world: WorldSpec, robot: RobotSpec, substep: float = SUBSTEP) -> None:
        self.world = world
        self.substep = substep
        self.space = pymunk.Space()
        self.space.collision_slop = COLLISION_SLOP
        static = self.space.static_body
        shapes: list[pymunk.Shape] = []
        for wall in world.walls:
            for a, b in zip(wall.points[:-1], wall.points[1:], strict=True):
                shapes.append(pymunk.Segment(static, tuple(map(float, a)), tuple(map(float, b)),
                                             WALL_RADIUS))
        for landmark in world.landmarks:
            if landmark.physical:
                corners = box_corners(landmark.center, landmark.size, landmark.angle)
                shapes.append(pymunk.Poly(static, [tuple(map(float, p)) for p in corners]))
        self._obstacles: list[tuple[Obstacle, pymunk.Body | None]] = []
        self._moving: list[tuple[pymunk.Body, np.ndarray]] = []  # body, wanted velocity
        for obstacle in world.obstacles:
            if not obstacle.moving:
                shapes.append(_obstacle_shape(static, obstacle, at_origin=False))
                self._obstacles.append((obstacle, None))
                continue
            body = pymunk.Body(OBSTACLE_MASS, math.inf)
            body.position = tuple(map(float, obstacle.center))
            body.angle = obstacle.angle
            shape = _obstacle_shape(body, obstacle, at_origin=True)
            shape.friction = 0.0
            self.space.add(body, shape)
            self._obstacles.append((obstacle, body))
            self._moving.append((body, np.array(obstacle.velocity, dtype=float)))
        for shape in shapes:
            shape.friction = 0.0
        self.space.add(*shapes)

        self.robot_body = pymunk.Body(ROBOT_MASS, math.inf)
        self.robot_shape = pymunk.Circle(self.robot_body, robot.radius)
        self.robot_shape.friction = 0.0
        self.robot_shape.collision_type = ROBOT_COLLISION_TYPE
        self.robot_shape.filter = pymunk.ShapeFilter(categories=ROBOT_CATEGORY)
        self.space.add(self.robot_body, self.robot_shape)
        self._command = (0.0, 0.0, 0.0)  # forward, lateral (m/s), angular (rad/s); body frame
        self._contacts = 0
        self._touching = 0
        self._pushes = 0
        self.space.on_collision(ROBOT_COLLISION_TYPE, None, begin=self._begin,
                                separate=self._separate)
        self.set_robot_pose(world.start)

    # --- the robot -----------------------------------------------------------------------

    def robot_pose(self) -> Pose:
        """The robot's true pose (world frame, metres and radians)."""
        x, y = self.robot_body.position
        return Pose(float(x), float(y), wrap_angle(self.robot_body.angle))

    def set_robot_pose(self, pose: Pose) -> None:
        """Put the robot at ``pose`` at rest (no collision check)."""
        self.robot_body.position = (pose.x, pose.y)
        self.robot_body.angle = pose.theta
        self.robot_body.velocity = (0.0, 0.0)
        self.robot_body.angular_velocity = 0.0
        self._command = (0.0, 0.0, 0.0)
        self.space.reindex_shapes_for_body(self.robot_body)

    def set_robot_velocity(self, forward: float, angular: float, lateral: float = 0.0) -> None:
        """Drive the robot at body-frame ``forward`` / ``lateral`` (left) m/s and ``angular``
        rad/s from now on; contacts may stop it short of that."""
        self._command = (float(forward), float(lateral), float(angular))

    def contacts_since_last(self) -> int:
        """How many times the robot started touching something since the last call."""
        count, self._contacts = self._contacts, 0
        return count

    def touching(self) -> bool:
        """True while the robot is in contact with anything."""
        return self._touching > 0

    def pushes_since_last(self) -> int:
        """Substeps since the last call in which the robot was driven into a contact (the
        solver took part of its velocity away): a wheeled robot's stall."""
        count, self._pushes = self._pushes, 0
        return count

    # --- obstacles -----------------------------------------------------------------------

    def obstacle_states(self) -> list[Obstacle]:
        """Every obstacle with its current centre, angle and velocity (world frame)."""
        out = []
        for obstacle, body in self._obstacles:
            if body is None:
                out.append(obstacle)
            else:
                out.append(dataclasses.replace(
                    obstacle, center=np.array(body.position, dtype=float), angle=body.angle,
                    velocity=np.array(body.velocity, dtype=float)))
        return out

    def obstacle_states_moving(self) -> list[Obstacle]:
        """Only the moving obstacles, as in ``obstacle_states`` (the static ones never change)."""
        return [o for o in self.obstacle_states() if o.moving]

    # --- time ----------------------------------------------------------------------------

    def step(self, dt: float) -> None:
        """Advance the space by ``dt`` seconds in equal substeps no longer than ``substep``."""
        if dt <= 0.0:
            return
        n = max(1, math.ceil(dt / self.substep - 1e-9))
        h = dt / n
        for _ in range(n):
            forward, lateral, angular = self._command
            c, s = math.cos(self.robot_body.angle), math.sin(self.robot_body.angle)
            velocity = np.array([c * forward - s * lateral, s * forward + c * lateral])
            # pymunk moves bodies before it solves contacts, so a velocity into a surface the
            # robot already touches would sink it in (about 5 cm at 0.3 m/s): slide instead.
            wanted = velocity.copy()
            for _ in range(3):
                self.robot_body.each_arbiter(_slide, self.robot_body, velocity)
            if float(np.abs(wanted - velocity).max()) > PUSH_M_S:
                self._pushes += 1
            self.robot_body.velocity = (float(velocity[0]), float(velocity[1]))
            self.robot_body.angular_velocity = angular
            for body, velocity in self._moving:
                body.velocity = (float(velocity[0]), float(velocity[1]))
                body.angular_velocity = 0.0
            self.space.step(h)
            for body, velocity in self._moving:
                body.each_arbiter(_reflect, body, velocity)

    def _begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self._contacts += 1
        self._touching += 1

    def _separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self._touching = max(0, self._touching - 1)


def _outward_normal(arbiter: pymunk.Arbiter, body: pymunk.Body) -> np.ndarray:
    """The contact normal pointing from ``body`` into the other shape."""
    normal = np.array(arbiter.normal, dtype=float)  # from shapes[0] towards shapes[1]
    return normal if arbiter.shapes[0].body is body else -normal


def _reflect(arbiter: pymunk.Arbiter, body: pymunk.Body, velocity: np.ndarray) -> None:
    """Mirror a moving obstacle's wanted ``velocity`` (in place) off a contact it moves into;
    the speed stays the same."""
    normal = _outward_normal(arbiter, body)
    approach = float(velocity @ normal)
    if approach > 0.0:
        velocity -= 2.0 * approach * normal


def _slide(arbiter: pymunk.Arbiter, body: pymunk.Body, velocity: np.ndarray) -> None:
    """Remove (in place) the part of the robot's ``velocity`` that goes into a contact."""
    normal = _outward_normal(arbiter, body)
    approach = float(velocity @ normal)
    if approach > 0.0:
        velocity -= approach * normal
