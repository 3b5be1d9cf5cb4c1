"""Synthetic camera views of a flat poster, for tests and benchmarks.

A poster is a seeded procedural texture (``vtm_bt.world.textures.procedural_image``, the one the
world's surfaces wear), rich in corners and blobs at every scale; a view puts a
perspective-warped copy of it on a plain wall in a camera-sized frame. Pixel coordinates have
their origin at the top-left corner, x to the right, y down. Nothing else in the package uses
this module.
"""

from __future__ import annotations

import cv2
import numpy as np

from vtm_bt.world.textures import procedural_image


def poster(seed: int, size: tuple[int, int] = (800, 600), blur: float = 0.8) -> np.ndarray:
    """A seeded textured grey poster.

    Args:
        seed: seeds the procedural texture (a non-negative integer); the same seed and size give
            the same image.
        size: (width, height) in pixels.
        blur: standard deviation of a Gaussian blur, pixels, softening the drawn edges a little
            as a camera lens would; 0 for none.

    Returns:
        (height, width) uint8 image.
    """
    width, height = size
    image = procedural_image(seed, width, height)
    if blur > 0.0:
        image = cv2.GaussianBlur(image, (0, 0), blur)
    return image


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
    """The texture warped onto ``quad`` of a plain frame (a perspective warp, bilinear).

    Args:
        texture: (h, w) uint8 texture, e.g. a poster.
        quad: (4, 2) corners in the frame, pixels, where the texture's corners (top-left,
            top-right, bottom-right, bottom-left) land (see random_quad).
        frame_size: (width, height) of the frame, pixels.
        wall: grey shade (0-255) of the plain background.

    Returns:
        (height, width) uint8 frame.
    """
    h, w = texture.shape[:2]
    source = np.array([[0, 0], [w - 1, 0], [w - 1, h - 1], [0, h - 1]], np.float32)
    homography = cv2.getPerspectiveTransform(source, quad.astype(np.float32))
    return cv2.warpPerspective(texture, homography, frame_size, flags=cv2.INTER_LINEAR,
                               borderMode=cv2.BORDER_CONSTANT, borderValue=wall)
