"""What the runs of an experiment share, carried to the workers as data.

A worker needs only the installed package. The world travels in every job (a ``WorldSpec``, a
few kilobytes); the files the runs read - the taught map, the tree file with the subtree files
it includes, the world's image textures - travel as one :class:`Payload` of bytes, sent to each
worker once (``parallel.run_jobs``: scattered on a Dask cluster, the initializer argument of a
local process pool). A worker writes them under a temporary folder of its own, each at its
client path below that folder (so a tree's relative subtree paths still hold), and loads and
indexes the map once per payload (:func:`unpack`).
"""

from __future__ import annotations

import atexit
import functools
import hashlib
import shutil
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path

from vtm_bt.experiments.common import image_textures
from vtm_bt.localisation.indexed_map import IndexedMap
from vtm_bt.mapping.mapfile import load_map
from vtm_bt.trees.spec import SUBTREE, NodeSpec
from vtm_bt.trees.yaml_format import parse_yaml_text
from vtm_bt.world.spec import Texture, WorldSpec


@dataclass(frozen=True)
class Payload:
    """Files by their absolute client paths, with their bytes; compared and hashed by ``key``
    (a digest of the paths and the bytes), which names it in the workers' cache.

    Attributes:
        key: the digest.
        map_file: the client path of the taught map among ``files``.
        tree: the client path of the tree file among ``files`` (None: the runs use no tree).
        files: (client path, bytes) of every file.
    """

    key: str
    map_file: str
    tree: str | None
    files: tuple[tuple[str, bytes], ...] = field(compare=False, repr=False)


def pack(map_file: str | Path, world: WorldSpec, tree: str | Path | None = None) -> Payload:
    """The payload of runs on ``world`` with the taught map ``map_file`` and, for tree runs,
    the tree file ``tree`` (and its subtrees)."""
    map_name = str(Path(map_file).resolve())
    trees = [str(p) for p in tree_files(Path(tree))] if tree is not None else []
    names = dict.fromkeys([map_name, *trees, *(str(p) for p in image_textures(world))])
    files = tuple((name, Path(name).read_bytes()) for name in names)
    digest = hashlib.sha256()
    for name, data in files:
        digest.update(name.encode() + b"\0" + hashlib.sha256(data).digest())
    return Payload(digest.hexdigest()[:16], map_name, trees[0] if trees else None, files)


def tree_files(tree: Path) -> list[Path]:
    """A tree file and the subtree files its YAML includes, recursively: resolved, each once,
    the tree first. A subtree file that does not exist is left out (loading the tree says so)."""
    found: list[Path] = []
    todo = [tree.resolve()]
    while todo:
        path = todo.pop(0)
        if path in found or not path.is_file():
            continue
        found.append(path)
        if path.suffix.lower() in (".yaml", ".yml"):  # XML names its subtrees inside the file
            spec = parse_yaml_text(path.read_text(encoding="utf-8"), str(path), path.stem)
            todo += [(path.parent / node.options["file"]).resolve()
                     for node in _nodes(spec.root) if node.kind == SUBTREE]
    return found


def _nodes(node: NodeSpec) -> Iterator[NodeSpec]:
    yield node
    for child in node.children:
        yield from _nodes(child)


@dataclass(frozen=True)
class Unpacked:
    """A payload on a worker: its files written below ``root``, its map indexed.

    Attributes:
        root: the worker's folder of copies.
        index: the taught map, indexed (``IndexedMap``).
        tree: the worker's copy of the tree file, or None.
    """

    root: Path
    index: IndexedMap
    tree: Path | None

    def local(self, name: str | Path) -> Path:
        """The worker's copy of the file at client path ``name``."""
        return _below(self.root, name)

    def world(self, world: WorldSpec) -> WorldSpec:
        """``world`` with its image textures read from the worker's copies."""

        def local(texture: Texture) -> Texture:
            if texture.kind != "image" or texture.path is None:
                return texture
            return replace(texture, path=self.local(texture.path))

        return replace(world, walls=tuple(replace(w, texture=local(w.texture))
                                          for w in world.walls),
                       landmarks=tuple(replace(lm, texture=local(lm.texture))
                                       for lm in world.landmarks))


def _below(root: Path, name: str | Path) -> Path:
    path = Path(name)
    return root / path.relative_to(path.anchor)


@functools.lru_cache(maxsize=2)
def unpack(payload: Payload) -> Unpacked:
    """The payload written out and its map indexed, once per worker process: a worker runs run
    after run on one payload, and indexing (the bag of words' k-means above all) takes seconds.
    The folder is removed when the process exits; the map's copy as soon as it is loaded."""
    root = Path(tempfile.mkdtemp(prefix="vtm-bt-payload-"))
    atexit.register(shutil.rmtree, root, ignore_errors=True)
    for name, data in payload.files:
        target = _below(root, name)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(data)
    map_copy = _below(root, payload.map_file)
    taught = load_map(map_copy)
    map_copy.unlink()
    return Unpacked(root, IndexedMap.from_map(taught),
                    _below(root, payload.tree) if payload.tree is not None else None)
