"""Per-tick trace of a running tree: an observer, never inside a leaf.

Each record holds the tick number, driver time, true and odometry poses, the status of every
node that ran (by path, e.g. ``Navigate/Visual step/Detect``) and the blackboard keys written
during the tick, with values summarised to JSON (frames and detections become counts and ids).
The recorder also keeps the true and odometry trajectories and every location estimate, for
the run's plot.
"""

from __future__ import annotations

import dataclasses
import json
import math
from typing import IO, Any

import numpy as np
import py_trees
from py_trees.blackboard import ActivityType, Blackboard

from vtm_bt.drivers.base import Driver, GroundTruth
from vtm_bt.geometry import Pose
from vtm_bt.localisation.estimate import Estimate
from vtm_bt.vision.detection import Detection


def node_paths(root: py_trees.behaviour.Behaviour) -> dict[Any, str]:
    """behaviour id -> "Root/Child/Leaf" path of every node in the tree."""
    paths: dict[Any, str] = {}

    def walk(node: py_trees.behaviour.Behaviour, prefix: str) -> None:
        path = f"{prefix}/{node.name}" if prefix else node.name
        paths[node.id] = path
        for child in node.children:
            walk(child, path)

    walk(root, "")
    return paths


def find_node(root: py_trees.behaviour.Behaviour, name_or_path: str
              ) -> py_trees.behaviour.Behaviour:
    """A node by its path ("Navigate/Visual step/Detect") or its unique name.

    Raises:
        KeyError: no node, or several, by that name (listing the paths).
    """
    paths = node_paths(root)
    nodes = list(root.iterate())
    by_path = [n for n in nodes if paths[n.id] == name_or_path]
    named = by_path or [n for n in nodes if n.name == name_or_path]
    if len(named) != 1:
        raise KeyError(f"{len(named)} nodes named {name_or_path!r}; paths: "
                       f"{sorted(paths.values())}")
    return named[0]


def summarise(value: Any) -> Any:
    """A JSON-friendly summary of a blackboard value."""
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return round(value, 5) if math.isfinite(value) else str(value)
    if isinstance(value, Pose):
        return value.to_file()
    if isinstance(value, Estimate):
        return {"location": value.location, "distance": summarise(value.distance),
                "is_target": value.is_target, "shared": value.shared,
                "candidates": value.candidates, "reason": value.reason}
    if isinstance(value, Detection):
        return {"model": value.model, "matches": value.matches,
                "body_x_deg": round(math.degrees(value.body_x), 2)}
    if isinstance(value, set | frozenset):
        return {"count": len(value)}
    if isinstance(value, list | tuple):
        if value and all(isinstance(v, Detection) for v in value):
            return {"count": len(value), "models": sorted(v.model for v in value)}
        if value and not isinstance(value[0], int | float | str):
            return {"count": len(value)}
        return [summarise(v) for v in value]
    if isinstance(value, np.ndarray):
        return {"shape": list(value.shape)}
    if dataclasses.is_dataclass(value):
        return type(value).__name__
    return str(value)


def pose_or_none(pose: Pose | None) -> list[float] | None:
    return pose.to_file() if pose is not None else None


class TraceRecorder:
    """A post-tick handler collecting one record per tick; optionally streams JSON lines.

    Args:
        tree: the BehaviourTree to observe (adds a SnapshotVisitor to it).
        driver: for the clock and the poses.
        stream: a text file to write one JSON object per line to, or None.
    """

    def __init__(self, tree: py_trees.trees.BehaviourTree, driver: Driver,
                 stream: IO[str] | None = None) -> None:
        self.snapshot = py_trees.visitors.SnapshotVisitor()
        tree.add_visitor(self.snapshot)
        self.paths = node_paths(tree.root)
        self.driver = driver
        self.stream = stream
        self.write_error: OSError | None = None  # why writing the trace stopped, if it did
        self.last: dict[str, Any] = {}
        self.true_path: list[Pose] = []
        self.odometry_path: list[Pose] = []
        self.estimates: list[tuple[Pose, Estimate]] = []  # (pose when estimated, estimate)
        Blackboard.enable_activity_stream(maximum_size=10000)

    def __call__(self, tree: py_trees.trees.BehaviourTree) -> None:
        truth = self.driver.true_pose() if isinstance(self.driver, GroundTruth) else None
        odometry = self.driver.odometry()
        changed: dict[str, Any] = {}
        stream = Blackboard.activity_stream
        if stream is not None:
            for item in stream.data:
                if item.activity_type in (ActivityType.WRITE.value, ActivityType.INITIALISED.value):
                    changed[item.key] = summarise(item.current_value)
                    if isinstance(item.current_value, Estimate):
                        self.estimates.append((truth or odometry, item.current_value))
            stream.clear()
        if truth is not None:
            self.true_path.append(truth)
        self.odometry_path.append(odometry)
        self.last = {
            "tick": tree.count + 1,  # py_trees counts the tick after post-tick handlers
            "time": round(self.driver.now(), 3),
            "true_pose": pose_or_none(truth),
            "odometry": pose_or_none(odometry),
            "statuses": {self.paths.get(uid, str(uid)): status.value
                         for uid, status in self.snapshot.visited.items()},
            "changed": changed,
        }
        if self.stream is not None:
            try:
                self.stream.write(json.dumps(self.last) + "\n")
            except OSError as error:  # a full disk: the run goes on, the caller reports it
                self.write_error = error
                self.stream = None
