"""Feature backends (keypoints + descriptors) behind one small interface.

The thesis used SURF (section 4.3.2, Table 4.1: 64-element descriptors, Hessian threshold 300,
3 octaves, 4 octave layers). SURF lives in OpenCV's non-free module, which the PyPI wheels leave
out, so SIFT, ORB and KAZE (64-float descriptors from a non-linear scale space, SURF's closest
free relative) stand beside it. ``make_backend("surf")`` works only where OpenCV was built with
the non-free module; elsewhere it raises one VtmError naming the alternatives.

Every backend takes an optional ``scale`` parameter: the image is resized by it before
extraction and the keypoints are mapped back, so they are always in pixels of the image given.
Keypoints are (x, y) with the origin at the top-left corner, x right, y down.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any, ClassVar

import cv2
import numpy as np

from vtm_bt.errors import VtmError, did_you_mean
from vtm_bt.vision.model import FeatureConfig

Param = float | int | bool | str


class FeatureBackend(ABC):
    """A keypoint detector + descriptor extractor with fixed parameters.

    Attributes:
        name: the backend's name ("sift", "orb", "kaze", "surf").
        binary: True for binary (Hamming) descriptors, False for float (L2) ones.
        config: the name and the full parameter set (defaults filled in), as maps store it.
    """

    name: ClassVar[str]
    binary: ClassVar[bool]
    defaults: ClassVar[dict[str, Param]]

    def __init__(self, **params: Param) -> None:
        unknown = sorted(set(params) - set(self.defaults) - {"scale"})
        if unknown:
            valid = ", ".join(sorted([*self.defaults, "scale"]))
            raise VtmError(f"feature backend {self.name!r} takes no parameter "
                           f"{', '.join(unknown)}; expected some of: {valid}")
        for key, value in params.items():
            _check_param(self.name, key, value, self.defaults.get(key, 1.0))
        merged: dict[str, Param] = {**self.defaults, "scale": 1.0, **params}
        self.scale = float(merged["scale"])
        if not 0.0 < self.scale <= 4.0:
            raise VtmError(f"feature backend {self.name!r}: scale must be in (0, 4], "
                           f"got {self.scale}")
        self.config = FeatureConfig(self.name, merged)
        try:
            self._extractor = self._create({k: v for k, v in merged.items() if k != "scale"})
        except cv2.error as error:  # OpenCV's own range checks, e.g. ORB's scaleFactor > 1
            lines = (error.err or str(error)).strip().splitlines()
            reason = lines[0].lstrip("> ").removesuffix(", where")
            raise VtmError(f"feature backend {self.name!r}: {reason}") from None

    @abstractmethod
    def _create(self, params: dict[str, Param]) -> Any:
        """The cv2 Feature2D object for these parameters."""

    @property
    def descriptor_size(self) -> int:
        """Length of one descriptor (floats, or bytes for binary descriptors)."""
        return int(self._extractor.descriptorSize())

    def extract(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Keypoints and descriptors of one image.

        Args:
            image: (H, W) grey or (H, W, 3) BGR uint8 pixels.

        Returns:
            (N, 2) float32 keypoint coordinates in pixels of ``image``, and (N, D) descriptors
            (float32, or uint8 for binary backends). N may be 0 (a plain wall).
        """
        points, descriptors, _ = self.extract_ranked(image)
        return points, descriptors

    def extract_ranked(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``extract`` plus each keypoint's detector response, (N,) float32 (larger: stronger),
        in the same order as the keypoints."""
        if image.dtype != np.uint8 or image.ndim not in (2, 3):
            raise ValueError(f"expected an (H, W) or (H, W, 3) uint8 image, got "
                             f"{image.shape} {image.dtype}")
        grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image
        if self.scale != 1.0:
            grey = cv2.resize(grey, None, fx=self.scale, fy=self.scale,
                              interpolation=cv2.INTER_AREA if self.scale < 1 else cv2.INTER_LINEAR)
        keypoints, descriptors = self._extractor.detectAndCompute(grey, None)
        dtype = np.uint8 if self.binary else np.float32
        if descriptors is None or not keypoints:
            return (np.zeros((0, 2), np.float32), np.zeros((0, self.descriptor_size), dtype),
                    np.zeros(0, np.float32))
        points = np.array([kp.pt for kp in keypoints], np.float32)
        if self.scale != 1.0:
            points = (points + 0.5) / self.scale - 0.5
        responses = np.array([kp.response for kp in keypoints], np.float32)
        return points, descriptors.astype(dtype, copy=False), responses


def _check_param(backend: str, key: str, value: Param, default: Param) -> None:
    """A parameter must be of its default's kind (an integer where the default is one, a
    finite number where it is a float, true/false where it is a flag).

    Raises:
        VtmError: naming the backend, the parameter and what was expected.
    """
    if isinstance(default, bool):
        ok, kind = isinstance(value, bool), "true or false"
    elif isinstance(default, int):
        ok, kind = isinstance(value, int) and not isinstance(value, bool), "an integer"
    else:
        ok = isinstance(value, int | float) and not isinstance(value, bool) \
            and math.isfinite(value)
        kind = "a finite number"
    if not ok:
        raise VtmError(f"feature backend {backend!r}: {key} must be {kind}, got {value!r}")


class SiftBackend(FeatureBackend):
    """SIFT, 128 floats; ``nfeatures`` caps the keypoints kept per image (strongest first)."""

    name = "sift"
    binary = False
    defaults: ClassVar[dict[str, Param]] = {
        "nfeatures": 1000, "nOctaveLayers": 3, "contrastThreshold": 0.04,
        "edgeThreshold": 10.0, "sigma": 1.6}

    def _create(self, params: dict[str, Param]) -> Any:
        return cv2.SIFT_create(**params)


class OrbBackend(FeatureBackend):
    """ORB, 32-byte binary descriptors (Hamming distance)."""

    name = "orb"
    binary = True
    defaults: ClassVar[dict[str, Param]] = {
        "nfeatures": 500, "scaleFactor": 1.2, "nlevels": 8, "fastThreshold": 20}

    def _create(self, params: dict[str, Param]) -> Any:
        return cv2.ORB_create(**params)


class KazeBackend(FeatureBackend):
    """KAZE, 64 floats (128 when ``extended``); octaves and layers default to Table 4.1's."""

    name = "kaze"
    binary = False
    defaults: ClassVar[dict[str, Param]] = {
        "extended": False, "upright": False, "threshold": 0.001, "nOctaves": 3,
        "nOctaveLayers": 4}

    def _create(self, params: dict[str, Param]) -> Any:
        # OpenCV 4 has KAZE in the main module; OpenCV 5 moved it to xfeatures2d (contrib).
        create = getattr(cv2, "KAZE_create", None) or cv2.xfeatures2d.KAZE_create
        return create(**params)


class SurfBackend(FeatureBackend):
    """SURF with the thesis' parameters (Table 4.1); needs OpenCV's non-free module."""

    name = "surf"
    binary = False
    defaults: ClassVar[dict[str, Param]] = {
        "hessianThreshold": 300.0, "nOctaves": 3, "nOctaveLayers": 4, "extended": False,
        "upright": False}

    def _create(self, params: dict[str, Param]) -> Any:
        try:
            return cv2.xfeatures2d.SURF_create(**params)
        except (cv2.error, AttributeError) as error:
            others = ", ".join(n for n in BACKENDS if n != "surf")
            raise VtmError(
                "SURF is not available in this OpenCV build (it is patented and needs "
                "OpenCV's non-free module, which the PyPI wheels leave out); use one of: "
                f"{others} (kaze is the closest, with 64-float descriptors)") from error


_CLASSES: dict[str, Callable[..., FeatureBackend]] = {
    cls.name: cls for cls in (SiftBackend, OrbBackend, KazeBackend, SurfBackend)}

BACKENDS: tuple[str, ...] = tuple(_CLASSES)
"""Names ``make_backend`` knows; ``available_backends()`` says which this OpenCV can build."""


def make_backend(name: str, **params: Param) -> FeatureBackend:
    """A feature backend by name.

    Args:
        name: one of BACKENDS (case-insensitive).
        **params: cv2 parameters of that backend (see each class's ``defaults``), and ``scale``.

    Raises:
        VtmError: for an unknown name or parameter, or a backend this OpenCV build lacks.
    """
    key = name.strip().lower()
    if key not in _CLASSES:
        raise VtmError(f"unknown feature backend {name!r}{did_you_mean(key, BACKENDS)}; "
                       f"expected one of: {', '.join(BACKENDS)}")
    return _CLASSES[key](**params)


def parse_backend(spec: str) -> FeatureBackend:
    """A backend from a command-line spec: ``NAME`` or ``NAME:KEY=VALUE,...``, e.g.
    ``sift:scale=0.5,nfeatures=800``. Values are read as int, float, true/false or text.

    Raises:
        VtmError: for a malformed spec, or as :func:`make_backend`.
    """
    name, _, rest = spec.partition(":")
    params: dict[str, Param] = {}
    for item in filter(None, rest.split(",")):
        key, eq, text = item.partition("=")
        if not eq or not key.strip():
            raise VtmError(f"feature spec {spec!r}: expected NAME:KEY=VALUE,..., got {item!r}")
        params[key.strip()] = _value(text.strip())
    return make_backend(name, **params)


def _value(text: str) -> Param:
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def backend_from_config(config: FeatureConfig) -> FeatureBackend:
    """The backend a map's models were built with (its name and stored parameters)."""
    return make_backend(config.name, **config.params)


def available_backends() -> tuple[str, ...]:
    """The names in BACKENDS that this OpenCV build can create."""
    names = []
    for name in BACKENDS:
        try:
            make_backend(name)
        except VtmError:
            continue
        names.append(name)
    return tuple(names)
