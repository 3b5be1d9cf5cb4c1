"""Shared pieces of the leaves: resource lookup in setup() and the long-running driver action."""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees.common import Access, Status

from vtm_bt.drivers.base import Driver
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
    """Starts one driver motion on its first update and returns RUNNING until it ends.

    Subclasses implement ``start()`` (issue the command; return False when there is nothing to
    do) and may override ``finished()`` (the status once the driver is idle). A preempted action
    (terminate with INVALID while RUNNING) stops the robot.
    """

    def setup(self, **kwargs: Any) -> None:
        self.driver: Driver = resource(kwargs, "driver", self)

    def initialise(self) -> None:
        self._started = False

    def start(self) -> bool:
        raise NotImplementedError

    def finished(self) -> Status:
        return Status.SUCCESS

    def update(self) -> Status:
        if not self._started:
            self._started = True
            if not self.start():
                return Status.SUCCESS
            return Status.RUNNING
        if self.driver.busy():
            return Status.RUNNING
        return self.finished()

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.status == Status.RUNNING:
            self.driver.stop()
            self.feedback_message = "preempted: stopped"
