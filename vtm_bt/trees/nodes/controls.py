"""BT.CPP 4's control nodes that py_trees has no exact twin for (``Sequence`` and
``ReactiveSequence`` are py_trees' Sequence, see ``vtm_bt.trees.spec``).

Each class follows the BT.CPP source file named in its docstring (BT.CPP 4.10).
"""

from __future__ import annotations

from collections.abc import Generator, Sequence
from typing import ClassVar

from py_trees.behaviour import Behaviour
from py_trees.common import Status
from py_trees.composites import Composite

from vtm_bt.trees.nodes.base import (
    FAILURE,
    INVALID,
    RUNNING,
    SKIPPED,
    SUCCESS,
    BtTick,
    Outcome,
    halt,
    tick_child,
)
from vtm_bt.trees.nodes.ports import Port


class _Chain(BtTick, Composite):
    """Ticks its children in order, moving on while they return ``PASS`` or SKIPPED; the first
    other completed status is the node's. All children passed: ``PASS``; all skipped: SKIPPED.

    ``KEEPS_PLACE``: after that other status, the next tick resumes at the same child instead of
    the first. ``YIELDS``: after a child that finished within the tick it started in, the node
    returns RUNNING and goes on at the next tick (interruptible between children).
    """

    PASS: ClassVar[Status]
    KEEPS_PLACE: ClassVar[bool] = False
    YIELDS: ClassVar[bool] = False

    def __init__(self, name: str, children: Sequence[Behaviour]) -> None:
        super().__init__(name, children)
        self.index = 0
        self.skips = 0

    def initialise(self) -> None:
        self.skips = 0
        if not self.KEEPS_PLACE:
            self.index = 0

    def run(self) -> Generator[Behaviour, None, Outcome]:
        while self.index < len(self.children):
            child = self.children[self.index]
            started_now = child.status != RUNNING
            result = yield from tick_child(child)
            if result == RUNNING:
                return RUNNING
            if result is SKIPPED:
                self.skips += 1
            elif result != self.PASS:
                halt(self.children[self.index:] if self.KEEPS_PLACE else self.children)
                return result
            self.index += 1
            if (self.YIELDS and result is not SKIPPED and started_now
                    and self.index < len(self.children)):
                return RUNNING
        all_skipped = self.skips == len(self.children)
        halt(self.children)
        self.index = self.skips = 0
        return SKIPPED if all_skipped else self.PASS


class Fallback(_Chain):
    """BT.CPP ``Fallback`` (fallback_node.cpp): the first child that does not fail decides;
    resumes a RUNNING child at the next tick without re-ticking the ones before it."""

    PASS = FAILURE


class AsyncFallback(Fallback):
    """BT.CPP ``AsyncFallback``: a Fallback that returns RUNNING after each child that failed
    within one tick, so that its parents can interrupt it between children."""

    YIELDS = True


class SequenceWithMemory(_Chain):
    """BT.CPP ``SequenceWithMemory`` (sequence_with_memory_node.cpp): a Sequence that, after a
    child fails, resumes at that child (not the first) the next time it is ticked, even after
    being halted."""

    PASS = SUCCESS
    KEEPS_PLACE = True


class AsyncSequence(_Chain):
    """BT.CPP ``AsyncSequence``: a Sequence that returns RUNNING after each child that succeeded
    within one tick, so that its parents can interrupt it between children."""

    PASS = SUCCESS
    YIELDS = True


class ReactiveFallback(BtTick, Composite):
    """BT.CPP ``ReactiveFallback`` (reactive_fallback.cpp): every tick starts again at the first
    child; a RUNNING child halts every other child; SUCCESS of any child is the node's."""

    def run(self) -> Generator[Behaviour, None, Outcome]:
        all_skipped = True
        for child in self.children:
            result = yield from tick_child(child)
            all_skipped = all_skipped and result is SKIPPED
            if result == RUNNING:
                halt(c for c in self.children if c is not child)
                return RUNNING
            if result == SUCCESS:
                halt(self.children)
                return SUCCESS
        halt(self.children)
        return SKIPPED if all_skipped else FAILURE


def threshold(count: int, children: int) -> int:
    """A Parallel count as BT.CPP reads it: ``count``, or ``children + 1 + count`` if negative."""
    return max(children + 1 + count, 0) if count < 0 else count


def check_threshold(node: Behaviour, port: str, count: int) -> int:
    """``threshold()``; RuntimeError when the children cannot reach it (BT.CPP's LogicError)."""
    needed = threshold(count, len(node.children))
    if needed > len(node.children):
        raise RuntimeError(f"{node.name}: {port}={count} needs {needed} of "
                           f"{len(node.children)} children")
    return needed


class _Concurrent(BtTick, Composite):
    """Ticks every child that has not finished yet, in order, every tick."""

    def initialise(self) -> None:
        self.finished: set[int] = set()
        self.successes = self.failures = 0


class Parallel(_Concurrent):
    """BT.CPP ``Parallel`` (parallel_node.cpp): SUCCESS once ``success_count`` children
    succeeded, FAILURE once ``failure_count`` failed or success became impossible; a negative
    count means ``children + 1 + count`` (-1: all). The counts are checked after each child, so
    the node can finish before ticking the later children; it then halts the running ones.
    With a negative ``success_count``, skipped children count as successes."""

    def __init__(self, name: str, children: Sequence[Behaviour], success_count: Port[int],
                 failure_count: Port[int]) -> None:
        super().__init__(name, children)
        self.success_count = success_count
        self.failure_count = failure_count

    def run(self) -> Generator[Behaviour, None, Outcome]:
        wanted = self.success_count.value(self)
        needed = check_threshold(self, "success_count", wanted)
        fatal = check_threshold(self, "failure_count", self.failure_count.value(self))
        skips = 0
        for index, child in enumerate(self.children):
            if index not in self.finished:
                result = yield from tick_child(child)
                if result is SKIPPED:
                    skips += 1
                elif result != RUNNING:
                    self.finished.add(index)
                    self.successes += result == SUCCESS
                    self.failures += result == FAILURE
            if self.successes >= needed or (wanted < 0 and self.successes + skips >= needed):
                halt(self.children)
                return SUCCESS
            if len(self.children) - self.failures < needed or self.failures == fatal:
                halt(self.children)
                return FAILURE
        return SKIPPED if skips == len(self.children) else RUNNING


class ParallelAll(_Concurrent):
    """BT.CPP ``ParallelAll`` (parallel_all_node.cpp): runs until every child finished (or was
    skipped); then FAILURE if at least ``max_failures`` failed (negative: ``children + 1 +
    max_failures``), else SUCCESS."""

    def __init__(self, name: str, children: Sequence[Behaviour],
                 max_failures: Port[int]) -> None:
        super().__init__(name, children)
        self.max_failures = max_failures

    def run(self) -> Generator[Behaviour, None, Outcome]:
        fatal = check_threshold(self, "max_failures", self.max_failures.value(self))
        skips = 0
        for index, child in enumerate(self.children):
            if index in self.finished:
                continue
            result = yield from tick_child(child)
            if result is SKIPPED:
                skips += 1
            elif result != RUNNING:
                self.finished.add(index)
                self.failures += result == FAILURE
        if skips == len(self.children):
            return SKIPPED
        if skips + len(self.finished) < len(self.children):
            return RUNNING
        halt(self.children)
        return FAILURE if self.failures >= fatal else SUCCESS


def _refuse_skipped_condition(node: Behaviour) -> RuntimeError:
    """BT.CPP throws when the condition of IfThenElse / WhileDoElse is SKIPPED; so does vtm-bt."""
    return RuntimeError(f"{node.name}: its first child (the condition) was skipped; "
                        f"{type(node).__name__} needs SUCCESS or FAILURE from it")


class IfThenElse(BtTick, Composite):
    """BT.CPP ``IfThenElse`` (if_then_else_node.cpp), 2 or 3 children: the first is the
    condition; SUCCESS ticks the second, FAILURE the third (with two children: FAILURE). Not
    reactive: once a branch runs, the condition is not ticked again until it finishes."""

    def initialise(self) -> None:
        self.branch = 0

    def run(self) -> Generator[Behaviour, None, Outcome]:
        if self.branch == 0:
            condition = yield from tick_child(self.children[0])
            if condition == RUNNING:
                return RUNNING
            if condition is SKIPPED:
                raise _refuse_skipped_condition(self)
            if condition == FAILURE and len(self.children) == 2:
                return FAILURE
            self.branch = 1 if condition == SUCCESS else 2
        result = yield from tick_child(self.children[self.branch])
        if result != RUNNING:
            halt(self.children)
            self.branch = 0
        return result


class WhileDoElse(BtTick, Composite):
    """BT.CPP ``WhileDoElse`` (while_do_else_node.cpp), 2 or 3 children: the reactive
    IfThenElse. The condition is ticked every tick; when it changes, the running branch is
    halted before the other starts. With two children, a failing condition is FAILURE."""

    def run(self) -> Generator[Behaviour, None, Outcome]:
        condition = yield from tick_child(self.children[0])
        if condition == RUNNING:
            return RUNNING
        if condition is SKIPPED:
            raise _refuse_skipped_condition(self)
        branches = self.children[1:]
        if condition == FAILURE and len(branches) == 1:
            result: Outcome = FAILURE
        else:
            chosen = branches[0] if condition == SUCCESS else branches[1]
            halt(b for b in branches if b is not chosen)
            result = yield from tick_child(chosen)
        if result != RUNNING:
            halt(self.children)
        return result


def same_text(variable: str, case: str) -> bool:
    """BT.CPP's ``CheckStringEquality``: equal as text, as integers, or as reals (within
    float32 epsilon)."""
    if variable == case:
        return True
    for kind in (int, float):
        try:
            left, right = kind(variable), kind(case)
        except ValueError:
            continue
        if kind is int and left == right:
            return True
        if kind is float and abs(left - right) <= 1.1920928955078125e-07:
            return True
    return False


def as_text(value: object) -> str:
    """A blackboard value as BT.CPP's ``getInput<std::string>`` gives it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


class Switch(BtTick, Composite):
    """BT.CPP ``Switch2`` ... ``Switch6`` (switch_node.h): ticks the child of the first case
    equal to ``variable`` (compared by :func:`same_text`), else the last child (the default).
    A case or a variable whose entry holds nothing matches nothing. When the match changes, the
    child that was running is halted first. A skipped child makes the node SKIPPED."""

    def __init__(self, name: str, children: Sequence[Behaviour], variable: Port[object],
                 cases: Sequence[Port[object] | None]) -> None:
        super().__init__(name, children)
        self.variable = variable
        self.cases = tuple(cases)
        self.running: Behaviour | None = None

    def initialise(self) -> None:
        self.running = None

    def _match(self) -> Behaviour:
        variable = self.variable.value(self, None)
        if variable is not None:
            for case, child in zip(self.cases, self.children, strict=False):
                value = case.value(self, None) if case is not None else None
                if value is not None and same_text(as_text(variable), as_text(value)):
                    return child
        return self.children[-1]

    def run(self) -> Generator[Behaviour, None, Outcome]:
        chosen = self._match()
        if self.running is not None and self.running is not chosen:
            halt([self.running])
        result = yield from tick_child(chosen)
        self.running = chosen if result == RUNNING else None
        if result not in (RUNNING, SKIPPED):
            halt(self.children)
        return result


class TryCatch(BtTick, Composite):
    """BT.CPP ``TryCatch`` (try_catch_node.cpp), 2 or more children: all but the last run as a
    Sequence (the try block; SUCCESS, or SKIPPED when all were skipped); when one fails, the
    last child (the catch block) runs until it finishes, and the node is then FAILURE whatever
    it returned. ``catch_on_halt``: halted during the try block, the node ticks the catch block
    once (halting it if it is still RUNNING)."""

    def __init__(self, name: str, children: Sequence[Behaviour],
                 catch_on_halt: Port[bool]) -> None:
        super().__init__(name, children)
        self.catch_on_halt = catch_on_halt
        self.index = self.skips = 0
        self.catching = False

    def initialise(self) -> None:
        self.index = self.skips = 0
        self.catching = False

    def run(self) -> Generator[Behaviour, None, Outcome]:
        tries = self.children[:-1]
        while not self.catching and self.index < len(tries):
            result = yield from tick_child(tries[self.index])
            if result == RUNNING:
                return RUNNING
            if result == FAILURE:
                halt(self.children)
                self.catching = True
            else:
                self.index += 1
                self.skips += result is SKIPPED
        if not self.catching:
            halt(self.children)
            return SKIPPED if self.skips == len(tries) else SUCCESS
        if (yield from tick_child(self.children[-1])) == RUNNING:
            return RUNNING
        halt(self.children)
        return FAILURE

    def stop(self, new_status: Status = INVALID) -> None:
        """Halted while the try block runs, with ``catch_on_halt``: tick the catch block first."""
        if (new_status == INVALID and self.status == RUNNING and not self.catching
                and self.catch_on_halt.value(self, False)):
            halt(self.children[:-1])
            catch = self.children[-1]
            for _ in catch.tick():
                pass
            halt([catch])
        super().stop(new_status)
