"""Shared pieces of the leaves: resource lookup in setup() and the long-running driver action."""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees.common import Access, Status

from vtm_bt.drivers.base import Driver
from vtm_bt.drivers.ownership import Actuators, Motion
from vtm_bt.errors import VtmError


def resource(kwargs: dict[str, Any], key: str, leaf: py_trees.behaviour.Behaviour) -> Any:
    """The setup() keyword ``key``, or a clear error naming the leaf that needed it."""
    if kwargs.get(key) is None:
        raise VtmError(f"leaf {leaf.name!r} ({type(leaf).__name__}) needs '{key}' in setup()")
    return kwargs[key]


class Leaf(py_trees.behaviour.Behaviour):
    """A leaf with a blackboard client; subclasses declare ``KEYS = {key: Access}``."""

    KEYS: dict[str, Access] = {}

    def __init__(self, name: str) -> None:
        super().__init__(name=name)
        self.bb = self.attach_blackboard_client(name=name)
        for key, access in self.KEYS.items():
            self.bb.register_key(key=key, access=access)

    def read(self, key: str, default: Any = None) -> Any:
        """A blackboard value, or ``default`` when the key was never written."""
        return self.bb.get(key) if self.bb.exists(key) else default


class DriverAction(Leaf):
    """Starts one motion on its first update and returns RUNNING while that motion runs.

    Subclasses implement ``start()`` (issue the command through ``self.actuators``; return
    its handle, or None when there is nothing to do) and may override ``finished()`` (the
    status once the motion ended). A preempted action (terminate with INVALID while RUNNING)
    stops the robot only if its own motion is still the latest one: a higher-priority leaf
    that has already taken over the body keeps its motion.
    """

    def setup(self, **kwargs: Any) -> None:
        self.driver: Driver = resource(kwargs, "driver", self)
        self.actuators: Actuators = resource(kwargs, "actuators", self)

    def initialise(self) -> None:
        self._started = False
        self._motion: Motion | None = None

    def start(self) -> Motion | None:
        raise NotImplementedError

    def finished(self) -> Status:
        return Status.SUCCESS

    def update(self) -> Status:
        if not self._started:
            self._started = True
            self._motion = self.start()
            return Status.SUCCESS if self._motion is None else Status.RUNNING
        if self.actuators.running(self._motion):
            return Status.RUNNING
        return self.finished()

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.status == Status.RUNNING \
                and self.actuators.release(self._motion):
            self.feedback_message = "preempted: stopped"
