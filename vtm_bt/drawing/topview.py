"""Top view of a world: walls, landmarks, obstacles, paths and their training locations.

Drawn with OpenCV into a BGR image, y axis up (image rows are flipped). One world metre is
``px_per_m`` pixels, and a margin of ``margin_px`` pixels surrounds the world's extent, so a
world of size (X, Y) gives an image of (round(Y * px_per_m) + 2 margin, round(X * px_per_m) +
2 margin). ``TopViewCanvas`` keeps that mapping, so run reports can overlay trajectories and poses
on the same pixels (``draw_trajectory``, ``draw_poses``, or the canvas' own methods).
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable, Sequence

import cv2
import numpy as np

from vtm_bt.geometry import Pose, box_corners
from vtm_bt.mapping.field import training_locations
from vtm_bt.world.free_space import free_space
from vtm_bt.world.spec import Landmark, Obstacle, PathSpec, WorldSpec

MARGIN_PX = 48
MIN_CLEARANCE = 0.2  # metres: field locations closer than this to something solid are not drawn
Color = tuple[int, int, int]  # B, G, R

BACKGROUND: Color = (255, 255, 255)
GRID: Color = (232, 232, 232)
WALL: Color = (40, 40, 40)
OBSTACLE: Color = (150, 150, 150)
MOVING: Color = (60, 60, 200)
ROUTE: Color = (200, 140, 30)
LOCATION: Color = (40, 150, 40)
TARGET_LOCATION: Color = (190, 40, 200)
TARGET: Color = (30, 30, 220)
STARTS: Color = (200, 120, 0)
TEXT: Color = (20, 20, 20)
FONT = cv2.FONT_HERSHEY_SIMPLEX


def world_to_px(world: WorldSpec, points: np.ndarray, px_per_m: float = 80.0,
                margin_px: int = MARGIN_PX) -> np.ndarray:
    """World points (N, 2) or (2,) in metres -> integer pixel (column, row), same shape."""
    pts = np.asarray(points, dtype=float)
    cols = margin_px + pts[..., 0] * px_per_m
    rows = margin_px + (world.size[1] - pts[..., 1]) * px_per_m
    return np.rint(np.stack([cols, rows], axis=-1)).astype(np.int32)


class TopViewCanvas:
    """A BGR image with the world-to-pixel mapping of one world.

    Args:
        world: the world drawn.
        px_per_m: pixels per metre.
        margin_px: blank border around the world's extent, pixels.
        image: draw on this image (it must have this canvas' shape) instead of a blank one.
    """

    def __init__(self, world: WorldSpec, px_per_m: float = 80.0, margin_px: int = MARGIN_PX,
                 image: np.ndarray | None = None) -> None:
        self.world = world
        self.px_per_m = float(px_per_m)
        self.margin_px = int(margin_px)
        shape = (int(round(world.size[1] * px_per_m)) + 2 * margin_px,
                 int(round(world.size[0] * px_per_m)) + 2 * margin_px, 3)
        if image is None:
            image = np.full(shape, BACKGROUND, dtype=np.uint8)
        elif image.shape != shape:
            raise ValueError(f"image shape {image.shape} does not match the canvas {shape}")
        self.image = image

    def to_px(self, points: np.ndarray) -> np.ndarray:
        """World metres (N, 2) or (2,) -> integer pixels (column, row)."""
        return world_to_px(self.world, points, self.px_per_m, self.margin_px)

    def length_px(self, metres: float) -> int:
        return max(1, int(round(metres * self.px_per_m)))

    def draw_polyline(self, points: np.ndarray, color: Color, thickness: int = 2,
                      closed: bool = False) -> None:
        """A polyline through world points (N, 2), metres."""
        pts = self.to_px(np.asarray(points, dtype=float).reshape(-1, 2))
        cv2.polylines(self.image, [pts.reshape(-1, 1, 2)], closed, color, thickness, cv2.LINE_AA)

    def draw_circle(self, center: Sequence[float] | np.ndarray, radius: float, color: Color,
                    thickness: int = 2) -> None:
        """A circle of ``radius`` metres; thickness -1 fills it."""
        cv2.circle(self.image, tuple(int(v) for v in self.to_px(center)), self.length_px(radius),
                   color, thickness, cv2.LINE_AA)

    def draw_arrow(self, start: Sequence[float] | np.ndarray, end: Sequence[float] | np.ndarray,
                   color: Color, thickness: int = 2) -> None:
        """An arrow between two world points, metres."""
        a, b = self.to_px(start), self.to_px(end)
        cv2.arrowedLine(self.image, (int(a[0]), int(a[1])), (int(b[0]), int(b[1])), color,
                        thickness, cv2.LINE_AA, tipLength=0.35)

    def draw_pose(self, pose: Pose, color: Color, length: float = 0.2,
                  thickness: int = 2) -> None:
        """A pose as an arrow ``length`` metres long along its heading."""
        start = np.array([pose.x, pose.y])
        self.draw_arrow(start, start + length * np.array([math.cos(pose.theta),
                                                           math.sin(pose.theta)]),
                        color, thickness)

    def draw_text(self, at: Sequence[float] | np.ndarray, text: str, color: Color = TEXT,
                  scale: float = 0.4) -> None:
        """Text whose lower-left corner is at a world point, metres."""
        p = self.to_px(at)
        cv2.putText(self.image, text, (int(p[0]), int(p[1])), FONT, scale, color, 1,
                    cv2.LINE_AA)

    def draw_box(self, center: np.ndarray, size: np.ndarray, angle: float, color: Color,
                 thickness: int = -1) -> None:
        """A rotated rectangle (centre and size in metres, angle in radians); -1 fills it."""
        pts = self.to_px(box_corners(center, size, angle))
        if thickness < 0:
            cv2.fillPoly(self.image, [pts], color, cv2.LINE_AA)
        else:
            cv2.polylines(self.image, [pts], True, color, thickness, cv2.LINE_AA)


def draw_top_view(world: WorldSpec, path: str | None = None, px_per_m: float = 80.0,
                  extra: Sequence[Callable[[TopViewCanvas], None]] = ()) -> np.ndarray:
    """The top view of a world as a BGR image (H, W, 3) uint8.

    Args:
        world: the world to draw.
        path: draw only this path; None draws all of them.
        px_per_m: pixels per metre.
        extra: overlays, each called with the canvas after the world is drawn.

    Raises:
        KeyError: when ``path`` names no path of the world.
    """
    canvas = TopViewCanvas(world, px_per_m)
    _draw_grid(canvas)
    for wall in world.walls:
        canvas.draw_polyline(wall.points, WALL, thickness=3)
    for obstacle in world.obstacles:
        _draw_obstacle(canvas, obstacle)
    for landmark in world.landmarks:
        _draw_landmark(canvas, landmark)
    paths = [world.path(path)] if path is not None else list(world.paths.values())
    keep = free_space(world, MIN_CLEARANCE)
    for spec in paths:
        _draw_path(canvas, spec, keep)
    canvas.draw_pose(world.start, STARTS, length=0.35, thickness=2)
    _draw_labels(canvas, world)
    for overlay in extra:
        overlay(canvas)
    return canvas.image


def draw_trajectory(img: np.ndarray, world: WorldSpec, points: np.ndarray, color: Color,
                    px_per_m: float = 80.0, thickness: int = 2) -> np.ndarray:
    """Draw a trajectory (N, 2) in world metres onto a top view of ``world``; returns ``img``."""
    TopViewCanvas(world, px_per_m, image=img).draw_polyline(points, color, thickness)
    return img


def draw_poses(img: np.ndarray, world: WorldSpec, poses: Sequence[Pose], color: Color,
               px_per_m: float = 80.0, length: float = 0.2) -> np.ndarray:
    """Draw poses as heading arrows onto a top view of ``world``; returns ``img``."""
    canvas = TopViewCanvas(world, px_per_m, image=img)
    for pose in poses:
        canvas.draw_pose(pose, color, length)
    return img


def landmark_color(landmark: Landmark) -> Color:
    """A stable, saturated colour per landmark name (BGR)."""
    hue = zlib.crc32(landmark.name.encode()) % 180
    hsv = np.array([[[hue, 200, 210]]], dtype=np.uint8)
    b, g, r = cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)[0, 0]
    return int(b), int(g), int(r)


def _draw_grid(canvas: TopViewCanvas) -> None:
    width, height = canvas.world.size
    for x in range(int(math.floor(width)) + 1):
        canvas.draw_polyline(np.array([[x, 0.0], [x, height]]), GRID, thickness=1)
    for y in range(int(math.floor(height)) + 1):
        canvas.draw_polyline(np.array([[0.0, y], [width, y]]), GRID, thickness=1)


def _draw_obstacle(canvas: TopViewCanvas, obstacle: Obstacle) -> None:
    shade = int(obstacle.shade)
    fill = (shade, shade, shade)
    if obstacle.kind == "circle":
        canvas.draw_circle(obstacle.center, obstacle.radius, fill, thickness=-1)
        canvas.draw_circle(obstacle.center, obstacle.radius, OBSTACLE, thickness=1)
    else:
        canvas.draw_box(obstacle.center, obstacle.size, obstacle.angle, fill)
        canvas.draw_box(obstacle.center, obstacle.size, obstacle.angle, OBSTACLE, thickness=1)
    if obstacle.moving:
        canvas.draw_arrow(obstacle.center, obstacle.center + 2.0 * obstacle.velocity, MOVING, 2)


def _draw_landmark(canvas: TopViewCanvas, landmark: Landmark) -> None:
    color = landmark_color(landmark)
    if landmark.kind == "box":
        canvas.draw_box(landmark.center, landmark.size, landmark.angle, color)
        canvas.draw_box(landmark.center, landmark.size, landmark.angle, WALL, thickness=1)
        label_at = np.asarray(landmark.center, dtype=float)
    else:
        canvas.draw_polyline(landmark.segment, color, thickness=max(4, canvas.length_px(0.07)))
        label_at = np.mean(landmark.segment, axis=0)
    col, row = canvas.to_px(label_at)
    cv2.putText(canvas.image, landmark.name, (int(col) + 3, int(row) - 4), FONT, 0.3, TEXT, 1,
                cv2.LINE_AA)


def _draw_path(canvas: TopViewCanvas, spec: PathSpec,
               keep: Callable[[float, float], bool]) -> None:
    canvas.draw_circle(spec.starts.center, spec.starts.radius, STARTS, thickness=1)
    canvas.draw_circle(spec.target.center, spec.target.radius, TARGET, thickness=2)
    canvas.draw_polyline(spec.route, ROUTE, thickness=2)
    for location in training_locations(spec, keep):
        canvas.draw_pose(location.pose, TARGET_LOCATION if location.is_target else LOCATION,
                         length=0.15, thickness=1)
    canvas.draw_text(np.asarray(spec.route[-1], dtype=float) + [0.1, 0.1], spec.name, ROUTE, 0.45)


def _draw_labels(canvas: TopViewCanvas, world: WorldSpec) -> None:
    """The world's name in the top margin and a 1 m scale bar in the bottom one."""
    img = canvas.image
    cv2.putText(img, world.name, (canvas.margin_px, canvas.margin_px - 16), FONT, 0.6, TEXT, 1,
                cv2.LINE_AA)
    row = img.shape[0] - canvas.margin_px // 2
    left = canvas.margin_px
    right = left + canvas.length_px(1.0)
    cv2.line(img, (left, row), (right, row), TEXT, 2, cv2.LINE_AA)
    for col in (left, right):
        cv2.line(img, (col, row - 5), (col, row + 5), TEXT, 1, cv2.LINE_AA)
    cv2.putText(img, "1 m", (right + 6, row + 4), FONT, 0.4, TEXT, 1, cv2.LINE_AA)
