"""A tick-by-tick harness for trees and leaves, importable by users' tests (and a pytest fixture
in tests/conftest.py).

It builds a tree from a file or a dict against a world (simulated), ticks it once or until a
condition holds, and exposes node statuses by path, id or unique name (``trace.NodeIndex``),
blackboard values and the true pose.
Tests can inject camera frames, range readings or driver faults through ``InjectingDriver``,
in the spirit of BehaviorTree.CPP's substitution rules.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, Literal

import py_trees
from py_trees.common import Status

from vtm_bt.drivers.sim import SimDriver
from vtm_bt.embodiment.profiles import REGISTRIES, Registry, embodiment
from vtm_bt.geometry import Pose
from vtm_bt.localisation.indexed_map import IndexedMap
from vtm_bt.mapping.mapfile import load_map
from vtm_bt.mapping.model import TaughtMap
from vtm_bt.runner import Session
from vtm_bt.trace import NodeIndex
from vtm_bt.trees.loader import build_tree, load_tree
from vtm_bt.vision.model import Frame
from vtm_bt.world.loader import load_world
from vtm_bt.world.spec import WorldSpec


class InjectingDriver:
    """A SimDriver proxy whose frames, ranges or methods a test can replace.

    ``frames``: a list of frames (or a callable returning one) returned by ``capture()``;
    ``ranges``: a dict returned by ``ranges()``; ``faults``: method name -> exception raised
    when that method is called. Everything else goes to the wrapped simulator.
    """

    def __init__(self, sim: SimDriver) -> None:
        self.sim = sim
        self.robot = sim.robot
        self.frames: list[Frame] | Callable[[], list[Frame]] | None = None
        self.ranges_override: dict[str, float] | None = None
        self.faults: dict[str, BaseException] = {}
        self.calls: list[str] = []

    def _call(self, method: str, *args: Any) -> Any:
        self.calls.append(method)
        if method in self.faults:
            raise self.faults[method]
        return getattr(self.sim, method)(*args)

    def capture(self) -> list[Frame]:
        if "capture" in self.faults:
            return self._call("capture")
        if self.frames is not None:
            self.calls.append("capture")
            return list(self.frames() if callable(self.frames) else self.frames)
        return self._call("capture")

    def ranges(self) -> dict[str, float]:
        if self.ranges_override is not None and "ranges" not in self.faults:
            return dict(self.ranges_override)
        return self._call("ranges")

    def set_head(self, yaw: float, pitch: float) -> None:
        self._call("set_head", yaw, pitch)

    def head(self) -> tuple[float, float]:
        return self._call("head")

    def walk(self, distance: float) -> None:
        self._call("walk", distance)

    def turn(self, angle: float) -> None:
        self._call("turn", angle)

    def set_velocity(self, forward: float, angular: float) -> None:
        self._call("set_velocity", forward, angular)

    def busy(self) -> bool:
        return self._call("busy")

    def bumped(self) -> bool:
        return self._call("bumped")

    def odometry(self) -> Pose:
        return self._call("odometry")

    def now(self) -> float:
        return self.sim.now()

    def stop(self) -> None:
        self._call("stop")

    def close(self) -> None:
        self._call("close")

    def true_pose(self) -> Pose:
        return self.sim.true_pose()

    def teleport(self, pose: Pose, reset_odometry: bool = False) -> None:
        self.sim.teleport(pose, reset_odometry)

    def advance(self, dt: float) -> None:
        self.sim.advance(dt)


class TreeHarness:
    """Build a tree against a simulated world and tick it from a test.

    Args:
        tree: a tree file, or a dict in the tree-file layout (docs/trees.md).
        world: a world file or a WorldSpec.
        taught: a TaughtMap or a map file, for trees with visual leaves (None otherwise).
        embodiment_name: overrides the tree's embodiment.
        start: the robot's start pose (default: the world's start).
        seed: seeds the simulator's noise.
        registries: leaf registries (default: the shipped embodiments').
        tick_period: simulated seconds per tick.
        tree_id: the BehaviorTree of an XML file to build (default: its main tree).
    """

    def __init__(self, tree: str | Path | Mapping[str, Any], world: str | Path | WorldSpec, *,
                 taught: TaughtMap | str | Path | None = None, embodiment_name: str | None = None,
                 start: Pose | None = None, seed: int = 0,
                 registries: Mapping[str, Registry] | None = None,
                 tick_period: float = 0.1, tree_id: str | None = None) -> None:
        self.world = world if isinstance(world, WorldSpec) else load_world(world)
        registries = registries or REGISTRIES
        if isinstance(tree, Mapping):
            self.loaded = build_tree(tree, registries, embodiment_name)
        else:
            self.loaded = load_tree(tree, registries, embodiment_name, tree_id=tree_id)
        robot = embodiment(self.loaded.embodiment).robot
        self.driver = InjectingDriver(SimDriver(self.world, robot, seed=seed,
                                                start=start or self.world.start))
        if isinstance(taught, str | Path):
            taught = load_map(taught)
        self.taught = taught
        self.indexed_map = IndexedMap.from_map(taught) if taught is not None else None
        self.session = Session(self.loaded, self.driver, self.indexed_map,
                               tick_period=tick_period)

    @property
    def root(self) -> py_trees.behaviour.Behaviour:
        return self.session.root

    def tick(self, n: int = 1) -> Status:
        """Tick ``n`` times; the root's status after the last tick."""
        for _ in range(n):
            self.session.tick()
        return self.root.status

    def tick_until(self, condition: Callable[[TreeHarness], bool], max_ticks: int = 10_000) -> int:
        """Tick until ``condition(self)`` holds; the number of ticks it took.

        Raises:
            AssertionError: when it does not hold within ``max_ticks`` (with the tree drawn).
        """
        for n in range(1, max_ticks + 1):
            self.session.tick()
            if condition(self):
                return n
        raise AssertionError(f"condition not met in {max_ticks} ticks\n{self.draw()}")

    @property
    def nodes(self) -> NodeIndex:
        """The tree's nodes with their ids and unique paths."""
        return self.session.nodes

    def node(self, spec: str | int) -> py_trees.behaviour.Behaviour:
        """A node by its path ("Navigate/Visual step/Detect", "Walk/StepForward#2"), its id
        (depth-first from 1 at the root) or its unique name.

        Raises:
            KeyError: no such node, or a name several nodes have.
        """
        return self.nodes.find(spec).behaviour

    def status(self, spec: str | int) -> Status:
        """A node's status, the node given as to :meth:`node`."""
        return self.node(spec).status

    def statuses(self, by: Literal["path", "uid"] = "path") -> dict[Any, Status]:
        """Every node's status by its unique path (or by its id), in depth-first order."""
        return {getattr(info, by): info.behaviour.status for info in self.nodes}

    def blackboard(self, key: str, default: Any = None) -> Any:
        return self.session.blackboard(key, default)

    @property
    def true_pose(self) -> Pose:
        return self.driver.true_pose()

    def draw(self) -> str:
        """The tree with statuses, as py_trees draws it (for failure messages)."""
        return py_trees.display.unicode_tree(self.root, show_status=True)
