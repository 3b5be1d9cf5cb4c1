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

from vtm_bt.geometry import Pose, wrap_angle
from vtm_bt.vision.detection import Detection
from vtm_bt.vision.model import FeatureConfig, ObjectModel, ViewFeatures


@dataclass(frozen=True)
class Location:
    """A training location: pose (metres; its heading, radians, is where the robot should head
    from here), target flag, the detections stored there, and the heading the robot faced when
    they were taken (``view``, radians; None: ``pose.theta``), and the features of the images
    taken there (``views``; empty in maps of version 2 and older)."""

    index: int
    pose: Pose
    is_target: bool
    detections: dict[int, Detection] = field(default_factory=dict)
    view: float | None = None
    views: tuple[ViewFeatures, ...] = field(default=(), compare=False, repr=False)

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
class TaughtMap:
    """Everything a run needs from teaching."""

    world: str
    path: str
    embodiment: str
    features: FeatureConfig
    models: tuple[ObjectModel, ...]
    locations: tuple[Location, ...]
    min_matches: int = 7

    @property
    def targets(self) -> tuple[Location, ...]:
        return tuple(loc for loc in self.locations if loc.is_target)
