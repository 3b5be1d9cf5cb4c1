"""BT.CPP 4's decorators (``KeepRunningUntilFailure`` is py_trees' ``Repeat(num_success=-1)``,
see ``vtm_bt.trees.spec``).

Each class follows the BT.CPP source file named in its docstring (BT.CPP 4.10).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Generator
from typing import Any, ClassVar

import py_trees
from py_trees.behaviour import Behaviour
from py_trees.common import Status
from py_trees.decorators import Decorator

from vtm_bt.trees import params
from vtm_bt.trees.nodes.base import (
    FAILURE,
    RUNNING,
    SKIPPED,
    SUCCESS,
    BtTick,
    Outcome,
    RobotClock,
    StatusName,
    as_outcome,
    halt,
    mark,
    run_script,
    skipped,
    tick_child,
)
from vtm_bt.trees.nodes.ports import Port, convert, split_queue
from vtm_bt.trees.scripting import Script


class PassesSkip(Decorator):
    """A py_trees decorator that is exactly BT.CPP's except for SKIPPED: a skipped child makes
    the decorator SKIPPED (BT.CPP's Inverter, ForceSuccess and ForceFailure)."""

    def update(self) -> Status:
        if skipped(self.decorated):
            return mark(self, SKIPPED)
        mark(self, self.decorated.status)
        return super().update()


class Inverter(PassesSkip, py_trees.decorators.Inverter):
    """BT.CPP ``Inverter`` (inverter_node.cpp): py_trees' Inverter, SKIPPED passed through."""


class ForceSuccess(PassesSkip, py_trees.decorators.FailureIsSuccess):
    """BT.CPP ``ForceSuccess``: py_trees' FailureIsSuccess, SKIPPED passed through."""


class ForceFailure(PassesSkip, py_trees.decorators.SuccessIsFailure):
    """BT.CPP ``ForceFailure``: py_trees' SuccessIsFailure, SKIPPED passed through."""


class _Again(BtTick, Decorator):
    """Ticks the child again, within the same tick, each time it returns ``AGAIN``; once it has
    returned it ``limit`` times (-1: never) the node returns ``AGAIN`` too. Any other outcome of
    the child (RUNNING, SKIPPED, the other of SUCCESS and FAILURE) is the node's at once."""

    AGAIN: ClassVar[Status]

    def __init__(self, name: str, child: Behaviour, limit: Port[int]) -> None:
        super().__init__(name, child)
        self.limit = limit
        self.count = 0

    def initialise(self) -> None:
        self.count = 0

    def run(self) -> Generator[Behaviour, None, Outcome]:
        limit = self.limit.value(self)
        while limit == -1 or self.count < limit:
            result = yield from tick_child(self.decorated)
            if result != self.AGAIN:
                return result
            self.count += 1
            limit = self.reread(limit)
        return self.AGAIN

    def reread(self, limit: int) -> int:
        """The limit after an iteration (BT.CPP's Repeat keeps the one read at the tick)."""
        return limit


class RetryUntilSuccessful(_Again):
    """BT.CPP ``RetryUntilSuccessful`` (retry_node.cpp): a failing child is ticked again at once,
    up to ``num_attempts`` attempts in all (-1: for ever), then FAILURE; SUCCESS as soon as it
    succeeds. ``num_attempts`` is read again after every failure."""

    AGAIN = FAILURE

    def __init__(self, name: str, child: Behaviour, num_attempts: Port[int]) -> None:
        super().__init__(name, child, num_attempts)

    def reread(self, limit: int) -> int:
        return self.limit.value(self)


class Repeat(_Again):
    """BT.CPP ``Repeat`` (repeat_node.cpp): a succeeding child is ticked again at once, until
    it succeeded ``num_cycles`` times (-1: for ever), then SUCCESS; FAILURE as soon as it
    fails."""

    AGAIN = SUCCESS

    def __init__(self, name: str, child: Behaviour, num_cycles: Port[int]) -> None:
        super().__init__(name, child, num_cycles)


class RunOnce(BtTick, Decorator):
    """BT.CPP ``RunOnce`` (run_once_node.h): runs the child until it first finishes; after that
    it is SKIPPED (``then_skip``, the default) or returns that first result, without ticking
    the child, for ever."""

    def __init__(self, name: str, child: Behaviour, then_skip: Port[bool]) -> None:
        super().__init__(name, child)
        self.then_skip = then_skip
        self.result: Status | None = None

    def run(self) -> Generator[Behaviour, None, Outcome]:
        skip = self.then_skip.value(self, True)
        if self.result is not None:
            return SKIPPED if skip else self.result
        result = yield from tick_child(self.decorated)
        if result in (SUCCESS, FAILURE):
            self.result = result  # type: ignore[assignment]
        return result


class Delay(RobotClock, BtTick, Decorator):
    """BT.CPP ``Delay`` (delay_node.cpp): RUNNING for ``delay_msec`` milliseconds of the robot's
    clock, then ticks the child (in that tick) and returns what it returns, until it finishes;
    the next activation waits again."""

    def __init__(self, name: str, child: Behaviour, delay_msec: Port[int]) -> None:
        super().__init__(name, child)
        self.delay_msec = delay_msec
        self.started: float | None = None
        self.seconds = 0.0

    def initialise(self) -> None:
        self.started = None

    def run(self) -> Generator[Behaviour, None, Outcome]:
        if self.started is None:
            self.started, self.seconds = self.now(), self.delay_msec.value(self) / 1000
        if not self.since(self.started, self.seconds):
            return RUNNING
        result = yield from tick_child(self.decorated)
        if result in (SUCCESS, FAILURE):
            self.started = None
        return result


class Timeout(RobotClock, BtTick, Decorator):
    """BT.CPP ``Timeout`` (timeout_node.cpp): returns what the child returns; but once the child
    has been RUNNING for ``msec`` milliseconds of the robot's clock since the node started it,
    the child is halted and the node FAILS without ticking it again (0: no limit)."""

    def __init__(self, name: str, child: Behaviour, msec: Port[float]) -> None:
        super().__init__(name, child)
        self.msec = msec
        self.started = 0.0
        self.seconds = 0.0

    def initialise(self) -> None:
        self.started, self.seconds = self.now(), self.msec.value(self) / 1000

    def run(self) -> Generator[Behaviour, None, Outcome]:
        if (self.seconds > 0 and self.decorated.status == RUNNING
                and self.since(self.started, self.seconds)):
            halt([self.decorated])
            self.feedback_message = f"timed out after {self.seconds:g} s"
            return FAILURE
        return (yield from tick_child(self.decorated))


class Precondition(BtTick, Decorator):
    """BT.CPP ``Precondition`` (script_precondition.h): ticks the child when the ``if`` script
    is true, else returns ``else`` (FAILURE by default) without ticking it. Once the child has
    been ticked, ``if`` is not evaluated again until the child finishes - and, as in BT.CPP,
    not after the node was halted while the child ran either."""

    def __init__(self, name: str, child: Behaviour, condition: Script,
                 otherwise: Port[StatusName]) -> None:
        super().__init__(name, child)
        self.condition = condition
        self.otherwise = otherwise
        self.child_started = False

    def run(self) -> Generator[Behaviour, None, Outcome]:
        otherwise = as_outcome(self.otherwise.value(self))
        if not self.child_started:
            self.child_started = run_script(self.board, self.condition, condition=True)
            if not self.child_started:
                return otherwise
        result = yield from tick_child(self.decorated)
        if result in (SUCCESS, FAILURE):
            self.child_started = False
        return result


class Loop(BtTick, Decorator):
    """BT.CPP ``LoopInt`` / ``LoopDouble`` / ``LoopString`` / ``LoopBool`` (loop_node.h): each
    tick while the child is not RUNNING, takes the next item off ``queue``, writes it to the
    ``value`` output and ticks the child; RUNNING after each item (FAILURE as soon as the child
    fails); when the queue is empty, ``if_empty`` (SUCCESS by default).

    ``queue`` given as text (``"1;2;3"``) is copied afresh at every activation. A ``{key}``
    queue is read from the blackboard when the node needs an item: a ``collections.deque``
    there is consumed in place (BT.CPP's shared queue: the items are gone from the blackboard);
    a list or tuple, or text, is copied once per activation.
    """

    def __init__(self, name: str, child: Behaviour, queue: Port[list[Any]],
                 if_empty: Port[StatusName], value: str | None, item: type) -> None:
        super().__init__(name, child)
        self.queue = queue
        self.if_empty = if_empty
        self.output = value
        self.item = item
        self.items: deque[Any] | None = None
        self.child_running = False

    def initialise(self) -> None:
        self.child_running = False
        self.items = None if self.queue.key else deque(self.queue.constant or ())

    def _refill(self, key: str) -> None:
        if not self.board.contains(key):
            return
        held = self.board.get(key)
        if isinstance(held, deque):
            self.items = held
        elif self.items is None:
            items = split_queue(held) if isinstance(held, str) else held
            if not isinstance(items, list | tuple):
                raise RuntimeError(f"{self.name}: port 'queue' reads "
                                   f"{self.board.scope.key(key)}, which holds "
                                   f"{type(held).__name__}, not a deque, list, tuple or "
                                   "'a;b;c' text")
            self.items = deque(items)

    def _next(self) -> Any:
        assert self.items is not None
        held = self.items.popleft()
        try:
            return convert(held, self.item)
        except params.TypeMismatch as error:
            raise RuntimeError(f"{self.name}: queue item {held!r} is not {error}") from error

    def run(self) -> Generator[Behaviour, None, Outcome]:
        if not self.child_running:
            if self.queue.key:
                self._refill(self.queue.key)
            if not self.items:
                return as_outcome(self.if_empty.value(self))
            item = self._next()
            if self.output is not None:
                self.board.set(self.output, item)
        result = yield from tick_child(self.decorated)
        self.child_running = result == RUNNING
        return FAILURE if result == FAILURE else RUNNING


class SubTree(BtTick, Decorator):
    """BT.CPP ``SubTree`` (subtree_node.cpp): ticks the root of another BehaviorTree and returns
    its outcome (SKIPPED included); halted, it halts it. The subtree's nodes read and write the
    blackboard in a scope of their own (``ports.Scope``), which the loader made for this
    instance; the SubTree's own condition scripts run in the scope of the tree that holds it.

    Attributes:
        tree_id: the ID of the BehaviorTree it runs.
        ports: its port attributes as written (``{"target": "{goal}", "speed": "3"}``).
        autoremap: BT.CPP's ``_autoremap``.
        namespace: the py_trees namespace of the subtree's own entries.
    """

    def __init__(self, name: str, child: Behaviour, tree_id: str, ports: dict[str, str],
                 autoremap: bool, namespace: str) -> None:
        super().__init__(name, child)
        self.tree_id = tree_id
        self.ports = ports
        self.autoremap = autoremap
        self.namespace = namespace

    def run(self) -> Generator[Behaviour, None, Outcome]:
        return (yield from tick_child(self.decorated))
