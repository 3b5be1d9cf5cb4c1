"""The top view: pixel mapping, what is drawn where, and the overlay API."""

from __future__ import annotations

import numpy as np
import pytest

from vtm_bt.drawing.topview import (
    MARGIN_PX,
    MOVING,
    TARGET_LOCATION,
    TopViewCanvas,
    draw_poses,
    draw_top_view,
    draw_trajectory,
    landmark_color,
    world_to_px,
)
from vtm_bt.geometry import Pose
from vtm_bt.world.spec import (
    Circle,
    FieldSpec,
    Landmark,
    Obstacle,
    PathSpec,
    Texture,
    Wall,
    WorldSpec,
)

PX = 50.0


@pytest.fixture
def world() -> WorldSpec:
    plain = Texture(kind="plain", shade=200)
    poster = Landmark(name="poster", kind="segment", bottom=0.3, top=1.0,
                      texture=Texture(kind="procedural", seed=3),
                      segment=np.array([[1.0, 3.99], [3.0, 3.99]]))
    sofa = Landmark(name="sofa", kind="box", bottom=0.0, top=0.8,
                    texture=Texture(kind="procedural", seed=4), center=np.array([4.0, 1.0]),
                    size=np.array([1.2, 0.8]))
    person = Obstacle(kind="circle", center=np.array([1.0, 1.0]), radius=0.25,
                      velocity=np.array([0.5, 0.0]))
    path = PathSpec(name="p", route=np.array([[0.5, 2.0], [4.0, 2.0]]),
                    target=Circle(np.array([4.0, 2.0]), 0.5),
                    starts=Circle(np.array([0.5, 2.0]), 0.3), field=FieldSpec(0.5, 0.5, 0.5))
    return WorldSpec(name="tiny", size=(5.0, 4.0), wall_height=2.0, seed=1, lighting=1.0,
                     walls=(Wall(np.array([[0, 0], [5, 0], [5, 4], [0, 4], [0, 0]], float),
                                 plain),),
                     landmarks=(poster, sofa), obstacles=(person,),
                     start=Pose(0.5, 2.0, 0.0), paths={"p": path})


def near(img: np.ndarray, world: WorldSpec, x: float, y: float, color) -> bool:
    """Whether a pixel within 1 px of (x, y) is within 40 of ``color`` (anti-aliased lines)."""
    col, row = world_to_px(world, np.array([x, y]), PX)
    window = img[row - 1:row + 2, col - 1:col + 2].reshape(-1, 3).astype(int)
    return bool(np.any(np.abs(window - color).max(axis=1) <= 40))


def pixel(img: np.ndarray, world: WorldSpec, x: float, y: float) -> tuple[int, ...]:
    col, row = world_to_px(world, np.array([x, y]), PX)
    return tuple(int(v) for v in img[row, col])


def test_shape_is_world_size_times_scale_plus_margins(world):
    img = draw_top_view(world, px_per_m=PX)
    assert img.shape == (4 * 50 + 2 * MARGIN_PX, 5 * 50 + 2 * MARGIN_PX, 3)
    assert img.dtype == np.uint8
    assert np.count_nonzero(np.any(img != 255, axis=2)) > 2000


def test_world_to_px_flips_y():
    spec = WorldSpec(name="w", size=(2.0, 1.0), wall_height=1, seed=0, lighting=1, walls=(),
                     landmarks=(), obstacles=(), start=Pose(0, 0, 0), paths={})
    px = world_to_px(spec, np.array([[0.0, 0.0], [2.0, 1.0]]), 100.0)
    assert px.tolist() == [[MARGIN_PX, MARGIN_PX + 100], [MARGIN_PX + 200, MARGIN_PX]]


def test_landmarks_drawn_in_their_colours_where_they_are(world):
    img = draw_top_view(world, px_per_m=PX)
    poster, sofa = world.landmarks
    assert pixel(img, world, 1.5, 3.99) == landmark_color(poster)
    assert pixel(img, world, 3.6, 0.75) == landmark_color(sofa)  # off the centred label
    assert landmark_color(poster) != landmark_color(sofa)
    assert pixel(img, world, 2.5, 3.5) == (255, 255, 255)  # blank floor off every grid line


def test_moving_obstacle_gets_a_velocity_arrow(world):
    img = draw_top_view(world, px_per_m=PX)
    # Arrow from the centre to centre + 2 s of velocity: (1, 1) -> (2, 1); beyond the body.
    assert pixel(img, world, 1.6, 1.0) == MOVING


def test_target_locations_drawn_in_their_own_colour(world):
    img = draw_top_view(world, px_per_m=PX)
    # The target location at (4, 2) faces +x: its arrow covers (4.05, 2).
    assert near(img, world, 4.05, 2.0, TARGET_LOCATION)
    assert not near(img, world, 1.05, 2.0, TARGET_LOCATION)  # a plain location there
    with pytest.raises(KeyError, match="no path"):
        draw_top_view(world, path="elsewhere", px_per_m=PX)


def test_overlays_share_the_mapping(world):
    img = draw_top_view(world, px_per_m=PX)
    red = (0, 0, 255)
    draw_trajectory(img, world, np.array([[0.5, 0.5], [3.0, 0.5]]), red, px_per_m=PX)
    assert pixel(img, world, 2.0, 0.5) == red
    draw_poses(img, world, [Pose(2.0, 3.0, np.pi / 2)], red, px_per_m=PX)
    assert pixel(img, world, 2.0, 3.1) == red
    with pytest.raises(ValueError, match="shape"):
        draw_trajectory(img[:-1], world, np.zeros((2, 2)), red, px_per_m=PX)


def test_extra_overlays_and_canvas_methods(world):
    green = (0, 200, 0)

    def overlay(canvas: TopViewCanvas) -> None:
        canvas.draw_circle((2.5, 3.0), 0.2, green, thickness=-1)

    img = draw_top_view(world, px_per_m=PX, extra=[overlay])
    assert pixel(img, world, 2.5, 3.0) == green
