"""What every experiment shares: shipped files, the taught-map cache and random start poses.

Maps are taught once per (world file, path, embodiment, features) and kept in a cache folder
(``~/.cache/vtm-bt`` unless told otherwise), named by a hash of the world file's bytes (and of
its image textures), the path, the embodiment, the features and the map file version; a cached
map that does not load is taught again.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np

from vtm_bt import shipped
from vtm_bt.errors import InputError
from vtm_bt.geometry import Pose, wrap_angle
from vtm_bt.jobs import teach_map
from vtm_bt.mapping.mapfile import MAP_VERSION, load_map
from vtm_bt.world.free_space import free_space
from vtm_bt.world.loader import load_world
from vtm_bt.world.spec import PathSpec, WorldSpec

DEFAULT_CACHE = Path.home() / ".cache" / "vtm-bt"
ALL_PATHS_KEY = "all-paths"
"""The path part of a cached map of every path of a world."""
START_JITTER = math.radians(20.0)
"""Random starts face the route's first direction within +-20 degrees."""


def resolve_world(world: str | Path) -> Path:
    """A world file, or the name of a shipped world ("lounge"; ``vtm_bt.shipped``).

    Raises:
        InputError: neither a file nor a shipped world.
    """
    return shipped.resolve("worlds", world, "--world")


def result_world(result: dict) -> Path:
    """The world file of a saved result: its "world" file, or, when that file is gone (a
    result made in another checkout), the shipped world of the same name.

    Raises:
        InputError: neither exists.
    """
    try:
        return resolve_world(result["world"])
    except InputError:
        return resolve_world(Path(result["world"]).stem)


def setting(result: dict) -> str:
    """World, path and robot of a result, for figure titles: "lounge (path kitchen), Nao"."""
    world = Path(result["world"]).stem
    path = f" (path {result['path']})" if result.get("path") not in (None, world) else ""
    if result.get("goals"):
        path = f" (every path, {result['goals']} goals)"
    return f"{world}{path}, {str(result.get('embodiment', 'nao')).capitalize()}"


def confidence(alpha: float) -> str:
    """The confidence of limits at ``alpha``, in words: "alpha = 0.01 (99 % confidence)"."""
    return f"alpha = {alpha:g} ({100.0 * (1.0 - alpha):g} % confidence)"


def count(n: int, noun: str) -> str:
    """ "1 run", "20 runs", "1 pass", "30 passes" """
    return f"{n} {noun}" if n == 1 else f"{n} {noun}{'es' if noun.endswith('s') else 's'}"


def default_tree(embodiment: str) -> Path:
    """The shipped navigation tree of an embodiment (<embodiment>_navigate)."""
    tree = shipped.path("trees", f"{embodiment}_navigate")
    if tree is None:
        raise InputError("--embodiment", None, f"an embodiment with a shipped tree, not "
                         f"{embodiment!r}")
    return tree


def map_key(world_file: Path, path: str, embodiment: str, features: str) -> str:
    """The cache key of a taught map: a hash of everything teaching depends on."""
    digest = hashlib.sha256()
    digest.update(world_file.read_bytes())
    for texture in image_textures(load_world(world_file)):
        digest.update(texture.read_bytes())
    digest.update(f"|{path}|{embodiment}|{features}|map v{MAP_VERSION}".encode())
    return digest.hexdigest()[:16]


def image_textures(world: WorldSpec) -> list[Path]:
    """The image files of a world's wall and landmark textures, each once, sorted by name."""
    textures = [w.texture for w in world.walls] + [lm.texture for lm in world.landmarks]
    return sorted({Path(t.path) for t in textures if t.kind == "image" and t.path is not None},
                  key=str)


def cached_map(world: str | Path, path: str | None, embodiment: str, features: str,
               cache: str | Path | None = None, quiet: bool = False,
               all_paths: bool = False) -> Path:
    """The map file of a taught path (or of all paths), teaching it first when the cache has
    no valid copy.

    Args:
        world: world file or shipped world name.
        path: the path's name (None: the world's only path, or all with ``all_paths``).
        embodiment: "nao" or "pioneer".
        features: feature backend name.
        cache: the cache folder (default ``~/.cache/vtm-bt``).
        quiet: no progress bar while teaching.

    Returns:
        The path of the map file in the cache.
    """
    world_file = resolve_world(world)
    spec = load_world(world_file)
    try:
        path_name = ALL_PATHS_KEY if all_paths else spec.path(path).name
    except KeyError as exc:
        raise InputError("--path", None, str(exc.args[0])) from None
    folder = Path(cache) if cache is not None else DEFAULT_CACHE
    folder.mkdir(parents=True, exist_ok=True)
    key = map_key(world_file, path_name, embodiment, features)
    target = folder / f"{spec.name}-{path_name}-{embodiment}-{features}-{key}.vtm"
    if target.is_file():
        try:
            load_map(target)
            return target
        except InputError:
            pass  # a stale or broken copy: teach again
    teach_map(world_file, None if all_paths else path_name, embodiment, features, target,
              quiet=quiet, all_paths=all_paths)
    return target


def route_heading(path: PathSpec) -> float:
    """Direction of the route's first segment, radians."""
    d = np.asarray(path.route[1], float) - np.asarray(path.route[0], float)
    return math.atan2(d[1], d[0])


def sample_starts(world: WorldSpec, path: PathSpec, count: int, seed: int, margin: float,
                  jitter: float = START_JITTER, tries: int = 10_000) -> list[Pose]:
    """Random start poses: uniform over the path's ``starts`` circle, facing the route's first
    direction within +-``jitter`` radians, each at least ``margin`` metres from anything solid.

    Raises:
        InputError: the starts circle has no free point (after ``tries`` draws).
    """
    rng = np.random.default_rng(seed)
    free = free_space(world, margin)
    heading = route_heading(path)
    centre, radius = np.asarray(path.starts.center, float), path.starts.radius
    poses: list[Pose] = []
    for _ in range(tries):
        if len(poses) == count:
            break
        r = radius * math.sqrt(rng.uniform())
        a = rng.uniform(0.0, 2.0 * math.pi)
        x, y = centre[0] + r * math.cos(a), centre[1] + r * math.sin(a)
        theta = wrap_angle(heading + rng.uniform(-jitter, jitter))
        if free(x, y):
            poses.append(Pose(float(x), float(y), theta))
    if len(poses) < count:
        raise InputError(world.source or world.name, f"paths.{path.name}.starts",
                         f"a starts circle with free space {margin:.2f} m from walls")
    return poses
