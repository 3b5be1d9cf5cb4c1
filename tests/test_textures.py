"""Texture images: sizes, seeded stability, richness in features, image files, errors."""

from __future__ import annotations

import hashlib

import cv2
import numpy as np
import pytest

from vtm_bt.errors import InputError
from vtm_bt.world.spec import Texture
from vtm_bt.world.textures import procedural_image, texture_image, texture_size


def procedural(seed: int, width_m: float = 1.0, height_m: float = 0.8) -> np.ndarray:
    return texture_image(Texture("procedural", seed=seed), width_m, height_m)


def test_sizes_follow_the_surface_within_limits():
    assert texture_size(1.0, 0.8) == (640, 800)  # 800 px/m
    assert texture_size(10.0, 2.5) == (256, 1024)  # long side capped at 1024
    assert texture_size(0.3, 0.5) == (600, 360)  # long side at least 600, aspect kept
    assert texture_size(20.0, 0.1) == (32, 1024)  # short side at least 32
    assert procedural(5).shape == (640, 800)
    with pytest.raises(ValueError):
        texture_size(0.0, 1.0)


def test_plain_is_constant():
    image = texture_image(Texture("plain", shade=77), 2.0, 1.0)
    assert image.dtype == np.uint8 and image.shape == texture_size(2.0, 1.0)
    assert np.all(image == 77)


def test_same_seed_same_image_and_seeds_differ():
    a, b = procedural(11), procedural(11)
    assert np.array_equal(a, b)
    c = procedural(12)
    assert np.mean(np.abs(a.astype(int) - c)) > 20


def test_procedural_is_stable_across_versions():
    # Taught maps hold keypoints of these images: a change here breaks every stored map.
    digest = hashlib.sha256(procedural(11).tobytes()).hexdigest()[:16]
    assert digest == GOLDEN_SEED_11


def test_procedural_is_rich_in_corners_and_blobs():
    image = procedural(3)
    assert len(cv2.SIFT_create().detect(image)) > 300
    corners = cv2.goodFeaturesToTrack(image, 1000, 0.01, 5)
    assert corners is not None and len(corners) > 300
    assert image.std() > 30  # varied grey levels, not a flat field


def test_procedural_image_is_the_procedural_texture_at_any_pixel_size():
    # texture_image's procedural kind and the test posters (world/synthetic_views) both draw here.
    assert np.array_equal(procedural_image(11, 800, 640), procedural(11))
    poster = procedural_image(4, 800, 600)
    assert poster.shape == (600, 800) and poster.dtype == np.uint8
    assert len(cv2.SIFT_create().detect(poster)) > 300
    assert len(cv2.ORB_create(1000).detect(poster)) > 300
    with pytest.raises(ValueError, match="positive"):
        procedural_image(4, 0, 600)


def test_image_texture_loads(tmp_path):
    picture = np.tile(np.arange(0, 250, 10, dtype=np.uint8), (12, 1))
    path = tmp_path / "poster.png"
    cv2.imwrite(str(path), picture)
    image = texture_image(Texture("image", path=path), 1.0, 1.0)
    assert np.array_equal(image, picture)


def test_missing_or_unreadable_image_names_the_path(tmp_path):
    missing = tmp_path / "nowhere.png"
    with pytest.raises(InputError, match="nowhere.png"):
        texture_image(Texture("image", path=missing), 1.0, 1.0)
    garbage = tmp_path / "garbage.png"
    garbage.write_text("not an image")
    with pytest.raises(InputError, match="garbage.png"):
        texture_image(Texture("image", path=garbage), 1.0, 1.0)
    with pytest.raises(InputError, match="needs a path"):
        texture_image(Texture("image"), 1.0, 1.0)


@pytest.mark.parametrize(("name", "data", "said"), [
    ("broken.png", b"\x89PNG\r\n\x1a\n" + b"garbage" * 20, "(cannot read it)"),
    ("broken.jpg", b"\xff\xd8\xff\xe0" + b"garbage" * 20,
     "(cannot read it: Premature end of JPEG file)"),
])
def test_a_broken_image_is_one_error_and_the_codecs_print_nothing(tmp_path, capfd, name, data,
                                                                   said):
    """libpng and libjpeg write to the process' stderr themselves; their words go into the
    error instead (OpenCV's own log is silenced while decoding)."""
    path = tmp_path / name
    path.write_bytes(data)
    with pytest.raises(InputError) as error:
        texture_image(Texture("image", path=path), 1.0, 1.0)
    assert str(error.value) == f"{path}: a readable PNG or JPEG image {said}"
    assert capfd.readouterr().err == ""


def test_unknown_kind_is_an_input_error():
    with pytest.raises(InputError, match="plain, procedural or image"):
        texture_image(Texture("marble"), 1.0, 1.0)


GOLDEN_SEED_11 = "bf77f6401a8341f6"  # sha256 prefix of procedural(11), 1.0 x 0.8 m
