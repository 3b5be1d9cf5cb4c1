"""Teaching a path (thesis sections 4.3.2 and 5.3) as plain functions over any driver.

1. ``collect_images``: walk the route and take the embodiment's look-around every
   ``2 * step`` metres; every image becomes one object model.
2. ``teach_locations``: stand at each training location facing its view heading, look around,
   and store the best view of every detected model; locations inside the target circle are
   target locations.

The robot is placed with ``go_to``: teleported when the driver has ground truth (the
simulator), otherwise driven there by odometry (turn, walk, turn).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from vtm_bt.drivers.base import Driver, GroundTruth, wait_until_idle
from vtm_bt.geometry import Pose, wrap_angle
from vtm_bt.mapping.field import TrainingLocation
from vtm_bt.mapping.model import Location, TaughtMap
from vtm_bt.vision.detector import Detector, build_models
from vtm_bt.vision.features import FeatureBackend
from vtm_bt.vision.model import VIEW_KEYPOINTS, Frame, ObjectModel
from vtm_bt.vision.model_bank import ModelBank
from vtm_bt.vision.properties import best_views

Tick = Callable[[], None]


def go_to(driver: Driver, pose: Pose) -> None:
    """Put the robot at ``pose``: teleport on a simulator, else turn-walk-turn by odometry."""
    if isinstance(driver, GroundTruth):
        driver.teleport(pose)
        return
    here = driver.odometry()
    dx, dy = pose.x - here.x, pose.y - here.y
    if math.hypot(dx, dy) > 0.01:
        driver.turn(wrap_angle(math.atan2(dy, dx) - here.theta))
        wait_until_idle(driver)
        driver.walk(math.hypot(dx, dy))
        wait_until_idle(driver)
        here = driver.odometry()
    driver.turn(wrap_angle(pose.theta - here.theta))
    wait_until_idle(driver)


def look_around(driver: Driver, views: Sequence[tuple[float, float]]) -> list[Frame]:
    """Frames from every camera at each head (yaw, pitch) view (radians), head back home."""
    frames: list[Frame] = []
    for yaw, pitch in views:
        driver.set_head(yaw, pitch)
        wait_until_idle(driver)
        frames.extend(driver.capture())
    if len(views) > 1:
        driver.set_head(0.0, 0.0)
        wait_until_idle(driver)
    return frames


def route_poses(route: np.ndarray, spacing: float) -> list[Pose]:
    """Poses every ``spacing`` metres along a polyline (including both ends), each facing along
    its segment."""
    route = np.asarray(route, dtype=float)
    seg = np.diff(route, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    stations = np.arange(0.0, cum[-1] + 1e-9, spacing)
    if cum[-1] - stations[-1] > 1e-6:
        stations = np.append(stations, cum[-1])
    poses = []
    for s in stations:
        i = min(int(np.searchsorted(cum, s, side="right")) - 1, len(seg) - 1)
        t = (s - cum[i]) / max(lengths[i], 1e-12)
        x, y = route[i] + t * seg[i]
        poses.append(Pose(float(x), float(y), math.atan2(seg[i, 1], seg[i, 0])))
    return poses


def collect_images(driver: Driver, route: np.ndarray, spacing: float,
                   views: Sequence[tuple[float, float]],
                   tick: Tick | None = None) -> list[tuple[np.ndarray, Pose, float]]:
    """Training images along the route: (image, pose where taken, camera yaw in the body)."""
    images = []
    for pose in route_poses(route, spacing):
        go_to(driver, pose)
        images.extend((f.image, pose, f.yaw) for f in look_around(driver, views))
        if tick:
            tick()
    return images


def teach_locations(driver: Driver, detector: Detector, locations: Sequence[TrainingLocation],
                    views: Sequence[tuple[float, float]], tick: Tick | None = None,
                    keep: int = VIEW_KEYPOINTS) -> list[Location]:
    """Visit each training location facing its view heading, look around, store what is
    detected and the ``keep`` strongest keypoints of every image."""
    taught = []
    for loc in locations:
        go_to(driver, Pose(loc.pose.x, loc.pose.y, loc.view))
        seen = [detector.detect_and_describe(f, keep=keep) for f in look_around(driver, views)]
        detections = best_views(d for found, _ in seen for d in found)
        taught.append(Location(index=loc.index, pose=loc.pose, is_target=loc.is_target,
                               detections={d.model: d.without_keypoints() for d in detections},
                               view=loc.view, views=tuple(view for _, view in seen)))
        if tick:
            tick()
    return taught


def teach(driver: Driver, *, world: str, path: str, embodiment: str,
          route: np.ndarray, step: float, views: Sequence[tuple[float, float]],
          locations: Sequence[TrainingLocation], backend: FeatureBackend,
          min_matches: int = 7, tick: Tick | None = None) -> TaughtMap:
    """The whole teaching of one path: models from images every ``2 * step`` metres, then the
    training locations. ``tick`` is called after each route stop and each location."""
    images = collect_images(driver, route, 2.0 * step, views, tick)
    models: list[ObjectModel] = build_models(images, backend)
    detector = Detector(backend, ModelBank(models, binary=backend.binary),
                        min_matches=min_matches)
    taught = teach_locations(driver, detector, locations, views, tick)
    return TaughtMap(world=world, path=path, embodiment=embodiment, features=backend.config,
                     models=tuple(models), locations=tuple(taught), min_matches=min_matches)
