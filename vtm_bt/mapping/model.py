"""The taught map as plain dataclasses: training locations and the map that holds them.

A training location is a pose with the detections the robot stored there (section 5.3), and
the strongest keypoints of every view it took there (what the peers of the thesis' method -
the bag of visual words and the Bearnav heading correction - compare against). The object
models, view features and feature configuration it refers to are vision's
(``vtm_bt.vision.model``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from vtm_bt.geometry import Pose, wrap_angle
from vtm_bt.vision.detection import Detection
from vtm_bt.vision.model import FeatureConfig, ObjectModel, ViewFeatures


@dataclass(frozen=True)
class Location:
    """A training location: pose (metres; its heading, radians, is where the robot should head
    from here along its own path), target flag, the detections stored there, and the heading
    the robot faced when they were taken (``view``, radians; None: ``pose.theta``), the
    features of the images taken there (``views``; empty in maps of version 2 and older), the
    path it was taught on and the room it lies in (None: the world names no rooms; both since
    version 4; older maps hold one path, the map's)."""

    index: int
    pose: Pose
    is_target: bool
    detections: dict[int, Detection] = field(default_factory=dict)
    view: float | None = None
    views: tuple[ViewFeatures, ...] = field(default=(), compare=False, repr=False)
    path: str = ""
    room: str | None = None

    @property
    def view_heading(self) -> float:
        """The heading (radians) the stored detections were taken at."""
        return self.pose.theta if self.view is None else self.view

    @property
    def view_pose(self) -> Pose:
        """Where the robot stood, facing the view heading, when the detections were taken."""
        return Pose(self.pose.x, self.pose.y, self.view_heading)

    @property
    def steer_offset(self) -> float:
        """Steering heading minus view heading, radians in [-pi, pi)."""
        return wrap_angle(self.pose.theta - self.view_heading)


def require_views(locations: Sequence[Location], needed_by: str) -> None:
    """Check that every location keeps its taught views.

    Raises:
        ValueError: naming ``needed_by``, the first bare locations and the remedy.
    """
    bare = [loc.index for loc in locations if not loc.views]
    if bare:
        raise ValueError(f"{needed_by} needs the taught views of every location; locations "
                         f"{bare[:5]} have none (teach the path again: maps before version 3 "
                         f"do not keep them)")


@dataclass(frozen=True)
class Place:
    """A named place of a map: a circle on the floor (centre (x, y) and radius in metres) and
    the locations inside it, of any path."""

    name: str
    center: tuple[float, float]
    radius: float
    locations: tuple[int, ...]


@dataclass(frozen=True)
class TaughtMap:
    """Everything a run needs from teaching.

    ``path`` is the taught path's name; a map of several paths (``teach --all-paths``) names
    them all in its locations and has ``path`` "" (``ALL_PATHS``). ``places`` are its named
    places (every path's target, and the world's ``places``), by name.
    """

    world: str
    path: str
    embodiment: str
    features: FeatureConfig
    models: tuple[ObjectModel, ...]
    locations: tuple[Location, ...]
    min_matches: int = 7
    places: dict[str, Place] = field(default_factory=dict)

    @property
    def targets(self) -> tuple[Location, ...]:
        return tuple(loc for loc in self.locations if loc.is_target)

    @property
    def paths(self) -> tuple[str, ...]:
        """The names of the paths taught, in the order of their first location."""
        return tuple(dict.fromkeys(loc.path or self.path for loc in self.locations))

    def place(self, name: str) -> Place:
        """The named place.

        Raises:
            KeyError: naming the places there are.
        """
        try:
            return self.places[name]
        except KeyError:
            raise KeyError(f"the map has no place {name!r}; it has {sorted(self.places)}") \
                from None


def target_place(name: str, locations: Sequence[Location]) -> Place | None:
    """The place of a map taught before places were kept: the circle around its target
    locations (centroid, farthest one), or None without targets."""
    targets = [loc for loc in locations if loc.is_target]
    if not targets:
        return None
    xy = np.array([[loc.pose.x, loc.pose.y] for loc in targets])
    center = xy.mean(axis=0)
    return Place(name, (float(center[0]), float(center[1])),
                 float(np.max(np.hypot(*(xy - center).T))), tuple(t.index for t in targets))


ALL_PATHS = ""
"""``TaughtMap.path`` of a map holding several paths."""
