"""The worlds and trees that ship with vtm-bt, found wherever the package is installed.

In a built wheel they are package data of ``vtm_bt.shipped`` (``vtm_bt/shipped/worlds/*.yaml``,
``vtm_bt/shipped/trees/*.yaml``: pyproject maps the checkout's top-level ``worlds/`` and
``trees/`` there). An editable install or a source checkout has no copies, so there the
top-level folders of the checkout are used.
"""

from __future__ import annotations

from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path

from vtm_bt.errors import InputError

_CHECKOUT = Path(__file__).resolve().parents[2]


def folder(kind: str) -> Traversable:
    """The folder of shipped ``kind`` files: "worlds" or "trees".

    Raises:
        ValueError: another kind.
    """
    if kind not in ("worlds", "trees"):
        raise ValueError(f"shipped files are 'worlds' or 'trees', not {kind!r}")
    packaged = resources.files(__name__) / kind
    return packaged if packaged.is_dir() else _CHECKOUT / kind


def names(kind: str) -> list[str]:
    """The names (file stems) of the shipped worlds or trees, sorted."""
    return sorted(Path(f.name).stem for f in folder(kind).iterdir()
                  if f.name.endswith((".yaml", ".xml")))


def path(kind: str, name: str) -> Path | None:
    """The file of the shipped world or tree ``name`` ("lounge", "nao_navigate"), or None.

    A wheel installed as a zip is not supported: the files must be on disk (pip unpacks
    wheels), since subtree includes and world textures are resolved relative to them.
    """
    for suffix in (".yaml", ".xml"):
        candidate = folder(kind) / f"{name}{suffix}"
        if candidate.is_file():
            return Path(str(candidate))
    return None


def resolve(kind: str, name_or_path: str | Path, option: str) -> Path:
    """A file given on the command line: an existing file, else a shipped one by name.

    Args:
        kind: "worlds" or "trees".
        name_or_path: a path, or a shipped name such as "lounge" or "nao_navigate".
        option: the argument it came from, for the error.

    Raises:
        InputError: neither an existing file nor a shipped name (listing the names).
    """
    candidate = Path(name_or_path)
    if candidate.is_file():
        return candidate
    shipped = path(kind, str(name_or_path))
    if shipped is not None:
        return shipped
    raise InputError(option, None, f"a {kind[:-1]} file or the name of a shipped one "
                     f"({', '.join(names(kind))}), not {str(name_or_path)!r}")
