"""How each kind of ``spec.KINDS`` is built into py_trees behaviours: :data:`MAKERS`.

A maker gets the node (for errors that need its places), the node's name, its built children
and its options ready to use: BT.CPP input ports as :class:`~vtm_bt.trees.nodes.ports.Port`,
scripts parsed (:func:`prepare`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import py_trees
from py_trees.behaviour import Behaviour

from vtm_bt.errors import InputError, did_you_mean
from vtm_bt.trees import scripting
from vtm_bt.trees.nodes import actions, conditions, controls, decorators, nav2
from vtm_bt.trees.nodes.ports import ROOT, Port, Scope
from vtm_bt.trees.spec import KINDS, NodeSpec, Ref, ScriptSpec

Maker = Callable[[NodeSpec, str, list[Behaviour], dict[str, Any]], Behaviour]


def parse_script(script: ScriptSpec) -> scripting.Script:
    """Parse a script of the file.

    Raises:
        InputError: at the script's place, naming its attribute and the column of the fault.
    """
    try:
        return scripting.parse(script.source)
    except scripting.ScriptError as error:
        column = f" at column {error.column}" if error.column is not None else ""
        raise InputError(script.file, script.where,
                         f"a valid script for '{script.option}' of {script.owner} "
                         f"({error.reason}{column} of {script.source!r})") from error


def prepare(node: NodeSpec) -> dict[str, Any]:
    """The node's options as its maker takes them: ports as Port, scripts parsed."""
    kind = KINDS[node.kind]
    ready: dict[str, Any] = {}
    for name, value in node.options.items():
        opt = kind.options[name]
        if opt.role == "script":
            ready[name] = parse_script(node.script(name, value))
        elif opt.role == "port" and isinstance(value, Ref):
            ready[name] = Port(name, opt.hint, key=value.key, check=opt.check)
        elif opt.role == "port":
            ready[name] = Port(name, opt.hint, constant=value)
        else:
            ready[name] = value
    return ready


def attach_conditions(node: NodeSpec, behaviour: Behaviour, scope: Scope = ROOT) -> Behaviour:
    """Give a built behaviour the node's pre/post-condition scripts, layer by layer, run in
    ``scope``."""
    for layer in node.conditions:
        conditions.attach(behaviour, {s.option: parse_script(s) for s in layer}, scope)
    return behaviour


def _policy(node: NodeSpec, children: list[Behaviour]) -> py_trees.common.ParallelPolicy.Base:
    policy, opts = node.options["policy"], node.options
    sync = {"synchronise": opts["synchronise"]} if "synchronise" in opts else {}
    if policy != "success_on_selected" and "selected" in opts:
        raise InputError(node.source, node.place_of("selected"),
                         "'selected:' only with policy: success_on_selected")
    if policy == "success_on_all":
        return py_trees.common.ParallelPolicy.SuccessOnAll(**sync)
    if policy == "success_on_one":
        if sync:
            raise InputError(node.source, node.place_of("synchronise"), "'synchronise:' "
                             "only with policy success_on_all or success_on_selected")
        return py_trees.common.ParallelPolicy.SuccessOnOne()
    if not opts.get("selected"):
        raise InputError(node.source, node.where, "'selected:' with a list of child names "
                         "for policy: success_on_selected")
    by_name = {c.name: c for c in children}
    chosen = []
    for wanted in opts["selected"]:
        if wanted not in by_name:
            raise InputError(node.source, node.place_of("selected"), "names of children "
                             f"in 'selected:', got '{wanted}'"
                             + did_you_mean(wanted, list(by_name)))
        chosen.append(by_name[wanted])
    if len(by_name) != len(children):
        raise InputError(node.source, node.where, "children with distinct names for "
                         "policy: success_on_selected")
    return py_trees.common.ParallelPolicy.SuccessOnSelected(children=chosen, **sync)


def _reachable(node: NodeSpec, children: list[Behaviour], options: dict[str, Any],
               *counts: str) -> None:
    """Refuse a constant Parallel count the children cannot reach (BT.CPP: at the first tick)."""
    for name in counts:
        count = options[name].constant
        if count is not None and controls.threshold(count, len(children)) > len(children):
            raise InputError(node.source, node.place_of(name), f"{node.label(name)} at most "
                             f"{len(children)} (the number of children; -1 to "
                             f"-{len(children) + 1} count back from it), got {count}")


def _parallel_node(node: NodeSpec, name: str, children: list[Behaviour],
                   o: dict[str, Any]) -> Behaviour:
    _reachable(node, children, o, "success_count", "failure_count")
    return controls.Parallel(name, children, **o)


def _parallel_all(node: NodeSpec, name: str, children: list[Behaviour],
                  o: dict[str, Any]) -> Behaviour:
    _reachable(node, children, o, "max_failures")
    return controls.ParallelAll(name, children, **o)


def _timeout(node: NodeSpec, name: str, children: list[Behaviour],
             o: dict[str, Any]) -> Behaviour:
    msec = o["msec"] if "msec" in o else Port("msec", float, constant=o["seconds"] * 1000)
    return decorators.Timeout(name, children[0], msec)


def _switch(node: NodeSpec, name: str, children: list[Behaviour],
            o: dict[str, Any]) -> Behaviour:
    cases = [o.get(f"case_{i}") for i in range(1, len(children))]
    return controls.Switch(name, children, o["variable"], cases)


def _loop(item: type) -> Maker:
    return lambda node, name, children, o: decorators.Loop(
        name, children[0], o["queue"], o["if_empty"], o.get("value"), item)


def _control(cls: Callable[..., Behaviour]) -> Maker:
    return lambda node, name, children, o: cls(name, children, **o)


def _decorator(cls: Callable[..., Behaviour]) -> Maker:
    return lambda node, name, children, o: cls(name, children[0], **o)


def _action(cls: Callable[..., Behaviour]) -> Maker:
    return lambda node, name, children, o: cls(name, **o)


MAKERS: dict[str, Maker] = {
    # py_trees' own nodes
    "sequence": lambda node, name, children, o: py_trees.composites.Sequence(
        name, memory=o["memory"], children=children),
    "selector": lambda node, name, children, o: py_trees.composites.Selector(
        name, memory=o["memory"], children=children),
    "parallel": lambda node, name, children, o: py_trees.composites.Parallel(
        name, policy=_policy(node, children), children=children),
    "inverter": _decorator(py_trees.decorators.Inverter),
    "retry": lambda node, name, children, o: py_trees.decorators.Retry(
        name, children[0], num_failures=o["times"]),
    "timeout": _timeout,
    "repeat": lambda node, name, children, o: py_trees.decorators.Repeat(
        name, children[0], num_success=o["times"]),
    "oneshot": lambda node, name, children, o: py_trees.decorators.OneShot(
        name, children[0], policy=py_trees.common.OneShotPolicy[o["policy"].upper()]),
    "failure_is_success": _decorator(py_trees.decorators.FailureIsSuccess),
    "success_is_failure": _decorator(py_trees.decorators.SuccessIsFailure),
    # BT.CPP 4's built-ins
    "sequence_with_memory": _control(controls.SequenceWithMemory),
    "async_sequence": _control(controls.AsyncSequence),
    "fallback": _control(controls.Fallback),
    "reactive_fallback": _control(controls.ReactiveFallback),
    "async_fallback": _control(controls.AsyncFallback),
    "parallel_node": _parallel_node,
    "parallel_all": _parallel_all,
    "if_then_else": _control(controls.IfThenElse),
    "while_do_else": _control(controls.WhileDoElse),
    **{f"switch{n}": _switch for n in range(2, 7)},
    "try_catch": _control(controls.TryCatch),
    "inverter_node": _decorator(decorators.Inverter),
    "force_success": _decorator(decorators.ForceSuccess),
    "force_failure": _decorator(decorators.ForceFailure),
    "retry_until_successful": _decorator(decorators.RetryUntilSuccessful),
    "repeat_node": _decorator(decorators.Repeat),
    "keep_running_until_failure": lambda node, name, children, o: py_trees.decorators.Repeat(
        name, children[0], num_success=-1),
    "run_once": _decorator(decorators.RunOnce),
    "delay": _decorator(decorators.Delay),
    "precondition": lambda node, name, children, o: decorators.Precondition(
        name, children[0], condition=o["if"], otherwise=o["else"]),
    "loop_int": _loop(int),
    "loop_double": _loop(float),
    "loop_string": _loop(str),
    "loop_bool": _loop(bool),
    "always_success": lambda node, name, children, o: py_trees.behaviours.Success(name),
    "always_failure": lambda node, name, children, o: py_trees.behaviours.Failure(name),
    "sleep": _action(actions.Sleep),
    "set_blackboard": _action(actions.SetBlackboard),
    "unset_blackboard": _action(actions.UnsetBlackboard),
    "script": _action(actions.ScriptNode),
    "script_condition": _action(actions.ScriptCondition),
    # Nav2's control nodes
    "pipeline_sequence": _control(nav2.PipelineSequence),
    "recovery_node": _control(nav2.RecoveryNode),
    "round_robin": _control(nav2.RoundRobin),
    "rate_controller": _decorator(nav2.RateController),
}
