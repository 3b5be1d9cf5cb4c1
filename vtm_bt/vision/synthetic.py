"""Seeded synthetic textures and perspective views of them, for vision tests and benchmarks.

A texture is a "poster" rich in corners and blobs drawn with anti-aliased cv2 primitives; a view
puts a perspective-warped copy of it on a plain wall in a camera-sized frame. Pixel coordinates
have their origin at the top-left corner, x to the right, y down.
"""

from __future__ import annotations

import cv2
import numpy as np


def poster(seed: int, size: tuple[int, int] = (800, 600), shapes: int = 160) -> np.ndarray:
    """A textured grey image of random anti-aliased shapes.

    Args:
        seed: seeds every random choice; the same seed gives the same image.
        size: (width, height) in pixels.
        shapes: how many circles, rectangles, polygons and lines to draw.

    Returns:
        (height, width) uint8 image.
    """
    rng = np.random.default_rng(seed)
    width, height = size
    image = np.full((height, width), int(rng.integers(60, 200)), np.uint8)
    for _ in range(shapes):
        shade = int(rng.integers(0, 256))
        x, y = int(rng.integers(0, width)), int(rng.integers(0, height))
        extent = int(rng.integers(8, max(9, min(width, height) // 6)))
        kind = rng.integers(0, 4)
        if kind == 0:
            cv2.circle(image, (x, y), extent // 2, shade, -1, cv2.LINE_AA)
        elif kind == 1:
            cv2.rectangle(image, (x, y), (x + extent, y + int(rng.integers(8, extent + 9))),
                          shade, -1, cv2.LINE_AA)
        elif kind == 2:
            points = rng.integers(-extent, extent, size=(int(rng.integers(3, 6)), 2)) + (x, y)
            cv2.fillPoly(image, [points.astype(np.int32)], shade, cv2.LINE_AA)
        else:
            end = (x + int(rng.integers(-extent, extent)), y + int(rng.integers(-extent, extent)))
            cv2.line(image, (x, y), end, shade, int(rng.integers(2, 6)), cv2.LINE_AA)
    return cv2.GaussianBlur(image, (3, 3), 0.8)


def random_quad(seed: int, frame_size: tuple[int, int] = (640, 480), scale: float = 0.7,
                jitter: float = 0.08) -> np.ndarray:
    """Corners of a perspective-distorted quadrilateral inside a frame.

    Args:
        seed: seeds the distortion.
        frame_size: (width, height) of the frame, pixels.
        scale: the quadrilateral's size as a fraction of the frame before jitter.
        jitter: each corner moves by up to this fraction of the frame size.

    Returns:
        (4, 2) float32 corners (top-left, top-right, bottom-right, bottom-left), pixels.
    """
    rng = np.random.default_rng(seed)
    width, height = frame_size
    half = np.array([width, height], np.float32) * scale / 2.0
    centre = np.array([width, height], np.float32) / 2.0
    corners = centre + half * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], np.float32)
    shake = rng.uniform(-jitter, jitter, size=(4, 2)) * (width, height)
    return (corners + shake).astype(np.float32)


def view(texture: np.ndarray, quad: np.ndarray, frame_size: tuple[int, int] = (640, 480),
         wall: int = 128) -> np.ndarray:
    """The texture warped onto ``quad`` of a plain frame.

    Args:
        texture: (h, w) uint8 texture.
        quad: (4, 2) corners in the frame where the texture's corners land (see random_quad).
        frame_size: (width, height) of the frame, pixels.
        wall: grey shade of the plain background.

    Returns:
        (height, width) uint8 frame.
    """
    h, w = texture.shape[:2]
    source = np.array([[0, 0], [w - 1, 0], [w - 1, h - 1], [0, h - 1]], np.float32)
    homography = cv2.getPerspectiveTransform(source, quad.astype(np.float32))
    return cv2.warpPerspective(texture, homography, frame_size, flags=cv2.INTER_LINEAR,
                               borderMode=cv2.BORDER_CONSTANT, borderValue=wall)
