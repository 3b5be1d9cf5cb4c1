"""The shipped worlds load, hold their paths, and their training locations are sound.

Sound means: inside free space (>= 0.2 m from every wall segment, outside boxes and static
obstacles), with at least three landmarks in view over a Nao head sweep, at the densities the
thesis reports (Table 5.1: elevator 84 locations at 9 per m2, lounge 64 at 6-14 per m2).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from vtm_bt.geometry import box_corners, box_distance
from vtm_bt.mapping.field import training_locations
from vtm_bt.world import loader
from vtm_bt.world.free_space import clearance

WORLDS = Path(__file__).resolve().parent.parent / "worlds"
ROOMS = ("kitchen", "copy_room", "meeting_room", "office", "lab", "library")
PATHS = {"u_maze": {"u", "u6", "u11"}, "maze9": {"maze9"}, "elevator": {"elevator"},
         "lounge": {"kitchen"}, "corner_office": {"corner"},
         "building": {"corridor_east", "corridor_west", *ROOMS, *(f"{r}_out" for r in ROOMS)}}
FIRST = {"building": "corridor_east"}
"""The path whose route the world's start faces along (default: the first by name)."""
SWEEP = math.radians(60.0 + 20.0)  # head yaw +-60 deg plus most of the half field of view
MAX_RANGE = 4.0  # metres
MAX_INCIDENCE = math.radians(70.0)  # from a surface's normal


def solid_boxes(world) -> list[tuple]:
    boxes = [(lm.center, lm.size, lm.angle) for lm in world.landmarks if lm.kind == "box"]
    return boxes + [(o.center, o.size, o.angle) for o in world.obstacles
                    if o.kind == "box" and not o.moving]


def free(world, x: float, y: float, margin: float) -> bool:
    """At least ``margin`` metres from walls, boxes (and out of them) and static circles."""
    return clearance(world, x, y) >= margin and all(
        box_distance(np.array([x, y]), c, s, a) >= margin for c, s, a in solid_boxes(world))


def load(name: str):
    return loader.load_world(WORLDS / f"{name}.yaml")


def wall_segments(world) -> np.ndarray:
    return np.concatenate([np.stack([w.points[:-1], w.points[1:]], axis=1) for w in world.walls])


def box_edges(center, size, angle) -> np.ndarray:
    corners = box_corners(center, size, angle)
    return np.stack([corners, np.roll(corners, -1, axis=0)], axis=1)


def crossing(eye: np.ndarray, points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """(R, K) whether the open segment eye-points[r] properly crosses segments[k] ((K, 2, 2))."""
    a, b = segments[None, :, 0], segments[None, :, 1]
    r, s = (points - eye)[:, None], b - a
    denom = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
    ok = np.abs(denom) > 1e-12
    ap = a - eye
    safe = np.where(ok, denom, 1)
    t = np.where(ok, (ap[..., 0] * s[..., 1] - ap[..., 1] * s[..., 0]) / safe, -1)
    u = np.where(ok, (ap[..., 0] * r[..., 1] - ap[..., 1] * r[..., 0]) / safe, -1)
    return ok & (t > 1e-6) & (t < 1 - 1e-6) & (u >= 0) & (u <= 1)


def view_points(landmark) -> list[tuple[np.ndarray, np.ndarray]]:
    """(point, outward normal) samples of a landmark's visible surface."""
    if landmark.kind == "segment":
        a, b = landmark.segment
        d = (b - a) / np.linalg.norm(b - a)
        normal = np.array([-d[1], d[0]])
        pts = [a + f * (b - a) for f in (0.1, 0.3, 0.5, 0.7, 0.9)]
        return [(p, n) for p in pts for n in (normal, -normal)]
    samples = []
    for edge in box_edges(landmark.center, landmark.size, landmark.angle):
        mid = edge.mean(axis=0)
        d = edge[1] - edge[0]
        normal = np.array([d[1], -d[0]]) / np.linalg.norm(d)  # corners run counter-clockwise
        samples.append((mid + 0.02 * normal, normal))
    return samples


class Sightlines:
    """What blocks the view in one world: every landmark's surface samples (point, normal,
    owner) and every occluding segment (walls, box obstacles, box landmarks) with its owner
    (-1 for walls and obstacles), so that a landmark never hides itself."""

    def __init__(self, world) -> None:
        self.names = [lm.name for lm in world.landmarks]
        samples = [(p, n, i) for i, lm in enumerate(world.landmarks) for p, n in view_points(lm)]
        self.points = np.array([p for p, _, _ in samples])
        self.normals = np.array([n for _, n, _ in samples])
        self.owner = np.array([i for _, _, i in samples])
        parts = [(wall_segments(world), -1)]
        parts += [(box_edges(o.center, o.size, o.angle), -1) for o in world.obstacles
                  if o.kind == "box"]
        parts += [(box_edges(lm.center, lm.size, lm.angle), i)
                  for i, lm in enumerate(world.landmarks) if lm.kind == "box"]
        self.segments = np.concatenate([seg for seg, _ in parts])
        self.segment_owner = np.concatenate([np.full(len(seg), i) for seg, i in parts])

    def visible(self, x: float, y: float, heading: float) -> list[str]:
        """Names of landmarks a Nao at (x, y) sees somewhere in its head sweep."""
        eye = np.array([x, y])
        ray = self.points - eye
        dist = np.linalg.norm(ray, axis=1)
        bearing = (np.arctan2(ray[:, 1], ray[:, 0]) - heading + math.pi) % (2 * math.pi) - math.pi
        cos_incidence = np.clip(np.einsum("ij,ij->i", -ray, self.normals) / dist, -1.0, 1.0)
        usable = ((dist <= MAX_RANGE) & (np.abs(bearing) <= SWEEP)
                  & (np.arccos(cos_incidence) <= MAX_INCIDENCE))
        rows = np.flatnonzero(usable)
        blocked = crossing(eye, self.points[rows], self.segments)
        blocked &= self.segment_owner[None, :] != self.owner[rows, None]
        seen = set(self.owner[rows[~blocked.any(axis=1)]].tolist())
        return [name for i, name in enumerate(self.names) if i in seen]


def field_area(path, cell: float = 0.02) -> float:
    """Area in m2 of the band within ``path.field.width`` of the route plus the target circle."""
    lo = path.route.min(axis=0) - path.field.width - path.target.radius
    hi = path.route.max(axis=0) + path.field.width + path.target.radius
    xs, ys = np.meshgrid(np.arange(lo[0], hi[0], cell), np.arange(lo[1], hi[1], cell))
    pts = np.stack([xs.ravel(), ys.ravel()], axis=1)
    a, b = path.route[:-1], path.route[1:]
    inside = np.hypot(*(pts - path.target.center).T) <= path.target.radius
    for p, q in zip(a, b, strict=True):
        t = np.clip((pts - p) @ (q - p) / float((q - p) @ (q - p)), 0, 1)
        inside |= np.linalg.norm(pts - (p + t[:, None] * (q - p)), axis=1) <= path.field.width
    return float(inside.sum()) * cell * cell


def locations(world, name):
    return training_locations(world.path(name), lambda x, y: free(world, x, y, 0.2))


@pytest.mark.parametrize("name", sorted(PATHS))
def test_world_loads_with_its_paths(name):
    world = load(name)
    assert world.name == name
    assert set(world.paths) == PATHS[name]
    for path in world.paths.values():
        assert any(loc.is_target for loc in locations(world, path.name)), path.name


@pytest.mark.parametrize("name", sorted(PATHS))
def test_locations_in_free_space_with_landmarks_in_view(name):
    world = load(name)
    walls = wall_segments(world)
    boxes = solid_boxes(world)
    sightlines = Sightlines(world)
    for path in world.paths.values():
        for loc in locations(world, path.name):
            x, y = loc.pose.x, loc.pose.y
            where = f"{path.name}[{loc.index}] at ({x:.2f}, {y:.2f})"
            assert 0 < x < world.size[0] and 0 < y < world.size[1], where
            a, b = walls[:, 0], walls[:, 1]
            t = np.clip(np.einsum("ij,ij->i", [x, y] - a, b - a)
                        / np.einsum("ij,ij->i", b - a, b - a), 0, 1)
            assert np.linalg.norm(a + t[:, None] * (b - a) - [x, y], axis=1).min() >= 0.2, where
            for center, size, angle in boxes:
                assert box_distance(np.array([x, y]), center, size, angle) >= 0.2, where
            seen = sightlines.visible(x, y, loc.pose.theta)
            assert len(seen) >= 3, f"{where} sees only {seen}"


@pytest.mark.parametrize("name", sorted(PATHS))
def test_route_clear_of_walls_and_start_faces_along_it(name):
    world = load(name)
    for path in world.paths.values():
        route = path.route
        for p, q in zip(route[:-1], route[1:], strict=True):
            for f in np.linspace(0, 1, 21):
                point = p + f * (q - p)
                assert free(world, *point, 0.4), f"{path.name} at {point}: within 0.4 m"
    first = world.path(FIRST.get(name, sorted(PATHS[name])[0])).route
    direction = first[1] - first[0]
    assert abs(math.remainder(world.start.theta - math.atan2(direction[1], direction[0]),
                              2 * math.pi)) < math.radians(1)


@pytest.mark.parametrize(("name", "path", "count", "density"),
                         [("elevator", "elevator", 84, (7.5, 10.5)),
                          ("lounge", "kitchen", 64, (6.0, 14.0))])
def test_field_size_and_density_as_in_table_5_1(name, path, count, density):
    world = load(name)
    n = len(locations(world, path))
    assert 0.85 * count <= n <= 1.15 * count
    per_m2 = n / field_area(world.path(path))
    assert density[0] <= per_m2 <= density[1]


def test_u_maze_as_in_experiment_1():
    world = load("u_maze")
    assert len(world.landmarks) >= 25
    u6, u11 = locations(world, "u6"), locations(world, "u11")
    assert (len(u6), len(u11)) == (6, 11)
    for locs, gap in ((u6, 0.9), (u11, 0.45)):
        steps = [a.pose.distance_to(b.pose) for a, b in zip(locs[:-1], locs[1:], strict=True)]
        assert max(steps) <= gap + 1e-3  # straight-line gaps; corners cut a little
        assert [loc.is_target for loc in locs] == [False] * (len(locs) - 1) + [True]


def test_maze9_has_nine_locations():
    world = load("maze9")
    assert len(locations(world, "maze9")) == 9


def test_lounge_person_crosses_the_route_and_white_shelf_is_plain():
    world = load("lounge")
    movers = [o for o in world.obstacles if o.moving]
    assert movers and all(0.2 <= o.radius <= 0.3 for o in movers)
    route = world.path("kitchen").route
    route_segments = np.stack([route[:-1], route[1:]], axis=1)
    for person in movers:
        v = person.velocity / np.linalg.norm(person.velocity)
        assert 0.2 <= float(np.linalg.norm(person.velocity)) <= 0.3
        reach = float(np.hypot(*world.size))
        assert crossing(person.center - reach * v, (person.center + reach * v)[None],
                        route_segments).any()
    shelves = [o for o in world.obstacles if o.kind == "box" and o.shade >= 230]
    assert shelves


def test_building_is_six_rooms_off_a_corridor_with_places_and_people():
    world = load("building")
    assert [r.name for r in world.rooms] == ["corridor", *sorted(ROOMS, key=ROOMS.index)] or \
        sorted(r.name for r in world.rooms) == sorted(["corridor", *ROOMS])
    assert set(world.places) == {*ROOMS, "west_end", "east_end"}
    total = sum(float(np.hypot(*np.diff(p.route, axis=0).T).sum()) for p in world.paths.values())
    assert total >= 60.0
    for room in ROOMS:  # the room's place is its path's target, inside the room
        place, target = world.places[room], world.path(room).target
        assert np.allclose(place.center, target.center) and place.radius == target.radius
        assert world.room_at(*place.center) == room
        assert world.room_at(*world.path(room).route[0]) == "corridor"
    people = [o for o in world.obstacles if o.moving]
    assert len(people) >= 2 and all(world.room_at(*o.center) == "corridor" for o in people)
    for path in world.paths.values():  # every training location lies in exactly one room
        for loc in training_locations(path):
            assert sum(r.contains(loc.pose.x, loc.pose.y) for r in world.rooms) == 1
