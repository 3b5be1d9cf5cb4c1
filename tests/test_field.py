"""Training locations: the vector field along a route, and explicit locations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vtm_bt.geometry import Pose
from vtm_bt.mapping.field import training_locations
from vtm_bt.world.spec import Circle, FieldSpec, PathSpec

FIELD = FieldSpec(spacing=0.5, width=0.5, lookahead=0.5)


def make_path(route, target=(2.0, 0.0), radius=0.6, field=FIELD,
              locations=None) -> PathSpec:
    return PathSpec(name="p", route=np.array(route, dtype=float),
                    target=Circle(np.array(target, dtype=float), radius),
                    starts=Circle(np.array(route[0], dtype=float), 0.5), field=field,
                    locations=locations)


def by_position(locations) -> dict[tuple[float, float], tuple[float, bool]]:
    return {(round(loc.pose.x, 3), round(loc.pose.y, 3)):
            (round(math.degrees(loc.pose.theta), 2), loc.is_target) for loc in locations}


def test_straight_route_by_hand():
    # Route (0,0)-(2,0), spacing 0.5, width 0.5: arc lengths 0, 0.5, ..., 2.0 (5 samples) x
    # offsets -0.5, 0, 0.5 = 15; the target grid (pitch 0.5 inside r = 0.6 around (2, 0)) adds
    # (1.5,0) (2,+-0.5) (2,0) (already there) and (2.5, 0) (new): 16 locations.
    # Headings outside the target face the route point 0.5 m ahead of their projection:
    # (x, +-0.5) -> (x + 0.5, 0): -+45 deg; on the route: 0 deg. Inside the target: 0 deg.
    # Targets: within 0.6 of (2, 0): (1.5,0) (2,-0.5) (2,0) (2,0.5) (2.5,0); (1.5, 0.5) is 0.71.
    got = by_position(training_locations(make_path([[0, 0], [2, 0]])))
    expected = {}
    for x in (0.0, 0.5, 1.0, 1.5):
        expected[(x, -0.5)] = (45.0, False)
        expected[(x, 0.0)] = (0.0, x == 1.5)
        expected[(x, 0.5)] = (-45.0, False)
    for y in (-0.5, 0.0, 0.5):
        expected[(2.0, y)] = (0.0, True)
    expected[(2.5, 0.0)] = (0.0, True)
    assert got == expected


def test_every_row_is_taught_facing_the_route():
    # View headings: from the projection toward the route point 0.5 m further on: along the
    # route (0 deg) for every location of the straight route, whatever its steering heading.
    locs = training_locations(make_path([[0, 0], [2, 0]]))
    assert {round(math.degrees(loc.view), 6) for loc in locs} == {0.0}
    # An L route (0,0)-(2,0)-(2,2): a location 0.25 m before the corner, 0.5 m to its right,
    # projects at s = 1.75 and views toward the route point at s = 2.25, (2, 0.25): 45 deg;
    # it steers toward that point from where it stands, (1.75, -0.5): atan2(0.75, 0.25).
    path = make_path([[0, 0], [2, 0], [2, 2]], target=(2, 2), radius=0.3,
                     field=FieldSpec(0.25, 0.5, 0.5))
    loc = next(loc for loc in training_locations(path)
               if (round(loc.pose.x, 3), round(loc.pose.y, 3)) == (1.75, -0.5))
    assert math.degrees(loc.view) == pytest.approx(45.0)
    assert loc.pose.theta == pytest.approx(math.atan2(0.75, 0.25))


def test_indices_follow_teaching_order():
    locs = training_locations(make_path([[0, 0], [2, 0]]))
    assert [loc.index for loc in locs] == list(range(16))
    assert (locs[0].pose.x, locs[0].pose.y) == (0.0, -0.5)  # first row, right side first


def test_lookahead_clipped_at_route_end():
    # Off-route location 0.25 m before the end, outside a tiny target: it faces the end itself.
    path = make_path([[0, 0], [2, 0]], radius=0.1, field=FieldSpec(0.25, 0.25, 1.0))
    got = by_position(training_locations(path))
    assert got[(1.75, 0.25)] == (round(math.degrees(math.atan2(-0.25, 0.25)), 2), False)
    assert got[(1.0, -0.25)] == (round(math.degrees(math.atan2(0.25, 1.0)), 2), False)


def test_l_shaped_route_fills_the_outer_corner_without_duplicates():
    # Route (0,0)-(2,0)-(2,2): a left turn, so the outside of the corner is lower right.
    path = make_path([[0, 0], [2, 0], [2, 2]], target=(2, 2), radius=0.3)
    locs = training_locations(path)
    got = by_position(locs)
    r = 0.5 / math.sqrt(2)
    # The corner fan: the first row's missing end (2, -0.5), the 45 deg point, and (2.5, 0) from
    # the second leg's rows. All three project on the vertex (2, 0) and face (2, 0.5).
    for point in ((2.0, -0.5), (2 + r, -r), (2.5, 0.0)):
        aim = np.array([2.0, 0.5]) - point
        heading, is_target = got[(round(point[0], 3), round(point[1], 3))]
        assert heading == pytest.approx(math.degrees(math.atan2(aim[1], aim[0])), abs=0.01)
        assert not is_target
    # Inside the corner, both legs' rows meet in one location.
    assert (1.5, 0.5) in got
    xy = np.array([[loc.pose.x, loc.pose.y] for loc in locs])
    gaps = np.linalg.norm(xy[:, None] - xy[None], axis=2) + np.eye(len(xy)) * 9
    assert gaps.min() >= 0.25 - 1e-9
    # Counted by hand: first leg s = 0..1.5: 4 x 3 = 12; second leg s = 2..4: 5 x 3 = 15, of
    # which (1.5, 0) and (1.5, 0.5) repeat first-leg ones: 13; the fan: (2, -0.5) and the
    # 45 deg point: 2. The target grid (r = 0.3) holds only its centre, already there. 27.
    assert len(locs) == 27


def route_distance(route: np.ndarray, p: np.ndarray) -> float:
    a, b = route[:-1], route[1:]
    t = np.clip(np.einsum("ij,ij->i", p - a, b - a) / np.einsum("ij,ij->i", b - a, b - a), 0, 1)
    return float(np.linalg.norm(a + t[:, None] * (b - a) - p, axis=1).min())


def test_off_route_locations_steer_back_to_the_route():
    # headings parallel to the route give no pull back; every off-route location
    # outside the target must head closer to the route.
    path = make_path([[0, 0], [3, 0], [3, 3]], target=(3, 3), radius=0.4,
                     field=FieldSpec(0.3, 0.6, 0.6))
    off_route = 0
    for loc in training_locations(path):
        p = np.array([loc.pose.x, loc.pose.y])
        step = 0.05 * np.array([math.cos(loc.pose.theta), math.sin(loc.pose.theta)])
        if not loc.is_target and route_distance(path.route, p) > 1e-6:
            off_route += 1
            assert route_distance(path.route, p + step) < route_distance(path.route, p), loc
    assert off_route > 40


def test_keep_filter_drops_candidates():
    locs = training_locations(make_path([[0, 0], [2, 0]]), keep=lambda x, y: y >= 0.0)
    assert len(locs) == 11  # the 16 minus the five at y = -0.5
    assert all(loc.pose.y >= 0 for loc in locs)


def test_width_zero_gives_one_row():
    locs = training_locations(make_path([[0, 0], [2, 0]], radius=0.1,
                                        field=FieldSpec(0.5, 0.0, 0.5)))
    assert [(loc.pose.x, loc.pose.y) for loc in locs] == [(0.0, 0.0), (0.5, 0.0), (1.0, 0.0),
                                                          (1.5, 0.0), (2.0, 0.0)]


def test_route_end_added_when_far_from_the_last_sample():
    # 1.4 m: samples at 0, 0.5, 1.0, and the end (0.4 > spacing / 2 short of the last one);
    # the target grid's centre (1.4, 0) is the end again and is dropped as a duplicate.
    locs = training_locations(make_path([[0, 0], [1.4, 0]], target=(1.4, 0), radius=0.1,
                                        field=FieldSpec(0.5, 0.0, 0.5)))
    assert [round(loc.pose.x, 3) for loc in locs] == [0.0, 0.5, 1.0, 1.4]
    assert [loc.is_target for loc in locs] == [False, False, False, True]


def test_explicit_locations_are_used_as_given():
    poses = (Pose(0.0, 0.0, 0.3), Pose(1.0, 0.0, -0.2), Pose(1.9, 0.1, 1.0))
    path = make_path([[0, 0], [2, 0]], radius=0.3, locations=poses)
    locs = training_locations(path, keep=lambda x, y: False)
    assert [loc.pose for loc in locs] == list(poses)
    assert [loc.is_target for loc in locs] == [False, False, True]


def test_bad_paths_raise():
    with pytest.raises(ValueError, match="neither"):
        training_locations(make_path([[0, 0], [2, 0]], field=None))
    with pytest.raises(ValueError, match="distinct"):
        training_locations(make_path([[1, 1], [1, 1]]))
