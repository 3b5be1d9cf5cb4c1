"""Ticking a loaded tree against a driver: the core of ``run``, ``debug`` and the test harness.

A ``Session`` owns one py_trees BehaviourTree, its initial blackboard, the robot's
``Actuators`` (one owner per motion) and the trace observer. Each ``tick()`` ticks the tree
once and then lets time pass: a Clocked driver (the simulator) is advanced by ``tick_period``
simulated seconds, a real robot is given the rest of the period in wall time. ``run()`` ticks
until the tree believes it arrived (Stop wrote /nav/arrived), a leaf gave the run up (wrote
/nav/gave_up), the step, tick or time budget is spent, or something fails - and, with
``tick_while_running`` (BehaviorTree.CPP's ``tickWhileRunning``), also once the root returns
anything but RUNNING; the robot is stopped in every case and the session closed
(``BehaviourTree.shutdown()``, every blackboard client of the tree released).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import IO, Any

import py_trees
from py_trees.blackboard import Blackboard
from py_trees.common import Access, Status

from vtm_bt import keys
from vtm_bt.drivers.base import Clocked, Driver
from vtm_bt.drivers.ownership import Actuators
from vtm_bt.localisation.indexed_map import IndexedMap
from vtm_bt.trace import NodeIndex, RunContext, TraceRecorder, trace_header
from vtm_bt.trees.loader import LoadedTree
from vtm_bt.trees.nodes.base import outcome


@dataclass
class Outcome:
    """How a run ended: ``stopped`` = the tree's own belief it arrived; ``failure`` = why it
    ended otherwise (None when stopped); ``tree_status`` = the root's last outcome (SUCCESS,
    FAILURE, SKIPPED, RUNNING) when the tree ended the run (``tick_while_running``), else None."""

    stopped: bool
    failure: str | None
    ticks: int
    steps: int
    tree_status: str | None = None


class Session:
    """One tree set up against one driver, ticked on demand.

    Args:
        loaded: the tree (from vtm_bt.trees.loader).
        driver: the robot.
        indexed_map: the taught map with its indexes (None for trees without visual leaves).
        tick_period: seconds between ticks (simulated for a Clocked driver).
        trace: a text stream for the trace's header and then one JSON record per tick, or None.
        context: the run's world, map, driver, seed and start, for the trace's header.

    Attributes:
        header: the trace's header record (the tree's nodes with their origins, the context).
        observers: called with the session after every tick, after the trace recorder (its
            ``recorder.last`` is this tick's record) and before the clock advances (a Rerun
            recording, ``vtm_bt.recording.live``).
    """

    def __init__(self, loaded: LoadedTree, driver: Driver, indexed_map: IndexedMap | None,
                 tick_period: float = 0.1, trace: IO[str] | None = None,
                 context: RunContext | None = None) -> None:
        for key in list(Blackboard.storage):  # values an earlier run left behind
            Blackboard.unset(key)
        self.bb = py_trees.blackboard.Client(name="runner")
        for key in (keys.ARRIVED, keys.STEPS, keys.GAVE_UP):
            self.bb.register_key(key, Access.READ)
        for key, value in loaded.blackboard.items():
            self.bb.register_key(key, Access.WRITE)
            self.bb.set(key, value)
        self.loaded = loaded
        self.driver = driver
        self.actuators = Actuators(driver)
        self.tick_period = tick_period
        self.tree = py_trees.trees.BehaviourTree(loaded.root)
        self.recorder = TraceRecorder(self.tree, driver, trace)
        self.observers: list[Callable[[Session], None]] = []
        self.header = trace_header(self.nodes, loaded, context or RunContext(), tick_period)
        if trace is not None:
            self.recorder.write(self.header)
        self.tree.setup(driver=driver, actuators=self.actuators, indexed_map=indexed_map)
        self.closed = False

    @property
    def root(self) -> py_trees.behaviour.Behaviour:
        return self.tree.root

    @property
    def nodes(self) -> NodeIndex:
        """The tree's nodes with their unique ids and paths (those of the trace)."""
        return self.recorder.nodes

    def tick(self) -> py_trees.common.Status:
        """Tick the tree once, then let one tick period pass."""
        started = time.monotonic()
        self.tree.tick(post_tick_handler=self.recorder)
        for observe in self.observers:
            observe(self)
        if isinstance(self.driver, Clocked):
            self.driver.advance(self.tick_period)
        else:
            time.sleep(max(0.0, self.tick_period - (time.monotonic() - started)))
        return self.tree.root.status

    @property
    def arrived(self) -> bool:
        """Whether the tree wrote /nav/arrived (Stop)."""
        return bool(self.bb.get(keys.ARRIVED)) if self.bb.exists(keys.ARRIVED) else False

    @property
    def gave_up(self) -> str | None:
        """Why a leaf gave the run up (/nav/gave_up), or None."""
        return self.bb.get(keys.GAVE_UP) if self.bb.exists(keys.GAVE_UP) else None

    @property
    def steps(self) -> int:
        """The visual steps the tree counted (/nav/steps)."""
        return int(self.bb.get(keys.STEPS)) if self.bb.exists(keys.STEPS) else 0

    def blackboard(self, key: str, default: Any = None) -> Any:
        """A blackboard value by absolute key, or ``default`` (debugging and tests read any
        key; the run itself reads only /nav/arrived, /nav/gave_up and /nav/steps)."""
        return Blackboard.get(key) if Blackboard.exists(key) else default

    def run(self, max_steps: int = 200, max_ticks: int = 200_000,
            max_time: float = 3600.0, tick_while_running: bool = False) -> Outcome:
        """Tick until arrival or a budget runs out; the robot is stopped whatever happens.

        ``max_time`` is in the driver's seconds. With ``tick_while_running`` the run also ends
        when a tick leaves the root SUCCESS, FAILURE or SKIPPED without the tree having
        arrived: failure "the tree returned FAILURE" (or SUCCESS, SKIPPED).
        KeyboardInterrupt stops the robot and ends the run with failure "interrupted"; an
        exception in a leaf or the driver ends it with its message as the failure.
        """
        failure: str | None = None
        tree_status: str | None = None
        start = self.driver.now()
        try:
            while not self.arrived:
                if self.gave_up is not None:
                    failure = self.gave_up
                    break
                if self.steps >= max_steps:
                    failure = f"step budget spent ({max_steps} steps)"
                    break
                if self.tree.count >= max_ticks:
                    failure = f"tick budget spent ({max_ticks} ticks)"
                    break
                if self.driver.now() - start > max_time:
                    failure = f"time budget spent ({max_time:.0f} s)"
                    break
                if self.tick() != Status.RUNNING and tick_while_running and not self.arrived:
                    tree_status = outcome(self.root).value
                    failure = f"the tree returned {tree_status}"
                    break
        except KeyboardInterrupt:
            failure = "interrupted"
        except Exception as exc:  # a leaf or the driver failed: end the run, robot stopped
            failure = f"{type(exc).__name__}: {exc}"
        finally:
            self.halt()
        result = Outcome(stopped=self.arrived and failure is None, failure=failure,
                         ticks=self.tree.count, steps=self.steps, tree_status=tree_status)
        self.close()
        return result

    def halt(self) -> None:
        """Interrupt the tree (running leaves stop their motion) and stop the robot."""
        try:
            self.tree.root.stop(py_trees.common.Status.INVALID)
        finally:
            self.actuators.stop()

    def close(self) -> None:
        """Shut the tree down and release every blackboard client it and the runner hold, with
        their values (the driver stays open: its owner closes it). Idempotent."""
        if self.closed:
            return
        self.closed = True
        self.tree.shutdown()
        for node in self.tree.root.iterate():
            for client in node.blackboards:
                client.unregister(clear=True)
        self.bb.unregister(clear=True)
