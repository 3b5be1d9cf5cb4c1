"""``LiveRecorder``: the observer that records a running session (``Session.observers``).

After every tick it hands the trace recorder's record to ``RunWriter`` and adds what only the
blackboard holds: every camera image the robot took (logged once, when the look-around wrote
it, at the robot time it was taken), the keypoints of each image, the detected models' matched
keypoints and boxes (coloured per model), the estimate's best few distances, the leaves'
feedback messages when they change, and the people moving in a simulated world.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vtm_bt import keys
from vtm_bt.drivers.sim import SimDriver
from vtm_bt.localisation.estimate import Estimate
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.recording import entities as ent
from vtm_bt.recording.writer import RunWriter
from vtm_bt.runner import Session
from vtm_bt.vision.detection import Detection
from vtm_bt.vision.model import Frame, ViewFeatures
from vtm_bt.world.spec import WorldSpec


class LiveRecorder:
    """Records a session into ``file``; add it to ``session.observers``, ``close()`` it at the
    end (also when the run failed).

    Args:
        file: the .rrd file.
        session: the session (its nodes, blackboard, driver, and the trace header
            ``session.header`` the recording starts with).
        world, taught: for the top view (``RunWriter``).
    """

    def __init__(self, file: str | Path, session: Session, world: WorldSpec | None,
                 taught: TaughtMap | None) -> None:
        self.writer = RunWriter(str(file), session.header, world, taught)
        self.rr = self.writer.rr
        self.seen: dict[str, Any] = {}
        self.frames: list[Frame] = []
        self.feedback: dict[int, str] = {}
        self.movers = isinstance(session.driver, SimDriver) and any(
            o.moving for o in session.driver.world.obstacles)

    def new(self, session: Session, key: str) -> Any:
        """The blackboard value of ``key`` when it is another object than last tick's."""
        value = session.blackboard(key)
        if value is None or value is self.seen.get(key):
            return None
        self.seen[key] = value
        return value

    def __call__(self, session: Session) -> None:
        record = session.recorder.last
        estimate = self.new(session, keys.ESTIMATE)
        distances = [d for _, d, _ in estimate.ranking] if isinstance(estimate, Estimate) \
            else None
        self.writer.tick(record, distances)
        frames = self.new(session, keys.FRAMES)
        if frames:
            self._images(frames)
        features = self.new(session, keys.FEATURES)
        if features:
            self._keypoints(features)
        detections = self.new(session, keys.DETECTIONS)
        if detections is not None:
            self._detections(detections)
        self.writer.at(record["tick"], record["time"])
        self._feedback(session)
        if self.movers:
            self.writer.people(session.driver.physics.obstacle_states_moving())

    def _at_frame(self, index: int) -> Frame | None:
        """Put what follows at the robot time frame ``index`` was taken (the tick stays)."""
        if index >= len(self.frames):
            return None
        frame = self.frames[index]
        self.writer.stream.set_time(ent.ROBOT_TIME, duration=frame.time)
        return frame

    def _images(self, frames: Sequence[Frame]) -> None:
        self.frames = list(frames)
        for k, frame in enumerate(self.frames):
            self._at_frame(k)
            model = "L" if frame.image.ndim == 2 else "BGR"
            self.writer.stream.log(ent.camera(frame.camera),
                                   self.rr.Image(frame.image, color_model=model))

    def _keypoints(self, features: Sequence[ViewFeatures]) -> None:
        for k, view in enumerate(features):
            if self._at_frame(k) is not None:
                self.writer.stream.log(ent.camera(view.camera, "keypoints"), self.rr.Points2D(
                    np.asarray(view.keypoints, float).reshape(-1, 2), colors=ent.KEYPOINT,
                    radii=1.5))

    def _detections(self, detections: Sequence[Detection]) -> None:
        rr, log = self.rr, self.writer.stream.log
        for k, frame in enumerate(self.frames):
            self._at_frame(k)
            found = [d for d in detections if d.camera == frame.camera and d.time == frame.time]
            where = ent.camera(frame.camera, "detections")
            if not found:
                log(where, rr.Clear(recursive=False))
                log(f"{where}/keypoints", rr.Clear(recursive=False))
                continue
            colors = [ent.model_color(d.model) for d in found]
            log(where, rr.Boxes2D(array=[d.box for d in found], array_format=rr.Box2DFormat.XYXY,
                                  colors=colors, labels=[f"model {d.model} ({d.matches})"
                                                         for d in found]))
            points = [np.asarray(d.keypoints if d.keypoints is not None else (), float)
                      .reshape(-1, 2) for d in found]
            log(f"{where}/keypoints", rr.Points2D(
                np.vstack(points), radii=2.5,
                colors=[c for c, p in zip(colors, points, strict=True) for _ in range(len(p))]))

    def _feedback(self, session: Session) -> None:
        for info in session.nodes:
            message = info.behaviour.feedback_message
            if message != self.feedback.get(info.uid, ""):
                self.feedback[info.uid] = message
                if message:
                    self.writer.stream.log(ent.FEEDBACK,
                                           self.rr.TextLog(f"{info.label}: {message}"))

    def close(self) -> None:
        """Flush and close the file (idempotent)."""
        self.writer.close()
