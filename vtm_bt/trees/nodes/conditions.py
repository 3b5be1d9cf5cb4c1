"""BT.CPP's pre- and post-condition scripts, on any node (tree_node.cpp, ``executeTick``).

Before the node's own tick, while the node is not RUNNING, the preconditions are checked in
BT.CPP's order - ``_failureIf`` (true: FAILURE), ``_successIf`` (true: SUCCESS), ``_skipIf``
(true: SKIPPED), ``_while`` (false: SKIPPED) - and the first that decides replaces the tick (the
node is not ticked). While the node is RUNNING only ``_while`` is checked: false halts the node
and makes it SKIPPED. After a tick (or a precondition) that ends SUCCESS or FAILURE,
``_onSuccess`` or ``_onFailure`` runs, then ``_post``. ``_onHalted`` runs when the node is
halted while RUNNING.

The scripts are attached to the node itself, so that the node reports the status BT.CPP gives
it and the tree keeps the shape of the file: :func:`attach` replaces the node's ``tick`` and
``stop`` by wrappers that run the scripts around the originals. The scripts read and write the
blackboard through a client of the node's own, in the scope of the tree the node is in (a
``<SubTree>``'s own conditions run in the scope of the tree that holds it, as in BT.CPP).
"""

from __future__ import annotations

from collections.abc import Generator, Mapping

from py_trees.behaviour import Behaviour
from py_trees.common import Status

from vtm_bt.trees.nodes.base import (
    FAILURE,
    INVALID,
    RUNNING,
    SKIPPED,
    SUCCESS,
    Outcome,
    mark,
    outcome,
    run_script,
    unmark,
)
from vtm_bt.trees.nodes.ports import ROOT, BlackboardVariables, Scope
from vtm_bt.trees.scripting import Script

#: The preconditions in BT.CPP's order of evaluation, each with (the script result that decides,
#: the outcome it decides).
PRECONDITIONS: dict[str, tuple[bool, Outcome]] = {
    "_failureIf": (True, FAILURE),
    "_successIf": (True, SUCCESS),
    "_skipIf": (True, SKIPPED),
    "_while": (False, SKIPPED),
}
#: The postconditions, in BT.CPP's order of execution (``_onHalted`` runs on halt instead).
POSTCONDITIONS = ("_onSuccess", "_onFailure", "_post", "_onHalted")
CONDITIONS = (*PRECONDITIONS, *POSTCONDITIONS)


class Conditions:
    """The condition scripts of one node, wrapped around its ``tick`` and ``stop``.

    Args:
        node: the node (any py_trees behaviour).
        scripts: condition attribute (``_skipIf``, ...) -> its parsed script.
        scope: the blackboard scope the scripts run in.
    """

    def __init__(self, node: Behaviour, scripts: Mapping[str, Script], scope: Scope = ROOT
                 ) -> None:
        self.node = node
        self.scripts = dict(scripts)
        self.board = BlackboardVariables(scope.client(node, f"{node.name} conditions"), scope)
        self.inner_tick = node.tick
        self.inner_stop = node.stop

    def _run(self, attribute: str, condition: bool = False) -> bool:
        return bool(run_script(self.board, self.scripts[attribute], condition))

    def precondition(self) -> Outcome | None:
        """The outcome a precondition decides now, or None (tick the node)."""
        running = self.node.status == RUNNING
        for attribute, (decides_when, result) in PRECONDITIONS.items():
            if attribute not in self.scripts or (running and attribute != "_while"):
                continue
            if self._run(attribute, condition=True) == decides_when:
                if running:
                    self.node.stop(INVALID)
                return result
        return None

    def postconditions(self, result: Outcome) -> None:
        """Run ``_onSuccess`` / ``_onFailure`` and ``_post`` after a node finished."""
        if result not in (SUCCESS, FAILURE):
            return
        for attribute in ("_onSuccess" if result == SUCCESS else "_onFailure", "_post"):
            if attribute in self.scripts:
                self._run(attribute)

    def tick(self) -> Generator[Behaviour, None, None]:
        """The node's tick, with its preconditions before and its postconditions after."""
        node = self.node
        unmark(node)  # the node's own tick decides, if it runs
        decided = self.precondition()
        if decided is None:
            for visited in self.inner_tick():
                if visited is node:
                    self.postconditions(outcome(node))
                yield visited
            return
        node.status = mark(node, decided)
        self.postconditions(decided)
        yield node

    def stop(self, new_status: Status = INVALID) -> None:
        """The node's stop; ``_onHalted`` after a halt of the RUNNING node."""
        halted = new_status == INVALID and self.node.status == RUNNING
        self.inner_stop(new_status)
        if halted and "_onHalted" in self.scripts:
            self._run("_onHalted")


def attach(node: Behaviour, scripts: Mapping[str, Script], scope: Scope = ROOT) -> Behaviour:
    """Give ``node`` its condition scripts, run in ``scope`` (see the module docstring); return
    the node."""
    conditions = Conditions(node, scripts, scope)
    node.tick = conditions.tick  # type: ignore[method-assign]
    node.stop = conditions.stop  # type: ignore[method-assign]
    return node
