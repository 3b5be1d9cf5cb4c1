"""Rerun recordings of runs (the ``viz`` extra: rerun-sdk), written beside the run, never
inside a leaf.

- ``sdk``: imports rerun lazily (one clear error without the extra) and opens a private
  recording stream onto a file;
- ``entities``: the entity paths, the node-status levels and the colours;
- ``scene``: the top view's static scene (walls, landmarks, path, field, target);
- ``layout``: the viewer's default layout (a blueprint sent with the recording);
- ``columns``: the per-tick rows (statuses, blackboard writes), sent column-wise;
- ``writer``: ``RunWriter``, what the trace holds (statuses, blackboard changes, poses,
  trajectories, estimates, corrections) on the "tick" and "robot_time" timelines;
- ``live``: ``LiveRecorder``, the observer of a running session, which adds what only the
  blackboard has (camera images, keypoints, detections, the estimate's ranking, feedback);
- ``convert``: ``convert_trace``, a trace file (JSON lines) into a recording.

docs/recordings.md describes the entity tree and the timelines.
"""
