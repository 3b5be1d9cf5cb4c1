"""The map file: one versioned, atomically written, validated file holding a taught path.

Layout: a numpy ``.npz`` zip archive (written by ``numpy.savez``, read with
``allow_pickle=False``) of ten arrays:

- ``header``: the UTF-8 bytes of a JSON object (uint8, 1-D) - ``format`` ("vtm-bt-map"),
  ``version`` (5), ``world``, ``path``, ``embodiment``, ``features`` ({name, params}),
  ``min_matches``, ``cameras`` (the camera names, since version 5), ``models`` (per model:
  id, image_size [w, h] px, pose [x, y, deg], camera_yaw deg) and ``locations`` (per
  location: index, pose [x, y, deg], target, view deg (the heading it was taught facing; since
  version 2, version 1 maps were taught facing the pose's heading), ``views``, the images
  taught there: [{camera, yaw deg, pitch deg}] (since version 3), ``path`` and ``room`` (its
  path's name, the world room it lies in or null; since version 4), and before version 5 its
  detections as objects), and ``places`` (per named place: name, center [x, y], radius,
  locations [indices]; since version 4; older maps have one place, the path's, around its
  target locations).
- ``keypoints``: (N, 2) float32, the keypoints of all models one after the other (px).
- ``descriptors``: (N, D) float32 or uint8, in the same order.
- ``offsets``: (M + 1,) int64; model i owns rows ``offsets[i]:offsets[i + 1]``.
- ``view_keypoints``, ``view_descriptors``, ``view_offsets``: the same for the views of all
  locations, in the order the header lists them (since version 3; older maps load with no
  views, and the baselines that need them say so).
- ``detection_offsets`` (L + 1,) int64, ``detection_ints`` (S, 4) int64 (``DETECTION_INTS``)
  and ``detection_values`` (S, 12) float64 (``DETECTION_VALUES``: body angles in degrees,
  centroid/box in px, covariances in px^2, time in s): every location's detections, location
  after location (since version 5: 2-3x faster to read than the JSON before).

Loading refuses, before reading any data, archive members that inflate more than 50:1 (numpy
stores its arrays uncompressed; only a crafted archive does that) and members whose array
header does not account for exactly their declared size.

Saving writes a temporary file beside the target (``.NAME.PID.HEX.tmp``), fsyncs it and renames
it over the target, so a crash leaves either the old map or the new one; the next save of the
same file removes the temporary files of saves whose process is gone. Loading checks everything
it relies on and reports a bad file as one InputError (file, place, what was expected).
"""

from __future__ import annotations

import contextlib
import glob
import json
import math
import os
import secrets
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from vtm_bt.errors import InputError, VtmError
from vtm_bt.geometry import Pose
from vtm_bt.mapping.model import Location, Place, TaughtMap, target_place
from vtm_bt.vision.detection import Detection
from vtm_bt.vision.features import make_backend
from vtm_bt.vision.model import FeatureConfig, ObjectModel, ViewFeatures

MAP_FORMAT = "vtm-bt-map"
MAP_VERSION = 5
VIEWS_SINCE = 3
GRAPH_SINCE = 4
DETECTION_ARRAYS_SINCE = 5

_ZIP_MAGIC = b"PK\x03\x04"
_ARRAYS = ("keypoints", "descriptors", "offsets")
_VIEW_ARRAYS = ("view_keypoints", "view_descriptors", "view_offsets")
_DETECTION_ARRAYS = ("detection_offsets", "detection_ints", "detection_values")
DETECTION_INTS = ("model", "matches", "views", "camera")
"""Columns of ``detection_ints`` (``camera``: an index into the header's ``cameras``)."""
DETECTION_VALUES = ("centroid_x", "centroid_y", "body_x", "body_y", "cov_x", "cov_y", "cov_xy",
                    "box_x0", "box_y0", "box_x1", "box_y1", "time")
"""Columns of ``detection_values``: px, px, degrees, degrees, px^2 x 3, px x 4, seconds."""
_ENTRIES = ("header", *_ARRAYS, *_VIEW_ARRAYS, *_DETECTION_ARRAYS)
_MAPPED = ("view_keypoints", "view_descriptors")
"""Members memory-mapped, not read, at load: the taught views, which only the baselines read
(59 MB of the Nao's 185 MB building map)."""
_DESCRIPTOR_DTYPES = (np.dtype(np.float32), np.dtype(np.uint8))
#: A member may inflate at most this much: numpy.savez stores its arrays (1:1), so only a
#: crafted archive (a zip bomb) comes near it. Members below _SMALL bytes are not checked.
MAX_INFLATION = 50
_SMALL = 1 << 20


# ----------------------------------------------------------------------------- saving

def _pose_out(pose: Pose) -> list[float]:
    return [pose.x, pose.y, math.degrees(pose.theta)]


def _detections_out(taught: TaughtMap) -> tuple[list[str], dict[str, np.ndarray]]:
    """The cameras named and the three detection arrays of every location, in order."""
    rows = [d for loc in taught.locations for d in loc.detections.values()]
    cameras = sorted({d.camera for d in rows})
    camera = {name: i for i, name in enumerate(cameras)}
    ints = np.array([[d.model, d.matches, d.views, camera[d.camera]] for d in rows],
                    np.int64).reshape(-1, len(DETECTION_INTS))
    values = np.array([[*d.centroid, math.degrees(d.body_x), math.degrees(d.body_y),
                        d.cov_x, d.cov_y, d.cov_xy, *d.box, d.time] for d in rows],
                      np.float64).reshape(-1, len(DETECTION_VALUES))
    if not np.all(np.isfinite(values)):
        raise ValueError("detections must hold finite numbers")
    counts = [len(loc.detections) for loc in taught.locations]
    offsets = np.concatenate([[0], np.cumsum(counts, dtype=np.int64)]).astype(np.int64)
    return cameras, {"detection_offsets": offsets, "detection_ints": ints,
                     "detection_values": values}


def _header_out(taught: TaughtMap, cameras: list[str]) -> dict[str, Any]:
    for loc in taught.locations:
        for key, d in loc.detections.items():
            if key != d.model:
                raise ValueError(f"location {loc.index} files model {d.model}'s detection "
                                 f"under key {key}")
    return {
        "format": MAP_FORMAT, "version": MAP_VERSION,
        "world": taught.world, "path": taught.path, "embodiment": taught.embodiment,
        "features": {"name": taught.features.name, "params": dict(taught.features.params)},
        "min_matches": taught.min_matches, "cameras": cameras,
        "models": [{"id": m.id, "image_size": list(m.image_size), "pose": _pose_out(m.pose),
                    "camera_yaw": math.degrees(m.camera_yaw)} for m in taught.models],
        "locations": [{"index": loc.index, "pose": _pose_out(loc.pose), "target": loc.is_target,
                       "view": math.degrees(loc.view_heading),
                       "path": loc.path or taught.path, "room": loc.room,
                       "views": [{"camera": v.camera, "yaw": math.degrees(v.yaw),
                                  "pitch": math.degrees(v.pitch)} for v in loc.views]}
                      for loc in taught.locations],
        "places": [{"name": p.name, "center": list(p.center), "radius": p.radius,
                    "locations": list(p.locations)} for p in taught.places.values()],
    }


def _arrays_out(rows: list[tuple[str, np.ndarray, np.ndarray]],
                prefix: str = "") -> dict[str, np.ndarray]:
    """keypoints / descriptors / offsets arrays of (owner, keypoints, descriptors) rows."""
    layouts = {(np.asarray(d).dtype, np.shape(d)[1:]) for _, _, d in rows}
    if len(layouts) > 1:
        raise ValueError(f"all {prefix or 'model'}s need descriptors of one dtype and width, "
                         f"found {layouts}")
    dtype, tail = layouts.pop() if layouts else (np.dtype(np.float32), (0,))
    if dtype not in _DESCRIPTOR_DTYPES or len(tail) != 1:
        raise ValueError(f"descriptors must be (N, D) float32 or uint8, found {dtype} {tail}")
    for owner, k, d in rows:
        if len(k) != len(d):
            raise ValueError(f"{owner}: {len(k)} keypoints but {len(d)} descriptors")
    sizes = [len(k) for _, k, _ in rows]
    return {
        f"{prefix}keypoints": np.concatenate([np.asarray(k, np.float32).reshape(-1, 2)
                                              for _, k, _ in rows]
                                             or [np.zeros((0, 2), np.float32)]),
        f"{prefix}descriptors": np.concatenate([d for _, _, d in rows]
                                               or [np.zeros((0, tail[0]), dtype)]),
        f"{prefix}offsets": np.concatenate([[0], np.cumsum(sizes, dtype=np.int64)]
                                           ).astype(np.int64),
    }


def _fsync_folder(folder: Path) -> None:
    if not hasattr(os, "O_DIRECTORY"):
        return
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _remove_stale_temporaries(path: Path) -> None:
    """Delete the temporary files of earlier saves of ``path`` whose process is gone (killed
    while writing); those of a save still running are left alone."""
    for stale in path.parent.glob(f".{glob.escape(path.name)}.*.tmp"):
        pid = stale.name[len(path.name) + 2:].split(".")[0]
        if pid.isdigit() and not _alive(int(pid)):
            with contextlib.suppress(OSError):
                stale.unlink()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # it exists, but belongs to someone else
        return True
    return True


def save_map(taught: TaughtMap, path: str | Path) -> None:
    """Write a taught map atomically (temporary file in the same folder, fsync, rename).

    Args:
        taught: the map.
        path: the map file to create or replace (suggested suffix ``.vtm``).

    Raises:
        ValueError: inconsistent models (descriptor dtypes or widths, row counts) or
            detections that are not finite.
        OSError: the folder is not writable; the old map, if any, is left as it was.
    """
    path = Path(path)
    cameras, arrays = _detections_out(taught)
    header = json.dumps(_header_out(taught, cameras), separators=(",", ":"),
                        allow_nan=False).encode("utf-8")
    arrays |= _arrays_out([(f"model {m.id}", m.keypoints, m.descriptors) for m in taught.models])
    arrays.update(_arrays_out([(f"location {loc.index} view {j}", v.keypoints, v.descriptors)
                               for loc in taught.locations for j, v in enumerate(loc.views)],
                              "view_"))
    _remove_stale_temporaries(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    try:
        with open(tmp, "xb") as f:
            np.savez(f, header=np.frombuffer(header, dtype=np.uint8), **arrays)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    _fsync_folder(path.parent)


# ----------------------------------------------------------------------------- loading

def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v: Any) -> bool:
    """A finite JSON number (not a boolean, not NaN or infinity, not an integer beyond any
    float)."""
    try:
        return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
    except OverflowError:
        return False


_KINDS: dict[str, Callable[[Any], bool]] = {
    "a string": lambda v: isinstance(v, str),
    "an integer": _is_int,
    "a finite number": _is_number,
    "true or false": lambda v: isinstance(v, bool),
    "a list": lambda v: isinstance(v, list),
    "an object": lambda v: isinstance(v, dict),
}


class _Header:
    """Typed access to the header's JSON with errors that name the key path."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, where: str, expected: str) -> InputError:
        return InputError(self.source, where, expected)

    def get(self, obj: dict[str, Any], key: str, kind: str, where: str = "") -> Any:
        place = f"{where}.{key}" if where else key
        if key not in obj:
            raise self.fail(place, f"{kind}; the key is missing")
        value = obj[key]
        if not _KINDS[kind](value):
            raise self.fail(place, f"{kind}, found {value!r:.60}")
        return value

    def numbers(self, obj: dict[str, Any], key: str, count: int, where: str) -> list[float]:
        values = self.get(obj, key, "a list", where)
        if len(values) != count or not all(_is_number(v) for v in values):
            raise self.fail(f"{where}.{key}",
                            f"a list of {count} finite numbers, found {values!r:.60}")
        return [float(v) for v in values]

    def items(self, obj: dict[str, Any], key: str, where: str = "") -> list[dict[str, Any]]:
        values = self.get(obj, key, "a list", where)
        place = f"{where}.{key}" if where else key
        for i, v in enumerate(values):
            if not isinstance(v, dict):
                raise self.fail(f"{place}[{i}]", f"an object, found {v!r:.60}")
        return values

    def pose(self, obj: dict[str, Any], where: str) -> Pose:
        return Pose.from_degrees(*self.numbers(obj, "pose", 3, where))


def _read_archive(source: str, path: Path) -> dict[str, np.ndarray]:
    try:
        with open(path, "rb") as f:
            magic = f.read(len(_ZIP_MAGIC))
    except FileNotFoundError:
        raise InputError(source, None, "a vtm-bt map file; there is no such file") from None
    except OSError as e:
        raise InputError(source, None, f"a readable vtm-bt map file ({e.strerror})") from None
    if magic != _ZIP_MAGIC:
        raise InputError(source, None, "a vtm-bt map file (an .npz zip archive); "
                                       "this file is something else")
    try:
        stored = _check_members(source, path)
        with np.load(path, allow_pickle=False) as npz:
            return {name: (_mapped(path, *stored[name]) if name in stored else npz[name])
                    for name in _ENTRIES if name in npz.files}
    except (zipfile.BadZipFile, ValueError, OSError, EOFError) as e:
        raise InputError(source, None, f"a complete vtm-bt map file; it is truncated or "
                                       f"damaged ({e})") from None
    except MemoryError:
        raise InputError(source, None, "a map file that fits in memory; this one does not"
                         ) from None


_Layout = tuple[int, tuple[int, ...], bool, np.dtype]
"""Where a stored member's array data starts in the file (bytes), its shape, whether it is
in Fortran order, its dtype."""


def _check_members(source: str, path: Path) -> dict[str, _Layout]:
    """Refuse, before any data is read, members that inflate more than MAX_INFLATION times
    or whose array header (shape and dtype) does not account for exactly their size.

    Returns:
        The layout of the ``_MAPPED`` members stored uncompressed and not empty (numpy.savez
        stores every member so), to be memory-mapped rather than read.
    """
    stored = {}
    with zipfile.ZipFile(path) as archive:
        members = {info.filename.removesuffix(".npy"): info for info in archive.infolist()}
        if "header" not in members:
            raise InputError(source, "header", "a 'header' entry; this zip archive is not a "
                                               "vtm-bt map")
        for name in _ENTRIES:
            info = members.get(name)
            if info is None:
                continue
            if info.file_size > max(_SMALL, MAX_INFLATION * info.compress_size):
                raise InputError(source, name, f"an array that inflates at most "
                                 f"{MAX_INFLATION}:1; it declares {info.file_size} bytes "
                                 f"from {info.compress_size}")
            with archive.open(info) as member:
                major, _ = np.lib.format.read_magic(member)
                read = (np.lib.format.read_array_header_1_0 if major == 1
                        else np.lib.format.read_array_header_2_0)
                shape, fortran, dtype = read(member)
                size = member.tell() + math.prod(shape) * dtype.itemsize
            if size != info.file_size:
                raise InputError(source, name, f"an array of {info.file_size} bytes as its "
                                 f"zip entry declares; its header says {dtype} {shape}")
            if (name in _MAPPED and info.compress_type == zipfile.ZIP_STORED
                    and math.prod(shape) and not dtype.hasobject):
                data = _member_data(path, info) + size - math.prod(shape) * dtype.itemsize
                stored[name] = (data, shape, fortran, dtype)
    return stored


def _member_data(path: Path, info: zipfile.ZipInfo) -> int:
    """Where the bytes of a zip member begin in the file: after its local file header (30
    bytes, then the file name and the extra field, whose lengths it gives)."""
    with open(path, "rb") as f:
        f.seek(info.header_offset)
        local = f.read(30)
    if len(local) < 30 or local[:4] != _ZIP_MAGIC:
        raise zipfile.BadZipFile(f"no local file header for {info.filename!r}")
    names, extra = np.frombuffer(local[26:30], "<u2")
    return info.header_offset + 30 + int(names) + int(extra)


def _mapped(path: Path, data: int, shape: tuple[int, ...], fortran: bool,
            dtype: np.dtype) -> np.ndarray:
    """A stored member's array as a read-only memory map of the map file: its pages are read
    only when used. Saving replaces a map file by renaming a new one over it, so the mapped
    file stays as it was."""
    return np.memmap(path, dtype, "r", offset=data, shape=shape,
                     order="F" if fortran else "C")


def _decode_header(source: str, raw: np.ndarray) -> dict[str, Any]:
    if raw.dtype != np.uint8 or raw.ndim != 1:
        raise InputError(source, "header", "the header as 1-D uint8 JSON bytes")
    try:
        header = json.loads(raw.tobytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise InputError(source, "header", f"a JSON object ({e})") from None
    except RecursionError:
        raise InputError(source, "header", "a JSON object nested a few levels deep; this one "
                                           "nests too deeply to read") from None
    if not isinstance(header, dict) or header.get("format") != MAP_FORMAT:
        found = header.get("format") if isinstance(header, dict) else type(header).__name__
        raise InputError(source, "header.format", f"format {MAP_FORMAT!r}, found {found!r:.60}")
    version = header.get("version")
    if not _is_int(version) or version < 1:
        raise InputError(source, "header.version", f"a version number >= 1, found {version!r}")
    if version > MAP_VERSION:
        raise InputError(source, "header.version",
                         f"map version {MAP_VERSION} or older; this map is version {version}, "
                         "written by a newer vtm-bt (upgrade vtm-bt or teach the path again)")
    return header


def _check_arrays(source: str, arrays: dict[str, np.ndarray], owners: int, prefix: str = "",
                  owner: str = "models") -> None:
    names = [f"{prefix}{n}" for n in _ARRAYS]
    for name in names:
        if name not in arrays:
            raise InputError(source, name, f"a {name!r} array; it is missing")
    kp, desc, off = (arrays[n] for n in names)
    if kp.dtype != np.float32 or kp.ndim != 2 or kp.shape[1] != 2:
        raise InputError(source, names[0],
                         f"an (N, 2) float32 array, found {kp.dtype} {kp.shape}")
    if desc.dtype not in _DESCRIPTOR_DTYPES or desc.ndim != 2 or len(desc) != len(kp):
        raise InputError(source, names[1], f"an ({len(kp)}, D) float32 or uint8 array, "
                                           f"found {desc.dtype} {desc.shape}")
    if off.dtype.kind not in "iu" or off.shape != (owners + 1,):
        raise InputError(source, names[2], f"{owners + 1} integers (one more than the "
                                           f"{owner}), found {off.dtype} {off.shape}")
    if off[0] != 0 or off[-1] != len(kp) or np.any(np.diff(off) < 0):
        raise InputError(source, names[2], f"non-decreasing offsets from 0 to {len(kp)}")


def _models_in(h: _Header, entries: list[dict[str, Any]],
               arrays: dict[str, np.ndarray]) -> tuple[ObjectModel, ...]:
    off = arrays["offsets"]
    models = []
    for i, entry in enumerate(entries):
        where = f"models[{i}]"
        if h.get(entry, "id", "an integer", where) != i:
            raise h.fail(f"{where}.id", f"{i} (models are numbered in order)")
        width, height = h.numbers(entry, "image_size", 2, where)
        if not (width >= 1 and height >= 1):
            raise h.fail(f"{where}.image_size", f"a width and a height of at least 1 px, "
                                               f"found [{width:g}, {height:g}]")
        a, b = int(off[i]), int(off[i + 1])
        models.append(ObjectModel(
            id=i, keypoints=arrays["keypoints"][a:b], descriptors=arrays["descriptors"][a:b],
            image_size=(int(width), int(height)), pose=h.pose(entry, where),
            camera_yaw=math.radians(h.get(entry, "camera_yaw", "a finite number", where))))
    return tuple(models)


def _detection_in(h: _Header, entry: dict[str, Any], where: str, models: int) -> Detection:
    model = h.get(entry, "model", "an integer", where)
    if not 0 <= model < models:
        raise h.fail(f"{where}.model", f"a model id in 0..{models - 1}, found {model}")
    cx, cy = h.numbers(entry, "centroid", 2, where)
    x0, y0, x1, y1 = h.numbers(entry, "box", 4, where)
    return Detection(
        model=model, matches=h.get(entry, "matches", "an integer", where), centroid=(cx, cy),
        body_x=math.radians(h.get(entry, "body_x", "a finite number", where)),
        body_y=math.radians(h.get(entry, "body_y", "a finite number", where)),
        cov_x=float(h.get(entry, "cov_x", "a finite number", where)),
        cov_y=float(h.get(entry, "cov_y", "a finite number", where)),
        cov_xy=float(h.get(entry, "cov_xy", "a finite number", where)),
        box=(x0, y0, x1, y1), views=h.get(entry, "views", "an integer", where),
        time=float(h.get(entry, "time", "a finite number", where)),
        camera=h.get(entry, "camera", "a string", where))


_NUMBER = {int, float}


def _detections_fast(entries: list[dict[str, Any]], models: int) -> list[Detection] | None:
    """The detections of one location when every one of them is well formed (what
    ``_detection_in`` checks, in one pass: a building's map holds 80,000 of them); None at the
    first doubt, and ``_detection_in`` then finds and names the fault."""
    out = []
    finite = math.isfinite
    try:
        for d in entries:
            model, matches, views = d["model"], d["matches"], d["views"]
            centroid, box, camera = d["centroid"], d["box"], d["camera"]
            numbers = (d["body_x"], d["body_y"], d["cov_x"], d["cov_y"], d["cov_xy"], d["time"])
            if not (type(model) is int and 0 <= model < models and type(matches) is int
                    and type(views) is int and type(camera) is str
                    and type(centroid) is list and len(centroid) == 2
                    and type(box) is list and len(box) == 4):
                return None
            values = (*numbers, *centroid, *box)
            if not (set(map(type, values)) <= _NUMBER and all(map(finite, values))):
                return None
            bx, by, cx, cy, cxy, seen = numbers
            out.append(Detection(model=model, matches=matches,
                                 centroid=(float(centroid[0]), float(centroid[1])),
                                 body_x=math.radians(bx), body_y=math.radians(by),
                                 cov_x=float(cx), cov_y=float(cy), cov_xy=float(cxy),
                                 box=tuple(float(v) for v in box), views=views,
                                 time=float(seen), camera=camera))
    except (KeyError, TypeError, OverflowError):
        return None
    return out


def _json_detections(h: _Header, entry: dict[str, Any], where: str, models: int
                     ) -> dict[int, Detection]:
    """The detections of one location as maps before version 5 list them in the header."""
    detections: dict[int, Detection] = {}
    entries = h.items(entry, "detections", where)
    fast = _detections_fast(entries, models)
    for j, d in enumerate(entries):
        detection = fast[j] if fast is not None else \
            _detection_in(h, d, f"{where}.detections[{j}]", models)
        if detection.model in detections:
            raise h.fail(f"{where}.detections[{j}].model",
                         f"one detection per model, model {detection.model} comes twice")
        detections[detection.model] = detection
    return detections


def _detection_table(h: _Header, header: dict[str, Any], arrays: dict[str, np.ndarray],
                     locations: int, models: int) -> list[dict[int, Detection]]:
    """The detections of every location from the three detection arrays (version 5), checked
    as a whole; a fault is named by its location and detection, and its array row."""
    cameras = h.get(header, "cameras", "a list")
    if not all(isinstance(c, str) for c in cameras):
        raise h.fail("cameras", f"a list of camera names, found {cameras!r:.60}")
    for name in _DETECTION_ARRAYS:
        if name not in arrays:
            raise h.fail(name, f"a {name!r} array; it is missing")
    off, ints, values = (arrays[n] for n in _DETECTION_ARRAYS)
    if off.dtype.kind not in "iu" or off.shape != (locations + 1,):
        raise h.fail("detection_offsets", f"{locations + 1} integers (one more than the "
                                          f"locations), found {off.dtype} {off.shape}")
    if ints.dtype.kind not in "iu" or ints.ndim != 2 or ints.shape[1] != len(DETECTION_INTS):
        raise h.fail("detection_ints", f"an (S, {len(DETECTION_INTS)}) integer array "
                                       f"({', '.join(DETECTION_INTS)}), found {ints.dtype} "
                                       f"{ints.shape}")
    rows = len(ints)
    if values.dtype != np.float64 or values.shape != (rows, len(DETECTION_VALUES)):
        raise h.fail("detection_values", f"a ({rows}, {len(DETECTION_VALUES)}) float64 array, "
                                         f"found {values.dtype} {values.shape}")
    if off[0] != 0 or off[-1] != rows or np.any(np.diff(off) < 0):
        raise h.fail("detection_offsets", f"non-decreasing offsets from 0 to {rows}")
    owner = np.repeat(np.arange(locations), np.diff(off))

    def fault(row: int, column: str, expected: str) -> InputError:
        loc = int(owner[row])
        return h.fail(f"locations[{loc}].detections[{row - int(off[loc])}].{column}",
                      f"{expected} (row {row} of the detection arrays)")

    for bad, column, expected, found in (
            (~np.isfinite(values).all(axis=1), "values", "finite numbers", values),
            ((ints[:, 0] < 0) | (ints[:, 0] >= models), "model",
             f"a model id in 0..{models - 1}", ints[:, 0]),
            (ints[:, 1] < 0, "matches", "a count of at least 0", ints[:, 1]),
            (ints[:, 2] < 0, "views", "a count of at least 0", ints[:, 2]),
            ((ints[:, 3] < 0) | (ints[:, 3] >= len(cameras)), "camera",
             f"an index into the header's {len(cameras)} cameras", ints[:, 3])):
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise fault(row, column, f"{expected}, found {found[row].tolist()}")
    keys = owner * models + ints[:, 0]
    order = np.argsort(keys, kind="stable")
    twice = np.flatnonzero(np.diff(keys[order]) == 0)
    if len(twice):
        row = int(order[twice[0] + 1])
        raise fault(row, "model", f"one detection per model, model {ints[row, 0]} comes twice")
    ints_rows = ints.tolist()
    value_rows = values.tolist()
    radians = math.radians  # as maps before version 5 convert: the same floats
    table = []
    for loc in range(locations):
        here = {}
        for r in range(int(off[loc]), int(off[loc + 1])):
            model, matches, views, camera = ints_rows[r]
            cx, cy, bx, by, vx, vy, vxy, x0, y0, x1, y1, seen = value_rows[r]
            here[model] = Detection(model=model, matches=matches, centroid=(cx, cy),
                                    body_x=radians(bx), body_y=radians(by), cov_x=vx,
                                    cov_y=vy, cov_xy=vxy, box=(x0, y0, x1, y1), views=views,
                                    time=seen, camera=cameras[camera])
        table.append(here)
    return table


def _views_in(h: _Header, entry: dict[str, Any], where: str, arrays: dict[str, np.ndarray],
              first: int) -> tuple[ViewFeatures, ...]:
    """The views of one location; ``first`` is the number of views listed before it."""
    views = []
    off = arrays["view_offsets"]
    for j, v in enumerate(h.items(entry, "views", where)):
        place, row = f"{where}.views[{j}]", first + j
        a, b = int(off[row]), int(off[row + 1])
        views.append(ViewFeatures(
            camera=h.get(v, "camera", "a string", place),
            yaw=math.radians(h.get(v, "yaw", "a finite number", place)),
            pitch=math.radians(h.get(v, "pitch", "a finite number", place)),
            keypoints=arrays["view_keypoints"][a:b],
            descriptors=arrays["view_descriptors"][a:b]))
    return tuple(views)


def _locations_in(h: _Header, header: dict[str, Any], models: int,
                  arrays: dict[str, np.ndarray]) -> tuple[Location, ...]:
    with_views = header["version"] >= VIEWS_SINCE
    entries = h.items(header, "locations")
    if with_views:
        counts = [len(h.items(e, "views", f"locations[{i}]")) for i, e in enumerate(entries)]
        _check_arrays(h.source, arrays, sum(counts), "view_", "views of all locations")
        model_desc, view_desc = arrays["descriptors"], arrays["view_descriptors"]
        if len(view_desc) and (view_desc.dtype, view_desc.shape[1]) != (model_desc.dtype,
                                                                        model_desc.shape[1]):
            raise h.fail("view_descriptors", f"descriptors like the models' ({model_desc.dtype}"
                                             f", {model_desc.shape[1]} wide), found "
                                             f"{view_desc.dtype} {view_desc.shape}")
    table = (_detection_table(h, header, arrays, len(entries), models)
             if header["version"] >= DETECTION_ARRAYS_SINCE else None)
    locations, first = [], 0
    for i, entry in enumerate(entries):
        where = f"locations[{i}]"
        if h.get(entry, "index", "an integer", where) != i:
            raise h.fail(f"{where}.index", f"{i} (locations are numbered in order)")
        detections = (table[i] if table is not None
                      else _json_detections(h, entry, where, models))
        view = (math.radians(h.get(entry, "view", "a finite number", where)) if "view" in entry
                else None)
        views = _views_in(h, entry, where, arrays, first) if with_views else ()
        first += len(views)
        path, room = h.get(header, "path", "a string"), None
        if header["version"] >= GRAPH_SINCE:
            path = h.get(entry, "path", "a string", where)
            room = entry.get("room")
            if room is not None and not isinstance(room, str):
                raise h.fail(f"{where}.room", f"a string or null, found {room!r:.60}")
        locations.append(Location(index=i, pose=h.pose(entry, where),
                                  is_target=h.get(entry, "target", "true or false", where),
                                  detections=detections, view=view, views=views, path=path,
                                  room=room))
    return tuple(locations)


def _places_in(h: _Header, header: dict[str, Any], locations: tuple[Location, ...]
               ) -> dict[str, Place]:
    if header["version"] < GRAPH_SINCE:
        place = target_place(header["path"], locations)
        return {place.name: place} if place is not None else {}
    places: dict[str, Place] = {}
    for i, entry in enumerate(h.items(header, "places")):
        where = f"places[{i}]"
        name = h.get(entry, "name", "a string", where)
        if name in places:
            raise h.fail(f"{where}.name", f"a place name used once, {name!r} comes twice")
        x, y = h.numbers(entry, "center", 2, where)
        radius = h.get(entry, "radius", "a finite number", where)
        members = h.get(entry, "locations", "a list", where)
        if not all(_is_int(m) and 0 <= m < len(locations) for m in members):
            raise h.fail(f"{where}.locations", f"location indices in 0..{len(locations) - 1}, "
                                               f"found {members!r:.60}")
        places[name] = Place(name, (float(x), float(y)), float(radius), tuple(members))
    return places


def load_map(path: str | Path) -> TaughtMap:
    """Read and validate a map file.

    Args:
        path: the map file.

    Returns:
        The taught map; each model's keypoints and descriptors are views into one array.

    Raises:
        InputError: the file is missing, truncated, not a map, of a newer version, or
            inconsistent; the message names the file, the place and what was expected.
    """
    source = str(path)
    arrays = _read_archive(source, Path(path))
    header = _decode_header(source, arrays["header"])
    h = _Header(source)
    features = h.get(header, "features", "an object")
    params = h.get(features, "params", "an object", "features")
    for key, value in params.items():
        if not isinstance(value, bool | int | float | str):
            raise h.fail(f"features.params.{key}", f"a number, string or boolean, "
                                                   f"found {value!r:.60}")
    name = h.get(features, "name", "a string", "features")
    try:
        make_backend(name, **params)
    except VtmError as error:  # a backend vtm-bt (or this OpenCV) could not build
        raise h.fail("features", f"feature parameters a backend accepts ({error})") from None
    entries = h.items(header, "models")
    _check_arrays(source, arrays, len(entries))
    models = _models_in(h, entries, arrays)
    locations = _locations_in(h, header, len(models), arrays)
    return TaughtMap(
        world=h.get(header, "world", "a string"), path=h.get(header, "path", "a string"),
        embodiment=h.get(header, "embodiment", "a string"),
        features=FeatureConfig(name, dict(params)),
        models=models, locations=locations,
        min_matches=h.get(header, "min_matches", "an integer"),
        places=_places_in(h, header, locations))


# ----------------------------------------------------------------------------- summary

def map_summary(taught: TaughtMap) -> dict[str, Any]:
    """What a map holds, as plain JSON-ready values (for ``vtm-bt map info``)."""
    counts = [len(loc.detections) for loc in taught.locations]
    return {
        "world": taught.world, "path": taught.path, "embodiment": taught.embodiment,
        "features": {"name": taught.features.name, "params": dict(taught.features.params)},
        "min_matches": taught.min_matches,
        "models": len(taught.models),
        "keypoints": int(sum(len(m.keypoints) for m in taught.models)),
        "locations": len(taught.locations),
        "views": int(sum(len(loc.views) for loc in taught.locations)),
        "targets": len(taught.targets),
        "places": len(taught.places),
        "detections_per_location": {
            "min": min(counts, default=0),
            "mean": float(np.mean(counts)) if counts else 0.0,
            "max": max(counts, default=0)},
    }
