"""World files (YAML, docs/worlds.md) -> a validated WorldSpec.

The file is read by :func:`vtm_bt.yaml_source.load` into mappings and lists that remember their
lines, so every error names the line and the key path of the offending value
(``line 12 (landmarks[2].segment)``) and says what was expected. Degrees in the file become
radians; image texture paths, relative to the world file, become absolute.

Besides types and ranges, the reader bounds what the simulator, the camera and teaching would
spend on a world (the MAX_* constants below, docs/worlds.md "What the loader refuses") and
checks placement: everything lies inside ``world.size``, and the start, route points and
explicit locations are clear of solid things.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple, NoReturn

import cv2
import numpy as np

from vtm_bt import yaml_source
from vtm_bt.errors import InputError, did_you_mean
from vtm_bt.geometry import Pose, box_corners
from vtm_bt.world.free_space import clearance
from vtm_bt.world.physics import WALL_RADIUS
from vtm_bt.world.route import field_candidates
from vtm_bt.world.spec import (
    Circle,
    FieldSpec,
    Landmark,
    Obstacle,
    PathSpec,
    Room,
    Texture,
    Wall,
    WorldSpec,
)

DEFAULT_FIELD = FieldSpec(spacing=0.25, width=0.5, lookahead=0.5)
DEFAULT_STARTS_RADIUS = 0.3  # metres around the route's first point
MIN_SEGMENT_M = 1e-3  # metres: consecutive wall, route or poster points closer are refused
DEFAULT_WALL_TEXTURE = Texture(kind="plain", shade=200)
TEXTURE_KINDS = ("plain", "procedural", "image")

MAX_TEXT_CHARS = 256 * 1024
"""Longest world file, characters: PyYAML reads about 4 s per MB; the shipped ones are < 6 KiB."""
MAX_LENGTH_M = 100.0
"""Longest world side, size, height, radius or field length, metres. A building floor fits;
``world show`` draws 80 px/m, so a 100 m side is an 8096 px image (200 MB for 100 x 100 m)."""
MAX_SPEED_M_S = 5.0
"""Fastest obstacle: 5 cm per 10 ms physics substep, so pymunk still sees it touch a wall."""
MAX_ITEMS = 1000
"""Longest list: walls, landmarks, obstacles, the points of a wall or route, locations."""
MAX_SURFACES = 2000
"""Most surfaces the camera intersects every column with: wall segments, posters, box faces (4
per box), circles. Each costs about 20 KB and 0.02 ms per frame (shipped worlds: < 100)."""
MAX_LOCATIONS = 2000
"""Most training locations of all paths together (a field's candidates before thinning,
``field_candidates``): laying out a field is quadratic in them (about 4 s for 2000) and
``world show`` lays out every path; the shipped worlds have at most 93 per path."""
EDGE_M = 1e-6
"""Rounding allowed at the edges of ``world.size`` (a rotated box's corners), metres."""
_COMPASS = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])


def load_world(path: str | Path) -> WorldSpec:
    """Read and validate a world file.

    Args:
        path: the YAML world file.

    Returns:
        The world, in metres and radians, with absolute texture paths.

    Raises:
        InputError: naming the file, the line and key path, and what was expected.
    """
    path = Path(path)
    try:
        with path.open(encoding="utf-8") as file:
            text = file.read(MAX_TEXT_CHARS + 1)  # parse_world refuses a longer one
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(path, None, f"a readable UTF-8 world file ({exc})") from None
    return parse_world(text, path)


def parse_world(text: str, source: str | Path) -> WorldSpec:
    """Validate the text of a world file.

    Args:
        text: the YAML text.
        source: the file it came from; names it in errors and anchors relative texture paths.

    Returns:
        The validated world.

    Raises:
        InputError: on a text longer than MAX_TEXT_CHARS, YAML syntax errors, anchors and
            aliases, repeated keys and on any missing, unknown, malformed, out-of-bounds or
            misplaced value.
    """
    if len(text) > MAX_TEXT_CHARS:
        raise InputError(source, None, f"a world file of at most {MAX_TEXT_CHARS} characters "
                                       f"(256 KiB); this one is longer")
    try:
        root = yaml_source.load(text, source)
    except yaml_source.RepeatedKeyError as exc:
        raise InputError(source, f"line {exc.line} ({_printable(exc.path)})",
                         f"the key '{_printable(str(exc.key))}' only once (first on line "
                         f"{exc.first_line})") from None
    if root is None:
        raise InputError(source, "line 1", "a world: mapping (the file is empty)")
    return _Reader(source).world(_Entry(root, yaml_source.own_line(root) or 1))


class _Entry(NamedTuple):
    """A value read from the file and the line it is on."""

    value: Any
    line: int


def _entry(container: dict | list, key: Any, fallback: int) -> _Entry:
    """``container[key]`` with the line it starts on (``fallback`` for a container not read
    from YAML)."""
    return _Entry(container[key], yaml_source.value_line(container, key) or fallback)


def _key(mapping: dict, key: Any, fallback: int) -> _Entry:
    """A key of a mapping, as an entry on the key's line."""
    return _Entry(key, yaml_source.line_of(mapping, key) or fallback)


def _has(entry: _Entry, key: str) -> bool:
    """Whether the entry is a mapping holding ``key``."""
    return isinstance(entry.value, dict) and key in entry.value


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _printable(text: str) -> str:
    """``text`` with non-printable characters escaped, so that a message stays on one line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _shown(value: Any) -> str:
    """How a value looks in an error message: a scalar as YAML writes it (strings quoted),
    else what kind of thing it is."""
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "a mapping"
    if value is None:
        return "null"
    if isinstance(value, bool):
        return str(value).lower()
    return str(value)


class _Reader:
    """Walks the located mappings and lists, converting and checking values as it goes."""

    def __init__(self, source: str | Path) -> None:
        self.source = source
        self.base = Path(source).resolve().parent
        self.landmark_names: dict[str, str] = {}  # name -> key path of its first use
        self.size = np.zeros(2)  # world.size, read before anything placed in it
        self.locations = 0  # training locations of the paths read so far

    # --- errors and generic values -------------------------------------------------------

    def fail(self, entry: _Entry, path: str, expected: str) -> NoReturn:
        raise InputError(self.source, f"line {entry.line} ({path or 'top level'})", expected)

    def mapping(self, entry: _Entry, path: str, required: tuple[str, ...],
                optional: tuple[str, ...] = ()) -> dict[str, _Entry]:
        """The key -> value entries of a mapping with exactly these keys allowed."""
        allowed = required + optional
        mapping = entry.value
        if not isinstance(mapping, dict):
            self.fail(entry, path, f"a mapping with keys {', '.join(allowed)}")
        out: dict[str, _Entry] = {}
        for key in mapping:
            if key not in allowed:
                shown = _printable(str(key))
                self.fail(_key(mapping, key, entry.line), f"{path}.{shown}" if path else shown,
                          f"one of the keys {', '.join(allowed)}{did_you_mean(key, allowed)}")
            out[key] = _entry(mapping, key, entry.line)
        for key in required:
            if key not in out:
                self.fail(entry, path or "top level", f"a {key}: key (it is missing)")
        return out

    def sequence(self, entry: _Entry, path: str, what: str) -> list[_Entry]:
        """The entries of a list of at most MAX_ITEMS items."""
        if not isinstance(entry.value, list):
            self.fail(entry, path, f"a list of {what} (got {_shown(entry.value)})")
        if len(entry.value) > MAX_ITEMS:
            self.fail(entry, path, f"a list of at most {MAX_ITEMS} {what} "
                                   f"(got {len(entry.value)})")
        return [_entry(entry.value, i, entry.line) for i in range(len(entry.value))]

    def number(self, entry: _Entry, path: str, minimum: float | None = None,
               positive: bool = False, maximum: float | None = None) -> float:
        """A finite int or float, optionally >= minimum or > 0, and <= maximum."""
        if not _is_number(entry.value):
            self.fail(entry, path, f"a number (got {_shown(entry.value)})")
        try:
            value = float(entry.value)
        except OverflowError:  # an integer beyond any float
            value = math.inf
        if not math.isfinite(value):
            self.fail(entry, path, "a finite number")
        if positive and value <= 0.0:
            self.fail(entry, path, f"a number > 0 (got {value:g})")
        if minimum is not None and value < minimum:
            self.fail(entry, path, f"a number >= {minimum:g} (got {value:g})")
        if maximum is not None and value > maximum:
            self.fail(entry, path, f"a number <= {maximum:g} (got {value:g})")
        return value

    def length(self, entry: _Entry, path: str, zero: bool = False) -> float:
        """A length in metres: > 0 (>= 0 when ``zero``) and at most MAX_LENGTH_M."""
        return self.number(entry, path, minimum=0.0 if zero else None, positive=not zero,
                           maximum=MAX_LENGTH_M)

    def integer(self, entry: _Entry, path: str, lo: int | None = None,
                hi: int | None = None) -> int:
        value = entry.value
        if not (isinstance(value, int) and not isinstance(value, bool)):
            self.fail(entry, path, f"an integer (got {_shown(value)})")
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            bounds = f"in {lo}..{hi}" if lo is not None and hi is not None else \
                f">= {lo}" if lo is not None else f"<= {hi}"
            self.fail(entry, path, f"an integer {bounds} (got {value})")
        return value

    def string(self, entry: _Entry, path: str) -> str:
        """Non-empty text of printable characters (names end up in messages and drawings)."""
        if not (isinstance(entry.value, str) and entry.value):
            self.fail(entry, path, f"a non-empty string (got {_shown(entry.value)})")
        if not entry.value.isprintable():
            self.fail(entry, path, f"a string of printable characters (got {entry.value!r})")
        return entry.value

    def numbers(self, entry: _Entry, path: str, count: int, what: str) -> list[float]:
        if not isinstance(entry.value, list) or len(entry.value) != count:
            self.fail(entry, path, f"{what}: a list of {count} numbers (got {_shown(entry.value)})")
        return [self.number(item, f"{path}[{i}]")
                for i, item in enumerate(self.sequence(entry, path, "numbers"))]

    def point(self, entry: _Entry, path: str) -> np.ndarray:
        return np.array(self.numbers(entry, path, 2, "an [x, y] point in metres"))

    def position(self, entry: _Entry, path: str) -> np.ndarray:
        """An [x, y] point inside the world."""
        point = self.point(entry, path)
        self.inside(entry, path, point, "a point")
        return point

    def points(self, entry: _Entry, path: str, min_count: int,
               max_count: int | None = None) -> np.ndarray:
        """A list of [x, y] points inside the world."""
        items = self.sequence(entry, path, "[x, y] points")
        if len(items) < min_count or (max_count is not None and len(items) > max_count):
            count = f"exactly {min_count}" if max_count == min_count else f"at least {min_count}"
            self.fail(entry, path, f"{count} [x, y] points (got {len(items)})")
        return np.array([self.position(item, f"{path}[{i}]") for i, item in enumerate(items)])

    def inside(self, entry: _Entry, path: str, points: np.ndarray, what: str) -> None:
        """Refuse points (an (N, 2) array or one point) outside [0, X] x [0, Y], world.size."""
        pts = np.reshape(points, (-1, 2))
        outside = np.flatnonzero(((pts < -EDGE_M) | (pts > self.size + EDGE_M)).any(axis=1))
        if outside.size:
            x, y = pts[outside[0]]
            self.fail(entry, path, f"{what} inside the world, 0..{self.size[0]:g} x "
                                   f"0..{self.size[1]:g} m (world.size); ({x:g}, {y:g}) is not")

    def clear(self, entry: _Entry, path: str, solids: WorldSpec, point: np.ndarray,
              what: str) -> None:
        """Refuse a point inside a wall (closer than its half thickness, WALL_RADIUS, to it),
        a landmark box or a static obstacle of ``solids``."""
        gap = clearance(solids, float(point[0]), float(point[1]))
        if gap < WALL_RADIUS:
            where = "inside one" if gap <= 0.0 else f"{gap * 100:.1f} cm from one"
            self.fail(entry, path, f"{what} clear of walls, landmark boxes and obstacles "
                                   f"({where}; walls are {2 * WALL_RADIUS * 100:g} cm thick)")

    def no_zero_length(self, entry: _Entry, path: str, points: np.ndarray) -> None:
        """Consecutive points at least MIN_SEGMENT_M apart (a zero-length piece has no
        direction)."""
        gaps = np.hypot(*np.diff(points, axis=0).T)
        short = np.flatnonzero(gaps < MIN_SEGMENT_M)
        if short.size:
            i = int(short[0])
            self.fail(entry, path, f"points at least {MIN_SEGMENT_M * 1000:g} mm apart "
                      f"(points {i} and {i + 1} are {gaps[i]:.4f} m apart)")

    def pose(self, entry: _Entry, path: str) -> Pose:
        """An [x, y, heading in degrees] pose inside the world."""
        x, y, deg = self.numbers(entry, path, 3, "an [x, y, heading in degrees] pose")
        self.inside(entry, path, np.array([x, y]), "a pose")
        return Pose.from_degrees(x, y, deg)

    def extent(self, entry: _Entry, path: str) -> np.ndarray:
        """An [x, y] pair of positive lengths in metres, at most MAX_LENGTH_M each."""
        size = np.array(self.numbers(entry, path, 2, "an [x, y] size in metres"))
        for i, value in enumerate(size):
            if value <= 0.0:
                self.fail(entry, f"{path}[{i}]", f"a positive size in metres (got {value:g})")
            if value > MAX_LENGTH_M:
                self.fail(entry, f"{path}[{i}]", f"a size of at most {MAX_LENGTH_M:g} m "
                                                 f"(got {value:g})")
        return size

    def items(self, entries: dict[str, _Entry], key: str,
              read: Callable[[_Entry, str], Any]) -> tuple[Any, ...]:
        """Read the optional top-level list ``key`` item by item (absent: an empty list)."""
        if key not in entries:
            return ()
        items = self.sequence(entries[key], key, key)
        return tuple(read(item, f"{key}[{i}]") for i, item in enumerate(items))

    # --- the sections of a world file ----------------------------------------------------

    def world(self, root: _Entry) -> WorldSpec:
        top = self.mapping(root, "", ("world", "start"),
                           ("walls", "landmarks", "obstacles", "paths", "rooms", "places"))
        head = self.mapping(top["world"], "world", ("name", "size", "wall_height"),
                            ("seed", "lighting"))
        self.size = self.extent(head["size"], "world.size")
        walls = self.items(top, "walls", self.wall)
        landmarks = self.items(top, "landmarks", self.landmark)
        obstacles = self.items(top, "obstacles", self.obstacle)
        self.surfaces(top, walls, landmarks, obstacles)
        world = WorldSpec(
            name=self.string(head["name"], "world.name"),
            size=(float(self.size[0]), float(self.size[1])),
            wall_height=self.length(head["wall_height"], "world.wall_height"),
            seed=self.integer(head["seed"], "world.seed", lo=0) if "seed" in head else 0,
            lighting=(self.number(head["lighting"], "world.lighting", positive=True)
                      if "lighting" in head else 1.0),
            walls=walls,
            landmarks=landmarks,
            obstacles=obstacles,
            start=self.pose(top["start"], "start"),
            paths={},
            source=Path(self.source).resolve() if Path(self.source).exists() else None,
        )
        # The robot starts where the moving obstacles start too.
        at_rest = dataclasses.replace(world, obstacles=tuple(
            dataclasses.replace(o, velocity=np.zeros(2)) for o in obstacles))
        self.clear(top["start"], "start", at_rest, np.array([world.start.x, world.start.y]),
                   "a start")
        paths: dict[str, PathSpec] = {}
        if "paths" in top:
            entry = top["paths"]
            if not isinstance(entry.value, dict):
                self.fail(entry, "paths", "a mapping of path name -> path")
            for key in entry.value:
                name = self.string(_key(entry.value, key, entry.line), "paths")
                paths[name] = self.path_spec(_entry(entry.value, key, entry.line),
                                             f"paths.{name}", name, world)
        rooms = tuple(Room(name, self.polygon(item, f"rooms.{name}"))
                      for name, item in self.named(top, "rooms"))
        places = {name: self.circle(item, f"places.{name}")
                  for name, item in self.named(top, "places")}
        return dataclasses.replace(world, paths=paths, rooms=rooms, places=places)

    def named(self, top: dict[str, _Entry], key: str) -> list[tuple[str, _Entry]]:
        """(name, entry) of the optional top-level mapping ``key`` of name -> value."""
        if key not in top:
            return []
        entry = top[key]
        if not isinstance(entry.value, dict) or len(entry.value) > MAX_ITEMS:
            self.fail(entry, key, f"a mapping of at most {MAX_ITEMS} name -> value")
        return [(self.string(_key(entry.value, name, entry.line), key),
                 _entry(entry.value, name, entry.line)) for name in entry.value]

    def polygon(self, entry: _Entry, path: str) -> np.ndarray:
        """A room's outline: at least 3 [x, y] points inside the world, enclosing an area."""
        points = self.points(entry, path, 3)
        x, y = points[:, 0], points[:, 1]
        area = 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
        if abs(area) < MIN_SEGMENT_M:
            self.fail(entry, path, "a polygon that encloses an area (these points lie on a "
                                   "line)")
        return points

    def surfaces(self, top: dict[str, _Entry], walls: tuple[Wall, ...],
                 landmarks: tuple[Landmark, ...], obstacles: tuple[Obstacle, ...]) -> None:
        """At most MAX_SURFACES for the camera; the list that goes over is named."""
        counts = {"walls": sum(len(wall.points) - 1 for wall in walls),
                  "landmarks": sum(4 if lm.kind == "box" else 1 for lm in landmarks),
                  "obstacles": sum(4 if ob.kind == "box" else 1 for ob in obstacles)}
        total = 0
        for key, count in counts.items():
            total += count
            if total > MAX_SURFACES:
                self.fail(top[key], key, f"at most {MAX_SURFACES} surfaces in all (wall "
                                         f"segments, posters, 4 faces per box, circles); "
                                         f"with the {key} there are {total}")

    def texture(self, entry: _Entry, path: str) -> Texture:
        if not isinstance(entry.value, dict):
            self.fail(entry, path, "a texture mapping {kind: plain|procedural|image, ...}")
        if "kind" not in entry.value:
            self.fail(entry, path, "a kind: key (plain, procedural or image)")
        kind_entry = _entry(entry.value, "kind", entry.line)
        kind = self.string(kind_entry, f"{path}.kind")
        if kind == "plain":
            entries = self.mapping(entry, path, ("kind",), ("shade",))
            shade = self.integer(entries["shade"], f"{path}.shade", 0, 255) \
                if "shade" in entries else DEFAULT_WALL_TEXTURE.shade
            return Texture(kind="plain", shade=shade)
        if kind == "procedural":
            entries = self.mapping(entry, path, ("kind", "seed"))
            return Texture(kind="procedural",
                           seed=self.integer(entries["seed"], f"{path}.seed", lo=0))
        if kind == "image":
            entries = self.mapping(entry, path, ("kind", "path"))
            return Texture(kind="image", path=self.image(entries["path"], f"{path}.path"))
        self.fail(kind_entry, f"{path}.kind", f"a texture kind: plain, procedural or image "
                                              f"(got {kind!r}){did_you_mean(kind, TEXTURE_KINDS)}")

    def image(self, entry: _Entry, path: str) -> Path:
        """An existing file OpenCV recognises as an image (by its first bytes), resolved."""
        image = Path(self.string(entry, path))
        image = image if image.is_absolute() else self.base / image
        try:
            found = image.is_file()
        except OSError as exc:  # e.g. a name too long for the file system
            self.fail(entry, path, f"an image file path ({exc.strerror})")
        if not found:
            self.fail(entry, path,
                      f"an existing image file relative to the world file ({image} is missing)")
        if not cv2.haveImageReader(str(image)):
            self.fail(entry, path, f"an image file OpenCV can read, such as PNG or JPEG "
                                   f"({image} is not one)")
        return image.resolve()

    def box(self, entry: _Entry, path: str) -> tuple[np.ndarray, np.ndarray, float]:
        """A {center, size, angle (degrees)} box inside the world -> centre, size, angle in
        radians."""
        entries = self.mapping(entry, path, ("center", "size"), ("angle",))
        size = self.extent(entries["size"], f"{path}.size")
        angle = math.radians(self.number(entries["angle"], f"{path}.angle")) \
            if "angle" in entries else 0.0
        center = self.point(entries["center"], f"{path}.center")
        self.inside(entry, path, box_corners(center, size, angle), "a box (every corner)")
        return center, size, angle

    def circle(self, entry: _Entry, path: str, whole: bool = False) -> Circle:
        """A {center, radius} circle: its centre inside the world, all of it when ``whole``."""
        entries = self.mapping(entry, path, ("center", "radius"))
        read = self.point if whole else self.position
        circle = Circle(center=read(entries["center"], f"{path}.center"),
                        radius=self.length(entries["radius"], f"{path}.radius"))
        if whole:
            self.inside(entry, path, circle.center + circle.radius * _COMPASS,
                        "a circle (all of it)")
        return circle

    def wall(self, entry: _Entry, path: str) -> Wall:
        entries = self.mapping(entry, path, ("points",), ("texture",))
        texture = self.texture(entries["texture"], f"{path}.texture") if "texture" in entries \
            else DEFAULT_WALL_TEXTURE
        points = self.points(entries["points"], f"{path}.points", 2)
        self.no_zero_length(entries["points"], f"{path}.points", points)
        return Wall(points=points, texture=texture)

    def landmark(self, entry: _Entry, path: str) -> Landmark:
        landmark = self.landmark_shape(entry, path)
        if landmark.name in self.landmark_names:
            first = self.landmark_names[landmark.name]
            self.fail(_entry(entry.value, "name", entry.line), f"{path}.name",
                      f"a unique landmark name ({landmark.name!r} is already {first})")
        self.landmark_names[landmark.name] = path
        return landmark

    def landmark_shape(self, entry: _Entry, path: str) -> Landmark:
        if _has(entry, "box"):
            entries = self.mapping(entry, path, ("name", "box", "height", "texture"))
            center, size, angle = self.box(entries["box"], f"{path}.box")
            return Landmark(
                name=self.string(entries["name"], f"{path}.name"), kind="box", bottom=0.0,
                top=self.length(entries["height"], f"{path}.height"),
                texture=self.texture(entries["texture"], f"{path}.texture"),
                center=center, size=size, angle=angle)
        entries = self.mapping(entry, path, ("name", "segment", "bottom", "top", "texture"))
        bottom = self.length(entries["bottom"], f"{path}.bottom", zero=True)
        top = self.number(entries["top"], f"{path}.top", maximum=MAX_LENGTH_M)
        if top <= bottom:
            self.fail(entries["top"], f"{path}.top",
                      f"top above bottom (top {top:g} m <= bottom {bottom:g} m)")
        segment = self.points(entries["segment"], f"{path}.segment", 2, 2)
        self.no_zero_length(entries["segment"], f"{path}.segment", segment)
        return Landmark(
            name=self.string(entries["name"], f"{path}.name"), kind="segment", bottom=bottom,
            top=top, texture=self.texture(entries["texture"], f"{path}.texture"),
            segment=segment)

    def obstacle(self, entry: _Entry, path: str) -> Obstacle:
        present = [key for key in ("circle", "box") if _has(entry, key)]
        if len(present) != 1:
            self.fail(entry, path, "exactly one of circle: {center, radius} or "
                                   "box: {center, size, angle}")
        entries = self.mapping(entry, path, (present[0],), ("velocity", "height", "shade"))
        extra: dict[str, Any] = {}
        if "velocity" in entries:
            extra["velocity"] = self.velocity(entries["velocity"], f"{path}.velocity")
        if "height" in entries:
            extra["height"] = self.length(entries["height"], f"{path}.height")
        if "shade" in entries:
            extra["shade"] = self.integer(entries["shade"], f"{path}.shade", 0, 255)
        if present[0] == "circle":
            circle = self.circle(entries["circle"], f"{path}.circle", whole=True)
            return Obstacle(kind="circle", center=circle.center, radius=circle.radius, **extra)
        center, size, angle = self.box(entries["box"], f"{path}.box")
        return Obstacle(kind="box", center=center, size=size, angle=angle, **extra)

    def velocity(self, entry: _Entry, path: str) -> np.ndarray:
        """A [vx, vy] velocity in m/s of at most MAX_SPEED_M_S."""
        velocity = self.point(entry, path)
        speed = float(np.hypot(*velocity))
        if speed > MAX_SPEED_M_S:
            self.fail(entry, path, f"a speed of at most {MAX_SPEED_M_S:g} m/s "
                                   f"(got {speed:g} m/s)")
        return velocity

    def path_spec(self, entry: _Entry, path: str, name: str, solids: WorldSpec) -> PathSpec:
        """A path whose route and explicit locations are clear of the solid things of
        ``solids`` and whose route crosses none of its walls."""
        entries = self.mapping(entry, path, ("route", "target"),
                               ("field", "locations", "starts"))
        route = self.points(entries["route"], f"{path}.route", 2)
        self.no_zero_length(entries["route"], f"{path}.route", route)
        for i, point in enumerate(route):
            self.clear(_entry(entries["route"].value, i, entries["route"].line),
                       f"{path}.route[{i}]", solids, point, "route points")
        self.no_wall_crossing(entries["route"], f"{path}.route", route, solids.walls)
        locations = None
        if "locations" in entries:
            poses = self.sequence(entries["locations"], f"{path}.locations",
                                  "[x, y, heading in degrees] poses")
            if not poses:
                self.fail(entries["locations"], f"{path}.locations", "at least one location")
            locations = tuple(self.pose(item, f"{path}.locations[{i}]")
                              for i, item in enumerate(poses))
            for i, (item, pose) in enumerate(zip(poses, locations, strict=True)):
                self.clear(item, f"{path}.locations[{i}]", solids, np.array([pose.x, pose.y]),
                           "locations")
        field = None
        if "field" in entries:
            field = self.field(entries["field"], f"{path}.field")
        elif locations is None:
            field = DEFAULT_FIELD
        starts = self.circle(entries["starts"], f"{path}.starts") if "starts" in entries \
            else Circle(center=route[0].copy(), radius=DEFAULT_STARTS_RADIUS)
        spec = PathSpec(name=name, route=route,
                        target=self.circle(entries["target"], f"{path}.target"),
                        starts=starts, field=field, locations=locations)
        counted = "locations" if locations is not None else "field"
        if counted in entries:
            self.count_locations(entries[counted], f"{path}.{counted}", spec)
        else:
            self.count_locations(entry, path, spec)
        return spec

    def no_wall_crossing(self, entry: _Entry, path: str, route: np.ndarray,
                         walls: tuple[Wall, ...]) -> None:
        """Refuse a route segment that properly crosses a wall segment."""
        if not walls:
            return
        a = np.concatenate([wall.points[:-1] for wall in walls])
        b = np.concatenate([wall.points[1:] for wall in walls])
        owner = np.repeat(np.arange(len(walls)), [len(wall.points) - 1 for wall in walls])
        for i, (p, q) in enumerate(zip(route[:-1], route[1:], strict=True)):
            crossed = np.flatnonzero((_cross(q - p, a - p) * _cross(q - p, b - p) < 0.0)
                                     & (_cross(b - a, p - a) * _cross(b - a, q - a) < 0.0))
            if crossed.size:
                self.fail(entry, path, f"a route that crosses no wall (from point {i} to "
                                       f"{i + 1} it crosses walls[{owner[crossed[0]]}])")

    def count_locations(self, entry: _Entry, path: str, spec: PathSpec) -> None:
        """Add the path's training locations (explicit ones, else its field's candidates) to
        the world's, at most MAX_LOCATIONS in all."""
        count = len(spec.locations) if spec.locations is not None else field_candidates(spec)
        before, self.locations = self.locations, self.locations + count
        if self.locations > MAX_LOCATIONS:
            up_to = f"up to {count:.4g}" if math.isfinite(count) else "more than 1e+308"
            what = f"{count} explicit locations" if spec.locations is not None else \
                f"a field of {up_to} candidates (spacing {spec.field.spacing:g} m, " \
                f"width {spec.field.width:g} m)"
            others = f" after {before:.4g} in the paths above" if before else ""
            self.fail(entry, path, f"at most {MAX_LOCATIONS} training locations in all paths "
                                   f"(path {spec.name!r} has {what}{others})")

    def field(self, entry: _Entry, path: str) -> FieldSpec:
        entries = self.mapping(entry, path, (), ("spacing", "width", "lookahead"))
        return FieldSpec(
            spacing=self.length(entries["spacing"], f"{path}.spacing")
            if "spacing" in entries else DEFAULT_FIELD.spacing,
            width=self.length(entries["width"], f"{path}.width", zero=True)
            if "width" in entries else DEFAULT_FIELD.width,
            lookahead=self.length(entries["lookahead"], f"{path}.lookahead")
            if "lookahead" in entries else DEFAULT_FIELD.lookahead,
        )


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The z component of u x v, row by row (either may be one vector)."""
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
