"""World files (YAML, docs/worlds.md) -> a validated WorldSpec.

The file is read by :func:`vtm_bt.yaml_source.load` into mappings and lists that remember their
lines, so every error names the line and the key path of the offending value
(``line 12 (landmarks[2].segment)``) and says what was expected. Degrees in the file become
radians; image texture paths, relative to the world file, become absolute.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple, NoReturn

import numpy as np

from vtm_bt import yaml_source
from vtm_bt.errors import InputError, did_you_mean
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

DEFAULT_FIELD = FieldSpec(spacing=0.25, width=0.5, lookahead=0.5)
DEFAULT_STARTS_RADIUS = 0.3  # metres around the route's first point
MIN_SEGMENT_M = 1e-3  # metres: consecutive wall, route or poster points closer are refused
DEFAULT_WALL_TEXTURE = Texture(kind="plain", shade=200)
TEXTURE_KINDS = ("plain", "procedural", "image")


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
        text = path.read_text(encoding="utf-8")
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
        InputError: on YAML syntax errors, anchors and aliases, repeated keys and on any
            missing, unknown or malformed key.
    """
    try:
        root = yaml_source.load(text, source)
    except yaml_source.RepeatedKeyError as exc:
        raise InputError(source, f"line {exc.line} ({exc.path})",
                         f"the key '{exc.key}' only once (first on line {exc.first_line})"
                         ) from None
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
                self.fail(_key(mapping, key, entry.line), f"{path}.{key}" if path else str(key),
                          f"one of the keys {', '.join(allowed)}{did_you_mean(key, allowed)}")
            out[key] = _entry(mapping, key, entry.line)
        for key in required:
            if key not in out:
                self.fail(entry, path or "top level", f"a {key}: key (it is missing)")
        return out

    def sequence(self, entry: _Entry, path: str, what: str) -> list[_Entry]:
        if not isinstance(entry.value, list):
            self.fail(entry, path, f"a list of {what} (got {_shown(entry.value)})")
        return [_entry(entry.value, i, entry.line) for i in range(len(entry.value))]

    def number(self, entry: _Entry, path: str, minimum: float | None = None,
               positive: bool = False) -> float:
        """A finite int or float, optionally >= minimum or > 0."""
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
        return value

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
        if not (isinstance(entry.value, str) and entry.value):
            self.fail(entry, path, f"a non-empty string (got {_shown(entry.value)})")
        return entry.value

    def numbers(self, entry: _Entry, path: str, count: int, what: str) -> list[float]:
        if not isinstance(entry.value, list) or len(entry.value) != count:
            self.fail(entry, path, f"{what}: a list of {count} numbers (got {_shown(entry.value)})")
        return [self.number(item, f"{path}[{i}]")
                for i, item in enumerate(self.sequence(entry, path, "numbers"))]

    def point(self, entry: _Entry, path: str) -> np.ndarray:
        return np.array(self.numbers(entry, path, 2, "an [x, y] point in metres"))

    def points(self, entry: _Entry, path: str, min_count: int,
               max_count: int | None = None) -> np.ndarray:
        items = self.sequence(entry, path, "[x, y] points")
        if len(items) < min_count or (max_count is not None and len(items) > max_count):
            count = f"exactly {min_count}" if max_count == min_count else f"at least {min_count}"
            self.fail(entry, path, f"{count} [x, y] points (got {len(items)})")
        return np.array([self.point(item, f"{path}[{i}]") for i, item in enumerate(items)])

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
        x, y, deg = self.numbers(entry, path, 3, "an [x, y, heading in degrees] pose")
        return Pose.from_degrees(x, y, deg)

    def extent(self, entry: _Entry, path: str) -> np.ndarray:
        """An [x, y] pair of positive lengths in metres."""
        size = np.array(self.numbers(entry, path, 2, "an [x, y] size in metres"))
        for i, value in enumerate(size):
            if value <= 0.0:
                self.fail(entry, f"{path}[{i}]", f"a positive size in metres (got {value:g})")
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
                           ("walls", "landmarks", "obstacles", "paths"))
        head = self.mapping(top["world"], "world", ("name", "size", "wall_height"),
                            ("seed", "lighting"))
        size = self.extent(head["size"], "world.size")
        walls = self.items(top, "walls", self.wall)
        landmarks = self.items(top, "landmarks", self.landmark)
        obstacles = self.items(top, "obstacles", self.obstacle)
        paths: dict[str, PathSpec] = {}
        if "paths" in top:
            entry = top["paths"]
            if not isinstance(entry.value, dict):
                self.fail(entry, "paths", "a mapping of path name -> path")
            for key in entry.value:
                name = self.string(_key(entry.value, key, entry.line), "paths")
                paths[name] = self.path_spec(_entry(entry.value, key, entry.line),
                                             f"paths.{name}", name)
        return WorldSpec(
            name=self.string(head["name"], "world.name"),
            size=(float(size[0]), float(size[1])),
            wall_height=self.number(head["wall_height"], "world.wall_height", positive=True),
            seed=self.integer(head["seed"], "world.seed", lo=0) if "seed" in head else 0,
            lighting=(self.number(head["lighting"], "world.lighting", positive=True)
                      if "lighting" in head else 1.0),
            walls=walls,
            landmarks=landmarks,
            obstacles=obstacles,
            start=self.pose(top["start"], "start"),
            paths=paths,
            source=Path(self.source).resolve() if Path(self.source).exists() else None,
        )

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
            image = Path(self.string(entries["path"], f"{path}.path"))
            image = image if image.is_absolute() else self.base / image
            if not image.is_file():
                self.fail(entries["path"], f"{path}.path",
                          f"an existing image file relative to the world file ({image} is missing)")
            return Texture(kind="image", path=image.resolve())
        self.fail(kind_entry, f"{path}.kind", f"a texture kind: plain, procedural or image "
                                              f"(got {kind!r}){did_you_mean(kind, TEXTURE_KINDS)}")

    def box(self, entry: _Entry, path: str) -> tuple[np.ndarray, np.ndarray, float]:
        """A {center, size, angle (degrees)} box -> centre, size, angle in radians."""
        entries = self.mapping(entry, path, ("center", "size"), ("angle",))
        size = self.extent(entries["size"], f"{path}.size")
        angle = math.radians(self.number(entries["angle"], f"{path}.angle")) \
            if "angle" in entries else 0.0
        return self.point(entries["center"], f"{path}.center"), size, angle

    def circle(self, entry: _Entry, path: str) -> Circle:
        entries = self.mapping(entry, path, ("center", "radius"))
        return Circle(center=self.point(entries["center"], f"{path}.center"),
                      radius=self.number(entries["radius"], f"{path}.radius", positive=True))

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
                top=self.number(entries["height"], f"{path}.height", positive=True),
                texture=self.texture(entries["texture"], f"{path}.texture"),
                center=center, size=size, angle=angle)
        entries = self.mapping(entry, path, ("name", "segment", "bottom", "top", "texture"))
        bottom = self.number(entries["bottom"], f"{path}.bottom", minimum=0.0)
        top = self.number(entries["top"], f"{path}.top")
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
            extra["velocity"] = self.point(entries["velocity"], f"{path}.velocity")
        if "height" in entries:
            extra["height"] = self.number(entries["height"], f"{path}.height", positive=True)
        if "shade" in entries:
            extra["shade"] = self.integer(entries["shade"], f"{path}.shade", 0, 255)
        if present[0] == "circle":
            circle = self.circle(entries["circle"], f"{path}.circle")
            return Obstacle(kind="circle", center=circle.center, radius=circle.radius, **extra)
        center, size, angle = self.box(entries["box"], f"{path}.box")
        return Obstacle(kind="box", center=center, size=size, angle=angle, **extra)

    def path_spec(self, entry: _Entry, path: str, name: str) -> PathSpec:
        entries = self.mapping(entry, path, ("route", "target"),
                               ("field", "locations", "starts"))
        route = self.points(entries["route"], f"{path}.route", 2)
        self.no_zero_length(entries["route"], f"{path}.route", route)
        locations = None
        if "locations" in entries:
            poses = self.sequence(entries["locations"], f"{path}.locations",
                                  "[x, y, heading in degrees] poses")
            if not poses:
                self.fail(entries["locations"], f"{path}.locations", "at least one location")
            locations = tuple(self.pose(item, f"{path}.locations[{i}]")
                              for i, item in enumerate(poses))
        field = None
        if "field" in entries:
            field = self.field(entries["field"], f"{path}.field")
        elif locations is None:
            field = DEFAULT_FIELD
        starts = self.circle(entries["starts"], f"{path}.starts") if "starts" in entries \
            else Circle(center=route[0].copy(), radius=DEFAULT_STARTS_RADIUS)
        return PathSpec(name=name, route=route,
                        target=self.circle(entries["target"], f"{path}.target"),
                        starts=starts, field=field, locations=locations)

    def field(self, entry: _Entry, path: str) -> FieldSpec:
        entries = self.mapping(entry, path, (), ("spacing", "width", "lookahead"))
        return FieldSpec(
            spacing=self.number(entries["spacing"], f"{path}.spacing", positive=True)
            if "spacing" in entries else DEFAULT_FIELD.spacing,
            width=self.number(entries["width"], f"{path}.width", minimum=0.0)
            if "width" in entries else DEFAULT_FIELD.width,
            lookahead=self.number(entries["lookahead"], f"{path}.lookahead", positive=True)
            if "lookahead" in entries else DEFAULT_FIELD.lookahead,
        )
