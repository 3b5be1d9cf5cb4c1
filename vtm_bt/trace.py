"""Per-tick trace of a running tree: an observer, never inside a leaf.

A trace file's first record is its header (:func:`trace_header`: the tree's nodes with their
ids, paths, types, parameters and the file and line each came from; the world, the map, the
driver, the seed, the start and the tick period), the others are tick records
(docs/reports.md). Each tick record holds the tick number, driver time, true and odometry
poses, the status of every node that ran (by its unique path, e.g.
``Navigate/Visual step/Detect``; see :class:`NodeIndex`) and the blackboard keys written
during the tick, with values summarised to JSON (frames and detections become counts and ids).
The recorder also keeps the true and odometry trajectories and every location estimate, for
the run's plot.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import IO, Any, Protocol, TypeVar
from uuid import UUID

import numpy as np
import py_trees
from py_trees.blackboard import ActivityType, Blackboard

from vtm_bt import __version__
from vtm_bt.drivers.base import Driver, GroundTruth
from vtm_bt.geometry import Pose
from vtm_bt.localisation.estimate import Estimate
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.trees.loader import LoadedTree
from vtm_bt.vision.detection import Detection
from vtm_bt.world.spec import WorldSpec

FORMAT = "vtm-bt trace"
"""The header's ``format``: what marks a file as a vtm-bt trace."""
VERSION = 1
"""The header's ``version``: the trace format this module writes."""


class Named(Protocol):
    """A node as lookups see it: a live :class:`NodeInfo` or a node of a trace's header."""

    @property
    def uid(self) -> int: ...

    @property
    def path(self) -> str: ...

    @property
    def name(self) -> str: ...

    @property
    def label(self) -> str: ...


N = TypeVar("N", bound=Named)


def find_node(nodes: Sequence[N], spec: str | int) -> N:
    """A node by its path, its uid (an int, or text such as ``9`` or ``#9``), or its name
    when no other node has that name - tried in that order. ``nodes`` are in uid order
    (uid 1 first).

    Raises:
        KeyError: no such node, or several of that name (the message lists the nodes).
    """
    text = str(spec)
    by_path = [node for node in nodes if node.path == text]
    if by_path:
        return by_path[0]
    digits = text.removeprefix("#")
    if digits.isdigit() and 1 <= int(digits) <= len(nodes):
        return nodes[int(digits) - 1]
    named = [node for node in nodes if node.name == text]
    if len(named) == 1:
        return named[0]
    shown = named or nodes
    raise KeyError(f"{len(named)} nodes named {text!r}; give a path or an id, one of: "
                   + ", ".join(node.label for node in shown))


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
    def name(self) -> str:
        """The node's own name (the last part of its path, without ``#2``)."""
        return self.behaviour.name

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
        """A node by path, uid or unique name (:func:`find_node`).

        Raises:
            KeyError: no such node, or several of that name (the message lists the nodes).
        """
        return find_node(self.nodes, spec)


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


@dataclass(frozen=True)
class RunContext:
    """What a run was set up with beyond its tree, for the trace's header.

    Attributes:
        world: the simulated (or target) world, or None.
        taught: the map, or None.
        map_file: the map's file, or None when the map was given loaded.
        driver: ``"sim"`` or the robot driver's URL; None when unknown.
        seed: the run's seed (the simulator's noise); None when unknown.
        start: the start pose (metres, radians), or None when unknown.
        goal: the place the run went to (``run --goal``), or None.
    """

    world: WorldSpec | None = None
    taught: TaughtMap | None = None
    map_file: str | None = None
    driver: str | None = None
    seed: int | None = None
    start: Pose | None = None
    goal: str | None = None


def trace_header(nodes: NodeIndex, loaded: LoadedTree, context: RunContext,
                 tick_period: float) -> dict[str, Any]:
    """The trace's first record (docs/reports.md, "Trace header").

    Args:
        nodes: the tree's nodes (those the tick records name).
        loaded: the loaded tree (its name, file, BehaviorTree ID, embodiment and the origin
            of every node).
        context: the run's world, map, driver, seed, start and goal.
        tick_period: seconds between ticks.
    """
    world, taught = context.world, context.taught
    return {
        "kind": "header", "format": FORMAT, "version": VERSION, "vtm_bt": __version__,
        "tree": {"name": loaded.name,
                 "file": str(loaded.source) if loaded.source is not None else None,
                 "tree_id": loaded.tree_id, "embodiment": loaded.embodiment,
                 "nodes": [_node_record(info, nodes, loaded) for info in nodes]},
        "world": None if world is None else {
            "name": world.name, "file": str(world.source) if world.source else None,
            "size": list(world.size)},
        "map": None if taught is None else {
            "file": context.map_file, "world": taught.world, "path": taught.path,
            "embodiment": taught.embodiment, "features": taught.features.name,
            "locations": len(taught.locations), "models": len(taught.models)},
        "driver": context.driver, "seed": context.seed,
        "start": pose_or_none(context.start), "goal": context.goal,
        "tick_period": tick_period,
    }


def _node_record(info: NodeInfo, nodes: NodeIndex, loaded: LoadedTree) -> dict[str, Any]:
    parent = info.behaviour.parent
    origin = loaded.origins.get(info.behaviour.id)
    return {"uid": info.uid, "path": info.path, "name": info.name,
            "parent": nodes.of(parent.id).uid if parent is not None else None,
            "type": type(info.behaviour).__name__,
            "parameters": origin.parameters if origin else {},
            "file": origin.file if origin else None, "line": origin.line if origin else None}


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
            "kind": "tick",
            "tick": tree.count + 1,  # py_trees counts the tick after post-tick handlers
            "time": round(self.driver.now(), 3),
            "true_pose": pose_or_none(truth),
            "odometry": pose_or_none(odometry),
            "statuses": {self.nodes.of(uid).path: status.value
                         for uid, status in self.snapshot.visited.items()},
            "changed": changed,
        }
        self.write(self.last)

    def write(self, record: dict[str, Any]) -> None:
        """Append one record (the header, or a tick) to the stream, if there is one."""
        if self.stream is not None:
            try:
                self.stream.write(json.dumps(record) + "\n")
            except OSError as error:  # a full disk: the run goes on, the caller reports it
                self.write_error = error
                self.stream = None
