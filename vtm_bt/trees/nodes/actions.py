"""BT.CPP 4's actions (``AlwaysSuccess`` / ``AlwaysFailure`` are py_trees' ``Success`` /
``Failure``, see ``vtm_bt.trees.spec``).

Each class follows the BT.CPP header named in its docstring (BT.CPP 4.10).
"""

from __future__ import annotations

from typing import Any

from py_trees.common import Status

from vtm_bt.trees import params
from vtm_bt.trees.nodes.base import FAILURE, RUNNING, SUCCESS, Boarded, RobotClock, run_script
from vtm_bt.trees.nodes.ports import Port, convert
from vtm_bt.trees.scripting import Script


class Sleep(RobotClock, Boarded):
    """BT.CPP ``Sleep`` (sleep_node.cpp): RUNNING until ``msec`` milliseconds of the robot's
    clock have passed since it started, then SUCCESS (0: SUCCESS at once)."""

    def __init__(self, name: str, msec: Port[int]) -> None:
        super().__init__(name)
        self.msec = msec
        self.started = 0.0
        self.seconds = 0.0

    def initialise(self) -> None:
        self.started, self.seconds = self.now(), self.msec.value(self) / 1000

    def update(self) -> Status:
        return SUCCESS if self.since(self.started, self.seconds) else RUNNING


class SetBlackboard(Boarded):
    """BT.CPP ``SetBlackboard`` (set_blackboard_node.h): writes ``value`` to the entry named by
    ``output_key``; SUCCESS. A ``{key}`` value copies that entry (an error if it holds
    nothing). Text written over an entry that holds a number or a boolean is converted to it,
    as BT.CPP converts it to the entry's type."""

    def __init__(self, name: str, value: Port[Any], output_key: Port[str]) -> None:
        super().__init__(name)
        self.value = value
        self.output_key = output_key

    def update(self) -> Status:
        target = self.output_key.value(self)
        source = self.value.key
        if source is not None and not self.board.contains(source):
            raise RuntimeError(f"{self.name}: port 'value' reads {self.board.scope.key(source)}, "
                               "which holds no value")
        new = self.board.get(source) if source is not None else self.value.constant
        current = self.board.get(target) if self.board.contains(target) else None
        if isinstance(new, str) and isinstance(current, bool | int | float):
            try:
                new = convert(new, type(current))
            except params.TypeMismatch as error:
                raise RuntimeError(f"{self.name}: can't write {new!r} over "
                                   f"{self.board.scope.key(target)}, which "
                                   f"holds {current!r} ({error})") from error
        self.board.set(target, new)
        return SUCCESS


class UnsetBlackboard(Boarded):
    """BT.CPP ``UnsetBlackboard`` (unset_blackboard_node.h): removes the entry named by
    ``key``; SUCCESS (also when there was none)."""

    def __init__(self, name: str, key: Port[str]) -> None:
        super().__init__(name)
        self.key = key

    def update(self) -> Status:
        self.board.unset(self.key.value(self))
        return SUCCESS


class ScriptNode(Boarded):
    """BT.CPP ``Script`` (script_node.h): runs ``code``; SUCCESS."""

    def __init__(self, name: str, code: Script) -> None:
        super().__init__(name)
        self.code = code

    def update(self) -> Status:
        run_script(self.board, self.code)
        return SUCCESS


class ScriptCondition(Boarded):
    """BT.CPP ``ScriptCondition`` (script_condition.h): SUCCESS when ``code`` is true, else
    FAILURE."""

    def __init__(self, name: str, code: Script) -> None:
        super().__init__(name)
        self.code = code

    def update(self) -> Status:
        return SUCCESS if run_script(self.board, self.code, condition=True) else FAILURE
