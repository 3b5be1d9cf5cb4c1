"""Texture images for the world's surfaces (``Texture`` specs of vtm_bt/world/spec.py).

A texture is a (h, w) uint8 grey image covering a surface ``width_m`` x ``height_m`` metres,
row 0 at the top of the surface and column 0 at its start (the first point of a segment or
polyline). Procedural textures are drawn with anti-aliased OpenCV primitives from a seeded
PCG64 stream, so a seed gives the same image on every run and every version (only uniform
doubles are drawn from the stream, whose sequence numpy keeps fixed).
"""

from __future__ import annotations

import math
import os
import sys
import tempfile

import cv2
import numpy as np

from vtm_bt.errors import InputError
from vtm_bt.world.spec import Texture

MIN_LONG_PX = 600  # long side of a procedural texture, pixels
MAX_LONG_PX = 1024
PX_PER_M = 800.0  # preferred resolution before clamping to the limits above
MIN_SHORT_PX = 32
SHAPE_AREA_PX = 3500.0  # one shape per this many pixels of texture
SUBPIXEL_BITS = 4  # fractional bits of cv2 drawing coordinates
_GLYPHS = "ABCDEFGHJKLMNPQRSTUVWXYZ0123456789#%&@"
_FONTS = (cv2.FONT_HERSHEY_SIMPLEX, cv2.FONT_HERSHEY_DUPLEX, cv2.FONT_HERSHEY_COMPLEX,
          cv2.FONT_HERSHEY_TRIPLEX)


def texture_image(texture: Texture, width_m: float, height_m: float) -> np.ndarray:
    """The grey image of ``texture`` on a surface ``width_m`` x ``height_m`` metres.

    Args:
        texture: the surface's texture spec.
        width_m: surface length along its base, metres (> 0).
        height_m: surface height, metres (> 0).

    Returns:
        (h, w) uint8. ``plain``: constant ``texture.shade``; ``procedural``: seeded image with
        600-1024 px on the long side and the surface's aspect ratio; ``image``: the file as read
        (grey, any size).

    Raises:
        InputError: an image texture whose path is missing or cannot be read, or an unknown kind.
    """
    if texture.kind == "image":
        return _read_image(texture)
    h, w = texture_size(width_m, height_m)
    if texture.kind == "plain":
        return np.full((h, w), int(np.clip(texture.shade, 0, 255)), dtype=np.uint8)
    if texture.kind == "procedural":
        return procedural_image(texture.seed, w, h)
    raise InputError("texture", None, f"kind plain, procedural or image, not {texture.kind!r}")


def texture_size(width_m: float, height_m: float) -> tuple[int, int]:
    """(h, w) in pixels of a generated texture for a width_m x height_m metre surface.

    About 800 px/m, with the long side clamped to 600-1024 px and the short side at least 32 px.
    """
    if not (width_m > 0.0 and height_m > 0.0):
        raise ValueError(f"surface size must be positive, got {width_m} x {height_m} m")
    long_m = max(width_m, height_m)
    long_px = int(np.clip(round(long_m * PX_PER_M), MIN_LONG_PX, MAX_LONG_PX))
    short_px = max(MIN_SHORT_PX, round(long_px * min(width_m, height_m) / long_m))
    return (short_px, long_px) if width_m >= height_m else (long_px, short_px)


def _read_image(texture: Texture) -> np.ndarray:
    """An image texture's file as grey uint8 (OpenCV's ``IMREAD_GRAYSCALE``).

    OpenCV and the codecs it wraps (libpng, libjpeg) print their own warnings straight to the
    process' stderr, around vtm-bt's one-line errors: while decoding, OpenCV's log is silenced
    and stderr captured, and a file that does not decode names the codec's message.
    """
    if texture.path is None:
        raise InputError("texture", None, "an image texture needs a path")
    level = cv2.utils.logging.getLogLevel()
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as captured:
        os.dup2(captured.fileno(), 2)
        cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_SILENT)
        try:
            image = cv2.imread(str(texture.path), cv2.IMREAD_GRAYSCALE)
        finally:
            cv2.utils.logging.setLogLevel(level)
            os.dup2(saved, 2)
            os.close(saved)
        captured.seek(0)
        said = " ".join(captured.read().decode("utf-8", "replace").split())
    if image is None:
        raise InputError(texture.path, None, "a readable PNG or JPEG image (cannot read it"
                         + (f": {said[:200]})" if said else ")"))
    return image


class _Stream:
    """Uniform draws from PCG64(seed), mapped to ranges by hand (stable across numpy)."""

    def __init__(self, seed: int) -> None:
        self._rng = np.random.Generator(np.random.PCG64(seed))

    def uniform(self, low: float, high: float) -> float:
        return low + (high - low) * float(self._rng.random())

    def index(self, n: int) -> int:
        return min(n - 1, int(self._rng.random() * n))

    def log_uniform(self, low: float, high: float) -> float:
        return math.exp(self.uniform(math.log(low), math.log(high)))


def procedural_image(seed: int, width: int, height: int) -> np.ndarray:
    """The seeded procedural texture of ``width`` x ``height`` pixels.

    Shapes of decreasing size (big ones first, so small ones stay visible) on a grey background
    with a soft gradient: blobs and corners at every scale. Circles, rings, star-like polygons,
    rotated rectangles, thick lines and glyphs, one per SHAPE_AREA_PX square pixels (at least
    12), with radii or half-lengths of 1.2-18 % of the short side. The same seed and size give
    the same image on every run (see the module docstring); ``texture_image`` draws its
    procedural textures with it.

    Args:
        seed: seeds every random choice (a non-negative integer).
        width: image width, pixels (> 0).
        height: image height, pixels (> 0).

    Returns:
        (height, width) uint8 image.

    Raises:
        ValueError: a size that is not positive.
    """
    w, h = int(width), int(height)
    if w <= 0 or h <= 0:
        raise ValueError(f"texture size must be positive, got {width} x {height} px")
    stream = _Stream(seed)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    angle = stream.uniform(0.0, 2.0 * math.pi)
    ramp = (xx * math.cos(angle) + yy * math.sin(angle)) / max(w, h)
    image = np.clip(stream.uniform(60, 190) + stream.uniform(-50, 50) * ramp, 0, 255)
    image = image.astype(np.uint8)
    short = min(w, h)
    count = max(12, round(w * h / SHAPE_AREA_PX))
    sizes = sorted((stream.log_uniform(0.012 * short, 0.18 * short) for _ in range(count)),
                   reverse=True)
    for size in sizes:
        _draw_shape(image, stream, size)
    return image


def _fixed(points: np.ndarray) -> np.ndarray:
    return np.round(points * (1 << SUBPIXEL_BITS)).astype(np.int32)


def _draw_shape(image: np.ndarray, stream: _Stream, size: float) -> None:
    h, w = image.shape
    cx, cy = stream.uniform(-0.05 * w, 1.05 * w), stream.uniform(-0.05 * h, 1.05 * h)
    grey = round(stream.uniform(0, 255))
    kind = stream.index(5)
    aa, shift = cv2.LINE_AA, SUBPIXEL_BITS
    if kind == 0:  # filled circle, sometimes a ring
        centre = tuple(int(v) for v in _fixed(np.array([cx, cy])))
        radius = int(size * (1 << shift))
        thickness = -1 if stream.uniform(0, 1) < 0.7 else max(1, round(size * 0.25))
        cv2.circle(image, centre, radius, grey, thickness, aa, shift)
    elif kind == 1:  # filled polygon, star-like for more corners
        n = 3 + stream.index(5)
        turn = np.array([2.0 * math.pi * (i + stream.uniform(-0.3, 0.3)) / n for i in range(n)])
        radii = np.array([size * stream.uniform(0.35, 1.0) for _ in range(n)])
        pts = np.stack([cx + radii * np.cos(turn), cy + radii * np.sin(turn)], axis=1)
        cv2.fillPoly(image, [_fixed(pts)], grey, aa, shift)
    elif kind == 2:  # rotated rectangle
        a = stream.uniform(0.0, math.pi)
        half = np.array([size, size * stream.uniform(0.2, 1.0)])
        corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
        rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        cv2.fillPoly(image, [_fixed(corners @ rot.T + [cx, cy])], grey, aa, shift)
    elif kind == 3:  # thick line
        a = stream.uniform(0.0, math.pi)
        d = np.array([math.cos(a), math.sin(a)]) * size * 1.5
        p0, p1 = _fixed(np.array([cx, cy]) - d), _fixed(np.array([cx, cy]) + d)
        thickness = max(1, round(size * stream.uniform(0.05, 0.3)))
        cv2.line(image, tuple(int(v) for v in p0), tuple(int(v) for v in p1), grey, thickness,
                 aa, shift)
    else:  # glyphs
        text = "".join(_GLYPHS[stream.index(len(_GLYPHS))] for _ in range(1 + stream.index(3)))
        font = _FONTS[stream.index(len(_FONTS))]
        scale = size / 22.0
        thickness = max(1, round(scale * stream.uniform(1.0, 3.0)))
        cv2.putText(image, text, (round(cx - size), round(cy + size * 0.5)), font, scale, grey,
                    thickness, aa)
