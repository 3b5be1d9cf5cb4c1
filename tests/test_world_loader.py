"""World files: a good file converts to metres/radians and absolute paths; every bad file gives
one InputError naming the file, the line, the key path and what was expected."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

from vtm_bt.errors import InputError
from vtm_bt.world.loader import load_world, parse_world

DATA = Path(__file__).parent / "data"
SHIPPED = sorted((Path(__file__).parents[1] / "worlds").glob("*.yaml"))

HEADER = """world:
  name: minimal
  size: [6.0, 4.0]
  wall_height: 2.5
start: [0.5, 0.5, 90]
"""


def test_good_world_converts_units_and_paths() -> None:
    world = load_world(DATA / "good_world.yaml")
    assert world.name == "test-room"
    assert world.size == (6.0, 4.0)
    assert (world.seed, world.lighting) == (7, 0.8)
    assert world.start.theta == pytest.approx(math.pi / 2)
    assert len(world.walls) == 2
    assert world.walls[0].points.shape == (5, 2)
    assert (world.walls[0].texture.kind, world.walls[0].texture.shade) == ("plain", 180)
    assert world.walls[1].texture.kind == "plain"  # default wall texture

    poster, crate = world.landmarks
    assert (poster.kind, poster.bottom, poster.top, poster.physical) == ("segment", 0.4, 1.2,
                                                                         False)
    assert poster.texture.path == (DATA / "textures" / "poster.png").resolve()
    assert poster.texture.path.is_absolute()
    assert (crate.kind, crate.bottom, crate.top, crate.physical) == ("box", 0.0, 0.8, True)
    assert crate.angle == pytest.approx(math.radians(30))
    np.testing.assert_allclose(crate.size, [0.6, 0.4])

    person, pillar = world.obstacles
    assert person.moving and (person.height, person.shade) == (1.6, 60)
    np.testing.assert_allclose(person.velocity, [0.2, 0.0])
    assert not pillar.moving and (pillar.height, pillar.shade) == (1.7, 90)  # defaults
    assert pillar.angle == pytest.approx(math.pi / 4)

    corridor = world.path("corridor")
    assert corridor.field is not None
    assert (corridor.field.spacing, corridor.field.width, corridor.field.lookahead) == (
        0.2, 0.5, 0.5)
    assert corridor.locations is None
    np.testing.assert_allclose(corridor.starts.center, [0.5, 0.5])  # default: route start
    assert corridor.starts.radius == 0.3
    explicit = world.path("explicit")
    assert explicit.field is None
    assert explicit.locations[1].theta == pytest.approx(-math.pi / 2)
    assert explicit.starts.radius == 0.2
    assert world.source == (DATA / "good_world.yaml").resolve()


def test_defaults_of_a_minimal_world() -> None:
    world = parse_world(HEADER + "paths:\n  p:\n    route: [[1, 1], [2, 1]]\n"
                        "    target: {center: [2, 1], radius: 0.3}\n", "mini.yaml")
    assert (world.seed, world.lighting) == (0, 1.0)
    assert world.walls == world.landmarks == world.obstacles == ()
    field = world.path().field
    assert (field.spacing, field.width, field.lookahead) == (0.25, 0.5, 0.5)


# file, line, key path, words of the expectation
BAD = [
    ("missing_key.yaml", 2, "world", "wall_height: key"),
    ("wrong_type.yaml", 3, "world.size", "a list of 2 numbers (got 'big')"),
    ("wrong_type_velocity.yaml", 8, "obstacles[0].velocity[1]", "a number (got 'fast')"),
    ("polyline_one_point.yaml", 7, "walls[0].points", "at least 2 [x, y] points"),
    ("segment_one_point.yaml", 8, "landmarks[0].segment", "exactly 2 [x, y] points"),
    ("bottom_above_top.yaml", 10, "landmarks[0].top", "top above bottom"),
    ("missing_image.yaml", 11, "landmarks[0].texture.path", "an existing image file"),
    ("unknown_texture.yaml", 8, "walls[0].texture.kind", "plain, procedural or image"),
    ("negative_radius.yaml", 7, "obstacles[0].circle.radius", "a number > 0"),
    ("negative_size.yaml", 7, "obstacles[0].box.size[1]", "a positive size"),
    ("unknown_top_key.yaml", 6, "wals", "did you mean 'walls'"),
    ("route_one_point.yaml", 8, "paths.p.route", "at least 2 [x, y] points"),
    ("field_spacing_zero.yaml", 9, "paths.p.field.spacing", "a number > 0"),
    ("duplicate_landmark.yaml", 12, "landmarks[1].name", "a unique landmark name"),
    ("duplicate_key.yaml", 6, "start", "only once"),
]


@pytest.mark.parametrize(("name", "line", "key", "expected"), BAD, ids=[b[0] for b in BAD])
def test_bad_file_names_file_line_key_and_expectation(name: str, line: int, key: str,
                                                      expected: str) -> None:
    path = DATA / "bad_worlds" / name
    with pytest.raises(InputError) as info:
        load_world(path)
    message = str(info.value)
    assert message.startswith(f"{path}:line {line} ({key}): "), message
    assert expected in message
    assert info.value.source == str(path)


def test_yaml_syntax_error_names_the_line() -> None:
    path = DATA / "bad_worlds" / "syntax_error.yaml"
    with pytest.raises(InputError, match=r"syntax_error\.yaml:line 8: valid YAML \(expected ','"):
        load_world(path)


def test_empty_and_unreadable_files() -> None:
    with pytest.raises(InputError, match=r"empty\.yaml:line 1: a world: mapping"):
        load_world(DATA / "bad_worlds" / "empty.yaml")
    with pytest.raises(InputError, match=r"nowhere\.yaml: a readable UTF-8 world file"):
        load_world(DATA / "nowhere.yaml")


@pytest.mark.parametrize(("snippet", "where", "expected"), [
    ("landmarks:\n  - name: p\n    segment: [[0, 1], [1, 1]]\n    bottom: 0\n    top: 1\n",
     "line 7 (landmarks[0])", "a texture: key"),
    ("landmarks:\n  - name: p\n    box: {center: [1, 1], size: [1, 1]}\n    height: 1\n"
     "    texture: {kind: procedural, seed: 1.5}\n", "line 10 (landmarks[0].texture.seed)",
     "an integer (got 1.5)"),
    ("walls:\n  - points: [[0, 0], [1, 0]]\n    texture: {kind: plain, shade: 300}\n",
     "line 8 (walls[0].texture.shade)", "an integer in 0..255 (got 300)"),
    ("obstacles:\n  - circle: {center: [1, 1], radius: 1}\n"
     "    box: {center: [1, 1], size: [1, 1]}\n",
     "line 7 (obstacles[0])", "exactly one of circle"),
    ("paths:\n  p:\n    route: [[1, 1], [2, 1]]\n    target: {center: [2, 1], radius: 0}\n",
     "line 9 (paths.p.target.radius)", "a number > 0"),
    ("paths:\n  p:\n    route: [[1, 1], [2, 1]]\n    locations: [[1, 1]]\n"
     "    target: {center: [2, 1], radius: 1}\n", "line 9 (paths.p.locations[0])",
     "an [x, y, heading in degrees] pose"),
    ("walls: {points: [[0, 0], [1, 0]]}\n", "line 6 (walls)", "a list of walls"),
    ("landmarks:\n  - name: p\n    box: {center: [1, 1], size: [1, 1]}\n    height: 1\n"
     "    texture: {kind: procedural, seed: -3}\n", "line 10 (landmarks[0].texture.seed)",
     "an integer >= 0 (got -3)"),
    ("landmarks:\n  - name: p\n    segment: [[1, 1], [1, 1]]\n    bottom: 0\n    top: 1\n"
     "    texture: {kind: plain}\n", "line 8 (landmarks[0].segment)",
     "points at least 1 mm apart (points 0 and 1 are 0.0000 m apart)"),
    ("walls:\n  - points: [[0, 0], [0, 0.0005]]\n", "line 7 (walls[0].points)",
     "points 0 and 1 are 0.0005 m apart"),
    ("paths:\n  p:\n    route: [[1, 1], [2, 1], [2, 1]]\n    target: {center: [2, 1], "
     "radius: 1}\n", "line 8 (paths.p.route)", "points 1 and 2 are 0.0000 m apart"),
])
def test_more_bad_snippets(snippet: str, where: str, expected: str) -> None:
    with pytest.raises(InputError) as info:
        parse_world(HEADER + snippet, "snippet.yaml")
    assert str(info.value).startswith(f"snippet.yaml:{where}: "), str(info.value)
    assert expected in str(info.value)


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_shipped_worlds_load(path: Path) -> None:
    world = load_world(path)
    assert world.walls and world.paths
    for spec in world.paths.values():
        assert spec.route.shape[0] >= 2


#: Nine levels of nine aliases each: 9**9 strings if expanded, about 340 bytes as text.
BILLION_LAUGHS = "".join(
    f"{name}: &{name} [{','.join([f'*{prev}' if prev else 'lol'] * 9)}]\n"
    for prev, name in zip([None, *"abcdefgh"], "abcdefghi", strict=True))


def test_aliases_are_refused_fast_with_the_line(tmp_path: Path) -> None:
    path = tmp_path / "laughs.yaml"
    path.write_text(HEADER + BILLION_LAUGHS)
    started = time.perf_counter()
    with pytest.raises(InputError) as info:
        load_world(path)
    assert time.perf_counter() - started < 0.5
    assert str(info.value).startswith(f"{path}:line 6: a value without an anchor (&a); ")
    assert "aliases (*name) are not allowed in vtm-bt files" in str(info.value)
    assert info.value.source == str(path)
    with pytest.raises(InputError, match=r"^a\.yaml:line 7: a value instead of an alias \(\*p\)"):
        parse_world(HEADER + "walls:\n  - points: *p\n", "a.yaml")


def test_repeated_key_in_a_nested_mapping_names_both_lines() -> None:
    snippet = ("landmarks:\n  - name: p\n    segment: [[0, 1], [1, 1]]\n    bottom: 0\n"
               "    top: 1\n    texture: {kind: plain}\n    bottom: 0.5\n")
    with pytest.raises(InputError) as info:
        parse_world(HEADER + snippet, "dup.yaml")
    assert str(info.value) == ("dup.yaml:line 12 (landmarks[0].bottom): the key 'bottom' only "
                               "once (first on line 9)")
