"""Teaching paths (thesis sections 4.3.2 and 5.3) as plain functions over any driver.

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
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from vtm_bt.drivers.base import Driver, GroundTruth, wait_until_idle
from vtm_bt.geometry import Pose, wrap_angle
from vtm_bt.mapping.field import TrainingLocation
from vtm_bt.mapping.model import ALL_PATHS, Location, Place, TaughtMap
from vtm_bt.vision.detector import Detector, build_models
from vtm_bt.vision.features import FeatureBackend
from vtm_bt.vision.model import VIEW_KEYPOINTS, Frame, ObjectModel
from vtm_bt.vision.model_bank import ModelBank
from vtm_bt.vision.properties import best_views
from vtm_bt.world.spec import Circle

Tick = Callable[[], None]
RoomAt = Callable[[float, float], "str | None"]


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
                    keep: int = VIEW_KEYPOINTS, path: str = "", first: int = 0,
                    room_at: RoomAt | None = None) -> list[Location]:
    """Visit each training location facing its view heading, look around, store what is
    detected and the ``keep`` strongest keypoints of every image. The locations are numbered
    from ``first`` and belong to ``path``, in the room ``room_at(x, y)`` names."""
    taught = []
    for loc in locations:
        go_to(driver, Pose(loc.pose.x, loc.pose.y, loc.view))
        seen = [detector.detect_and_describe(f, keep=keep) for f in look_around(driver, views)]
        detections = best_views(d for found, _ in seen for d in found)
        taught.append(Location(index=first + loc.index, pose=loc.pose, is_target=loc.is_target,
                               detections={d.model: d.without_keypoints() for d in detections},
                               view=loc.view, views=tuple(view for _, view in seen),
                               path=path,
                               room=room_at(loc.pose.x, loc.pose.y) if room_at else None))
        if tick:
            tick()
    return taught


@dataclass(frozen=True)
class PathToTeach:
    """One path of a teaching: its name, route polyline ((N, 2) metres), training locations
    and target circle."""

    name: str
    route: np.ndarray
    locations: Sequence[TrainingLocation]
    target: Circle


def places_of(locations: Sequence[Location], circles: Mapping[str, Circle]) -> dict[str, Place]:
    """Named places: every circle with the locations (of any path) inside it, by name."""
    return {name: Place(name, (float(c.center[0]), float(c.center[1])), c.radius,
                        tuple(loc.index for loc in locations if c.contains(loc.pose.x,
                                                                            loc.pose.y)))
            for name, c in circles.items()}


def teach(driver: Driver, *, world: str, paths: Sequence[PathToTeach], embodiment: str,
          step: float, views: Sequence[tuple[float, float]], backend: FeatureBackend,
          min_matches: int = 7, places: Mapping[str, Circle] | None = None,
          room_at: RoomAt | None = None, tick: Tick | None = None) -> TaughtMap:
    """Teach one path, or several into one map (thesis 4.3.2 and 5.3 for each): object models
    from the images taken every ``2 * step`` metres along every route (one set of models for
    the whole map, so that locations of different paths share them), then every path's
    training locations, numbered one path after the other. ``tick`` is called after each
    route stop and each location.

    The map's places are every path's target and ``places`` (a name in both: ``places``'
    circle); its ``path`` is the only path's name, or ``ALL_PATHS``.
    """
    images = [image for p in paths
              for image in collect_images(driver, p.route, 2.0 * step, views, tick)]
    models: list[ObjectModel] = build_models(images, backend)
    detector = Detector(backend, ModelBank(models, binary=backend.binary),
                        min_matches=min_matches)
    taught: list[Location] = []
    for p in paths:
        taught += teach_locations(driver, detector, p.locations, views, tick, path=p.name,
                                  first=len(taught), room_at=room_at)
    circles = {p.name: p.target for p in paths} | dict(places or {})
    return TaughtMap(world=world, path=paths[0].name if len(paths) == 1 else ALL_PATHS,
                     embodiment=embodiment, features=backend.config, models=tuple(models),
                     locations=tuple(taught), min_matches=min_matches,
                     places=places_of(taught, circles))
