"""The synthetic pinhole camera: grey 640x480 images of a world from a camera pose.

Rendering is column-factored. Every image column is one ray in the floor plane (columns to the
right look clockwise); it is intersected with every vertical surface at once in numpy: walls
(full height), landmark posters (``bottom``..``top``), landmark box faces and obstacles (from the
floor up to their top), and exact circles. Per column the nearest wall is the background and
the ``LAYERS`` nearest shorter surfaces in front of it are composited over it, nearest on top,
then the ceiling above the horizon and the floor below where nothing covers a pixel. A surface
at perpendicular depth d spans rows v(z) = cy + f tan(pitch) - f (z - z_cam) / d: pitch is
approximated by a vertical shift of the image, valid for |pitch| up to about 15 degrees.

Textures are mapped by arc length along the whole wall polyline, poster or box perimeter (no
seams) and read left to right from whichever side the camera is on (never mirrored). Every
texture is stored with mip levels halved separately in u and in v and picked per column from
the surface's footprint, so slanted surfaces do not alias. All levels live in one flat atlas,
stored column-major, so each pixel costs one multiply-add and one ``np.take``. The lighting
factor is baked into the atlas; optional Gaussian pixel noise comes from a seeded stream.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from vtm_bt.geometry import Pose, box_corners, wrap_angle
from vtm_bt.robots import CameraMount
from vtm_bt.world.spec import Obstacle, Texture, WorldSpec
from vtm_bt.world.textures import MAX_LONG_PX, texture_image

LAYERS = 4  # shorter-than-wall surfaces composited per column; farther ones are dropped
FLOOR_SHADE = 120
CEILING_SHADE = 225
MIN_LEVEL_PX = 2  # smallest mip level side, pixels
_EPS = 1e-9


@dataclass(frozen=True)
class CameraView:
    """A camera pose and its intrinsics.

    Attributes:
        x, y, z: optical centre in the world frame, metres.
        yaw: optical axis heading, radians, counter-clockwise from +x.
        pitch: optical axis elevation, radians, nose-up positive.
        width, height: image size, pixels.
        focal_px: focal distance, pixels.
    """

    x: float
    y: float
    z: float
    yaw: float
    pitch: float
    width: int = 640
    height: int = 480
    focal_px: float = 721.6


def camera_view(pose: Pose, mount: CameraMount, head_yaw: float = 0.0,
                head_pitch: float = 0.0) -> CameraView:
    """The view of camera ``mount`` on a robot at ``pose``.

    The mount offset (body frame: x forward, y left) and the mount yaw/pitch are added to the
    body pose; for a head camera (``mount.on_head``) the head turns about the body origin, so
    head yaw rotates the offset as well, and head yaw/pitch add to the camera angles.

    Args:
        pose: robot pose in the world, metres / radians.
        mount: the camera on the robot.
        head_yaw: head yaw, radians, counter-clockwise positive.
        head_pitch: head pitch, radians, nose-up positive.
    """
    if not mount.on_head:
        head_yaw = head_pitch = 0.0
    at = pose.compose(0.0, 0.0, head_yaw).compose(mount.x, mount.y)
    return CameraView(x=at.x, y=at.y, z=mount.z, yaw=wrap_angle(at.theta + mount.yaw),
                      pitch=mount.pitch + head_pitch, width=mount.width, height=mount.height,
                      focal_px=mount.focal_px)


@dataclass
class _Surfaces:
    """Vertical rectangles over floor segments p0 -> p0 + d, one row per segment.

    ``tex`` indexes the atlas' textures (-1: plain ``shade``); ``u0`` is the arc length of p0
    along its whole surface of length ``length``; ``cull`` drops a face seen from inside.
    """

    p0: np.ndarray  # (S, 2)
    d: np.ndarray  # (S, 2)
    bottom: np.ndarray  # (S,)
    top: np.ndarray
    tex: np.ndarray  # (S,) int
    shade: np.ndarray  # (S,) int
    u0: np.ndarray
    length: np.ndarray
    cull: np.ndarray  # (S,) bool: one-sided (box faces, counter-clockwise)

    @classmethod
    def empty(cls) -> _Surfaces:
        z = np.zeros(0)
        return cls(np.zeros((0, 2)), np.zeros((0, 2)), z, z, z.astype(int), z.astype(int), z, z,
                   z.astype(bool))

    @classmethod
    def polyline(cls, points: np.ndarray, bottom: float, top: float, tex: int, shade: int,
                 closed_faces: bool = False) -> _Surfaces:
        pts = np.asarray(points, dtype=float)
        d = np.diff(pts, axis=0)
        seg_len = np.hypot(d[:, 0], d[:, 1])
        n = len(d)
        u0 = np.concatenate([[0.0], np.cumsum(seg_len)[:-1]])
        full = np.full(n, float(seg_len.sum()))
        return cls(pts[:-1], d, np.full(n, bottom), np.full(n, top), np.full(n, tex),
                   np.full(n, shade), u0, full, np.full(n, closed_faces))

    def take(self, keep: np.ndarray) -> _Surfaces:
        return _Surfaces(*(getattr(self, f)[keep] for f in _SURFACE_FIELDS))

    @classmethod
    def concat(cls, parts: Sequence[_Surfaces]) -> _Surfaces:
        if not parts:
            return cls.empty()
        return cls(*(np.concatenate([getattr(p, f) for p in parts]) for f in _SURFACE_FIELDS))

    def in_view(self, origin: np.ndarray, yaw: float, half_fov: float) -> _Surfaces:
        """The segments that may cross the horizontal field of view (those with both ends
        outside the same edge of the view wedge cannot)."""
        rel0, rel1 = self.p0 - origin, self.p0 + self.d - origin
        keep = np.ones(len(rel0), dtype=bool)
        for side in (1.0, -1.0):  # left edge, right edge
            a = yaw + side * half_fov
            edge = np.array([math.cos(a), math.sin(a)])
            out0 = side * (edge[0] * rel0[:, 1] - edge[1] * rel0[:, 0]) > 0
            out1 = side * (edge[0] * rel1[:, 1] - edge[1] * rel1[:, 0]) > 0
            keep &= ~(out0 & out1)
        return self.take(keep)


_SURFACE_FIELDS = ("p0", "d", "bottom", "top", "tex", "shade", "u0", "length", "cull")


def _box_outline(center: np.ndarray, size: np.ndarray, angle: float) -> np.ndarray:
    """Closed counter-clockwise corner polyline (5, 2) of a box, metres."""
    corners = box_corners(center, size, angle)
    return np.vstack([corners, corners[:1]])


def _obstacle_parts(obstacles: Sequence[Obstacle]) -> tuple[_Surfaces, np.ndarray]:
    """Plain box faces, and circles as rows (cx, cy, radius, height, shade)."""
    boxes = [_Surfaces.polyline(_box_outline(o.center, o.size, o.angle), 0.0, o.height, -1,
                                o.shade, closed_faces=True)
             for o in obstacles if o.kind == "box"]
    circles = np.array([[o.center[0], o.center[1], o.radius, o.height, o.shade]
                        for o in obstacles if o.kind == "circle"], dtype=float).reshape(-1, 5)
    return _Surfaces.concat(boxes), circles


class _Atlas:
    """All textures with their u/v mip levels in one flat uint8 array, lighting applied.

    Level (lu, lv) of texture i is stored column-major with one padding texel above and below
    each column, so a v lookup that rounds past either edge stays inside the texture. Entries
    0..255 of the atlas are the plain shades (the palette).
    """

    def __init__(self, images: Sequence[np.ndarray], lighting: float) -> None:
        self.n_u = np.array([_levels(im.shape[1]) for im in images], dtype=int)
        self.n_v = np.array([_levels(im.shape[0]) for im in images], dtype=int)
        top = int(max([*self.n_u, *self.n_v, 1]))
        self.offset = np.zeros((len(images), top, top), dtype=np.int64)
        self.width = np.ones((len(images), top), dtype=np.int64)  # per u level
        self.height = np.ones((len(images), top), dtype=np.int64)  # per v level
        size = 256
        for i, image in enumerate(images):  # where each level goes, from the sizes alone
            heights = _halvings(image.shape[0], self.n_v[i])
            self.height[i, :len(heights)] = heights
            for lu, w in enumerate(_halvings(image.shape[1], self.n_u[i])):
                self.width[i, lu] = w
                for lv, h in enumerate(heights):
                    self.offset[i, lu, lv] = size
                    size += (h + 2) * w
        lit = np.clip(np.rint(np.arange(256) * lighting), 0, 255).astype(np.uint8)
        # One allocation, each level lit and written in place as it is made: building all
        # levels first and copying them in held twice the atlas at the peak, and the many
        # freed levels stayed in the process (the building's 173 MB atlas cost 390 MB).
        self.data = np.empty(size, dtype=np.uint8)
        self.data[:256] = lit
        for i, image in enumerate(images):
            column = image
            for lu in range(self.n_u[i]):
                level = column
                for lv in range(self.n_v[i]):
                    h, w = level.shape
                    at = int(self.offset[i, lu, lv])
                    block = self.data[at:at + (h + 2) * w].reshape(w, h + 2)  # column-major
                    block[:, 1:-1] = lit[level.T]
                    block[:, 0], block[:, -1] = lit[level[0]], lit[level[-1]]
                    level = _halve(level, axis=0)
                column = _halve(column, axis=1)


def _halvings(n: int, levels: int) -> list[int]:
    """The side of each of ``levels`` mip levels from ``n`` pixels (as ``_halve`` makes them)."""
    sides = [n]
    while len(sides) < levels:
        sides.append(max(1, (sides[-1] + 1) // 2))
    return sides


def _levels(n: int) -> int:
    return 1 + max(0, int(math.floor(math.log2(max(n, 1) / MIN_LEVEL_PX))))


def _halve(image: np.ndarray, axis: int) -> np.ndarray:
    h, w = image.shape
    size = (w, max(1, (h + 1) // 2)) if axis == 0 else (max(1, (w + 1) // 2), h)
    return cv2.resize(image, size, interpolation=cv2.INTER_AREA)


def _atlas_image(texture: Texture, width_m: float, height_m: float) -> np.ndarray:
    image = texture_image(texture, width_m, height_m)
    scale = MAX_LONG_PX / max(image.shape)
    if scale < 1.0:
        size = (max(1, round(image.shape[1] * scale)), max(1, round(image.shape[0] * scale)))
        image = cv2.resize(image, size, interpolation=cv2.INTER_AREA)
    return image


class Renderer:
    """Renders grey images of one world; textures and the atlas are built once, here.

    Args:
        world: the world; its walls, landmarks and static obstacles are drawn.
        lighting: brightness factor multiplying every shade (clipped to 255); None takes
            ``world.lighting``.
        noise_std: standard deviation of Gaussian pixel noise, grey levels (0: none).
        seed: seeds the noise, so a renderer gives the same sequence of frames for a seed.
    """

    def __init__(self, world: WorldSpec, lighting: float | None = None, noise_std: float = 0.0,
                 seed: int = 0) -> None:
        self.world = world
        self.lighting = float(world.lighting if lighting is None else lighting)
        self.noise_std = float(noise_std)
        self._rng = np.random.Generator(np.random.PCG64(seed))
        images: list[np.ndarray] = []
        self._tex_size: list[tuple[float, float]] = []  # metres (u, v) of each texture

        def texture_id(texture: Texture, width_m: float, height_m: float) -> int:
            if texture.kind == "plain":
                return -1
            images.append(_atlas_image(texture, width_m, height_m))
            self._tex_size.append((width_m, height_m))
            return len(images) - 1

        h = world.wall_height
        walls = []
        for wall in world.walls:
            length = float(np.hypot(*np.diff(wall.points, axis=0).T).sum())
            walls.append(_Surfaces.polyline(wall.points, 0.0, h,
                                            texture_id(wall.texture, length, h),
                                            wall.texture.shade))
        self._walls = _Surfaces.concat(walls)
        parts = []
        for mark in world.landmarks:
            if mark.kind == "box":
                points = _box_outline(mark.center, mark.size, mark.angle)
            else:
                points = np.asarray(mark.segment, dtype=float)
            length = float(np.hypot(*np.diff(points, axis=0).T).sum())
            tex = texture_id(mark.texture, length, mark.top - mark.bottom)
            parts.append(_Surfaces.polyline(points, mark.bottom, mark.top, tex,
                                            mark.texture.shade, closed_faces=mark.kind == "box"))
        static = [o for o in world.obstacles if not o.moving]
        boxes, self._circles = _obstacle_parts(static)
        self._partial = _Surfaces.concat([*parts, boxes])
        self._atlas = _Atlas(images, self.lighting)
        self._tex_m = np.array(self._tex_size, dtype=float).reshape(-1, 2)
        self._rows: dict[tuple[int, int], np.ndarray] = {}

    def render(self, view: CameraView, movers: Sequence[Obstacle] = ()) -> np.ndarray:
        """The grey image seen from ``view``.

        Args:
            view: camera pose and intrinsics.
            movers: the current states of moving obstacles (their ``center`` now), drawn plain
                in ``shade`` from the floor to ``height``, occluding what is behind them.

        Returns:
            (view.height, view.width) uint8 grey image.
        """
        w, h, f = view.width, view.height, view.focal_px
        offsets = np.arctan((w / 2.0 - np.arange(w) - 0.5) / f)  # column -> angle, radians
        rays = np.stack([np.cos(view.yaw + offsets), np.sin(view.yaw + offsets)], axis=1)
        origin = np.array([view.x, view.y])

        half_fov = abs(float(offsets[0])) + 1e-6
        walls = self._walls.in_view(origin, view.yaw, half_fov)
        wall = _hits(origin, rays, walls, np.zeros((0, 5))).nearest(1)
        mover_boxes, mover_circles = _obstacle_parts(movers)
        partial = _Surfaces.concat([self._partial, mover_boxes]).in_view(origin, view.yaw,
                                                                          half_fov)
        hits = _hits(origin, rays, partial, np.concatenate([self._circles, mover_circles]))
        hits.t[hits.t > wall.t + 1e-6] = np.inf  # hidden behind the nearest wall
        layers = _Layers.concat([hits.nearest(LAYERS), wall])  # nearest first, wall last

        visible = np.isfinite(layers.t)
        depth = np.where(visible, np.maximum(layers.t * np.cos(offsets)[:, None], _EPS), 1.0)
        horizon = h / 2.0 + f * math.tan(view.pitch)
        v_top = horizon - f * (layers.top - view.z) / depth
        v_bot = horizon - f * (layers.bottom - view.z) / depth
        row_top = np.where(visible, np.clip(np.ceil(v_top - 0.5), 0, h), 0).astype(np.int64)
        row_bot = np.where(visible, np.clip(np.ceil(v_bot - 0.5), 0, h), 0).astype(np.int64)
        base, scale = self._lookup(layers, depth, f)
        base -= v_top * scale  # texel row = (row + 0.5 - v_top) * scale
        return self._compose(view, row_top, row_bot, int(np.clip(math.ceil(horizon - 0.5), 0, h)),
                             base, scale)

    def _lookup(self, layers: _Layers, depth: np.ndarray, f: float
                ) -> tuple[np.ndarray, np.ndarray]:
        """Atlas line per (column, layer): index = base + (row + 0.5 - v_top) * scale.

        Textured layers pick the mip level whose texels are about one pixel wide (horizontal
        footprint t cos^2(offset) / (f cos(incidence)), vertical d / f, in texels of level 0)
        and return (index of the top texel of the hit's texture column, texels per row);
        plain layers read their palette entry with scale 0.
        """
        a = self._atlas
        textured = layers.tex >= 0
        base = layers.shade.astype(float)
        scale = np.zeros(base.shape)
        if not textured.any():
            return base, scale
        ti = np.where(textured, layers.tex, 0)
        width_m, height_m = self._tex_m[ti, 0], self._tex_m[ti, 1]
        foot_u = depth**2 / layers.t / (f * np.maximum(layers.cos_inc, 1e-3)) \
            * (a.width[ti, 0] / width_m)
        foot_v = depth / f * (a.height[ti, 0] / height_m)
        lu = np.clip(np.floor(np.log2(np.maximum(foot_u, 1e-9)) + 0.5), 0, a.n_u[ti] - 1)
        lv = np.clip(np.floor(np.log2(np.maximum(foot_v, 1e-9)) + 0.5), 0, a.n_v[ti] - 1)
        lu, lv = lu.astype(int), lv.astype(int)
        wl, hl = a.width[ti, lu], a.height[ti, lv]
        u_px = np.clip(np.floor(layers.u / width_m * wl), 0, wl - 1)
        tex_base = a.offset[ti, lu, lv] + u_px * (hl + 2) + 1
        return (np.where(textured, tex_base, base),
                np.where(textured, depth / f * hl / height_m, scale))

    def _compose(self, view: CameraView, row_top: np.ndarray, row_bot: np.ndarray,
                 row_horizon: int, base: np.ndarray, scale: np.ndarray) -> np.ndarray:
        """Per column, cut the rows into runs owned by one layer (the first, i.e. nearest,
        covering them; else ceiling above the horizon and floor below), expand the runs to
        pixels and read the atlas."""
        w, h = view.width, view.height
        edges = np.concatenate([row_top, row_bot, np.broadcast_to([[0, h, row_horizon]], (w, 3))],
                               axis=1)
        edges.sort(axis=1)
        lengths = np.diff(edges, axis=1)
        mid = (edges[:, :-1] + edges[:, 1:]) * 0.5
        cover = (row_top[:, None, :] <= mid[:, :, None]) & (mid[:, :, None] < row_bot[:, None, :])
        owner = np.argmax(cover, axis=2)
        owned = cover.any(axis=2)
        cols = np.arange(w)[:, None]
        background = np.where(mid < row_horizon, CEILING_SHADE, FLOOR_SHADE)
        run_base = np.where(owned, base[cols, owner], background)
        run_scale = np.where(owned, scale[cols, owner], 0.0)
        flat_len = lengths.ravel()
        pixel_base = np.repeat(run_base.ravel(), flat_len)
        pixel_base += self._row_centres(w, h) * np.repeat(run_scale.ravel(), flat_len)
        image = np.take(self._atlas.data, pixel_base.astype(np.intp)).reshape(w, h).T
        if self.noise_std > 0.0:
            noise = self._rng.standard_normal((h, w), dtype=np.float32)
            noise *= self.noise_std
            noise += image
            noise += 0.5
            return np.clip(noise, 0, 255, out=noise).astype(np.uint8)
        return np.ascontiguousarray(image)

    def _row_centres(self, w: int, h: int) -> np.ndarray:
        """row + 0.5 for every pixel, column-major (the order runs are expanded in)."""
        key = (w, h)
        if key not in self._rows:
            self._rows[key] = np.tile(np.arange(h) + 0.5, w)
        return self._rows[key]


@dataclass
class _Layers:
    """What each column (row of these (W, L) arrays) sees in its L depth layers: distance t
    along the ray (inf: nothing), arc length u along the surface as read from the camera's
    side, |cos| of the incidence on the surface, its bottom/top heights, texture and shade."""

    t: np.ndarray
    u: np.ndarray
    cos_inc: np.ndarray
    bottom: np.ndarray
    top: np.ndarray
    tex: np.ndarray
    shade: np.ndarray

    @classmethod
    def concat(cls, parts: Sequence[_Layers]) -> _Layers:
        return cls(*(np.concatenate([getattr(p, f) for p in parts], axis=1)
                     for f in ("t", "u", "cos_inc", "bottom", "top", "tex", "shade")))


@dataclass
class _Hits:
    """Every column's hits with N surfaces: per-hit arrays (W, N), per-surface ones (N,).

    The last surface is a dummy that is never hit, so "no hit" is an index like any other.
    """

    t: np.ndarray
    u: np.ndarray
    cos_inc: np.ndarray
    bottom: np.ndarray
    top: np.ndarray
    tex: np.ndarray
    shade: np.ndarray

    def nearest(self, count: int) -> _Layers:
        """The ``count`` nearest hits of every column, nearest first."""
        if count < self.t.shape[1]:
            k = np.argpartition(self.t, count - 1, axis=1)[:, :count]
        else:
            k = np.broadcast_to(np.arange(self.t.shape[1]), self.t.shape)
        k = np.take_along_axis(k, np.argsort(np.take_along_axis(self.t, k, axis=1), axis=1),
                               axis=1)
        cols = np.arange(len(k))[:, None]
        return _Layers(self.t[cols, k], self.u[cols, k], self.cos_inc[cols, k], self.bottom[k],
                       self.top[k], self.tex[k], self.shade[k])


def _hits(origin: np.ndarray, rays: np.ndarray, surf: _Surfaces, circles: np.ndarray) -> _Hits:
    """Intersect unit ``rays`` (W, 2) from ``origin`` with segments and circles (rows
    cx, cy, radius, height, shade); t is inf for a miss, a culled back face, or a circle the
    camera is inside."""
    w, q = len(rays), len(circles)
    d = surf.d
    rel = surf.p0 - origin  # (S, 2)
    denom = rays[:, :1] * d[:, 1] - rays[:, 1:] * d[:, 0]  # cross(ray, d), (W, S)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_seg = (rel[:, 0] * d[:, 1] - rel[:, 1] * d[:, 0]) / denom
        s = (rel[:, 0] * rays[:, 1:] - rel[:, 1] * rays[:, :1]) / denom
    seg_len = np.hypot(d[:, 0], d[:, 1])
    # The camera is left of p0 -> p0 + d (inside a counter-clockwise outline) or right of it.
    left = d[:, 0] * -rel[:, 1] - d[:, 1] * -rel[:, 0] > 0
    ok = (t_seg > _EPS) & (s >= 0.0) & (s <= 1.0) & ~(surf.cull & left)
    u = surf.u0 + s * seg_len
    u = np.where(left, surf.length - u, u)  # so that texture columns run left to right

    rel_c = circles[:, :2] - origin  # (Q, 2)
    b = rays @ rel_c.T  # (W, Q)
    c = (rel_c**2).sum(axis=1) - circles[:, 2] ** 2
    disc = b**2 - c
    with np.errstate(invalid="ignore"):
        t_circ = b - np.sqrt(disc)
    hit_c = (disc >= 0.0) & (c > 0.0) & (t_circ > _EPS)

    never = np.full((w, 1), np.inf)
    zeros = np.zeros((w, q + 1))
    return _Hits(
        t=np.concatenate([np.where(ok, t_seg, np.inf), np.where(hit_c, t_circ, np.inf), never],
                         axis=1),
        u=np.concatenate([np.where(ok, u, 0.0), zeros], axis=1),
        cos_inc=np.concatenate([np.abs(denom) / seg_len, zeros + 1.0], axis=1),
        bottom=np.concatenate([surf.bottom, np.zeros(q + 1)]),
        top=np.concatenate([surf.top, circles[:, 3], [0.0]]),
        tex=np.concatenate([surf.tex, np.full(q + 1, -1)]).astype(int),
        shade=np.concatenate([surf.shade, circles[:, 4], [0.0]]).astype(int))
