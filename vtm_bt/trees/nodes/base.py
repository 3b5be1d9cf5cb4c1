"""What the BT.CPP built-ins share: SKIPPED, ticking children BT.CPP-style, the robot's clock.

See the package docstring (``vtm_bt.trees.nodes``) for the design.
"""

from __future__ import annotations

import enum
import time
from collections.abc import Callable, Generator, Iterable
from functools import cached_property
from typing import Any, Literal

import py_trees
from py_trees.behaviour import Behaviour
from py_trees.common import Status

from vtm_bt.trees.nodes.ports import ROOT, BlackboardVariables, Scope
from vtm_bt.trees.scripting import Script, ScriptError, truthy

SUCCESS, FAILURE, RUNNING, INVALID = Status.SUCCESS, Status.FAILURE, Status.RUNNING, Status.INVALID

#: Seconds of tolerance when comparing elapsed time with a duration, so that sums of
#: simulated periods (30 x 0.05 s) count as the duration they add up to (1.5 s).
CLOCK_TOLERANCE = 1e-9


class Skipped(enum.Enum):
    """BT.CPP's SKIPPED, which py_trees' Status lacks (a node's outcome, never its status)."""

    SKIPPED = "SKIPPED"


SKIPPED = Skipped.SKIPPED
Outcome = Status | Literal[Skipped.SKIPPED]
"""What a node's tick ends with, in BT.CPP's terms."""

StatusName = Literal["SUCCESS", "FAILURE", "SKIPPED", "RUNNING"]
"""A status as BT.CPP ports spell it (``else`` of Precondition, ``if_empty`` of the loops)."""

#: The attribute that marks a node whose last tick was SKIPPED.
SKIPPED_FLAG = "bt_skipped"


def as_outcome(name: StatusName) -> Outcome:
    """The outcome a status word names."""
    return SKIPPED if name == "SKIPPED" else Status[name]


def skipped(node: Behaviour) -> bool:
    """Whether ``node``'s last tick was SKIPPED.

    A skipped node has status SUCCESS and the flag ``bt_skipped`` true. A node without the
    flag (py_trees' own nodes) is not skipped, except a py_trees Sequence that succeeded with
    every child skipped: BT.CPP's rule for its Sequence, which py_trees' Sequence is.
    """
    if node.status != SUCCESS:
        return False
    flag = getattr(node, SKIPPED_FLAG, None)
    if flag is not None:
        return bool(flag)
    return isinstance(node, py_trees.composites.Sequence) and all(
        skipped(child) for child in node.children)


def outcome(node: Behaviour) -> Outcome:
    """A node's outcome after its tick: its status, or SKIPPED."""
    return SKIPPED if skipped(node) else node.status


def mark(node: Behaviour, result: Outcome) -> Status:
    """Record ``result`` on ``node``'s skipped flag; return the py_trees status that stands for it.

    A skipped node reports SUCCESS to py_trees, with the feedback message "skipped".
    """
    unmark(node)
    setattr(node, SKIPPED_FLAG, result is SKIPPED)
    if result is SKIPPED:
        node.feedback_message = "skipped"
        return SUCCESS
    return result


def unmark(node: Behaviour) -> None:
    """Forget that ``node`` was skipped (flag and message), before it ticks again."""
    vars(node).pop(SKIPPED_FLAG, None)
    if node.feedback_message == "skipped":
        node.feedback_message = ""


def tick_child(child: Behaviour) -> Generator[Behaviour, None, Outcome]:
    """Tick ``child`` (yielding what it yields, for py_trees' visitors); return its outcome."""
    yield from child.tick()
    return outcome(child)


def halt(children: Iterable[Behaviour]) -> None:
    """BT.CPP's ``haltChild``: stop (INVALID) the children that are RUNNING."""
    for child in children:
        if child.status == RUNNING:
            child.stop(INVALID)


class Boarded(Behaviour):
    """A node that reads ports or runs scripts: its blackboard, made when first used, in the
    node's ``scope`` (the main tree's unless the loader set the scope of a SubTree)."""

    scope: Scope = ROOT

    @cached_property
    def board(self) -> BlackboardVariables:
        """The node's blackboard client, as the scripts' ``Variables``."""
        return BlackboardVariables(self.scope.client(self), self.scope)


def run_script(board: BlackboardVariables, script: Script, condition: bool = False) -> Any:
    """Run a script against a node's blackboard: its value, or (``condition``) whether that
    value is true (``scripting.truthy``). Errors name the node (the client) and the script.

    Raises:
        RuntimeError: the script failed (a missing variable, a wrong type, ...).
    """
    try:
        value = script.run(board)
        return truthy(value) if condition else value
    except ScriptError as error:
        raise RuntimeError(f"{board.client.name}: script {script.source!r}: {error}") from error


class BtTick(Boarded):
    """A composite or decorator whose tick is written as BT.CPP writes it.

    Subclasses implement :meth:`run`, a generator that ticks children with
    ``yield from tick_child(child)`` and returns the node's outcome (SKIPPED included). As for any
    py_trees node, ``initialise()`` is called when the node is ticked while not RUNNING: the
    place where a node resets what BT.CPP resets when the node is IDLE (halted or finished).
    """

    def tick(self) -> Generator[Behaviour, None, None]:
        """Tick the node: initialise if it is not RUNNING, run, record the outcome, yield itself."""
        if self.status != RUNNING:
            self.initialise()
        status = mark(self, (yield from self.run()))
        if status == RUNNING:
            self.status = RUNNING
        else:
            self.stop(status)
        yield self

    def run(self) -> Generator[Behaviour, None, Outcome]:
        """BT.CPP's ``tick()``: tick children as needed; return the outcome."""
        raise NotImplementedError

    def update(self) -> Status:
        """Unused (py_trees' decorators require it): :meth:`tick` runs :meth:`run` instead."""
        return self.status


class RobotClock(Behaviour):
    """A node that measures time on the robot's clock.

    ``setup(driver=...)`` (the runner's) makes ``now`` the driver's ``now()``: the simulator's
    simulated time, a robot's own clock. Set up without a driver (or not at all), the node
    counts ``time.monotonic()`` seconds.
    """

    now: Callable[[], float] = staticmethod(time.monotonic)

    def setup(self, **kwargs: Any) -> None:
        """Take the clock from the ``driver`` keyword, when there is one."""
        super().setup(**kwargs)
        driver = kwargs.get("driver")
        if driver is not None:
            self.now = driver.now

    def since(self, start: float, seconds: float) -> bool:
        """Whether ``seconds`` have passed since ``start`` (within CLOCK_TOLERANCE)."""
        return self.now() - start >= seconds - CLOCK_TOLERANCE
