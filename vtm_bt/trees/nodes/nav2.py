"""Nav2's control nodes (``nav2_behavior_tree/plugins``), the ones its recovery trees are made
of: PipelineSequence, RecoveryNode, RoundRobin and RateController.

They are BT.CPP plugins, not BT.CPP built-ins; each class follows the Nav2 source file named in
its docstring (Nav2 main of 2026, on BT.CPP 4), SKIPPED included, on ``base``'s conventions -
but for one thing: when they finish, they set every child IDLE (:func:`reset`), as BT.CPP's
``ControlNode::haltChildren``, which they call, does. vtm-bt's BT.CPP built-ins leave finished
children with their last status, which changes nothing for any node but RateController, whose
timer restarts only when its parent resets it.
"""

from __future__ import annotations

from collections.abc import Generator, Iterable, Sequence

from py_trees.behaviour import Behaviour
from py_trees.common import Status
from py_trees.composites import Composite
from py_trees.decorators import Decorator

from vtm_bt.trees.nodes.base import (
    FAILURE,
    INVALID,
    RUNNING,
    SKIPPED,
    SUCCESS,
    BtTick,
    Outcome,
    RobotClock,
    skipped,
    tick_child,
)
from vtm_bt.trees.nodes.ports import Port


def reset(children: Iterable[Behaviour]) -> None:
    """BT.CPP's ``haltChildren``: halt the running children and set every child IDLE (py_trees'
    INVALID); a finished child is not halted (``resetStatus``: its own state stays)."""
    for child in children:
        if child.status == RUNNING:
            child.stop(INVALID)
        else:
            child.status = INVALID


class PipelineSequence(BtTick, Composite):
    """Nav2 ``PipelineSequence`` (control/pipeline_sequence.cpp): every tick ticks the children
    from the first, moving past those that succeed, and past a RUNNING one that it has already
    got beyond; it returns RUNNING at the first RUNNING child it had not got beyond yet, FAILURE
    at the first failure (halting all), SUCCESS once the last succeeded (halting the rest, e.g.
    a RateController's child still running); all skipped: SKIPPED."""

    def initialise(self) -> None:
        self.reached = 0

    def run(self) -> Generator[Behaviour, None, Outcome]:
        skips = 0
        for index, child in enumerate(self.children):
            result = yield from tick_child(child)
            if result == FAILURE:
                reset(self.children)
                return FAILURE
            skips += result is SKIPPED
            if result == RUNNING and index >= self.reached:
                self.reached = index
                return RUNNING
        reset(self.children)
        return SKIPPED if skips == len(self.children) else SUCCESS


class RecoveryNode(BtTick, Composite):
    """Nav2 ``RecoveryNode`` (control/recovery_node.cpp), two children: the action and its
    recovery. The action's SUCCESS is the node's; when it fails, the recovery runs and, if it
    succeeds, the action is tried again, up to ``number_of_retries`` recoveries; the action
    failing after those, or the recovery failing, is FAILURE. A skipped action makes the node
    SKIPPED, a skipped recovery FAILURE. ``number_of_retries`` is read at every tick."""

    def __init__(self, name: str, children: Sequence[Behaviour],
                 number_of_retries: Port[int]) -> None:
        super().__init__(name, children)
        self.number_of_retries = number_of_retries

    def initialise(self) -> None:
        self.current = self.retries = 0

    def _end(self, result: Outcome) -> Outcome:
        reset(self.children)
        self.initialise()
        return result

    def run(self) -> Generator[Behaviour, None, Outcome]:
        allowed = self.number_of_retries.value(self)
        action, recovery = self.children
        while self.retries <= allowed:
            if self.current == 0:
                result = yield from tick_child(action)
                if result == RUNNING:
                    return RUNNING
                if result != FAILURE or self.retries >= allowed:
                    return self._end(result)
                reset([action])
                self.current = 1
            else:
                result = yield from tick_child(recovery)
                if result == RUNNING:
                    return RUNNING
                if result == FAILURE:
                    return self._end(FAILURE)
                reset([recovery])
                self.current = 0
                if result is SKIPPED:
                    return FAILURE
                self.retries += 1
        return self._end(FAILURE)


class RoundRobin(BtTick, Composite):
    """Nav2 ``RoundRobin`` (control/round_robin_node.cpp): ticks one child after the other,
    each activation going on with the child after the one that last finished: SUCCESS as soon
    as one succeeds; when it fails, the next child is ticked within the same tick; FAILURE when
    every child failed in a row (SKIPPED when all were skipped). After the last child it goes
    on with the first only with ``wrap_around`` (Nav2's default: false; this node, unlike
    Nav2's, also returns the SUCCESS of the last child then)."""

    def __init__(self, name: str, children: Sequence[Behaviour], wrap_around: Port[bool]
                 ) -> None:
        super().__init__(name, children)
        self.wrap_around = wrap_around
        self.current = self.failed = 0

    def stop(self, new_status: Status = INVALID) -> None:
        """Halted, it starts again at the first child (Nav2's ``halt``)."""
        if new_status == INVALID:
            self.current = self.failed = 0
        super().stop(new_status)

    def run(self) -> Generator[Behaviour, None, Outcome]:
        wrap = self.wrap_around.value(self)
        count = len(self.children)
        skips = 0
        while self.failed + skips < count:
            result = yield from tick_child(self.children[self.current])
            if result == RUNNING:
                return RUNNING
            if result == SUCCESS:
                self.failed = 0
                self.current = (self.current + 1) % count
                reset(self.children)
                return SUCCESS
            self.failed += result == FAILURE
            skips += result is SKIPPED
            self.current += 1
            if self.current == count:
                if not wrap:
                    break
                self.current = 0
        all_skipped = skips == count
        self.current = self.failed = 0
        reset(self.children)
        return SKIPPED if all_skipped else FAILURE


class RateController(RobotClock, BtTick, Decorator):
    """Nav2 ``RateController`` (decorator/rate_controller.cpp): ticks its child at most ``hz``
    times a second of the robot's clock: when it starts, while the child runs, and once a
    period has passed since the child last succeeded; in between it returns RUNNING without
    ticking it. A node that finished stays started (BT.CPP's ``isStatusActive``) until it is
    halted or reset (py_trees: stopped with INVALID; :func:`reset`) or skipped, so that
    PipelineSequence, the parent Nav2 gives it, can re-tick it every tick."""

    def __init__(self, name: str, child: Behaviour, hz: Port[float]) -> None:
        super().__init__(name, child)
        self.hz = hz
        self.period = self.start = 0.0
        self.first = True

    def initialise(self) -> None:
        if self.status == INVALID or skipped(self):
            self.period, self.start, self.first = 1.0 / self.hz.value(self), self.now(), True

    def run(self) -> Generator[Behaviour, None, Outcome]:
        due = self.first or self.decorated.status == RUNNING or self.since(self.start,
                                                                            self.period)
        if not due:
            return RUNNING
        self.first = False
        result = yield from tick_child(self.decorated)
        if result == SUCCESS:
            self.start = self.now()
        return result
