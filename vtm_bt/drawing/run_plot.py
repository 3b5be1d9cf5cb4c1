"""The picture of a run: true and odometry trajectories over the top view, with the training
locations and, at each visual step, a line from the robot to the location it estimated."""

from __future__ import annotations

import cv2
import numpy as np

from vtm_bt.drawing.topview import TopViewCanvas, draw_top_view
from vtm_bt.mapping.model import Place, TaughtMap
from vtm_bt.trace import TraceRecorder
from vtm_bt.world.spec import PathSpec, WorldSpec

TRUE = (40, 160, 40)
ODOMETRY = (0, 140, 255)
ESTIMATE = (200, 60, 200)
TAUGHT = (150, 150, 150)
TAUGHT_TARGET = (30, 30, 220)


def plot_run(world: WorldSpec, path: PathSpec | None, taught: TaughtMap,
             recorder: TraceRecorder, px_per_m: float = 80.0,
             goal: Place | None = None) -> np.ndarray:
    """A BGR image of the run recorded by ``recorder`` (H, W, 3 uint8): over the top view of
    ``path`` (None: every path of the world) and, going to a named place, its circle."""

    def overlay(canvas: TopViewCanvas) -> None:
        if goal is not None:
            canvas.draw_circle(goal.center, goal.radius, TAUGHT_TARGET, thickness=3)
            canvas.draw_text(np.array(goal.center) + [goal.radius, goal.radius], goal.name,
                             TAUGHT_TARGET, 0.5)
        for loc in taught.locations:
            canvas.draw_pose(loc.pose, TAUGHT_TARGET if loc.is_target else TAUGHT, length=0.12,
                             thickness=1)
        for pose, estimate in recorder.estimates:
            if estimate.location is not None:
                at = taught.locations[estimate.location].pose
                canvas.draw_polyline(np.array([[pose.x, pose.y], [at.x, at.y]]), ESTIMATE, 1)
        if recorder.odometry_path:
            canvas.draw_polyline(np.array([[p.x, p.y] for p in recorder.odometry_path]),
                                 ODOMETRY, 2)
        if recorder.true_path:
            canvas.draw_polyline(np.array([[p.x, p.y] for p in recorder.true_path]), TRUE, 2)
            canvas.draw_pose(recorder.true_path[-1], TRUE, length=0.25, thickness=3)
        legend = [("true", TRUE), ("odometry", ODOMETRY), ("estimate", ESTIMATE)]
        for i, (label, color) in enumerate(legend):
            cv2.putText(canvas.image, label, (10 + 110 * i, canvas.image.shape[0] - 12),
                        cv2.FONT_HERSHEY_SIMPLEX, 0.5, color, 2, cv2.LINE_AA)

    return draw_top_view(world, path.name if path is not None else None, px_per_m,
                         extra=[overlay])
