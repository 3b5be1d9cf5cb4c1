"""Maps of places, piece by piece: the world's rooms and places, the map file's version 4,
arrival at a named place, the heading a route asks for, and the Pioneer's sharp turns."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest
from test_mapfile import as_version_4, make_map, rewrite

from vtm_bt.errors import InputError
from vtm_bt.geometry import Pose
from vtm_bt.localisation.arrival import ArrivalRule
from vtm_bt.localisation.estimate import Estimate
from vtm_bt.localisation.heading import heading_correction, turn_for
from vtm_bt.mapping.mapfile import load_map, save_map
from vtm_bt.mapping.model import Location, Place, target_place
from vtm_bt.vision.detection import Detection
from vtm_bt.world.loader import parse_world

HEADER = """world: {name: w, size: [6, 4], wall_height: 2.5}
start: [0.5, 0.5, 0]
"""


def test_rooms_and_places_load_and_name_points() -> None:
    world = parse_world(HEADER + "rooms:\n  hall: [[0, 0], [3, 0], [3, 4], [0, 4]]\n"
                        "  lab: [[3, 0], [6, 0], [6, 4], [3, 4]]\n"
                        "places:\n  desk: {center: [4.5, 2], radius: 0.4}\n", "w.yaml")
    assert [r.name for r in world.rooms] == ["hall", "lab"]
    assert world.room_at(1.0, 1.0) == "hall" and world.room_at(4.0, 1.0) == "lab"
    assert world.room_at(3.0, 2.0) == "hall"  # on the shared edge: the first room
    assert world.places["desk"].radius == 0.4
    assert world.places["desk"].contains(4.6, 2.1)


@pytest.mark.parametrize("snippet,where,expected", [
    ("rooms: [1, 2]\n", "line 3 (rooms)", "a mapping of at most 1000 name -> value"),
    ("rooms:\n  hall: [[0, 0], [1, 0]]\n", "line 4 (rooms.hall)", "at least 3 [x, y] points"),
    ("rooms:\n  hall: [[0, 0], [1, 1], [2, 2]]\n", "line 4 (rooms.hall)",
     "a polygon that encloses an area"),
    ("rooms:\n  hall: [[0, 0], [9, 0], [9, 1]]\n", "line 4 (rooms.hall[1])",
     "a point inside the world"),
    ("places:\n  desk: {center: [1, 1]}\n", "line 4 (places.desk)", "a radius: key"),
    ("places:\n  desk: {center: [1, 1], radius: -1}\n", "line 4 (places.desk.radius)",
     "a number > 0"),
])
def test_bad_rooms_and_places_name_the_line(snippet: str, where: str, expected: str) -> None:
    with pytest.raises(InputError) as caught:
        parse_world(HEADER + snippet, "w.yaml")
    assert f"w.yaml:{where}: " in str(caught.value) and expected in str(caught.value)


def test_version_4_keeps_paths_rooms_and_places(tmp_path: Path) -> None:
    base = make_map()
    locations = tuple(dataclasses.replace(loc, path="a" if loc.index < 2 else "b",
                                          room="hall" if loc.index else None)
                      for loc in base.locations)
    taught = dataclasses.replace(base, path="", locations=locations,
                                 places={"end": Place("end", (1.5, 2.0), 0.3, (2,))})
    save_map(taught, tmp_path / "m.vtm")
    loaded = load_map(tmp_path / "m.vtm")
    assert [(loc.path, loc.room) for loc in loaded.locations] == [("a", None), ("a", "hall"),
                                                                  ("b", "hall")]
    assert loaded.paths == ("a", "b")
    assert loaded.places == {"end": Place("end", (1.5, 2.0), 0.3, (2,))}
    rewrite(tmp_path / "m.vtm", lambda h: h["places"][0].update(locations=[7]))
    with pytest.raises(InputError, match=r"m\.vtm:places\[0\]\.locations: location indices "
                                         r"in 0\.\.2"):
        load_map(tmp_path / "m.vtm")


def test_a_version_3_map_is_one_path_with_its_target_as_place(tmp_path: Path) -> None:
    save_map(make_map(), tmp_path / "m.vtm")

    def as_version_3(h: dict) -> None:
        h.update(version=3)
        h.pop("places")
        for entry in h["locations"]:
            entry.pop("path")
            entry.pop("room")

    as_version_4(tmp_path / "m.vtm")
    rewrite(tmp_path / "m.vtm", as_version_3)
    loaded = load_map(tmp_path / "m.vtm")
    assert loaded.paths == ("kitchen",)
    assert {loc.path for loc in loaded.locations} == {"kitchen"}
    place = loaded.place("kitchen")
    assert place.locations == (2,) and place.center == (1.5, 2.0) and place.radius == 0.0
    with pytest.raises(KeyError, match=r"no place 'lab'; it has \['kitchen'\]"):
        loaded.place("lab")


def det(model: int, body_x: float = 0.0) -> Detection:
    return Detection(model=model, matches=10, centroid=(0.0, 0.0), body_x=body_x, body_y=0.0,
                     cov_x=1.0, cov_y=1.0, cov_xy=0.0, box=(0.0, 0.0, 1.0, 1.0))


def test_target_place_circles_the_target_locations() -> None:
    locations = [Location(i, Pose(x, 0.0, 0.0), i > 0, {}) for i, x in enumerate([0, 1, 3])]
    assert target_place("p", locations) == Place("p", (2.0, 0.0), 1.0, (1, 2))
    assert target_place("p", locations[:1]) is None


def test_arrival_at_a_place_counts_its_locations_along_their_view() -> None:
    # location 0 is its path's target; the goal place is locations 1 and 2, whose own
    # headings point away from the goal but whose views face along +x
    locations = [Location(0, Pose(0.0, 0.0, 0.0), True, {}),
                 Location(1, Pose(1.0, 0.0, math.pi), False, {}, view=0.0),
                 Location(2, Pose(1.4, 0.0, math.pi), False, {}, view=0.0)]
    rule = ArrivalRule(locations, confirm=2, min_shared=3, targets=[1, 2])
    assert rule.goal.tolist() == pytest.approx([1.2, 0.0])
    here = Estimate(0, 0.1, True, 5, 3, "ok")
    assert rule.observe(Pose(0.0, 0.0, 0.0), here).targets == 0  # the map's target: no
    first = rule.observe(Pose(0.9, 0.0, 0.0), Estimate(1, 0.1, False, 5, 3, "ok"))
    assert first.targets == 1 and first.to_go == pytest.approx(0.2)  # along the view
    # walked 0.1 m; predictions 0.2 and 0.1 + 0.2: median 0.25, 0.15 m to go
    second = rule.observe(Pose(1.0, 0.0, 0.0), Estimate(1, 0.1, False, 5, 3, "ok"))
    assert second.targets == 2 and not second.arrived and second.to_go == pytest.approx(0.15)
    # walked 0.3 m; the third prediction 0.3 - 0.2: median 0.2, 0.1 m past it
    third = rule.observe(Pose(1.2, 0.0, 0.0), Estimate(2, 0.1, False, 5, 3, "ok"))
    assert third.arrived and third.to_go == pytest.approx(-0.1)


def test_a_route_heading_replaces_the_location_steering_offset() -> None:
    # taught facing +y (view 90 deg), its own path steering to 120 deg; a landmark 10 deg
    # further left than stored: the robot is turned 10 deg right
    loc = Location(0, Pose(0.0, 0.0, math.radians(120)), False, {5: det(5, 0.0)},
                   view=math.radians(90))
    now = [det(5, math.radians(10))]
    assert math.degrees(heading_correction(now, loc)) == pytest.approx(10 + 30)
    assert math.degrees(heading_correction(now, loc, steer=0.0)) == pytest.approx(10 - 90)
    assert math.degrees(heading_correction(now, loc, steer=math.pi)) == pytest.approx(10 + 90)


@pytest.mark.parametrize("correction,turn", [(3, 0), (20, 5), (-44, -5), (46, 46), (-80, -80),
                                             (120, 90), (-170, -90)])
def test_the_pioneer_turns_large_corrections_on_the_spot(correction: float, turn: float) -> None:
    got = turn_for(math.radians(correction), step=math.radians(5), dead_band=math.radians(5),
                   max_turn=math.radians(90), sharp=math.radians(45))
    assert math.degrees(got) == pytest.approx(turn)
    assert turn_for(math.radians(80), step=math.radians(5), dead_band=0.0) == \
        pytest.approx(math.radians(5))  # no sharp turns: the fixed step
