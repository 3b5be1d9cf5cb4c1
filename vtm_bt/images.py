"""Writing pictures (top views, camera views, run plots) to PNG/JPEG files."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from vtm_bt.errors import InputError

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")


def write_image(path: str | Path, image: np.ndarray) -> Path:
    """Write ``image`` (grey or BGR uint8), creating the folder.

    Raises:
        InputError: when the file cannot be written (bad suffix, no permission).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        ok = cv2.imwrite(str(path), image)
    except cv2.error:
        ok = False
    if not ok:
        raise InputError(path, None, "a writable .png or .jpg file name")
    return path
