"""World files (YAML, FORMATS.md "World file") -> a validated WorldSpec.

The file is composed into YAML nodes first, so every error names the line and the key path of
the offending value (``line 12 (landmarks[2].segment)``) and says what was expected. Degrees in
the file become radians; image texture paths, relative to the world file, become absolute.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn

import numpy as np
import yaml

from vtm_bt.errors import InputError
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
DEFAULT_WALL_TEXTURE = Texture(kind="plain", shade=200)
TEXTURE_KINDS = ("plain", "procedural", "image")

_INT = "tag:yaml.org,2002:int"
_FLOAT = "tag:yaml.org,2002:float"
_STR = "tag:yaml.org,2002:str"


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
        InputError: on YAML syntax errors and on any missing, unknown or malformed key.
    """
    loader = yaml.SafeLoader(text)
    try:
        root = loader.get_single_node()
        if root is None:
            raise InputError(source, "line 1", "a world: mapping (the file is empty)")
        return _Reader(source, loader).world(root)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}" if mark is not None else None
        raise InputError(source, where, f"valid YAML ({exc.problem or exc.context})") from None
    except yaml.YAMLError as exc:
        raise InputError(source, None, f"valid YAML ({exc})") from None
    finally:
        loader.dispose()


def _child(node: yaml.Node, key: str) -> yaml.Node | None:
    """The value node of ``key`` in a mapping node, or None (also when it is no mapping)."""
    if isinstance(node, yaml.MappingNode):
        for key_node, value in node.value:
            if isinstance(key_node, yaml.ScalarNode) and key_node.value == key:
                return value
    return None


def _shown(node: yaml.Node) -> str:
    """How a node looks in an error message: a scalar's text, else what kind of thing it is."""
    if isinstance(node, yaml.ScalarNode):
        return repr(node.value) if node.tag == _STR else node.value
    if isinstance(node, yaml.SequenceNode):
        return f"a list of {len(node.value)}"
    return "a mapping"


class _Reader:
    """Walks the composed YAML nodes, converting and checking values as it goes."""

    def __init__(self, source: str | Path, loader: yaml.SafeLoader) -> None:
        self.source = source
        self.base = Path(source).resolve().parent
        self.loader = loader
        self.landmark_names: dict[str, str] = {}  # name -> key path of its first use

    # --- errors and generic values -------------------------------------------------------

    def fail(self, node: yaml.Node, path: str, expected: str) -> NoReturn:
        raise InputError(self.source, f"line {node.start_mark.line + 1} ({path})", expected)

    def mapping(self, node: yaml.Node, path: str, required: tuple[str, ...],
                optional: tuple[str, ...] = ()) -> dict[str, yaml.Node]:
        """The key -> value nodes of a mapping with exactly these keys allowed."""
        allowed = required + optional
        if not isinstance(node, yaml.MappingNode):
            self.fail(node, path, f"a mapping with keys {', '.join(allowed)}")
        out: dict[str, yaml.Node] = {}
        for key_node, value in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
            where = f"{path}.{key}" if path else str(key)
            if key not in allowed:
                close = difflib.get_close_matches(str(key), allowed, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                self.fail(key_node, where, f"one of the keys {', '.join(allowed)}{hint}")
            if key in out:
                self.fail(key_node, where, f"the key {key!r} only once")
            out[key] = value
        for key in required:
            if key not in out:
                self.fail(node, path or "top level", f"a {key}: key (it is missing)")
        return out

    def sequence(self, node: yaml.Node, path: str, what: str) -> list[yaml.Node]:
        if not isinstance(node, yaml.SequenceNode):
            self.fail(node, path, f"a list of {what} (got {_shown(node)})")
        return list(node.value)

    def number(self, node: yaml.Node, path: str, minimum: float | None = None,
               positive: bool = False) -> float:
        """A finite int or float scalar, optionally >= minimum or > 0."""
        if not (isinstance(node, yaml.ScalarNode) and node.tag in (_INT, _FLOAT)):
            self.fail(node, path, f"a number (got {_shown(node)})")
        value = float(self.loader.construct_object(node))
        if not math.isfinite(value):
            self.fail(node, path, "a finite number")
        if positive and value <= 0.0:
            self.fail(node, path, f"a number > 0 (got {value:g})")
        if minimum is not None and value < minimum:
            self.fail(node, path, f"a number >= {minimum:g} (got {value:g})")
        return value

    def integer(self, node: yaml.Node, path: str, lo: int | None = None,
                hi: int | None = None) -> int:
        if not (isinstance(node, yaml.ScalarNode) and node.tag == _INT):
            self.fail(node, path, f"an integer (got {_shown(node)})")
        value = int(self.loader.construct_object(node))
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            self.fail(node, path, f"an integer in {lo}..{hi} (got {value})")
        return value

    def string(self, node: yaml.Node, path: str) -> str:
        if not (isinstance(node, yaml.ScalarNode) and node.tag == _STR and node.value):
            self.fail(node, path, f"a non-empty string (got {_shown(node)})")
        return str(node.value)

    def numbers(self, node: yaml.Node, path: str, count: int, what: str) -> list[float]:
        if not isinstance(node, yaml.SequenceNode) or len(node.value) != count:
            self.fail(node, path, f"{what}: a list of {count} numbers (got {_shown(node)})")
        return [self.number(item, f"{path}[{i}]") for i, item in enumerate(node.value)]

    def point(self, node: yaml.Node, path: str) -> np.ndarray:
        return np.array(self.numbers(node, path, 2, "an [x, y] point in metres"))

    def points(self, node: yaml.Node, path: str, min_count: int,
               max_count: int | None = None) -> np.ndarray:
        items = self.sequence(node, path, "[x, y] points")
        if len(items) < min_count or (max_count is not None and len(items) > max_count):
            count = f"exactly {min_count}" if max_count == min_count else f"at least {min_count}"
            self.fail(node, path, f"{count} [x, y] points (got {len(items)})")
        return np.array([self.point(item, f"{path}[{i}]") for i, item in enumerate(items)])

    def pose(self, node: yaml.Node, path: str) -> Pose:
        x, y, deg = self.numbers(node, path, 3, "an [x, y, heading in degrees] pose")
        return Pose.from_degrees(x, y, deg)

    def extent(self, node: yaml.Node, path: str) -> np.ndarray:
        """An [x, y] pair of positive lengths in metres."""
        size = np.array(self.numbers(node, path, 2, "an [x, y] size in metres"))
        for i, value in enumerate(size):
            if value <= 0.0:
                self.fail(node, f"{path}[{i}]", f"a positive size in metres (got {value:g})")
        return size

    def items(self, nodes: dict[str, yaml.Node], key: str,
              read: Callable[[yaml.Node, str], Any]) -> tuple[Any, ...]:
        """Read the optional top-level list ``key`` item by item (absent: an empty list)."""
        if key not in nodes:
            return ()
        entries = self.sequence(nodes[key], key, key)
        return tuple(read(item, f"{key}[{i}]") for i, item in enumerate(entries))

    # --- the sections of a world file ----------------------------------------------------

    def world(self, root: yaml.Node) -> WorldSpec:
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
            if not isinstance(top["paths"], yaml.MappingNode):
                self.fail(top["paths"], "paths", "a mapping of path name -> path")
            for key_node, value in top["paths"].value:
                name = self.string(key_node, "paths")
                if name in paths:
                    self.fail(key_node, f"paths.{name}", "each path name only once")
                paths[name] = self.path_spec(value, f"paths.{name}", name)
        return WorldSpec(
            name=self.string(head["name"], "world.name"),
            size=(float(size[0]), float(size[1])),
            wall_height=self.number(head["wall_height"], "world.wall_height", positive=True),
            seed=self.integer(head["seed"], "world.seed") if "seed" in head else 0,
            lighting=(self.number(head["lighting"], "world.lighting", positive=True)
                      if "lighting" in head else 1.0),
            walls=walls,
            landmarks=landmarks,
            obstacles=obstacles,
            start=self.pose(top["start"], "start"),
            paths=paths,
            source=Path(self.source).resolve() if Path(self.source).exists() else None,
        )

    def texture(self, node: yaml.Node, path: str) -> Texture:
        if not isinstance(node, yaml.MappingNode):
            self.fail(node, path, "a texture mapping {kind: plain|procedural|image, ...}")
        kind_node = _child(node, "kind")
        if kind_node is None:
            self.fail(node, path, "a kind: key (plain, procedural or image)")
        kind = self.string(kind_node, f"{path}.kind")
        if kind == "plain":
            nodes = self.mapping(node, path, ("kind",), ("shade",))
            shade = self.integer(nodes["shade"], f"{path}.shade", 0, 255) if "shade" in nodes \
                else DEFAULT_WALL_TEXTURE.shade
            return Texture(kind="plain", shade=shade)
        if kind == "procedural":
            nodes = self.mapping(node, path, ("kind", "seed"))
            return Texture(kind="procedural", seed=self.integer(nodes["seed"], f"{path}.seed"))
        if kind == "image":
            nodes = self.mapping(node, path, ("kind", "path"))
            image = Path(self.string(nodes["path"], f"{path}.path"))
            image = image if image.is_absolute() else self.base / image
            if not image.is_file():
                self.fail(nodes["path"], f"{path}.path",
                          f"an existing image file relative to the world file ({image} is missing)")
            return Texture(kind="image", path=image.resolve())
        close = difflib.get_close_matches(kind, TEXTURE_KINDS, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        self.fail(kind_node, f"{path}.kind",
                  f"a texture kind: plain, procedural or image (got {kind!r}){hint}")

    def box(self, node: yaml.Node, path: str) -> tuple[np.ndarray, np.ndarray, float]:
        """A {center, size, angle (degrees)} box -> centre, size, angle in radians."""
        nodes = self.mapping(node, path, ("center", "size"), ("angle",))
        size = self.extent(nodes["size"], f"{path}.size")
        angle = math.radians(self.number(nodes["angle"], f"{path}.angle")) \
            if "angle" in nodes else 0.0
        return self.point(nodes["center"], f"{path}.center"), size, angle

    def circle(self, node: yaml.Node, path: str) -> Circle:
        nodes = self.mapping(node, path, ("center", "radius"))
        return Circle(center=self.point(nodes["center"], f"{path}.center"),
                      radius=self.number(nodes["radius"], f"{path}.radius", positive=True))

    def wall(self, node: yaml.Node, path: str) -> Wall:
        nodes = self.mapping(node, path, ("points",), ("texture",))
        texture = self.texture(nodes["texture"], f"{path}.texture") if "texture" in nodes \
            else DEFAULT_WALL_TEXTURE
        return Wall(points=self.points(nodes["points"], f"{path}.points", 2), texture=texture)

    def landmark(self, node: yaml.Node, path: str) -> Landmark:
        landmark = self.landmark_shape(node, path)
        if landmark.name in self.landmark_names:
            first = self.landmark_names[landmark.name]
            self.fail(_child(node, "name"), f"{path}.name",
                      f"a unique landmark name ({landmark.name!r} is already {first})")
        self.landmark_names[landmark.name] = path
        return landmark

    def landmark_shape(self, node: yaml.Node, path: str) -> Landmark:
        if _child(node, "box") is not None:
            nodes = self.mapping(node, path, ("name", "box", "height", "texture"))
            center, size, angle = self.box(nodes["box"], f"{path}.box")
            return Landmark(
                name=self.string(nodes["name"], f"{path}.name"), kind="box", bottom=0.0,
                top=self.number(nodes["height"], f"{path}.height", positive=True),
                texture=self.texture(nodes["texture"], f"{path}.texture"),
                center=center, size=size, angle=angle)
        nodes = self.mapping(node, path, ("name", "segment", "bottom", "top", "texture"))
        bottom = self.number(nodes["bottom"], f"{path}.bottom", minimum=0.0)
        top = self.number(nodes["top"], f"{path}.top")
        if top <= bottom:
            self.fail(nodes["top"], f"{path}.top",
                      f"top above bottom (top {top:g} m <= bottom {bottom:g} m)")
        return Landmark(
            name=self.string(nodes["name"], f"{path}.name"), kind="segment", bottom=bottom,
            top=top, texture=self.texture(nodes["texture"], f"{path}.texture"),
            segment=self.points(nodes["segment"], f"{path}.segment", 2, 2))

    def obstacle(self, node: yaml.Node, path: str) -> Obstacle:
        shapes = ("circle", "box")
        present = [key for key in shapes if _child(node, key) is not None]
        if len(present) != 1:
            self.fail(node, path, "exactly one of circle: {center, radius} or "
                                  "box: {center, size, angle}")
        nodes = self.mapping(node, path, (present[0],), ("velocity", "height", "shade"))
        extra: dict[str, Any] = {}
        if "velocity" in nodes:
            extra["velocity"] = self.point(nodes["velocity"], f"{path}.velocity")
        if "height" in nodes:
            extra["height"] = self.number(nodes["height"], f"{path}.height", positive=True)
        if "shade" in nodes:
            extra["shade"] = self.integer(nodes["shade"], f"{path}.shade", 0, 255)
        if present[0] == "circle":
            circle = self.circle(nodes["circle"], f"{path}.circle")
            return Obstacle(kind="circle", center=circle.center, radius=circle.radius, **extra)
        center, size, angle = self.box(nodes["box"], f"{path}.box")
        return Obstacle(kind="box", center=center, size=size, angle=angle, **extra)

    def path_spec(self, node: yaml.Node, path: str, name: str) -> PathSpec:
        nodes = self.mapping(node, path, ("route", "target"), ("field", "locations", "starts"))
        route = self.points(nodes["route"], f"{path}.route", 2)
        locations = None
        if "locations" in nodes:
            entries = self.sequence(nodes["locations"], f"{path}.locations",
                                    "[x, y, heading in degrees] poses")
            if not entries:
                self.fail(nodes["locations"], f"{path}.locations", "at least one location")
            locations = tuple(self.pose(item, f"{path}.locations[{i}]")
                              for i, item in enumerate(entries))
        field = None
        if "field" in nodes:
            field = self.field(nodes["field"], f"{path}.field")
        elif locations is None:
            field = DEFAULT_FIELD
        starts = self.circle(nodes["starts"], f"{path}.starts") if "starts" in nodes \
            else Circle(center=route[0].copy(), radius=DEFAULT_STARTS_RADIUS)
        return PathSpec(name=name, route=route, target=self.circle(nodes["target"],
                                                                   f"{path}.target"),
                        starts=starts, field=field, locations=locations)

    def field(self, node: yaml.Node, path: str) -> FieldSpec:
        nodes = self.mapping(node, path, (), ("spacing", "width", "lookahead"))
        return FieldSpec(
            spacing=self.number(nodes["spacing"], f"{path}.spacing", positive=True)
            if "spacing" in nodes else DEFAULT_FIELD.spacing,
            width=self.number(nodes["width"], f"{path}.width", minimum=0.0)
            if "width" in nodes else DEFAULT_FIELD.width,
            lookahead=self.number(nodes["lookahead"], f"{path}.lookahead", positive=True)
            if "lookahead" in nodes else DEFAULT_FIELD.lookahead,
        )
