"""BehaviorTree.CPP 4's built-in nodes, tick by tick, as BT.CPP 4.10's source defines them.

Trees are loaded from XML strings (BT.CPP's tags and ports) with scripted leaves: ``<Step
name="A" play="S;R;F"/>`` returns SUCCESS, then RUNNING, then FAILURE (one status per tick of
it, the last one repeated) and counts its ticks and halts. After each root tick the outcome of
the named nodes is compared with BT.CPP's, written as letters: S success, F failure, R running,
K skipped, - not ticked / halted (INVALID). Expected values cite the BT.CPP source file or test
they come from.
"""

from __future__ import annotations

from collections import deque
from pathlib import Path

import py_trees
import pytest
from py_trees.blackboard import Blackboard
from py_trees.common import Status

from vtm_bt.errors import InputError
from vtm_bt.trees import build_tree, load_tree
from vtm_bt.trees.nodes.base import SKIPPED, outcome
from vtm_bt.trees.spec import KINDS

S, F, R, INV = Status.SUCCESS, Status.FAILURE, Status.RUNNING, Status.INVALID
LETTERS = {S: "S", F: "F", R: "R", INV: "-", SKIPPED: "K"}
PLAY = {"S": S, "F": F, "R": R}


class Step(py_trees.behaviour.Behaviour):
    """A scripted leaf: ``play`` lists its statuses, one per tick, the last one repeated."""

    def __init__(self, name: str, play: str = "S") -> None:
        super().__init__(name)
        self.plan = [PLAY[letter] for letter in play.split(";")]
        self.ticks = 0
        self.halts = 0

    def update(self) -> Status:
        status = self.plan[min(self.ticks, len(self.plan) - 1)]
        self.ticks += 1
        return status

    def terminate(self, new_status: Status) -> None:
        if new_status == INV and self.status == R:
            self.halts += 1


REGISTRIES = {"nao": {"Step": Step}}


class Clock:
    """A driver that is only a clock (``now()``), set by the test."""

    def __init__(self) -> None:
        self.t = 0.0

    def now(self) -> float:
        return self.t


@pytest.fixture(autouse=True)
def clean_blackboard():
    Blackboard.clear()
    yield
    Blackboard.clear()


class Tree:
    """A tree loaded from XML text, ticked by the test."""

    def __init__(self, root: py_trees.behaviour.Behaviour, clock: Clock | None = None) -> None:
        self.root = root
        self.clock = clock or Clock()
        self.tree = py_trees.trees.BehaviourTree(root)
        self.tree.setup(driver=self.clock)
        self.nodes = {node.name: node for node in root.iterate()}

    def tick(self, at: float | None = None) -> str:
        """Tick once (at clock time ``at``); the root's outcome as a letter."""
        if at is not None:
            self.clock.t = at
        self.tree.tick()
        return LETTERS[outcome(self.root)]

    def states(self, *names: str) -> str:
        """The named nodes' outcomes, ``"A=S B=R"``."""
        return " ".join(f"{n}={LETTERS[outcome(self.nodes[n])]}" for n in names)

    def __getitem__(self, name: str) -> py_trees.behaviour.Behaviour:
        return self.nodes[name]

    def board(self, key: str) -> object:
        return Blackboard.get(key)


def xml_tree(tmp_path: Path, body: str) -> Tree:
    path = tmp_path / "t.xml"
    path.write_text(f'<root BTCPP_format="4"><BehaviorTree ID="t">\n{body}\n'
                    "</BehaviorTree></root>")
    return Tree(load_tree(path, REGISTRIES).root)


def xml_error(tmp_path: Path, body: str) -> str:
    with pytest.raises(InputError) as caught:
        xml_tree(tmp_path, body)
    return str(caught.value)


# --- Sequence family -------------------------------------------------------------------------

def test_sequence_moves_past_skipped_children_and_is_skipped_when_all_are(tmp_path) -> None:
    # sequence_node.cpp: SKIPPED -> next child; all skipped -> SKIPPED (gtest_skipping SkipAll);
    # fallback_node.cpp moves past a SKIPPED child too
    t = xml_tree(tmp_path, """<Fallback name="Root">
      <Sequence name="Seq"><Step name="A" _skipIf="true"/><Step name="B" _skipIf="true"/></Sequence>
      <Step name="C" play="F"/></Fallback>""")
    assert t.tick() == "F"
    assert t.states("Seq", "A", "B", "C") == "Seq=K A=K B=K C=F"
    assert (t["A"].ticks, t["B"].ticks) == (0, 0)


def test_sequence_with_memory_resumes_at_the_failed_child(tmp_path) -> None:
    # sequence_with_memory_node.cpp: "DO NOT reset current_child_idx_ on failure"
    t = xml_tree(tmp_path, """<SequenceWithMemory name="Root">
      <Step name="A"/><Step name="B" play="F;S"/><Step name="C"/></SequenceWithMemory>""")
    assert t.tick() == "F"
    assert t.states("A", "B", "C") == "A=S B=F C=-"
    assert t.tick() == "S"  # resumes at B: A is not ticked again
    assert (t["A"].ticks, t["B"].ticks, t["C"].ticks) == (1, 2, 1)
    assert t.tick() == "S"  # all done: starts again at A
    assert t["A"].ticks == 2


def test_sequence_with_memory_keeps_its_place_after_a_halt(tmp_path) -> None:
    t = xml_tree(tmp_path, """<ReactiveFallback name="Root"><Step name="Guard" play="F;F;F;S;F"/>
      <SequenceWithMemory name="Work"><Step name="A" play="F;S"/><Step name="B" play="R"/>
      </SequenceWithMemory></ReactiveFallback>""")
    assert t.tick() == "F"  # A fails
    assert t.tick() == "R"  # resumes at A (succeeds), B runs
    assert t.tick() == "R"
    assert t.tick() == "S"  # Guard succeeds: Work halted (B halted)
    assert t.states("Work", "B") == "Work=- B=-" and t["B"].halts == 1
    assert t.tick() == "R"  # Guard fails again: Work goes on from B, not from A
    assert (t["A"].ticks, t["B"].ticks) == (2, 3)


def test_async_sequence_returns_running_between_children(tmp_path) -> None:
    # sequence_node.cpp (asynch_): RUNNING after a child that succeeded in its first tick
    t = xml_tree(tmp_path, """<AsyncSequence name="Root">
      <Step name="A"/><Step name="B"/><Step name="C"/></AsyncSequence>""")
    assert [t.tick(), t.tick(), t.tick()] == ["R", "R", "S"]
    assert (t["A"].ticks, t["B"].ticks, t["C"].ticks) == (1, 1, 1)


def test_async_fallback_returns_running_between_children(tmp_path) -> None:
    t = xml_tree(tmp_path, """<AsyncFallback name="Root">
      <Step name="A" play="F"/><Step name="B" play="F"/><Step name="C"/></AsyncFallback>""")
    assert [t.tick(), t.tick(), t.tick()] == ["R", "R", "S"]


def test_fallback_resumes_the_running_child(tmp_path) -> None:
    # fallback_node.cpp: the index is kept while RUNNING
    t = xml_tree(tmp_path, """<Fallback name="Root">
      <Step name="A" play="F"/><Step name="B" play="R;S"/></Fallback>""")
    assert t.tick() == "R"
    assert t.tick() == "S"
    assert (t["A"].ticks, t["B"].ticks) == (1, 2)


def test_fallback_of_skipped_children_is_skipped(tmp_path) -> None:
    t = xml_tree(tmp_path, """<Sequence name="Root"><Fallback name="Fb">
      <Step name="A" _skipIf="true"/></Fallback><Step name="B"/></Sequence>""")
    assert t.tick() == "S"
    assert t.states("Fb", "B") == "Fb=K B=S"


def test_reactive_fallback_halts_the_running_child_when_a_higher_one_succeeds(tmp_path) -> None:
    # reactive_fallback.cpp: every tick from the first child; SUCCESS resets the children
    t = xml_tree(tmp_path, """<ReactiveFallback name="Root">
      <Step name="A" play="F;S"/><Step name="B" play="R"/></ReactiveFallback>""")
    assert t.tick() == "R"
    assert t.tick() == "S"
    assert t.states("A", "B") == "A=S B=-" and t["B"].halts == 1


def test_reactive_sequence_of_skipped_children_is_skipped(tmp_path) -> None:
    # reactive_sequence.cpp: all_skipped -> SKIPPED (gtest_skipping ReactiveSingleChild)
    t = xml_tree(tmp_path, """<ReactiveSequence name="Root">
      <AlwaysSuccess _skipIf="true"/></ReactiveSequence>""")
    assert t.tick() == "K"


# --- Parallel ---------------------------------------------------------------------------------

PARALLEL_CASES = [
    # (attributes, children plays, root per tick); parallel_node.cpp, gtest_parallel.cpp
    ('', "S R;S R;R;S", "RRS"),  # -1: all must succeed; finished children are not ticked again
    ('success_count="1"', "R;S R", "RS"),
    ('success_count="2"', "S F R", "F"),  # failure_count defaults to 1
    ('success_count="2" failure_count="2"', "S F R;S", "RS"),  # 3 - 1 failure leaves 2
    ('success_count="3"', "S F R", "F"),  # impossible once one failed
    ('success_count="-2"', "S S F", "S"),  # 3 + 1 - 2 = 2: decided before the third child
    ('failure_count="2"', "F R F", "F"),
    ('failure_count="2" success_count="1"', "F R;R;S F;F", "F"),
    ('success_count="1" failure_count="-1"', "F R;F F", "RF"),  # Threshold_thresholdFneg1
    ('success_count="0"', "R R", "S"),  # a threshold of 0 is met after the first child
]


@pytest.mark.parametrize(("attrs", "plays", "ticks"), PARALLEL_CASES)
def test_parallel_thresholds(tmp_path, attrs: str, plays: str, ticks: str) -> None:
    children = "".join(f'<Step name="C{i}" play="{p}"/>' for i, p in enumerate(plays.split()))
    t = xml_tree(tmp_path, f'<Parallel name="Root" {attrs}>{children}</Parallel>')
    assert "".join(t.tick() for _ in ticks) == ticks


def test_parallel_stops_in_the_middle_and_halts_the_running_children(tmp_path) -> None:
    t = xml_tree(tmp_path, """<Parallel name="Root" success_count="1">
      <Step name="A" play="R"/><Step name="B" play="R;S"/><Step name="C" play="R"/></Parallel>""")
    assert t.tick() == "R"
    assert t.tick() == "S"  # B succeeds: C is not ticked in this tick, A is halted
    assert (t["A"].halts, t["C"].ticks, t["C"].halts) == (1, 1, 1)


def test_parallel_counts_skipped_children_only_for_a_negative_success_count(tmp_path) -> None:
    t = xml_tree(tmp_path, """<Parallel name="Root"><Step name="A"/>
      <Step name="B" _skipIf="true"/></Parallel>""")
    assert t.tick() == "S"
    t = xml_tree(tmp_path, """<Parallel name="Root" success_count="2"><Step name="A"/>
      <Step name="B" _skipIf="true"/></Parallel>""")
    assert [t.tick(), t.tick()] == ["R", "R"]  # B is ticked (and skipped) again and again
    # all skipped: SKIPPED - but with a negative success_count the skips reach it first
    both = '<Step name="A" _skipIf="true"/><Step name="B" _skipIf="true"/>'
    assert xml_tree(tmp_path, f'<Parallel success_count="1">{both}</Parallel>').tick() == "K"
    assert xml_tree(tmp_path, f"<Parallel>{both}</Parallel>").tick() == "S"


def test_parallel_all_runs_every_child_to_the_end(tmp_path) -> None:
    # parallel_all_node.cpp: FAILURE when failures >= max_failures, once all are done
    body = '<Step name="A" play="F"/><Step name="B" play="R;S"/>'
    t = xml_tree(tmp_path, f'<ParallelAll name="Root">{body}</ParallelAll>')
    assert [t.tick(), t.tick()] == ["R", "F"]
    assert t["A"].ticks == 1
    t = xml_tree(tmp_path, f'<ParallelAll name="Root" max_failures="2">{body}</ParallelAll>')
    assert [t.tick(), t.tick()] == ["R", "S"]
    t = xml_tree(tmp_path, f'<ParallelAll name="Root" max_failures="-1">{body}</ParallelAll>')
    assert [t.tick(), t.tick()] == ["R", "S"]  # -1: all 2 must fail


def test_parallel_thresholds_the_children_cannot_reach_are_refused(tmp_path) -> None:
    message = xml_error(tmp_path, '<Parallel success_count="3"><Step/><Step/></Parallel>')
    assert message.endswith("t.xml:line 2: 'success_count' of <Parallel> at most 2 (the number "
                            "of children; -1 to -3 count back from it), got 3")
    assert "'max_failures' of <ParallelAll>" in xml_error(
        tmp_path, '<ParallelAll max_failures="3"><Step/><Step/></ParallelAll>')


# --- IfThenElse, WhileDoElse, Switch, TryCatch --------------------------------------------------

def test_if_then_else_is_not_reactive(tmp_path) -> None:
    # if_then_else_node.cpp: the condition is not ticked while the branch runs
    t = xml_tree(tmp_path, """<IfThenElse name="Root"><Step name="If" play="S;F"/>
      <Step name="Then" play="R;S"/><Step name="Else"/></IfThenElse>""")
    assert [t.tick(), t.tick()] == ["R", "S"]
    assert (t["If"].ticks, t["Else"].ticks) == (1, 0)
    assert t.tick() == "S"  # the condition now fails: the else branch
    assert t.states("If", "Else") == "If=F Else=S"


def test_if_then_else_with_two_children_fails_with_its_condition(tmp_path) -> None:
    t = xml_tree(tmp_path, """<IfThenElse name="Root"><Step name="If" play="F"/>
      <Step name="Then"/></IfThenElse>""")
    assert t.tick() == "F" and t["Then"].ticks == 0
    assert "2 or 3 child nodes in <IfThenElse>, got 1" in xml_error(
        tmp_path, "<IfThenElse><Step/></IfThenElse>")


def test_while_do_else_halts_the_branch_when_the_condition_changes(tmp_path) -> None:
    # while_do_else_node.cpp: the condition every tick; the other branch halted first
    t = xml_tree(tmp_path, """<WhileDoElse name="Root"><Step name="If" play="S;F"/>
      <Step name="Do" play="R"/><Step name="Else" play="R"/></WhileDoElse>""")
    assert t.tick() == "R"
    assert t.tick() == "R"
    assert t.states("Do", "Else") == "Do=- Else=R" and t["Do"].halts == 1


def test_switch_ticks_the_matching_case_or_the_default(tmp_path) -> None:
    # switch_node.h / CheckStringEquality: text, then integer, then real equality
    t = xml_tree(tmp_path, """<Switch3 name="Root" variable="{v}" case_1="1" case_2="42.0"
      case_3="x"><Step name="One"/><Step name="FortyTwo"/><Step name="X"/><Step name="Default"/>
      </Switch3>""")
    Blackboard.set("/v", 42)
    assert t.tick() == "S" and t["FortyTwo"].ticks == 1
    Blackboard.set("/v", "x")
    assert t.tick() == "S" and t["X"].ticks == 1
    Blackboard.unset("/v")
    assert t.tick() == "S" and t["Default"].ticks == 1  # no value: the default


def test_switch_halts_the_running_case_when_the_match_changes(tmp_path) -> None:
    t = xml_tree(tmp_path, """<Switch2 name="Root" variable="{v}" case_1="a" case_2="b">
        <Step name="A" play="R"/><Step name="B" play="R"/><Step name="Default"/></Switch2>""")
    Blackboard.set("/v", "a")
    assert t.tick() == "R"
    Blackboard.set("/v", "b")
    assert t.tick() == "R"
    assert t.states("A", "B") == "A=- B=R" and t["A"].halts == 1
    assert "exactly 3 child nodes in <Switch2>, got 2" in xml_error(
        tmp_path, '<Switch2 variable="{v}"><Step/><Step/></Switch2>')


def test_try_catch_runs_the_catch_block_and_fails(tmp_path) -> None:
    # try_catch_node.cpp: the catch child runs to its end, then FAILURE whatever it returned
    t = xml_tree(tmp_path, """<TryCatch name="Root"><Step name="A"/><Step name="B" play="F"/>
      <Step name="Catch" play="R;S"/></TryCatch>""")
    assert [t.tick(), t.tick()] == ["R", "F"]
    assert (t["A"].ticks, t["B"].ticks, t["Catch"].ticks) == (1, 1, 2)
    t = xml_tree(tmp_path, """<TryCatch name="Root"><Step name="A"/><Step name="B"/>
      <Step name="Catch"/></TryCatch>""")
    assert t.tick() == "S" and t["Catch"].ticks == 0


def test_try_catch_on_halt_ticks_the_catch_block(tmp_path) -> None:
    t = xml_tree(tmp_path, """<ReactiveFallback name="Root"><Step name="Guard" play="F;S"/>
      <TryCatch name="TC" catch_on_halt="true"><Step name="A" play="R"/><Step name="Catch"/>
      </TryCatch></ReactiveFallback>""")
    assert [t.tick(), t.tick()] == ["R", "S"]
    assert (t["A"].halts, t["Catch"].ticks) == (1, 1)


# --- Decorators -------------------------------------------------------------------------------

@pytest.mark.parametrize(("tag", "plays", "ticks"), [
    ("Inverter", "S", "F"), ("Inverter", "F", "S"), ("Inverter", "R;S", "RF"),
    ("ForceSuccess", "F", "S"), ("ForceSuccess", "R;F", "RS"),
    ("ForceFailure", "S", "F"), ("ForceFailure", "R;S", "RF"),
    ("KeepRunningUntilFailure", "S;S;F", "RRF"),  # keep_running_until_failure_node.h
])
def test_simple_decorators(tmp_path, tag: str, plays: str, ticks: str) -> None:
    t = xml_tree(tmp_path, f'<{tag} name="Root"><Step name="A" play="{plays}"/></{tag}>')
    assert "".join(t.tick() for _ in ticks) == ticks


@pytest.mark.parametrize(("tag", "skipped_child"), [
    ("Inverter", "K"), ("ForceSuccess", "K"), ("ForceFailure", "K"),
    ("KeepRunningUntilFailure", "R"),  # returns its own status(): RUNNING
    ("RetryUntilSuccessful num_attempts=\"2\"", "K"), ("Repeat num_cycles=\"2\"", "K"),
])
def test_decorators_with_a_skipped_child(tmp_path, tag: str, skipped_child: str) -> None:
    name = tag.split()[0]
    t = xml_tree(tmp_path, f'<{tag} name="Root"><Step name="A" _skipIf="true"/></{name}>')
    assert t.tick() == skipped_child


def test_retry_loops_within_one_tick(tmp_path) -> None:
    # retry_node.cpp: the while loop ticks a child that fails at once again (RetryTestA)
    t = xml_tree(tmp_path, """<RetryUntilSuccessful name="Root" num_attempts="3">
      <Step name="A" play="F;F;S"/></RetryUntilSuccessful>""")
    assert t.tick() == "S" and t["A"].ticks == 3
    t = xml_tree(tmp_path, """<RetryUntilSuccessful name="Root" num_attempts="2">
      <Step name="A" play="F;F;S"/></RetryUntilSuccessful>""")
    assert t.tick() == "F" and t["A"].ticks == 2
    t = xml_tree(tmp_path, """<RetryUntilSuccessful name="Root" num_attempts="-1">
      <Step name="A" play="F;F;F;F;F;R;S"/></RetryUntilSuccessful>""")
    assert [t.tick(), t.tick()] == ["R", "S"]  # five failures in the first tick
    assert t["A"].ticks == 7


def test_repeat_loops_within_one_tick(tmp_path) -> None:
    # repeat_node.cpp (RepeatTestA): three successes in one tick
    t = xml_tree(tmp_path, """<Repeat name="Root" num_cycles="3">
      <Step name="A"/></Repeat>""")
    assert t.tick() == "S" and t["A"].ticks == 3
    t = xml_tree(tmp_path, """<Repeat name="Root" num_cycles="3">
      <Step name="A" play="S;R;S;S;F"/></Repeat>""")
    assert [t.tick(), t.tick()] == ["R", "S"]  # S, R | S, S
    assert t.tick() == "F"  # a new activation: the fifth tick of A fails
    t = xml_tree(tmp_path, """<Repeat name="Root" num_cycles="{n}">
      <Step name="A"/></Repeat>""")
    Blackboard.set("/n", 2)
    assert t.tick() == "S" and t["A"].ticks == 2


def test_run_once_skips_after_the_first_run(tmp_path) -> None:
    # run_once_node.h; gtest_decorator RunOnce: TestA once, TestB every time
    t = xml_tree(tmp_path, """<Sequence name="Root"><RunOnce name="Once">
      <Step name="A" play="R;F"/></RunOnce><Step name="B"/></Sequence>""")
    assert [t.tick(), t.tick()] == ["R", "F"]
    assert [t.tick(), t.tick()] == ["S", "S"]
    assert t.states("Once") == "Once=K"
    assert (t["A"].ticks, t["B"].ticks) == (2, 2)
    t = xml_tree(tmp_path, """<RunOnce name="Root" then_skip="false">
      <Step name="A" play="F;S"/></RunOnce>""")
    assert [t.tick(), t.tick(), t.tick()] == ["F", "F", "F"] and t["A"].ticks == 1


def test_delay_waits_on_the_robot_clock(tmp_path) -> None:
    # delay_node.cpp: RUNNING until delay_msec passed, then the child's status
    t = xml_tree(tmp_path, """<Delay name="Root" delay_msec="500">
      <Step name="A" play="R;S"/></Delay>""")
    assert [t.tick(at=0.0), t.tick(at=0.4)] == ["R", "R"] and t["A"].ticks == 0
    assert [t.tick(at=0.5), t.tick(at=0.6)] == ["R", "S"] and t["A"].ticks == 2
    assert t.tick(at=0.7) == "R" and t["A"].ticks == 2  # the next activation waits again


def test_timeout_fails_on_the_robot_clock_and_halts_the_child(tmp_path) -> None:
    # timeout_node.cpp: the child halted once msec passed, FAILURE without ticking it
    t = xml_tree(tmp_path, """<Timeout name="Root" msec="1000">
      <Step name="A" play="R"/></Timeout>""")
    assert [t.tick(at=10.0), t.tick(at=10.5), t.tick(at=10.999)] == ["R", "R", "R"]
    assert t.tick(at=11.0) == "F"
    assert (t["A"].ticks, t["A"].halts) == (3, 1)
    t = xml_tree(tmp_path, """<Timeout name="Root" msec="1000">
      <Step name="A" play="R;S"/></Timeout>""")
    assert [t.tick(at=0.0), t.tick(at=5.0)] == ["R", "F"]  # time is up before the tick


def test_yaml_timeout_counts_the_robot_clock_too() -> None:
    doc = {"root": {"timeout": {"seconds": 1.5, "child": {"Step": {"play": "R"}}}}}
    t = Tree(build_tree(doc, REGISTRIES).root)
    assert [t.tick(at=0.0), t.tick(at=1.4), t.tick(at=1.5)] == ["R", "R", "F"]


def test_sleep_counts_the_robot_clock(tmp_path) -> None:
    # sleep_node.cpp: msec 0 -> SUCCESS at once
    t = xml_tree(tmp_path, '<Sleep name="Root" msec="300"/>')
    assert [t.tick(at=1.0), t.tick(at=1.2), t.tick(at=1.3)] == ["R", "R", "S"]
    assert xml_tree(tmp_path, '<Sleep name="Root" msec="0"/>').tick() == "S"


def test_precondition_checks_its_condition_once_per_run(tmp_path) -> None:
    # script_precondition.h (ChecksConditionOnce): not re-evaluated while the child runs
    t = xml_tree(tmp_path, """<Precondition name="Root" if="a == 1" else="SKIPPED">
        <Sequence name="Body"><Script code="a := 2"/><Step name="A" play="R;S"/></Sequence>
      </Precondition>""")
    Blackboard.set("/a", 1)
    assert [t.tick(), t.tick()] == ["R", "S"]
    assert t.tick() == "K" and t["A"].ticks == 2  # a == 2 now: else="SKIPPED"
    t = xml_tree(tmp_path, '<Precondition name="Root" if="false"><Step/></Precondition>')
    assert t.tick() == "F"  # else defaults to FAILURE


def test_loop_int_pops_one_item_per_tick(tmp_path) -> None:
    # loop_node.h (StaticIntQueue): RUNNING after each item, if_empty when the queue is done
    t = xml_tree(tmp_path, """<Sequence name="Root"><Script code="sum := 0"/>
      <LoopInt name="Loop" queue="1;2;3" value="{v}"><Script code="sum += v"/></LoopInt>
      </Sequence>""")
    assert [t.tick(), t.tick(), t.tick(), t.tick()] == ["R", "R", "R", "S"]
    assert t.board("/sum") == 6
    assert [t.tick(), t.tick(), t.tick(), t.tick()] == ["R", "R", "R", "S"]  # copied afresh
    assert t.board("/sum") == 6


@pytest.mark.parametrize(("if_empty", "result"), [("SUCCESS", "S"), ("FAILURE", "F"),
                                                  ("SKIPPED", "K")])
def test_loop_of_an_empty_queue_returns_if_empty(tmp_path, if_empty: str, result: str) -> None:
    t = xml_tree(tmp_path, f"""<LoopString name="Root" queue="" if_empty="{if_empty}">
      <Step name="A"/></LoopString>""")
    assert t.tick() == result and t["A"].ticks == 0


def test_loop_stops_when_the_child_fails(tmp_path) -> None:
    t = xml_tree(tmp_path, """<LoopDouble name="Root" queue="0.5;1.5;2.5" value="{x}">
      <ScriptCondition code="x &lt; 1"/></LoopDouble>""")
    assert [t.tick(), t.tick()] == ["R", "F"]
    assert t.board("/x") == 1.5


def test_loop_consumes_a_deque_on_the_blackboard_and_copies_a_list(tmp_path) -> None:
    # loop_node.h (DynamicQueueFromBlackboard, VectorInput_Issue969)
    t = xml_tree(tmp_path, """<LoopBool name="Root" queue="{q}" value="{b}">
      <ScriptCondition code="b"/></LoopBool>""")
    shared = deque([True, "true", "1"])
    Blackboard.set("/q", shared)
    assert [t.tick(), t.tick(), t.tick(), t.tick()] == ["R", "R", "R", "S"]
    assert not shared  # consumed in place
    Blackboard.set("/q", [True, True])
    assert [t.tick(), t.tick(), t.tick()] == ["R", "R", "S"]
    assert Blackboard.get("/q") == [True, True]
    Blackboard.set("/q", "true;false")
    assert [t.tick(), t.tick()] == ["R", "F"]


# --- Actions ----------------------------------------------------------------------------------

def test_always_success_and_failure(tmp_path) -> None:
    assert xml_tree(tmp_path, "<AlwaysSuccess/>").tick() == "S"
    assert xml_tree(tmp_path, "<AlwaysFailure/>").tick() == "F"
    assert xml_tree(tmp_path, '<Action ID="AlwaysFailure"/>').tick() == "F"  # generic spelling


def test_set_and_unset_blackboard(tmp_path) -> None:
    # set_blackboard_node.h: text, a copy of {key}, text converted to the entry's type
    t = xml_tree(tmp_path, """<Sequence name="Root">
      <SetBlackboard value="42" output_key="text"/>
      <Script code="n := 1"/><SetBlackboard value="42" output_key="n"/>
      <SetBlackboard value="{n}" output_key="copy"/>
      <SetBlackboard value="kitchen" output_key="/nav/target"/>
      <UnsetBlackboard key="gone"/></Sequence>""")
    Blackboard.set("/gone", 1)
    assert t.tick() == "S"
    assert (t.board("/text"), t.board("/n"), t.board("/copy")) == ("42", 42, 42)
    assert t.board("/nav/target") == "kitchen" and not Blackboard.exists("/gone")
    t = xml_tree(tmp_path, '<SetBlackboard value="{missing}" output_key="x"/>')
    with pytest.raises(RuntimeError, match=r"port 'value' reads /missing, which holds no value"):
        t.tick()


def test_script_and_script_condition(tmp_path) -> None:
    t = xml_tree(tmp_path, """<Sequence name="Root"><Script code="a := 2; b := a * 3"/>
      <ScriptCondition name="C" code="b == 6 &amp;&amp; a &lt; b"/></Sequence>""")
    assert t.tick() == "S" and t.board("/b") == 6
    t = xml_tree(tmp_path, '<ScriptCondition code="1 &gt; 2"/>')
    assert t.tick() == "F"
    t = xml_tree(tmp_path, '<Script name="S" code="x = 1"/>')
    with pytest.raises(RuntimeError, match=r"S: script 'x = 1': .*doesn't exist yet"):
        t.tick()


# --- Pre- and post-conditions -------------------------------------------------------------------

def test_preconditions_in_bt_cpp_order(tmp_path) -> None:
    # tree_node.cpp checkPreConditions: _failureIf, _successIf, _skipIf, _while
    body = ('<Step name="A" _successIf="A==2" _failureIf="A!=1" _skipIf="A==1" '
            '_onSuccess="done := true"/>')
    for a, result, ticks in ((1, "K", 0), (2, "F", 0), (3, "F", 0)):
        t = xml_tree(tmp_path, body)
        Blackboard.set("/A", a)
        assert (t.tick(), t["A"].ticks) == (result, ticks)
    t = xml_tree(tmp_path, '<Step name="A" _successIf="true" _onSuccess="done := true"/>')
    assert t.tick() == "S" and t["A"].ticks == 0 and t.board("/done") is True


def test_preconditions_are_not_checked_while_running(tmp_path) -> None:
    # gtest_preconditions Issue615_NoSkipWhenRunning_B
    t = xml_tree(tmp_path, '<Step name="A" play="R" _skipIf="check == false"/>')
    Blackboard.set("/check", False)
    assert t.tick() == "K"
    Blackboard.set("/check", True)
    assert t.tick() == "R"
    Blackboard.set("/check", False)
    assert t.tick() == "R"


def test_while_halts_a_running_node_and_runs_on_halted(tmp_path) -> None:
    # gtest_preconditions WhileCallsOnHalt; gtest_skipping WhileSkip
    t = xml_tree(tmp_path, """<Sequence name="Root">
      <Step name="A" play="R" _while="a == 1" _onHalted="b := 69"/></Sequence>""")
    Blackboard.set("/a", 1)
    assert t.tick() == "R" and not Blackboard.exists("/b")
    Blackboard.set("/a", 0)
    assert t.tick() == "K"
    assert t["A"].halts == 1 and t.board("/b") == 69
    assert t.tick() == "K" and t["A"].ticks == 1  # false while idle: skipped, not ticked


def test_post_conditions_run_after_each_attempt(tmp_path) -> None:
    # gtest_postconditions Issue539: x == 5 and y == 5 after five attempts in one tick
    t = xml_tree(tmp_path, """<Sequence name="Root"><Script code="x := 0; y := 0"/>
      <RetryUntilSuccessful num_attempts="5">
        <AlwaysFailure _onFailure="x += 1" _post="y += 1"/></RetryUntilSuccessful></Sequence>""")
    assert t.tick() == "F"
    assert (t.board("/x"), t.board("/y")) == (5, 5)


def test_on_halted_runs_when_a_parallel_halts_a_running_child(tmp_path) -> None:
    # gtest_postconditions Issue601: halted, so 'halted' and not 'post'
    t = xml_tree(tmp_path, """<Sequence name="Root"><Script code="test := 'start'"/>
      <Parallel failure_count="1" success_count="-1">
        <Sleep msec="1000" _onHalted="test = 'halted'" _post="test = 'post'"/>
        <AlwaysFailure/></Parallel></Sequence>""")
    assert t.tick() == "F" and t.board("/test") == "halted"


def test_skip_if_and_on_success_chain_over_ticks(tmp_path) -> None:
    # gtest_preconditions Issue533
    t = xml_tree(tmp_path, """<Sequence name="Root"><Step name="A" _skipIf="A!=1"/>
      <Step name="B" _skipIf="A!=2" _onSuccess="A=1"/>
      <Step name="C" _skipIf="A!=3" _onSuccess="A=2"/></Sequence>""")
    Blackboard.set("/A", 3)
    counts = []
    for _ in range(3):
        t.tick()
        counts.append((t["A"].ticks, t["B"].ticks, t["C"].ticks))
    assert counts == [(0, 0, 1), (0, 1, 1), (1, 1, 1)]


def test_conditions_on_a_subtree(tmp_path) -> None:
    # gtest_skipping SkipSubtree
    path = tmp_path / "sub.xml"
    path.write_text("""<root BTCPP_format="4" main_tree_to_execute="main">
      <BehaviorTree ID="main"><Sequence name="Root"><Step name="A"/>
        <Script code="data := true"/><SubTree ID="sub" _skipIf="data"/></Sequence></BehaviorTree>
      <BehaviorTree ID="sub"><Step name="B" _skipIf="false"/></BehaviorTree></root>""")
    t = Tree(load_tree(path, REGISTRIES).root)
    assert t.tick() == "S" and (t["A"].ticks, t["B"].ticks) == (1, 0)


def test_conditions_on_a_yaml_subtree_are_errors_of_the_including_file(tmp_path) -> None:
    (tmp_path / "sub.yaml").write_text("root:\n  Step: {name: B}\n")
    main = tmp_path / "main.yaml"
    main.write_text("root:\n  sequence:\n    children:\n      - Step: {name: A}\n"
                    "      - subtree: {file: sub.yaml, _skipIf: 'done'}\n")
    t = Tree(load_tree(main, REGISTRIES).root)
    Blackboard.set("/done", True)
    assert t.tick() == "S" and (t["A"].ticks, t["B"].ticks) == (1, 0)
    main.write_text("root:\n  subtree: {file: sub.yaml, _skipIf: 'done =='}\n")
    with pytest.raises(InputError, match=rf"^{main}:line 2: a valid script for '_skipIf' of "
                                         r"subtree \(expected an expression"):
        load_tree(main, REGISTRIES)


def test_conditions_in_yaml() -> None:
    doc = {"root": {"sequence": {"name": "Root", "memory": True, "children": [
        {"script": {"code": "n := 3"}},
        {"Step": {"name": "A", "_skipIf": "n > 2", "_post": "seen := true"}},
        {"Step": {"name": "B", "_onSuccess": "seen := 'B'"}}]}}}
    t = Tree(build_tree(doc, REGISTRIES).root)
    assert t.tick() == "S" and t.states("A", "B") == "A=K B=S" and t.board("/seen") == "B"


def test_attributes_bt_cpp_ignores_are_ignored_but_condition_typos_refused(tmp_path) -> None:
    # xml_parsing.cpp: a name that is no valid port name goes to other_attributes, unused
    t = xml_tree(tmp_path, '<Sequence name="Root" _uid="7" _fullpath="x"><Step _id="3"/>'
                           "</Sequence>")
    assert t.tick() == "S"
    message = xml_error(tmp_path, '<Step _skipif="true"/>')
    assert message.endswith("line 2: a condition attribute among _failureIf, _successIf, "
                            "_skipIf, _while, _onSuccess, _onFailure, _post, _onHalted, got "
                            "'_skipif' (did you mean '_skipIf'?)")


# --- Errors at load ---------------------------------------------------------------------------

@pytest.mark.parametrize(("body", "expected"), [
    ('<RetryUntilSuccessful><Step/></RetryUntilSuccessful>',
     "a num_attempts attribute on <RetryUntilSuccessful>"),
    ('<RetryUntilSuccessful num_attempts="x"><Step/></RetryUntilSuccessful>',
     "an integer for 'num_attempts' of <RetryUntilSuccessful>, got 'x'"),
    ('<Repeat num_cycles="-2"><Step/></Repeat>',
     "'num_cycles' of <Repeat> at least -1 (-1: for ever), got '-2'"),
    ('<Delay delay_msec="-5"><Step/></Delay>',
     "'delay_msec' of <Delay> at least 0 (milliseconds), got '-5'"),
    ('<RunOnce then_skip="yes"><Step/></RunOnce>',
     "true or false for 'then_skip' of <RunOnce>, got 'yes'"),
    ('<Precondition if="a ==" else="DONE"><Step/></Precondition>',
     "one of SUCCESS, FAILURE, SKIPPED, RUNNING for 'else' of <Precondition>, got 'DONE'"),
    ('<Precondition if="a == " ><Step/></Precondition>', "a valid script for 'if' of "
     "<Precondition> (expected an expression after '==' but the script ends at column 6 of "
     "'a == ')"),
    ('<Script code="{code}"/>', "a script written out (scripts are parsed when the tree "
     "loads, not read from the blackboard) for 'code' of <Script>, got '{code}'"),
    ("<Script/>", "a code attribute on <Script>"),
    ('<LoopInt queue="1;x"><Step/></LoopInt>',
     "a ';'-separated list of integers for 'queue' of <LoopInt>, got '1;x'"),
    ('<LoopInt queue="1" value="v"><Step/></LoopInt>',
     "a {key} naming the entry to write for 'value' of <LoopInt>, got 'v'"),
    ('<Sleep msec="5" mesc="5"/>', "an attribute of <Sleep> among name, msec, got 'mesc'"),
    ('<Sleep msec="5"><Step/></Sleep>', "no child nodes in <Sleep>, got 1"),
    ('<Inverter><Step/><Step/></Inverter>', "exactly one child node in <Inverter>, got 2"),
    ("<WasEntryUpdated entry='{x}'/>", "BT.CPP built-in WasEntryUpdated is not supported: "
     "py_trees' blackboard keeps no count of an entry's writes ("),
    ("<SkipUnlessUpdated entry='{x}'><Step/></SkipUnlessUpdated>",
     "BT.CPP built-in SkipUnlessUpdated is not supported"),
    ('<Step _skipIf="1 +"/>', "a valid script for '_skipIf' of <Step> ("),
    ('<Action/>', "an ID attribute naming the node on <Action>"),
])
def test_bad_built_ins_are_one_error_with_the_line(tmp_path, body: str, expected: str) -> None:
    message = xml_error(tmp_path, body)
    assert message.startswith(f"{tmp_path / 't.xml'}:line 2: "), message
    assert expected in message, message


def test_a_port_read_from_the_blackboard_is_checked_at_the_tick(tmp_path) -> None:
    t = xml_tree(tmp_path, '<Repeat num_cycles="{n}"><Step/></Repeat>')
    Blackboard.set("/n", "many")
    with pytest.raises(RuntimeError, match=r"port 'num_cycles' needs int, /n holds 'many'"):
        t.tick()
    Blackboard.set("/n", -3)
    with pytest.raises(RuntimeError, match=r"needs at least -1 \(-1: for ever\), /n holds -3"):
        t.tick()


# --- The robot's clock in the simulator -------------------------------------------------------

@pytest.mark.parametrize("fmt", ["yaml", "xml"])
def test_timeout_around_a_nao_look_around_fails_at_1_5_simulated_seconds(harness, tmp_path,
                                                                         fmt: str) -> None:
    # The Nao's look-around takes about 7.5 simulated s; the harness ticks every 0.05 s, so
    # tick k runs at simulated time (k - 1) * 0.05 and the 1.5 s are up at tick 31, however
    # fast or slow the machine runs the simulation.
    if fmt == "yaml":
        tree: object = {"embodiment": "nao", "root": {"timeout": {
            "name": "Limit", "seconds": 1.5, "child": {"LookAround": {}}}}}
    else:
        tree = tmp_path / "limit.xml"
        tree.write_text('<root BTCPP_format="4" embodiment="nao"><BehaviorTree ID="t">'
                        '<Timeout name="Limit" msec="1500"><LookAround/></Timeout>'
                        "</BehaviorTree></root>")
    h = harness(tree)
    for tick in range(1, 31):
        h.tick()
        assert (h.status("Limit"), h.status("LookAround")) == (R, R), f"tick {tick}"
    assert h.driver.now() == pytest.approx(1.5)
    h.tick()  # tick 31, at 1.5 s
    assert (h.status("Limit"), h.status("LookAround")) == (F, INV)
    assert h.node("Limit").feedback_message == "timed out after 1.5 s"


# --- YAML spellings -----------------------------------------------------------------------------

YAML_SAMPLES = {
    # kind: (options as YAML values, the same as XML attribute text)
    "parallel_node": ({"success_count": 1, "failure_count": -1},
                      'success_count="1" failure_count="-1"'),
    "parallel_all": ({"max_failures": -1}, 'max_failures="-1"'),
    "timeout": ({"seconds": 0.25}, 'msec="250"'),
    **{f"switch{n}": ({"variable": "{v}", "case_1": 1, "case_2": "b"},
                      'variable="{v}" case_1="1" case_2="b"') for n in range(2, 7)},
    "try_catch": ({"catch_on_halt": True}, 'catch_on_halt="true"'),
    "retry_until_successful": ({"num_attempts": "{n}"}, 'num_attempts="{n}"'),
    "repeat_node": ({"num_cycles": 3}, 'num_cycles="3"'),
    "run_once": ({"then_skip": False}, 'then_skip="false"'),
    "delay": ({"delay_msec": 250}, 'delay_msec="250"'),
    "precondition": ({"if": "a > 1", "else": "SKIPPED"}, 'if="a &gt; 1" else="SKIPPED"'),
    "loop_int": ({"queue": [1, 2], "value": "{v}"}, 'queue="1;2" value="{v}"'),
    "loop_double": ({"queue": "0.5;1", "if_empty": "FAILURE"}, 'queue="0.5;1" if_empty="FAILURE"'),
    "loop_string": ({"queue": "{q}"}, 'queue="{q}"'),
    "loop_bool": ({"queue": [True]}, 'queue="true"'),
    "sleep": ({"msec": 20}, 'msec="20"'),
    "set_blackboard": ({"value": "42", "output_key": "k"}, 'value="42" output_key="k"'),
    "unset_blackboard": ({"key": "k"}, 'key="k"'),
    "script": ({"code": "x := 1"}, 'code="x := 1"'),
    "script_condition": ({"code": "x == 1"}, 'code="x == 1"'),
}


def describe(node: py_trees.behaviour.Behaviour) -> tuple:
    """A node's class, its ports and scripts (by value) and its children, recursively."""
    def value(v: object) -> object:
        if hasattr(v, "hint"):  # a Port
            return ("port", v.key, v.constant)
        return ("script", v.source) if hasattr(v, "source") else v
    fields = {k: value(v) for k, v in vars(node).items()
              if hasattr(v, "hint") or hasattr(v, "source") or k in ("item", "output")}
    return type(node).__name__, fields, tuple(describe(c) for c in node.children)


@pytest.mark.parametrize("kind", [k for k, spec in KINDS.items() if spec.tags
                                  and k != "sequence"])
def test_every_built_in_has_a_yaml_spelling(tmp_path, kind: str) -> None:
    spec = KINDS[kind]
    options, attributes = YAML_SAMPLES.get(kind, ({}, ""))
    count = spec.children[0]
    yaml_children = [{"Step": {"name": f"C{i}"}} for i in range(count)]
    link = {} if count == 0 else (
        {"child": yaml_children[0]} if spec.children == (1, 1) else {"children": yaml_children})
    from_yaml = build_tree({"root": {kind: {"name": "N", **options, **link}}}, REGISTRIES).root
    (tag,) = spec.tags
    children = "".join(f'<Step name="C{i}"/>' for i in range(count))
    from_xml = xml_tree(tmp_path, f'<{tag} name="N" {attributes}>{children}</{tag}>').root
    assert describe(from_yaml) == describe(from_xml)


# --- SKIPPED as py_trees sees it ----------------------------------------------------------------

def test_a_skipped_node_reports_success_to_py_trees_with_a_flag(tmp_path) -> None:
    # BT.CPP parents move past a skipped child; py_trees' own selector sees the SUCCESS
    doc = {"root": {"sequence": {"name": "Root", "children": [
        {"selector": {"name": "PySelector", "children": [
            {"Step": {"name": "A", "_skipIf": "true"}}, {"Step": {"name": "B"}}]}},
        {"fallback": {"name": "BtFallback", "children": [
            {"Step": {"name": "C", "_skipIf": "true"}}, {"Step": {"name": "D", "play": "F"}}]}},
    ]}}}
    t = Tree(build_tree(doc, REGISTRIES).root)
    assert t.tick() == "F"
    a = t["A"]
    assert (a.status, a.bt_skipped, a.feedback_message) == (S, True, "skipped")
    assert t.states("PySelector", "B", "BtFallback", "D") == "PySelector=S B=- BtFallback=F D=F"


def test_a_sequence_decided_by_its_precondition_is_not_skipped(tmp_path) -> None:
    t = xml_tree(tmp_path, """<Sequence name="Root" _successIf="done">
      <Step name="A" _skipIf="true"/></Sequence>""")
    Blackboard.set("/done", False)
    assert t.tick() == "K"  # its only child skipped
    Blackboard.set("/done", True)
    assert t.tick() == "S"  # _successIf: SUCCESS, whatever its children did before


@pytest.mark.parametrize(("node", "where", "expected"), [
    ({"retry_until_successful": {"child": {"Step": {}}}}, "",
     "'num_attempts:' for retry_until_successful"),
    ({"repeat_node": {"num_cycles": -2, "child": {"Step": {}}}}, ".num_cycles",
     "'num_cycles' of repeat_node at least -1 (-1: for ever), got -2"),
    ({"run_once": {"then_skip": "no", "child": {"Step": {}}}}, ".then_skip",
     "expected bool for 'then_skip' of run_once, got str 'no'"),
    ({"if_then_else": {"children": [{"Step": {}}]}}, ".children",
     "'children:' with a list of 2 or 3 nodes under if_then_else, got 1"),
    ({"sleep": {"msec": 5, "child": {"Step": {}}}}, ".child",
     "an option of sleep among name, msec, got 'child'"),
    ({"loop_int": {"queue": "1;a", "child": {"Step": {}}}}, ".queue",
     "expected a list of int for 'queue' of loop_int, got str '1;a'"),
    ({"precondition": {"if": "a >", "child": {"Step": {}}}}, ".if",
     "a valid script for 'if' of precondition (expected an expression after '>'"),
    ({"Step": {"_skipIf": 1}}, "._skipIf", "a script (a string) for '_skipIf', got int"),
    ({"Step": {"_onSucess": "x := 1"}}, "._onSucess", "a parameter of leaf 'Step' (play), got "
     "'_onSucess'"),
    ({"was_entry_updated": {"entry": "{x}"}}, "",
     "BT.CPP built-in WasEntryUpdated is not supported"),
])
def test_bad_built_ins_in_yaml_name_the_key_path(node: dict, where: str, expected: str) -> None:
    with pytest.raises(InputError) as caught:
        build_tree({"root": node}, REGISTRIES, source="t.yaml")
    (kind,) = node
    assert str(caught.value).startswith(f"t.yaml:root.{kind}{where}: "), str(caught.value)
    assert expected in str(caught.value), str(caught.value)
