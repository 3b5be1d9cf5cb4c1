"""The synthetic camera: projection, occlusion, texture orientation, lighting, noise, and that
real feature detectors find and match keypoints whose spread follows the geometry."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from vtm_bt.geometry import Pose
from vtm_bt.robots import NAO, PIONEER
from vtm_bt.world.camera import (
    CEILING_SHADE,
    FLOOR_SHADE,
    CameraView,
    Renderer,
    camera_view,
)
from vtm_bt.world.spec import Landmark, Obstacle, Texture, Wall, WorldSpec

F = 721.6  # focal distance of the default view, pixels
WALL = 200
INK = 0  # shade of test posters


def room(landmarks=(), obstacles=(), size=(10.0, 10.0), lighting=1.0) -> WorldSpec:
    """A plain square room (counter-clockwise outline, walls 2.5 m high)."""
    sx, sy = size
    outline = np.array([[0, 0], [sx, 0], [sx, sy], [0, sy], [0, 0]], dtype=float)
    return WorldSpec("test", size, 2.5, 1, lighting, (Wall(outline, Texture("plain", WALL)),),
                     tuple(landmarks), tuple(obstacles), Pose(1.0, 1.0, 0.0), {})


def poster(a, b, bottom=0.2, top=0.8, texture=None, name="poster") -> Landmark:
    return Landmark(name, "segment", bottom, top, texture or Texture("plain", shade=INK),
                    segment=np.array([a, b], dtype=float))


def east_poster(angle_from, angle_to, **kw) -> Landmark:
    """A poster on the east wall (x = 9.99) spanning the given bearings seen from (5, 5)."""
    y = [5.0 + 4.99 * math.tan(a) for a in (angle_from, angle_to)]
    return poster([9.99, y[0]], [9.99, y[1]], **kw)


EAST = CameraView(5.0, 5.0, 0.5, 0.0, 0.0)  # looking +x at the east wall, 4.99 m away


def ink(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    rows, cols = np.nonzero(image == INK)
    return rows, cols


def test_landmark_straight_ahead_projects_to_the_centre():
    image = Renderer(room([east_poster(-0.02, 0.02)])).render(EAST)
    rows, cols = ink(image)
    assert abs(cols.mean() + 0.5 - 320.0) < 2.0
    # v = cy - f (z - z_cam) / d: top 0.8 m -> 240 - 721.6 * 0.3 / 4.99 = 196.6,
    # bottom 0.2 m -> 283.4; rows whose centres (row + 0.5) fall inside are 197..282.
    assert rows.min() == 197 and rows.max() == 282
    assert image[190, 320] == WALL and image[290, 320] == WALL


def test_wall_top_and_foot_meet_ceiling_and_floor():
    image = Renderer(room(size=(20.0, 10.0))).render(EAST)  # east wall 15 m away
    # top 2.5 m: 240 - 721.6 * 2.0 / 15 = 143.8; foot: 240 + 721.6 * 0.5 / 15 = 264.05
    column = image[:, 100]
    assert np.all(column[:144] == CEILING_SHADE) and np.all(column[144:264] == WALL)
    assert np.all(column[264:] == FLOOR_SHADE)


def test_field_of_view_edges():
    half_fov = math.atan(320.0 / F)
    inner = math.atan(310.0 / F)
    left = east_poster(inner, half_fov + 0.1)  # bearings beyond the edge are cut off
    right = east_poster(-half_fov - 0.1, -inner)
    beyond = east_poster(half_fov + 0.005, half_fov + 0.2, name="beyond")
    _, cols = ink(Renderer(room([left])).render(EAST))
    assert set(cols) == set(range(10))  # x = 320 - col - 0.5 >= 310
    _, cols = ink(Renderer(room([right])).render(EAST))
    assert set(cols) == set(range(630, 640))
    assert ink(Renderer(room([beyond])).render(EAST))[0].size == 0


def test_pitch_shifts_the_image_vertically():
    renderer = Renderer(room([east_poster(-0.02, 0.02)]))
    up = CameraView(5.0, 5.0, 0.5, 0.0, math.radians(10))
    rows, _ = ink(renderer.render(up))
    shift = F * math.tan(math.radians(10))  # 127.2 px: looking up moves the scene down
    assert rows.min() == math.ceil(196.6 + shift - 0.5)
    assert rows.max() == math.ceil(283.4 + shift - 0.5) - 1


def test_a_box_between_camera_and_poster_hides_it():
    mark = east_poster(-0.05, 0.05)
    tall = Landmark("crate", "box", 0.0, 1.2, Texture("plain", shade=60),
                    center=np.array([7.0, 5.0]), size=np.array([0.6, 0.6]))
    image = Renderer(room([mark, tall])).render(EAST)
    assert ink(image)[0].size == 0 and np.any(image == 60)
    # A box only up to camera height (0.5 m) hides the poster below the horizon only.
    low = Obstacle("box", np.array([7.0, 5.0]), size=np.array([0.6, 0.6]), height=0.5)
    rows, _ = ink(Renderer(room([mark], [low])).render(EAST))
    assert rows.size > 0 and rows.max() == 239  # box top at row 240 - f * 0 / d = 240


def test_a_mover_hides_the_poster_and_is_drawn_only_when_given():
    mark = east_poster(-0.02, 0.02)
    person = Obstacle("circle", np.array([7.0, 5.0]), radius=0.3,
                      velocity=np.array([0.2, 0.0]), shade=90)
    renderer = Renderer(room([mark], [person]))  # a moving obstacle is not static scenery
    assert ink(renderer.render(EAST))[0].size > 0
    image = renderer.render(EAST, [person])
    assert ink(image)[0].size == 0
    # The circle's near side is 1.7 m away: 2 * atan(0.3 / 2) wide ~ 2 * f * 0.3 / 1.7 px.
    cols = np.nonzero(image[240] == 90)[0]
    expected = 2 * F * math.tan(math.asin(0.3 / 2.0))
    assert abs(len(cols) - expected) <= 2


def _split_texture(tmp_path) -> Texture:
    picture = np.zeros((100, 200), np.uint8)
    picture[:, 100:] = 255  # left half black, right half white
    path = tmp_path / "split.png"
    cv2.imwrite(str(path), picture)
    return Texture("image", path=path)


def test_textures_read_left_to_right_from_either_side(tmp_path):
    texture = _split_texture(tmp_path)
    for a, b in (([9.99, 5.5], [9.99, 4.5]), ([9.99, 4.5], [9.99, 5.5])):
        mark = poster(a, b, bottom=0.3, top=0.7, texture=texture)
        row = Renderer(room([mark])).render(EAST)[240]
        left, right = row[255:310], row[330:385]  # the poster spans cols 248..391
        assert left.max() < 20 and right.min() > 235


def test_a_world_without_walls_shows_ceiling_above_and_floor_below_the_horizon():
    open_world = WorldSpec("open", (10.0, 10.0), 2.5, 1, 1.0, (), (), (), Pose(0, 0, 0), {})
    image = Renderer(open_world).render(CameraView(5.0, 5.0, 0.5, 1.0, math.radians(5)))
    horizon = 240 + F * math.tan(math.radians(5))  # 303.1
    assert np.all(image[:303] == CEILING_SHADE) and np.all(image[303:] == FLOOR_SHADE)
    assert math.ceil(horizon - 0.5) == 303


def test_walls_use_arc_length_without_mirroring_or_seams(tmp_path):
    # A ramp texture along the whole counter-clockwise outline (40 m), seen from inside: it
    # must read left to right (increasing) facing a wall and across a corner (no seam).
    ramp = np.tile(np.arange(256, dtype=np.uint8), (16, 1))
    path = tmp_path / "ramp.png"
    cv2.imwrite(str(path), ramp)
    outline = np.array([[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]], dtype=float)
    world = WorldSpec("ramp", (10.0, 10.0), 2.5, 1, 1.0,
                      (Wall(outline, Texture("image", path=path)),), (), (),
                      Pose(1.0, 1.0, 0.0), {})
    renderer = Renderer(world)
    for yaw in (0.0, math.pi / 4, math.pi / 2):  # east wall, north-east corner, north wall
        row = renderer.render(CameraView(5.0, 5.0, 0.5, yaw, 0.0))[240].astype(int)
        assert np.all(np.diff(row) >= 0) and row[-1] - row[0] > 20
    # Facing east, the image centre is 5 m from the start of the east wall; read from
    # inside, texture u = 40 m - 15 m = 25 m -> texel 25 / 40 * 256 = 160.
    assert abs(renderer.render(EAST)[240, 320] - 160) <= 1


def test_mipmaps_average_fine_stripes_instead_of_aliasing(tmp_path):
    stripes = np.zeros((256, 512), np.uint8)
    stripes[:, ::2] = 255  # 1-texel vertical stripes
    path = tmp_path / "stripes.png"
    cv2.imwrite(str(path), stripes)
    mark = poster([9.99, 4.0], [9.99, 6.0], bottom=0.0, top=1.0,
                  texture=Texture("image", path=path))
    image = Renderer(room([mark])).render(EAST)
    patch = image[245:270, 200:440].astype(float)  # 2 m at 5 m: ~3.5 texels per pixel
    assert abs(patch.mean() - 127.5) < 8 and patch.std() < 12


def test_lighting_scales_pixel_values():
    world = room([east_poster(-0.3, 0.3, texture=Texture("procedural", seed=4))])
    bright = Renderer(world, lighting=1.0).render(EAST).astype(float)
    dim = Renderer(world, lighting=0.6).render(EAST).astype(float)
    assert np.abs(dim - np.rint(bright * 0.6)).max() <= 1.0
    assert Renderer(room(lighting=0.5)).render(EAST)[240, 320] == WALL // 2  # world default


def test_noise_is_reproducible_with_a_seed():
    world = room([east_poster(-0.3, 0.3, texture=Texture("procedural", seed=4))])
    clean = Renderer(world).render(EAST).astype(float)
    a, b = Renderer(world, noise_std=4.0, seed=1), Renderer(world, noise_std=4.0, seed=1)
    first, second = a.render(EAST), a.render(EAST)
    assert np.array_equal(first, b.render(EAST)) and np.array_equal(second, b.render(EAST))
    assert not np.array_equal(first, second)
    other = Renderer(world, noise_std=4.0, seed=2).render(EAST)
    assert not np.array_equal(first, other)
    flat = (clean > 20) & (clean < 235)  # away from clipping
    assert abs((first.astype(float) - clean)[flat].std() - 4.0) < 0.2


def test_camera_view_from_robot_pose_and_mount():
    nao = NAO.cameras[0]
    view = camera_view(Pose(1.0, 2.0, math.pi / 2), nao)
    assert view == CameraView(1.0, 2.05, 0.5, math.pi / 2, 0.0, 640, 480, nao.focal_px)
    turned = camera_view(Pose(1.0, 2.0, math.pi / 2), nao, head_yaw=0.5, head_pitch=-0.1)
    assert turned.x == pytest.approx(1.0 - 0.05 * math.sin(0.5))
    assert turned.y == pytest.approx(2.0 + 0.05 * math.cos(0.5))
    assert turned.yaw == pytest.approx(math.pi / 2 + 0.5) and turned.pitch == -0.1
    assert nao.focal_px == pytest.approx(721.6, abs=0.1)  # eq. 4.3 for 640x480, 58 deg
    left = PIONEER.cameras[0]
    fixed = camera_view(Pose(0.0, 0.0, 0.0), left, head_yaw=0.5, head_pitch=0.2)
    assert (fixed.x, fixed.y, fixed.z) == (0.15, 0.06, 1.0)
    assert fixed.yaw == pytest.approx(math.radians(25)) and fixed.pitch == 0.0


# --- real feature detectors on rendered views ------------------------------------------------

LANDMARK = poster([4.5, 9.99], [5.5, 9.99], bottom=0.2, top=1.0,
                  texture=Texture("procedural", seed=21))  # 1 m wide on the north wall


def facing(distance: float, off_normal_deg: float = 0.0) -> CameraView:
    """A Nao camera (z = 0.5 m) `distance` from the landmark's centre, looking at it."""
    a = math.radians(off_normal_deg)
    x, y = 5.0 + distance * math.sin(a), 9.99 - distance * math.cos(a)
    return CameraView(x, y, 0.5, math.pi / 2 + a, 0.0)


def inliers(detector, reference: np.ndarray, view: np.ndarray, norm: int,
            ratio: float = 0.75) -> np.ndarray:
    """Pixel coordinates in ``view`` of matches to ``reference`` that pass the ratio test and
    are RANSAC inliers of a homography."""
    kr, dr = detector.detectAndCompute(reference, None)
    kv, dv = detector.detectAndCompute(view, None)
    pairs = cv2.BFMatcher(norm).knnMatch(dv, dr, k=2)
    good = [p[0] for p in pairs if len(p) == 2 and p[0].distance < ratio * p[1].distance]
    assert len(good) >= 8
    src = np.float32([kv[m.queryIdx].pt for m in good])
    dst = np.float32([kr[m.trainIdx].pt for m in good])
    _, mask = cv2.findHomography(src, dst, cv2.RANSAC, 4.0)
    return src[mask.ravel() == 1]


@pytest.fixture(scope="module")
def landmark_renderer() -> Renderer:
    return Renderer(room([LANDMARK]))


def test_sift_spread_grows_as_the_camera_approaches(landmark_renderer):
    sift = cv2.SIFT_create()
    reference = landmark_renderer.render(facing(1.5))
    spreads = []
    for distance in (1.8, 1.2, 0.6):
        points = inliers(sift, reference, landmark_renderer.render(facing(distance)),
                         cv2.NORM_L2)
        assert len(points) >= 30
        spreads.append(np.var(points[:, 0], ddof=1))
    assert spreads[0] < spreads[1] < spreads[2]
    # 1.8 m: the poster is f / 1.8 = 401 px wide; uniform keypoints give 401^2 / 12 = 13.4k.
    assert 0.6 * 13400 < spreads[0] < 1.3 * 13400


def test_sift_spread_narrows_seen_off_the_normal(landmark_renderer):
    sift = cv2.SIFT_create()
    reference = landmark_renderer.render(facing(1.5))
    head_on = inliers(sift, reference, landmark_renderer.render(facing(1.2)), cv2.NORM_L2)
    slanted = inliers(sift, reference, landmark_renderer.render(facing(1.2, 60.0)), cv2.NORM_L2)
    assert len(slanted) >= 15
    # about cos^2(60 deg) = 0.25 of the head-on variance
    ratio = np.var(slanted[:, 0], ddof=1) / np.var(head_on[:, 0], ddof=1)
    assert ratio < 0.5


def test_orb_matches_across_viewpoints(landmark_renderer):
    orb = cv2.ORB_create(1000)
    a = landmark_renderer.render(facing(1.4, -7.5))
    b = landmark_renderer.render(facing(1.4, 7.5))
    assert len(inliers(orb, a, b, cv2.NORM_HAMMING, ratio=0.8)) >= 100  # 555 measured
