"""World files: a good file converts to metres/radians and absolute paths; every bad file gives
one InputError naming the file, the line, the key path and what was expected."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vtm_bt.errors import InputError
from vtm_bt.mapping.field import training_locations
from vtm_bt.world.loader import MAX_TEXT_CHARS, load_world, parse_world
from vtm_bt.world.route import field_candidates
from vtm_bt.world.spec import Circle, FieldSpec, PathSpec

DATA = Path(__file__).parent / "data"
ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted((ROOT / "worlds").glob("*.yaml"))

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
    started = time.process_time()  # CPU time: what other jobs on the machine do not change
    with pytest.raises(InputError) as info:
        load_world(path)
    assert time.process_time() - started < 0.5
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


# --- the shipped worlds do not change --------------------------------------------------------

#: sha256 of ``canonical(load_world(...))``, taken before the loader's placement checks and
#: bounds were added (corner_office: when it was added): the navigation results are measured
#: on exactly these worlds.
SHIPPED_DIGESTS = {
    "building.yaml": "dcddd37f9356c2411ad58b41abf27b59052408cdf80addbe549103538da603ba",
    "corner_office.yaml": "cff07622394471b7754c59336251f479de09f83750f10fc64911f2f41c080482",
    "elevator.yaml": "9b608a15e336b0fe08fd4473f14de04b139faa19f4b99f8d5486f50e64431fc0",
    "lounge.yaml": "b33608762aa034d08831a7b2dd3619fee84bf24b8d5052eb1b69d7801e45a5e2",
    "maze9.yaml": "c3a8159ed2593a15e8dde445c5bc21ca590461c5c2027a5ef7095645b1f5b59f",
    "u_maze.yaml": "71fd1960d75e3ab719dcc7b108efb6a62e64e894de75ae33de094c7b8d109c1f",
}


LATER = {"rooms", "places"}
"""WorldSpec fields added after the digests were taken, left out while empty."""


def canonical(value: Any) -> Any:
    """A JSON-able form of a loaded world that keeps every type, dtype, shape and float bit;
    paths relative to the checkout, so that the digest does not depend on where it is."""
    if dataclasses.is_dataclass(value):
        return [type(value).__name__,
                {f.name: canonical(getattr(value, f.name)) for f in dataclasses.fields(value)
                 if f.name not in LATER or getattr(value, f.name)}]
    if isinstance(value, np.ndarray):
        return ["ndarray", str(value.dtype), list(value.shape),
                canonical(value.ravel().tolist())]
    if isinstance(value, dict):
        return ["dict", [[key, canonical(item)] for key, item in value.items()]]
    if isinstance(value, list | tuple):
        return [type(value).__name__, [canonical(item) for item in value]]
    if isinstance(value, float):
        return ["float", value.hex()]
    if isinstance(value, Path):
        return ["Path", value.relative_to(ROOT).as_posix()]
    return [type(value).__name__, value]


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_shipped_worlds_load_exactly_as_before(path: Path) -> None:
    digest = hashlib.sha256(json.dumps(canonical(load_world(path))).encode()).hexdigest()
    assert digest == SHIPPED_DIGESTS[path.name]


def test_every_shipped_world_is_snapshotted() -> None:
    assert sorted(SHIPPED_DIGESTS) == [p.name for p in SHIPPED]


# --- hostile and careless inputs --------------------------------------------------------------

PATH = "paths:\n  p:\n    route: [[1, 1], [2, 1]]\n    target: {center: [2, 1], radius: 0.3}\n"


def refused(text: str, source: str = "w.yaml") -> str:
    """The one-line message of the InputError ``text`` raises."""
    with pytest.raises(InputError) as info:
        parse_world(text, source)
    message = str(info.value)
    assert message.startswith(f"{source}:") and len(message.splitlines()) == 1, message
    return message


@pytest.mark.parametrize("character", ["\x00", "\x01", "\x1b", "\x7f"])
def test_a_control_character_is_refused_with_file_and_line(character: str,
                                                           tmp_path: Path) -> None:
    path = tmp_path / "control.yaml"
    path.write_text(HEADER + f"# a comment {character}\n" + PATH, encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_world(path)
    assert str(info.value).startswith(
        f"{path}:line 6: valid YAML (unacceptable character #x{ord(character):04x}")


@pytest.mark.parametrize(("size", "expected"), [
    ("[1e6, 1e6]", "(world.size[0]): a size of at most 100 m (got 1e+06)"),
    ("[1_000, 4]", "(world.size[0]): a number (got '1_000')"),
    ("[1.0e+6, 4]", "(world.size[0]): a size of at most 100 m (got 1e+06)"),
    ("[6, 1.0e+308]", "(world.size[1]): a size of at most 100 m (got 1e+308)"),
    ("[0, 4]", "(world.size[0]): a positive size in metres (got 0)"),
    ("[6, -4]", "(world.size[1]): a positive size in metres (got -4)"),
    ("[.nan, 4]", "(world.size[0]): a finite number"),
    ("[6, .inf]", "(world.size[1]): a finite number"),
])
def test_absurd_world_sizes(size: str, expected: str) -> None:
    assert refused(HEADER.replace("[6.0, 4.0]", size) + PATH) == f"w.yaml:line 3 {expected}"


def test_the_largest_world_loads() -> None:
    world = parse_world(HEADER.replace("[6.0, 4.0]", "[100, 100]") + PATH, "w.yaml")
    assert world.size == (100.0, 100.0)


@pytest.mark.parametrize(("snippet", "where", "expected"), [
    ("obstacles:\n  - circle: {center: [3, 3], radius: .nan}\n",
     "line 7 (obstacles[0].circle.radius)", "a finite number"),
    ("obstacles:\n  - circle: {center: [3, .inf], radius: 0.2}\n",
     "line 7 (obstacles[0].circle.center[1])", "a finite number"),
    ("obstacles:\n  - circle: {center: [3, 3], radius: 0.2}\n    velocity: [-.inf, 0]\n",
     "line 8 (obstacles[0].velocity[0])", "a finite number"),
    ("obstacles:\n  - circle: {center: [3, 3], radius: 0.2}\n    velocity: [4, 3.1]\n",
     "line 8 (obstacles[0].velocity)", "a speed of at most 5 m/s (got 5.06"),
    ("obstacles:\n  - circle: {center: [3, 3], radius: 0.2}\n    height: 1.0e+200\n",
     "line 8 (obstacles[0].height)", "a number <= 100 (got 1e+200)"),
    ("landmarks:\n  - {name: p, segment: [[1, 3], [2, 3]], bottom: 0, top: .nan, "
     "texture: {kind: plain}}\n", "line 7 (landmarks[0].top)", "a finite number"),
    ("landmarks:\n  - {name: p, box: {center: [3, 3], size: [1, 1], angle: .inf}, height: 1, "
     "texture: {kind: plain}}\n", "line 7 (landmarks[0].box.angle)", "a finite number"),
])
def test_nan_inf_and_absurd_numbers(snippet: str, where: str, expected: str) -> None:
    assert refused(HEADER + snippet + PATH).startswith(f"w.yaml:{where}: {expected}")


def test_nan_and_huge_values_in_the_header() -> None:
    assert refused(HEADER.replace("2.5", ".nan") + PATH) == \
        "w.yaml:line 4 (world.wall_height): a finite number"
    assert refused(HEADER.replace("[0.5, 0.5, 90]", "[0.5, 0.5, -.inf]") + PATH) == \
        "w.yaml:line 5 (start[2]): a finite number"


@pytest.mark.parametrize("nested", [
    "[" * 5000 + "]" * 5000,
    "{a: " * 5000 + "1" + "}" * 5000,
    "\n" + "".join(" " * i + "-\n" for i in range(2, 600)),
])
def test_deep_nesting_is_refused(nested: str) -> None:
    started = time.perf_counter()
    assert refused(HEADER + "walls: " + nested + "\n" + PATH).startswith(
        "w.yaml: YAML nested less deeply")
    # a guard against a hang, not a speed claim: PyYAML's scanner looks 5000 nested "[" ahead
    # in about a second (2.3 s with three experiments on the two cores)
    assert time.perf_counter() - started < 30.0


def test_a_huge_file_is_refused_before_it_is_read_whole(tmp_path: Path) -> None:
    path = tmp_path / "huge.yaml"
    path.write_text(HEADER + "walls:\n" + "  - points: [[0, 0], [1, 1]]\n" * 20000)
    started = time.perf_counter()
    with pytest.raises(InputError) as info:
        load_world(path)
    assert str(info.value) == (f"{path}: a world file of at most {MAX_TEXT_CHARS} characters "
                               f"(256 KiB); this one is longer")
    assert time.perf_counter() - started < 0.5


@pytest.mark.parametrize(("snippet", "where", "expected"), [
    ("landmarks:\n  - {name: p, segment: [[5, 3], [7, 3]], bottom: 0, top: 1, "
     "texture: {kind: plain}}\n", "line 7 (landmarks[0].segment[1])",
     "a point inside the world, 0..6 x 0..4 m (world.size); (7, 3) is not"),
    ("walls:\n  - points: [[0, 0], [6, 0], [6, -0.1]]\n", "line 7 (walls[0].points[2])",
     "a point inside the world, 0..6 x 0..4 m (world.size); (6, -0.1) is not"),
    ("obstacles:\n  - box: {center: [5.6, 2], size: [1, 0.2], angle: 30}\n",
     "line 7 (obstacles[0].box)", "a box (every corner) inside the world"),
    ("landmarks:\n  - name: b\n    box: {center: [3, 3.9], size: [1, 0.4]}\n    height: 1\n"
     "    texture: {kind: plain}\n", "line 8 (landmarks[0].box)",
     "a box (every corner) inside the world"),
    ("obstacles:\n  - circle: {center: [0.1, 3], radius: 0.2}\n",
     "line 7 (obstacles[0].circle)", "a circle (all of it) inside the world"),
    ("walls:\n  - points: [[0, 0.5], [6, 0.5]]\n", "line 5 (start)",
     "a start clear of walls, landmark boxes and obstacles (inside one; walls are 2 cm thick)"),
    ("walls:\n  - points: [[0, 0.505], [6, 0.505]]\n", "line 5 (start)",
     "a start clear of walls, landmark boxes and obstacles (0.5 cm from one;"),
    ("obstacles:\n  - box: {center: [0.6, 0.6], size: [0.5, 0.5]}\n", "line 5 (start)",
     "a start clear of walls, landmark boxes and obstacles (inside one;"),
    ("obstacles:\n  - circle: {center: [0.7, 0.5], radius: 0.3}\n    velocity: [0, 0.3]\n",
     "line 5 (start)", "a start clear of walls"),
    ("landmarks:\n  - {name: b, box: {center: [0.5, 0.7], size: [1, 1]}, height: 1, "
     "texture: {kind: plain}}\n", "line 5 (start)", "a start clear of walls"),
    ("walls:\n  - points: [[2, 0], [2, 3]]\n", "line 10 (paths.p.route[1])",
     "route points clear of walls, landmark boxes and obstacles (inside one;"),
    ("walls:\n  - points: [[0, 2], [6, 2]]\n  - points: [[1.5, 0], [1.5, 1.5]]\n",
     "line 11 (paths.p.route)",
     "a route that crosses no wall (from point 0 to 1 it crosses walls[1])"),
])
def test_misplaced_things(snippet: str, where: str, expected: str) -> None:
    assert refused(HEADER + snippet + PATH).startswith(f"w.yaml:{where}: {expected}")


@pytest.mark.parametrize(("old", "new", "where", "expected"), [
    ("[0.5, 0.5, 90]", "[6.5, 0.5, 90]", "line 5 (start)",
     "a pose inside the world, 0..6 x 0..4 m (world.size); (6.5, 0.5) is not"),
    ("[[1, 1], [2, 1]]", "[[1, 1], [2, 4.5]]", "line 8 (paths.p.route[1])",
     "a point inside the world"),
    ("center: [2, 1]", "center: [2, -1]", "line 9 (paths.p.target.center)",
     "a point inside the world"),
])
def test_start_route_and_target_outside_the_world(old: str, new: str, where: str,
                                                  expected: str) -> None:
    assert refused((HEADER + PATH).replace(old, new)).startswith(f"w.yaml:{where}: {expected}")


def test_starts_circle_and_explicit_locations_are_placed_too() -> None:
    assert refused(HEADER + PATH + "    starts: {center: [9, 1], radius: 0.3}\n").startswith(
        "w.yaml:line 10 (paths.p.starts.center): a point inside the world")
    assert refused(HEADER + PATH + "    locations: [[1, 1, 0], [1, 9, 0]]\n").startswith(
        "w.yaml:line 10 (paths.p.locations[1]): a pose inside the world")
    boxed = HEADER + "obstacles:\n  - box: {center: [1.5, 2], size: [1, 1]}\n" + PATH
    assert refused(boxed + "    locations: [[1, 1, 0], [1.5, 2, 0]]\n").startswith(
        "w.yaml:line 12 (paths.p.locations[1]): locations clear of walls")


def test_things_on_the_edge_of_the_world_load() -> None:
    world = parse_world(HEADER + "walls:\n  - points: [[0, 0], [6, 0], [6, 4], [0, 4], [0, 0]]\n"
                        "obstacles:\n  - box: {center: [0.5, 3.5], size: [1, 1], angle: 90}\n"
                        "  - circle: {center: [5.8, 2], radius: 0.2}\n" + PATH, "w.yaml")
    assert len(world.obstacles) == 2


def test_a_route_may_end_at_a_wall_without_crossing_it() -> None:
    # The route's end at (2, 1) is clear of the wall's end at (2, 1.5): not a crossing.
    parse_world(HEADER + "walls:\n  - points: [[2, 1.5], [2, 3]]\n" + PATH, "w.yaml")


def test_textures_that_are_not_images(tmp_path: Path) -> None:
    (tmp_path / "notes.png").write_text("not an image")
    (tmp_path / "poster.png").write_bytes((DATA / "textures" / "poster.png").read_bytes())
    poster = ("landmarks:\n  - {name: p, segment: [[1, 3], [2, 3]], bottom: 0, top: 1, "
              "texture: {kind: image, path: %s}}\n")
    source = tmp_path / "w.yaml"
    world = parse_world(HEADER + poster % "poster.png" + PATH, source)
    assert world.landmarks[0].texture.path == (tmp_path / "poster.png").resolve()
    where = f"{source}:line 7 (landmarks[0].texture.path): "
    assert refused(HEADER + poster % "notes.png" + PATH, str(source)) == (
        f"{where}an image file OpenCV can read, such as PNG or JPEG "
        f"({tmp_path / 'notes.png'} is not one)")
    assert refused(HEADER + poster % "gone.png" + PATH, str(source)).startswith(
        f"{where}an existing image file relative to the world file")
    assert refused(HEADER + poster % ("x" * 5000) + PATH, str(source)) == (
        f"{where}an image file path (File name too long)")


def test_negative_and_fractional_texture_seeds() -> None:
    wall = "walls:\n  - points: [[0, 0], [1, 0]]\n    texture: {kind: procedural, seed: %s}\n"
    assert refused(HEADER + wall % "-1" + PATH) == \
        "w.yaml:line 8 (walls[0].texture.seed): an integer >= 0 (got -1)"
    assert "an integer (got 1.5)" in refused(HEADER + wall % "1.5" + PATH)


def test_a_world_without_paths_loads_but_cannot_be_taught(tmp_path: Path) -> None:
    path = tmp_path / "bare.yaml"
    path.write_text(HEADER)
    world = load_world(path)
    assert world.paths == {}
    with pytest.raises(KeyError, match=rf"has no paths; teaching needs one .*{path.name}"):
        world.path()
    assert parse_world(HEADER + "paths: {}\n", "w.yaml").paths == {}


@pytest.mark.parametrize(("field", "where", "expected"), [
    ("{spacing: 0.0001}", "paths.p.field", "at most 2000 training locations in all paths "
     "(path 'p' has a field of up to 1.36e+08 candidates (spacing 0.0001 m, width 0.5 m))"),
    ("{spacing: 0.25, width: 100}", "paths.p.field", "a field of up to 4815 candidates"),
    ("{spacing: 1.0e-300}", "paths.p.field", "a field of more than 1e+308 candidates"),
    ("{width: 10000}", "paths.p.field.width", "a number <= 100 (got 10000)"),
    ("{spacing: 10000}", "paths.p.field.spacing", "a number <= 100 (got 10000)"),
    ("{lookahead: 10000}", "paths.p.field.lookahead", "a number <= 100 (got 10000)"),
    ("{spacing: 0}", "paths.p.field.spacing", "a number > 0 (got 0)"),
    ("{lookahead: -1}", "paths.p.field.lookahead", "a number > 0 (got -1)"),
    ("{width: -0.1}", "paths.p.field.width", "a number >= 0 (got -0.1)"),
    ("{spacing: .nan}", "paths.p.field.spacing", "a finite number"),
])
def test_fields_that_would_hang_teaching_are_refused_fast(field: str, where: str,
                                                          expected: str) -> None:
    started = time.perf_counter()
    message = refused(HEADER + PATH + f"    field: {field}\n")
    assert message.startswith(f"w.yaml:line 10 ({where}): "), message
    assert expected in message
    assert time.perf_counter() - started < 0.5


def test_tiny_lookahead_and_width_are_fine() -> None:
    world = parse_world(HEADER + PATH + "    field: {width: 0.0001, lookahead: 0.0001}\n", "w")
    assert 0 < len(training_locations(world.path())) < 20


def test_the_locations_of_all_paths_are_bounded_together() -> None:
    paths = "".join(f"  p{i}:\n    route: [[1, 1], [5, 1]]\n    target: {{center: [5, 1], "
                    f"radius: 0.3}}\n    field: {{spacing: 0.1}}\n" for i in range(12))
    message = refused(HEADER + "paths:\n" + paths)
    assert message == ("w.yaml:line 22 (paths.p3.field): at most 2000 training locations in "
                       "all paths (path 'p3' has a field of up to 511 candidates (spacing 0.1 "
                       "m, width 0.5 m) after 1533 in the paths above)")
    many = ", ".join(["[1, 1, 0]"] * 1001)
    assert refused(HEADER + PATH + f"    locations: [{many}]\n").startswith(
        "w.yaml:line 10 (paths.p.locations): a list of at most 1000 [x, y, heading in degrees] "
        "poses (got 1001)")


def test_field_candidates_bound_the_layout() -> None:
    rng = np.random.default_rng(3)
    for _ in range(30):
        route = rng.uniform(0.0, 5.0, (int(rng.integers(2, 6)), 2))
        path = PathSpec("p", route, Circle(route[-1], float(rng.uniform(0.05, 1.0))),
                        Circle(route[0], 0.3),
                        FieldSpec(float(rng.uniform(0.1, 1.0)), float(rng.uniform(0.0, 1.0)),
                                  0.5))
        assert len(training_locations(path)) <= field_candidates(path)
    for world in map(load_world, SHIPPED):
        for path in world.paths.values():
            if path.field is not None:
                assert field_candidates(path) < 1.2 * len(training_locations(path)) + 10


def test_huge_lists_and_too_many_surfaces() -> None:
    walls = "walls:\n" + "  - points: [[0, 0], [1, 0]]\n" * 1001
    assert refused(HEADER + walls) == "w.yaml:line 7 (walls): a list of at most 1000 walls " \
                                      "(got 1001)"
    zigzag = ", ".join(f"[{i % 2 + 1}, {3.0 * i / 1000:.4f}]" for i in range(1000))
    boxes = "obstacles:\n" + "  - box: {center: [5, 3], size: [0.1, 0.1]}\n" * 300
    assert refused(HEADER + f"walls:\n  - points: [{zigzag}]\n" + boxes) == (
        "w.yaml:line 9 (obstacles): at most 2000 surfaces in all (wall segments, posters, 4 "
        "faces per box, circles); with the obstacles there are 2199")


def test_names_and_keys_with_control_characters_stay_on_one_line() -> None:
    assert refused(HEADER.replace("minimal", '"two\\nlines"') + PATH) == \
        "w.yaml:line 2 (world.name): a string of printable characters (got 'two\\nlines')"
    assert refused(HEADER + '"wa\\nlls": []\n').startswith(
        "w.yaml:line 6 (wa\\nlls): one of the keys world, start")
    assert refused(HEADER + '"a\\tb": 1\n"a\\tb": 2\n') == \
        "w.yaml:line 7 (a\\tb): the key 'a\\tb' only once (first on line 6)"
    assert "(paths): a string of printable characters" in refused(
        HEADER + PATH.replace("  p:", '  "p\\x07":'))


@pytest.mark.parametrize(("snippet", "where", "expected"), [
    ("walls: 3\n", "line 6 (walls)", "a list of walls (got 3)"),
    ("paths: [1, 2]\n", "line 6 (paths)", "a mapping of path name -> path"),
    ("paths:\n  7: {route: [[1, 1], [2, 1]], target: {center: [2, 1], radius: 1}}\n",
     "line 7 (paths)", "a non-empty string (got 7)"),
    ("landmarks:\n  - [1, 2]\n", "line 7 (landmarks[0])", "a mapping with keys name, segment"),
    ("obstacles:\n  - null\n", "line 7 (obstacles[0])", "exactly one of circle"),
    ("walls:\n  - points: [[0, 0], [1, 0]]\n    texture: plain\n",
     "line 8 (walls[0].texture)", "a texture mapping"),
    ("landmarks:\n  - {name: [p], segment: [[1, 3], [2, 3]], bottom: 0, top: 1, "
     "texture: {kind: plain}}\n", "line 7 (landmarks[0].name)", "a non-empty string"),
    ("walls:\n  - points: [[0, 0], [1, 0]]\n    colour: red\n", "line 8 (walls[0].colour)",
     "one of the keys points, texture"),
])
def test_wrong_types_and_unknown_keys(snippet: str, where: str, expected: str) -> None:
    assert refused(HEADER + snippet).startswith(f"w.yaml:{where}: {expected}")
