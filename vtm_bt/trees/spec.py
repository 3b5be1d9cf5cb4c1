"""The intermediate description of a tree that both file formats are read into, and the kinds.

YAML (``yaml_format``) and BehaviorTree.CPP XML (``xml_format``) files become the same
:class:`TreeSpec` of :class:`NodeSpec` nodes; ``loader`` turns one into py_trees behaviours. Each
node remembers the file and the place (``"line 12"``, or a key path for dict input) it came from,
so that errors found while building still name the file and the line.

:data:`KINDS` is the table of every node kind besides leaves and subtrees: its YAML name, its
options (YAML keys; XML attributes, BT.CPP's port names), how many children it takes and the
BT.CPP tags that spell it in XML. Three families (docs/trees.md):

- py_trees' own nodes, the YAML dialect's original kinds: ``sequence``, ``selector``
  {memory = false}; ``parallel`` {policy, selected, synchronise}; ``inverter``, ``retry``
  {times}, ``repeat`` {times; -1 forever}, ``oneshot`` {policy}, ``failure_is_success``,
  ``success_is_failure``; and ``timeout`` {seconds}, now on the robot's clock. BT.CPP's
  ``Sequence`` / ``ReactiveSequence`` are ``sequence`` with memory true / false.
- BT.CPP 4's built-ins with BT.CPP's semantics (``vtm_bt.trees.nodes``), named by the
  snake_case of their tag (``Fallback`` -> ``fallback``), or, where that is one of the names
  above, of BT.CPP's class (``Parallel`` -> ``parallel_node``, ``Inverter`` ->
  ``inverter_node``, ``Repeat`` -> ``repeat_node``); ``Timeout`` is ``timeout`` with ``msec``.
- Nav2's control nodes with Nav2's semantics (``vtm_bt.trees.nodes.nav2``), named the same
  way: ``pipeline_sequence``, ``recovery_node``, ``round_robin``, ``rate_controller``.

XML's ``<SubTree>`` is no row of the table: it becomes a :data:`SCOPED_SUBTREE` node.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any, Literal, get_origin

from vtm_bt.trees import params
from vtm_bt.trees.nodes.base import StatusName
from vtm_bt.trees.nodes.conditions import CONDITIONS
from vtm_bt.trees.nodes.ports import from_text, reference
from vtm_bt.trees.params import Check

PolicyName = Literal["success_on_all", "success_on_one", "success_on_selected"]
OneShotPolicyName = Literal["on_successful_completion", "on_completion"]
Scalar = str | int | float | bool

REQUIRED: Any = object()
"""Opt.default of an option that must be given."""
ABSENT: Any = object()
"""Opt.default of an option that may be left out, without a value then."""


@dataclass(frozen=True)
class Ref:
    """A ``{key}`` given for a BT.CPP input port: the entry is read at every tick.

    Attributes:
        key: the blackboard name as written (``{=}``: the port's own name), resolved in the
            node's scope when the tree is built (``nodes.ports.Scope``).
    """

    key: str


@dataclass(frozen=True)
class Opt:
    """One option of a kind.

    Attributes:
        hint: the type of its values (checked with ``params.coerce``).
        default: its value when left out, or REQUIRED, or ABSENT.
        check: what a value must also satisfy ("at least 1"), or None.
        role: ``"value"``; ``"port"``, a BT.CPP input port, which may also be a ``{key}``;
            ``"output"``, a BT.CPP output port, which must be a ``{key}``; ``"script"``, a
            script, parsed when the tree loads.
        xml: whether XML files may give it (as an attribute).
        yaml: whether YAML files may give it.
    """

    hint: Any
    default: Any = REQUIRED
    check: Check | None = None
    role: Literal["value", "port", "output", "script"] = "value"
    xml: bool = True
    yaml: bool = True

    def read(self, name: str, value: Any, text: bool) -> Any:
        """Check a value given for the option; return it in the option's type.

        Args:
            name: the option's name (``{=}`` names the entry of that name).
            value: as given: XML attribute text (``text``), or a YAML value.
            text: True for XML: the value is text, converted as BT.CPP converts port text.

        Returns:
            The value; a :class:`Ref` for a ``{key}`` port; the entry's key for an output.

        Raises:
            params.TypeMismatch: wrong type (the message names the type expected).
            OutOfRange: outside ``check``.
        """
        key = reference(value, name)
        if self.role == "output":
            if key is None:
                raise params.TypeMismatch("a {key} naming the entry to write")
            return key
        if key is not None:
            if self.role != "port":
                raise params.TypeMismatch(
                    "a script written out (scripts are parsed when the tree loads, not read "
                    "from the blackboard)" if self.role == "script" else params.describe(self.hint))
            return Ref(key)
        if text or (isinstance(value, str) and get_origin(self.hint) is list):
            checked = from_text(value, self.hint)
        else:
            checked = params.coerce(value, self.hint)
        return self.check(checked) if self.check is not None else checked


def fill_defaults(options: dict[str, Any], given: Mapping[str, Opt],
                  missing: Callable[[str], Exception]) -> None:
    """Add the default of every option of ``given`` left out of ``options``; raise
    ``missing(name)`` (an error in the file's own words) for a required one."""
    for name, opt in given.items():
        if name in options or opt.default is ABSENT:
            continue
        if opt.default is REQUIRED:
            raise missing(name)
        options[name] = opt.default


def port(hint: Any, default: Any = REQUIRED, **extra: Any) -> Opt:
    """A BT.CPP input port (a value, or a ``{key}`` read at every tick)."""
    return Opt(hint, default, role="port", **extra)


COUNT = {"check": params.at_least(-1, "at least -1 (-1: for ever)")}
MSEC = {"check": params.at_least(0, "at least 0 (milliseconds)")}
COUNTED = {"check": params.at_least(0, "at least 0")}
NAMED = {"check": Check(bool, "a non-empty blackboard name")}

Arity = tuple[int, int | None]
"""(fewest, most) children; most None: no limit."""
LEAF_LIKE: Arity = (0, 0)
ONE: Arity = (1, 1)
MANY: Arity = (1, None)


def count_words(arity: Arity, noun: str) -> str:
    """How many children an arity allows, in words: "at least one node", "2 or 3 nodes"."""
    fewest, most = arity
    if most is None:
        count = "at least one" if fewest == 1 else f"at least {fewest}"
    elif fewest == most:
        count = {0: "no", 1: "exactly one"}.get(fewest, f"exactly {fewest}")
    else:
        count = f"{fewest} or {most}" if most == fewest + 1 else f"{fewest} to {most}"
    return f"{count} {noun}" + ("" if count.endswith("one") else "s")


@dataclass(frozen=True)
class Kind:
    """What a node kind takes.

    Attributes:
        options: option name -> Opt.
        children: how many children (LEAF_LIKE, ONE, MANY or an explicit (fewest, most)).
        tags: BT.CPP XML tags that spell this kind -> the options each tag fixes.
        name: the default node name (else the first tag).
    """

    options: dict[str, Opt]
    children: Arity = ONE
    tags: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    name: str = ""

    @property
    def default_name(self) -> str:
        """The name of a node of this kind that the file does not name."""
        return self.name or next(iter(self.tags))

    def given(self, dialect: Literal["xml", "yaml"], tag: str | None = None) -> dict[str, Opt]:
        """The options a dialect may give (for XML: those the tag does not fix)."""
        fixed = self.tags.get(tag, {}) if tag else {}
        return {name: opt for name, opt in self.options.items()
                if getattr(opt, dialect) and name not in fixed}


def _switch(cases: int) -> Kind:
    options = {"variable": port(Scalar)} | {f"case_{i}": port(Scalar, ABSENT)
                                             for i in range(1, cases + 1)}
    return Kind(options, (cases + 1, cases + 1), {f"Switch{cases}": {}})


def _loop(tag: str, item: type) -> Kind:
    queue = port(list[item])  # type: ignore[valid-type]
    return Kind({"queue": queue, "if_empty": port(StatusName, "SUCCESS"),
                 "value": Opt(item, ABSENT, role="output")}, ONE, {tag: {}})


KINDS: dict[str, Kind] = {
    # py_trees' own nodes (the YAML dialect's original kinds)
    "sequence": Kind({"memory": Opt(bool, False, xml=False)}, MANY,
                     {"Sequence": {"memory": True}, "ReactiveSequence": {"memory": False}},
                     name="Sequence"),
    "selector": Kind({"memory": Opt(bool, False)}, MANY, name="Selector"),
    "parallel": Kind({"policy": Opt(PolicyName, "success_on_all"),
                      "selected": Opt(list[str], ABSENT), "synchronise": Opt(bool, ABSENT)},
                     MANY, name="Parallel"),
    "inverter": Kind({}, name="Inverter"),
    "retry": Kind({"times": Opt(int, check=params.at_least(1, "at least 1"))}, name="Retry"),
    "timeout": Kind({"seconds": Opt(float, check=params.above(0), xml=False),
                     "msec": port(int, **MSEC, yaml=False)}, tags={"Timeout": {}}),
    "repeat": Kind({"times": Opt(int, check=Check(lambda t: t >= 1 or t == -1,
                                                  "at least 1 (or -1: forever)"))},
                   name="Repeat"),
    "oneshot": Kind({"policy": Opt(OneShotPolicyName, "on_successful_completion")},
                    name="OneShot"),
    "failure_is_success": Kind({}, name="FailureIsSuccess"),
    "success_is_failure": Kind({}, name="SuccessIsFailure"),
    # BT.CPP 4's built-ins (vtm_bt.trees.nodes)
    "sequence_with_memory": Kind({}, MANY, {"SequenceWithMemory": {}}),
    "async_sequence": Kind({}, MANY, {"AsyncSequence": {}}),
    "fallback": Kind({}, MANY, {"Fallback": {}}),
    "reactive_fallback": Kind({}, MANY, {"ReactiveFallback": {}}),
    "async_fallback": Kind({}, MANY, {"AsyncFallback": {}}),
    "parallel_node": Kind({"success_count": port(int, -1), "failure_count": port(int, 1)},
                          MANY, {"Parallel": {}}),
    "parallel_all": Kind({"max_failures": port(int, 1)}, MANY, {"ParallelAll": {}}),
    "if_then_else": Kind({}, (2, 3), {"IfThenElse": {}}),
    "while_do_else": Kind({}, (2, 3), {"WhileDoElse": {}}),
    **{f"switch{n}": _switch(n) for n in range(2, 7)},
    "try_catch": Kind({"catch_on_halt": port(bool, False)}, (2, None), {"TryCatch": {}}),
    "inverter_node": Kind({}, ONE, {"Inverter": {}}),
    "force_success": Kind({}, ONE, {"ForceSuccess": {}}),
    "force_failure": Kind({}, ONE, {"ForceFailure": {}}),
    "retry_until_successful": Kind({"num_attempts": port(int, **COUNT)}, ONE,
                                   {"RetryUntilSuccessful": {}}),
    "repeat_node": Kind({"num_cycles": port(int, **COUNT)}, ONE, {"Repeat": {}}),
    "keep_running_until_failure": Kind({}, ONE, {"KeepRunningUntilFailure": {}}),
    "run_once": Kind({"then_skip": port(bool, True)}, ONE, {"RunOnce": {}}),
    "delay": Kind({"delay_msec": port(int, **MSEC)}, ONE, {"Delay": {}}),
    "precondition": Kind({"if": Opt(str, role="script"), "else": port(StatusName, "FAILURE")},
                         ONE, {"Precondition": {}}),
    "loop_int": _loop("LoopInt", int),
    "loop_double": _loop("LoopDouble", float),
    "loop_string": _loop("LoopString", str),
    "loop_bool": _loop("LoopBool", bool),
    "always_success": Kind({}, LEAF_LIKE, {"AlwaysSuccess": {}}),
    "always_failure": Kind({}, LEAF_LIKE, {"AlwaysFailure": {}}),
    "sleep": Kind({"msec": port(int, **MSEC)}, LEAF_LIKE, {"Sleep": {}}),
    "set_blackboard": Kind({"value": port(Any), "output_key": port(str, **NAMED)},
                           LEAF_LIKE, {"SetBlackboard": {}}),
    "unset_blackboard": Kind({"key": port(str, **NAMED)}, LEAF_LIKE, {"UnsetBlackboard": {}}),
    "script": Kind({"code": Opt(str, role="script")}, LEAF_LIKE, {"Script": {}}),
    "script_condition": Kind({"code": Opt(str, role="script")}, LEAF_LIKE,
                             {"ScriptCondition": {}}),
    # Nav2's control nodes (vtm_bt.trees.nodes.nav2)
    "pipeline_sequence": Kind({}, MANY, {"PipelineSequence": {}}),
    "recovery_node": Kind({"number_of_retries": port(int, 1, **COUNTED)}, (2, 2),
                          {"RecoveryNode": {}}),
    "round_robin": Kind({"wrap_around": port(bool, False)}, MANY, {"RoundRobin": {}}),
    "rate_controller": Kind({"hz": port(float, 10.0, check=params.above(0))}, ONE,
                            {"RateController": {}}),
}

#: BT.CPP tag -> (kind, the options the tag fixes).
TAGS: dict[str, tuple[str, Mapping[str, Any]]] = {
    tag: (name, fixed) for name, kind in KINDS.items() for tag, fixed in kind.tags.items()}

_NO_UPDATE_COUNT = ("py_trees' blackboard keeps no count of an entry's writes (its activity "
                    "stream is optional, bounded, cleared by vtm-bt's tracer every tick and "
                    "misses Blackboard.set; comparing values misses a write of an equal value)")
#: BT.CPP 4 built-ins vtm-bt refuses: tag -> (YAML spelling, why).
UNSUPPORTED: dict[str, tuple[str, str]] = {
    "WasEntryUpdated": ("was_entry_updated", _NO_UPDATE_COUNT),
    "SkipUnlessUpdated": ("skip_unless_updated", _NO_UPDATE_COUNT),
    "WaitValueUpdate": ("wait_value_update", _NO_UPDATE_COUNT),
}


#: BehaviorTree.CPP 3's names that BT.CPP 4 renamed or dropped (its convert_v3_to_v4.py and
#: bt_factory.cpp) -> what BT.CPP 4 writes instead.
BTCPP3_NAMES: dict[str, str] = {
    "SequenceStar": "SequenceWithMemory",
    "SubTreePlus": "SubTree",
    "RetryUntilSuccesful": "RetryUntilSuccessful",
    "BlackboardCheckInt": "Precondition or ScriptCondition",
    "BlackboardCheckDouble": "Precondition or ScriptCondition",
    "BlackboardCheckString": "Precondition or ScriptCondition",
    "BlackboardCheckBool": "Precondition or ScriptCondition",
}


def unsupported(name: str) -> str | None:
    """The message for a BT.CPP built-in vtm-bt lacks (by tag or YAML spelling), or a BT.CPP 3
    name, else None."""
    for tag, (spelling, why) in UNSUPPORTED.items():
        if name in (tag, spelling):
            return f"BT.CPP built-in {tag} is not supported: {why}"
    if name in BTCPP3_NAMES:
        return (f"a BT.CPP 4 node, got {name}, BT.CPP 3's name: BT.CPP 4 (and vtm-bt) write "
                f"{BTCPP3_NAMES[name]}")
    return None


SUBTREE = "subtree"
"""The YAML ``subtree: {file}``: the other file's root, inlined (an include)."""
SCOPED_SUBTREE = "scoped_subtree"
"""An XML ``<SubTree ID>``: a node of its own over the other tree, with a blackboard scope."""
LEAF = "leaf"

#: Every kind a YAML node key may name besides a leaf.
BUILTIN_KINDS: tuple[str, ...] = (*KINDS, SUBTREE)


@dataclass(frozen=True)
class ScriptSpec:
    """A script written in a file, with where it is written, for errors.

    Attributes:
        option: the option or condition attribute that holds it (``code``, ``_skipIf``).
        source: the script's text.
        file: the file it is written in.
        where: its place there.
        owner: the node that holds it, in the file's words (``<Script>``, ``script``,
            ``leaf 'Detect'``).
    """

    option: str
    source: str
    file: str
    where: str
    owner: str


@dataclass(frozen=True)
class NodeSpec:
    """One node of a tree file, format-independent and not yet built.

    Attributes:
        kind: a key of KINDS, ``"subtree"`` or ``"leaf"``.
        source: the file (or ``<dict>``) the node is written in.
        where: its place there: ``"line 12"`` or a key path.
        name: the ``name:`` given, else None (the builder picks a default).
        options: the kind's options, checked and complete (defaults filled in; ABSENT ones
            left out; ``{key}`` ports as :class:`Ref`; scripts as their text); for a YAML
            subtree ``{"file": path}``; for an XML SubTree ``{"id": tree ID, "ports": {port:
            attribute text}, "autoremap": bool}``, its tree's root the one child.
        children: child nodes (one for a decorator).
        leaf: the leaf name (kind ``"leaf"``).
        params: leaf parameters as written (``class`` included).
        params_are_text: True for XML attributes (strings to convert to the annotated type).
        param_where: parameter or option name -> its place (falls back to ``where``).
        tag: the XML element (``RetryUntilSuccessful``) for XML nodes, so that errors found
            later use XML's words; None for YAML.
        conditions: BT.CPP pre/post-condition scripts (``_skipIf`` ...), in layers: the node's
            own first, then those of a SubTree that was inlined into it.
    """

    kind: str
    source: str
    where: str
    name: str | None = None
    options: dict[str, Any] = field(default_factory=dict)
    children: tuple[NodeSpec, ...] = ()
    leaf: str | None = None
    params: dict[str, Any] = field(default_factory=dict)
    params_are_text: bool = False
    param_where: dict[str, str] = field(default_factory=dict)
    tag: str | None = None
    conditions: tuple[tuple[ScriptSpec, ...], ...] = ()

    def place_of(self, param: str) -> str:
        """Return the place of one parameter (its own line when known)."""
        return self.param_where.get(param, self.where)

    @property
    def class_param(self) -> str:
        """The parameter that picks a leaf's class: ``_class`` in XML (BT.CPP ignores
        attributes that start with ``_``), ``class`` in YAML."""
        return "_class" if self.tag is not None else "class"

    @property
    def owner(self) -> str:
        """The node in the file's words: ``<Timeout>`` (XML), ``timeout`` or ``leaf 'Detect'``."""
        if self.tag is not None:
            return f"<{self.tag}>"
        return self.kind if self.kind != LEAF else f"leaf {self.leaf!r}"

    def label(self, option: str) -> str:
        """An option named in the file's words: ``'msec' of <Timeout>``."""
        return f"'{option}' of {self.owner}"

    def script(self, option: str, source: str) -> ScriptSpec:
        """One of the node's scripts, located."""
        return ScriptSpec(option, source, self.source, self.place_of(option), self.owner)

    def with_conditions(self, items: Mapping[str, Any]) -> NodeSpec:
        """The node with its condition scripts (``_skipIf`` ... among ``items``) as a new
        outermost layer, in BT.CPP's order; the node itself when there are none."""
        layer = tuple(self.script(name, items[name]) for name in CONDITIONS if name in items)
        return replace(self, conditions=(*self.conditions, layer)) if layer else self


@dataclass(frozen=True)
class TreeSpec:
    """A whole tree file.

    Attributes:
        name: the tree's name.
        embodiment: the file's default embodiment, or None.
        blackboard: initial blackboard values, ``"/ns/key" -> value``.
        root: the root node.
        source: the file (or ``<dict>``).
        embodiment_where: the place the file names its embodiment, or None.
        xml: the file is BT.CPP XML (errors about it speak XML).
    """

    name: str
    embodiment: str | None
    blackboard: dict[str, Any]
    root: NodeSpec
    source: str
    embodiment_where: str | None = None
    xml: bool = False
