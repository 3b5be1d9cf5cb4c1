"""Per-tick trace of a running tree: an observer, never inside a leaf.

Each record holds the tick number, driver time, true and odometry poses, the status of every
node that ran (by its unique path, e.g. ``Navigate/Visual step/Detect``; see
:class:`NodeIndex`) and the blackboard keys written during the tick, with values summarised to
JSON (frames and detections become counts and ids).
The recorder also keeps the true and odometry trajectories and every location estimate, for
the run's plot.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import IO, Any
from uuid import UUID

import numpy as np
import py_trees
from py_trees.blackboard import ActivityType, Blackboard

from vtm_bt.drivers.base import Driver, GroundTruth
from vtm_bt.geometry import Pose
from vtm_bt.localisation.estimate import Estimate
from vtm_bt.vision.detection import Detection


@dataclass(frozen=True)
class NodeInfo:
    """One node of a tree, with its identity in traces, the harness and the debugger.

    Attributes:
        uid: as BehaviorTree.CPP's UIDs: a depth-first counter from 1 at the root.
        path: the names from the root joined by ``/`` ("Navigate/Visual step/Detect"); a
            name repeated among siblings gets ``#2``, ``#3``... from its second occurrence
            ("Walk/StepForward#2"), so that every path is unique.
        behaviour: the py_trees node.
    """

    uid: int
    path: str
    behaviour: py_trees.behaviour.Behaviour

    @property
    def label(self) -> str:
        """The node as messages name it: ``Navigate/Visual step/Detect (#8)``."""
        return f"{self.path} (#{self.uid})"


class NodeIndex:
    """Every node of a tree with a unique id and a unique path, in depth-first order.

    The tree's shape is read once: the index stays right as long as no node is added or
    removed (vtm-bt never changes a tree's shape while it runs).
    """

    def __init__(self, root: py_trees.behaviour.Behaviour) -> None:
        self.nodes: list[NodeInfo] = []
        self._walk(root, root.name)
        self._by_id = {info.behaviour.id: info for info in self.nodes}

    def _walk(self, node: py_trees.behaviour.Behaviour, path: str) -> None:
        self.nodes.append(NodeInfo(len(self.nodes) + 1, path, node))
        taken: set[str] = set()
        for child in node.children:
            name, count = child.name, 1
            while name in taken:
                count += 1
                name = f"{child.name}#{count}"
            taken.add(name)
            self._walk(child, f"{path}/{name}")

    def __iter__(self) -> Iterator[NodeInfo]:
        return iter(self.nodes)

    def __len__(self) -> int:
        return len(self.nodes)

    def of(self, behaviour_id: UUID) -> NodeInfo:
        """The node of a py_trees behaviour id (``behaviour.id``)."""
        return self._by_id[behaviour_id]

    def find(self, spec: str | int) -> NodeInfo:
        """A node by its path, its uid (an int, or text such as ``9`` or ``#9``), or its name
        when no other node has that name - tried in that order.

        Raises:
            KeyError: no such node, or several of that name (the message lists the nodes).
        """
        text = str(spec)
        by_path = [info for info in self.nodes if info.path == text]
        if by_path:
            return by_path[0]
        digits = text.removeprefix("#")
        if digits.isdigit() and 1 <= int(digits) <= len(self.nodes):
            return self.nodes[int(digits) - 1]
        named = [info for info in self.nodes if info.behaviour.name == text]
        if len(named) == 1:
            return named[0]
        shown = named or self.nodes
        raise KeyError(f"{len(named)} nodes named {text!r}; give a path or an id, one of: "
                       + ", ".join(info.label for info in shown))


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

    Attributes:
        nodes: the tree's nodes with their unique ids and paths (the records' keys).
    """

    def __init__(self, tree: py_trees.trees.BehaviourTree, driver: Driver,
                 stream: IO[str] | None = None) -> None:
        self.snapshot = py_trees.visitors.SnapshotVisitor()
        tree.add_visitor(self.snapshot)
        self.nodes = NodeIndex(tree.root)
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
            "statuses": {self.nodes.of(uid).path: status.value
                         for uid, status in self.snapshot.visited.items()},
            "changed": changed,
        }
        if self.stream is not None:
            try:
                self.stream.write(json.dumps(self.last) + "\n")
            except OSError as error:  # a full disk: the run goes on, the caller reports it
                self.write_error = error
                self.stream = None
