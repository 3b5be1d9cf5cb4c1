"""BT.CPP's SubTree, blackboard scopes and documents: tutorial trees ticked tick by tick.

The trees follow BT.CPP 4.10's tutorials (examples/t05, t06, t10, t11) and its
tests/gtest_subtree.cpp; the leaves stand in for the tutorials' (CrossDoor, MoveBase,
SaySomething).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import py_trees
import pytest
from py_trees.behaviour import Behaviour
from py_trees.blackboard import Blackboard
from py_trees.common import Status
from py_trees.ports import BehaviourWithPorts, PortInformation

from vtm_bt.errors import InputError
from vtm_bt.trees import LoadedTree, load_tree
from vtm_bt.trees.loader import read_embodiment
from vtm_bt.trees.nodes.base import SKIPPED, outcome
from vtm_bt.trees.nodes.decorators import SubTree
from vtm_bt.trees.xml_format import FormatWarning

DATA = Path(__file__).parent / "data" / "trees"
LETTER = {Status.SUCCESS: "S", Status.FAILURE: "F", Status.RUNNING: "R", Status.INVALID: "-",
          SKIPPED: "K"}


@dataclass
class Door:
    """BT.CPP's CrossDoor (sample_nodes/crossdoor_nodes.cpp): the lock gives at the 5th pick."""

    open: bool = False
    locked: bool = True
    picks: int = 0
    calls: list[str] = field(default_factory=list)

    def is_closed(self) -> bool:
        return not self.open

    def pass_through(self) -> bool:
        return self.open

    def open_door(self) -> bool:
        self.open = self.open or not self.locked
        return self.open

    def pick_lock(self) -> bool:
        self.picks += 1
        if self.picks > 4:
            self.locked, self.open = False, True
        return self.open

    def smash(self) -> bool:
        self.locked, self.open = False, True
        return True


class DoorNode(Behaviour):
    """One of CrossDoor's simple actions and conditions."""

    def __init__(self, name: str, door: Door, action: str) -> None:
        super().__init__(name)
        self.door, self.action = door, action

    def update(self) -> Status:
        self.door.calls.append(self.name)
        return Status.SUCCESS if getattr(self.door, self.action)() else Status.FAILURE


class Say(BehaviourWithPorts, register=False):
    """BT.CPP's SaySomething / PrintToConsole: FAILURE when ``message`` holds nothing."""

    INPUT_PORTS = {"message": PortInformation(data_type=str)}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    said: list[str] = []

    def update(self) -> Status:
        if not self.blackboard_client.exists("message"):
            return Status.FAILURE
        self.said.append(self.get_input("message"))
        return Status.SUCCESS


class MoveBase(BehaviourWithPorts, register=False):
    """BT.CPP's MoveBaseAction: RUNNING for two ticks, then SUCCESS; keeps the goals read."""

    INPUT_PORTS = {"goal": PortInformation(data_type=str)}
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    goals: list[str] = []

    def initialise(self) -> None:
        self.ticks = 0
        self.goals.append(self.get_input("goal"))

    def update(self) -> Status:
        self.ticks += 1
        return Status.SUCCESS if self.ticks > 2 else Status.RUNNING


def registries(door: Door | None = None) -> dict[str, dict[str, Any]]:
    door = door or Door()
    actions = {"IsDoorClosed": "is_closed", "PassThroughDoor": "pass_through",
               "OpenDoor": "open_door", "PickLock": "pick_lock", "SmashDoor": "smash"}
    leaves = {name: partial(DoorNode, door=door, action=action)
              for name, action in actions.items()}
    return {"nao": {**leaves, "Say": Say, "MoveBase": MoveBase}}


@pytest.fixture(autouse=True)
def clean() -> Iterator[None]:
    Blackboard.clear()
    Say.said, MoveBase.goals = [], []
    yield
    Blackboard.clear()


class Ticker:
    """A loaded tree with its initial blackboard written, ticked by a py_trees BehaviourTree."""

    def __init__(self, loaded: LoadedTree) -> None:
        self.loaded = loaded
        for key, value in loaded.blackboard.items():
            Blackboard.set(key, value)
        self.tree = py_trees.trees.BehaviourTree(loaded.root)

    def tick(self) -> list[str]:
        """Tick once; ``path:letter`` of every node, depth first."""
        self.tree.tick()
        return list(self.walk(self.loaded.root, ""))

    def walk(self, node: Behaviour, prefix: str) -> Iterator[str]:
        path = f"{prefix}/{node.name}" if prefix else node.name
        yield f"{path}:{LETTER[outcome(node)]}"
        for child in node.children:
            yield from self.walk(child, path)


def ticker(name: str | Path, door: Door | None = None, **kwargs: Any) -> Ticker:
    return Ticker(load_tree(DATA / name, registries(door), **kwargs))


def xml(tmp_path: Path, body: str, root: str = 'BTCPP_format="4"') -> Path:
    path = tmp_path / "tree.xml"
    path.write_text(f"<root {root}>\n{body}\n</root>\n", encoding="utf-8")
    return path


# --- the tutorials ------------------------------------------------------------------------------

def test_t05_crossdoor_picks_the_lock_in_a_subtree() -> None:
    door = Door()
    t = ticker("t05_crossdoor.xml", door, tree_id="MainTree")  # as the tutorial's createTree
    subtree = t.loaded.root.children[0].children[1]
    assert (type(subtree), subtree.name, subtree.tree_id) == (SubTree, "DoorClosed", "DoorClosed")
    # tick 1: the door is closed -> the SubTree: OpenDoor fails (locked), the 5th pick succeeds
    assert t.tick() == [
        "Sequence:S", "Sequence/Fallback:S", "Sequence/Fallback/Inverter:F",
        "Sequence/Fallback/Inverter/IsDoorClosed:S", "Sequence/Fallback/DoorClosed:S",
        "Sequence/Fallback/DoorClosed/Fallback:S",
        "Sequence/Fallback/DoorClosed/Fallback/OpenDoor:F",
        "Sequence/Fallback/DoorClosed/Fallback/RetryUntilSuccessful:S",
        "Sequence/Fallback/DoorClosed/Fallback/RetryUntilSuccessful/PickLock:S",
        "Sequence/Fallback/DoorClosed/Fallback/SmashDoor:-", "Sequence/PassThroughDoor:S"]
    assert door.calls == ["IsDoorClosed", "OpenDoor", *["PickLock"] * 5, "PassThroughDoor"]
    # tick 2: the door is open -> the SubTree is not ticked (IDLE: the Sequence, starting
    # again, reset its finished children, as BT.CPP does)
    assert t.tick()[2:5] == ["Sequence/Fallback/Inverter:S",
                             "Sequence/Fallback/Inverter/IsDoorClosed:F",
                             "Sequence/Fallback/DoorClosed:-"]
    assert door.calls[8:] == ["IsDoorClosed", "PassThroughDoor"]


def test_t06_ports_carry_values_into_and_out_of_a_subtree() -> None:
    t = ticker("t06_subtree_remapping.xml")
    running = ["Sequence:R", "Sequence/Script:S", "Sequence/MoveRobot:R",
               "Sequence/MoveRobot/Fallback:R", "Sequence/MoveRobot/Fallback/Sequence:R",
               "Sequence/MoveRobot/Fallback/Sequence/MoveBase:R",
               "Sequence/MoveRobot/Fallback/Sequence/Script:-",
               "Sequence/MoveRobot/Fallback/ForceFailure:-",
               "Sequence/MoveRobot/Fallback/ForceFailure/Script:-", "Sequence/Say:-"]
    # ticks 1-2: MoveBase moves to the goal the main tree's script set, through {target}
    assert t.tick() == running
    assert t.tick() == running[:1] + ["Sequence/Script:S"] + running[2:]
    assert MoveBase.goals == ["1;2;3"]
    # tick 3: arrived; the subtree's script writes result, which is the main tree's move_result
    assert t.tick() == ["Sequence:S", "Sequence/Script:S", "Sequence/MoveRobot:S",
                        "Sequence/MoveRobot/Fallback:S", "Sequence/MoveRobot/Fallback/Sequence:S",
                        "Sequence/MoveRobot/Fallback/Sequence/MoveBase:S",
                        "Sequence/MoveRobot/Fallback/Sequence/Script:S",
                        "Sequence/MoveRobot/Fallback/ForceFailure:-",
                        "Sequence/MoveRobot/Fallback/ForceFailure/Script:-", "Sequence/Say:S"]
    assert Say.said == ["goal reached"]
    # BT.CPP's debugMessage: the main blackboard holds move_goal and move_result; the subtree's
    # target and result are remapped to them and hold nothing of their own
    assert dict(Blackboard.storage) == {"/move_goal": "1;2;3", "/move_result": "goal reached"}
    move_base = t.loaded.root.children[1].decorated.children[0].children[0]
    assert move_base.blackboard_client.remappings["/subtrees/MoveRobot_0/goal"] == "/move_goal"


def test_t10_nested_subtrees_have_unique_paths_and_scopes() -> None:
    t = ticker("t10_observer.xml", tree_id="MainTree")  # as the tutorial's createTree
    assert t.tick() == [
        "Sequence:S", "Sequence/Fallback:S", "Sequence/Fallback/failing_action:F",
        "Sequence/Fallback/mysub:S", "Sequence/Fallback/mysub/Sequence:S",
        "Sequence/Fallback/mysub/Sequence/action_subA:S",
        "Sequence/Fallback/mysub/Sequence/sub_nested:S",
        "Sequence/Fallback/mysub/Sequence/sub_nested/action_subB:S",
        "Sequence/Fallback/mysub/Sequence/SubTreeB:S",
        "Sequence/Fallback/mysub/Sequence/SubTreeB/action_subB:S", "Sequence/last_action:S"]
    subtrees = [n for n in t.loaded.root.iterate() if isinstance(n, SubTree)]
    assert sorted(s.namespace for s in subtrees) == [
        "/subtrees/mysub", "/subtrees/mysub/SubTreeB_2", "/subtrees/mysub/sub_nested"]


def test_t11_autoremap_and_a_condition_script_inside_the_subtree() -> None:
    t = ticker("t11_groot_howto.xml")
    assert t.tick()[0] == "Sequence:S"
    # the Fallback's _onSuccess wrote the subtree's door_open: the main tree's
    assert Blackboard.get("/door_open") is True
    assert not [key for key in Blackboard.storage if key.startswith("/subtrees")]


# --- remapping (gtest_subtree.cpp) --------------------------------------------------------------

SAY_PARAM = '<BehaviorTree ID="mySubtree"><Say message="{param}"/></BehaviorTree>'


def test_a_remapped_port_a_constant_and_autoremap(tmp_path) -> None:
    # SubtreePlusA: {myParam}, a constant, _autoremap
    t = Ticker(load_tree(xml(tmp_path, """
      <BehaviorTree ID="MainTree"><Sequence>
        <Script code="myParam := 'Hello'"/>
        <SubTree ID="mySubtree" param="{myParam}"/>
        <SubTree ID="mySubtree" param="World"/>
        <Script code="param := 'Auto remapped'"/>
        <SubTree ID="mySubtree" _autoremap="1"/>
      </Sequence></BehaviorTree>""" + SAY_PARAM, 'BTCPP_format="4" main_tree_to_execute='
        '"MainTree"'), registries()))
    assert t.tick()[0] == "Sequence:S"
    assert Say.said == ["Hello", "World", "Auto remapped"]
    assert t.loaded.blackboard == {"/subtrees/mySubtree_1/param": "World"}


def test_equals_sign_remaps_to_the_same_name_and_writes_flow_out(tmp_path) -> None:
    # ScriptRemap, with {=}
    t = Ticker(load_tree(xml(tmp_path, """
      <BehaviorTree ID="MainTree"><Sequence>
        <Script code="value:=0"/><SubTree ID="sub" value="{=}" other="{=}"/>
      </Sequence></BehaviorTree>
      <BehaviorTree ID="sub"><Script code="value:=1; other:=value + 1; mine:=3"/></BehaviorTree>
      """, 'BTCPP_format="4" main_tree_to_execute="MainTree"'), registries()))
    t.tick()
    assert dict(Blackboard.storage) == {"/value": 1, "/other": 2, "/subtrees/sub_0/mine": 3}


def test_private_names_are_not_autoremapped(tmp_path) -> None:
    # PrivateAutoRemapping
    t = Ticker(load_tree(xml(tmp_path, """
      <BehaviorTree ID="Subtree"><Sequence>
        <SetBlackboard output_key="public_value" value="hello"/>
        <SetBlackboard output_key="_private_value" value="world"/>
      </Sequence></BehaviorTree>
      <BehaviorTree ID="MainTree"><Sequence>
        <SubTree ID="Subtree" _autoremap="true"/>
        <Say message="{public_value}"/>
        <Say message="{_private_value}"/>
      </Sequence></BehaviorTree>""", 'BTCPP_format="4" main_tree_to_execute="MainTree"'),
        registries()))
    assert t.tick()[0] == "Sequence:F"
    assert Say.said == ["hello"]
    assert Blackboard.get("/subtrees/Subtree_0/_private_value") == "world"


def test_nested_autoremap_reaches_the_constant_of_the_enclosing_subtree(tmp_path) -> None:
    # RemappingIssue696
    t = Ticker(load_tree(xml(tmp_path, """
      <BehaviorTree ID="Subtree1"><Sequence>
        <Say message="{msg1}"/><Say message="{msg2}"/>
      </Sequence></BehaviorTree>
      <BehaviorTree ID="Subtree2"><Sequence>
        <SubTree ID="Subtree1" msg1="foo1" _autoremap="true"/>
        <SubTree ID="Subtree1" msg1="foo2" _autoremap="true"/>
      </Sequence></BehaviorTree>
      <BehaviorTree ID="MainTree"><SubTree ID="Subtree2" msg2="bar"/></BehaviorTree>"""),
        registries(), tree_id="MainTree"))
    t.tick()
    assert Say.said == ["foo1", "bar", "foo2", "bar"]


def test_constants_keep_their_numeric_types_and_at_names_the_root(tmp_path) -> None:
    # LiteralNumericPortsPreserveType, and @ from inside a subtree
    t = Ticker(load_tree(xml(tmp_path, """
      <BehaviorTree ID="MainTree">
        <SubTree ID="DoMath" int_val="42" dbl_val="3.14" str_val="hello"
                 remapped_val="{from_parent}"/>
      </BehaviorTree>
      <BehaviorTree ID="DoMath"><Sequence>
        <ScriptCondition code="int_val + 1 == 43"/>
        <ScriptCondition code="dbl_val > 3.0"/>
        <ScriptCondition code="str_val == 'hello'"/>
        <ScriptCondition code="remapped_val + 1 == 101"/>
        <Script code="@total := int_val + remapped_val"/>
      </Sequence></BehaviorTree>""", 'BTCPP_format="4" main_tree_to_execute="MainTree"'),
        registries()))
    Blackboard.set("/from_parent", 100)
    assert t.tick()[0] == "DoMath:S"
    assert Blackboard.get("/total") == 142
    assert {k: type(v) for k, v in t.loaded.blackboard.items()} == {
        "/subtrees/DoMath_0/int_val": int, "/subtrees/DoMath_0/dbl_val": float,
        "/subtrees/DoMath_0/str_val": str}


def test_subtree_models_give_defaults_and_require_the_others(tmp_path) -> None:
    # SubtreeModels
    model = """<TreeNodesModel><SubTree ID="MySub">
        <input_port name="in_value" default="42"/><input_port name="in_name"/>
        <output_port name="out_result" default="{output}"/><output_port name="out_state"/>
      </SubTree></TreeNodesModel>
      <BehaviorTree ID="MySub"><Sequence>
        <ScriptCondition code="in_name=='john' &amp;&amp; in_value==42"/>
        <Script code="out_result:=69; out_state:='ACTIVE'"/>
      </Sequence></BehaviorTree>"""
    t = Ticker(load_tree(xml(tmp_path, model + """<BehaviorTree ID="MainTree"><Sequence>
        <Script code="my_name:= 'john'"/>
        <SubTree ID="MySub" in_name="{my_name}" out_state="{my_state}"/>
        <ScriptCondition code="output==69 &amp;&amp; my_state=='ACTIVE'"/>
      </Sequence></BehaviorTree>""", 'BTCPP_format="4" main_tree_to_execute="MainTree"'),
        registries()))
    assert t.tick()[0] == "Sequence:S"
    path = xml(tmp_path, model + """<BehaviorTree ID="MainTree">
        <SubTree ID="MySub" in_name="{my_name}"/></BehaviorTree>""",
               'BTCPP_format="4" main_tree_to_execute="MainTree"')
    with pytest.raises(InputError, match=r"tree\.xml:line 10: a remapping of port 'out_state' "
                                         r"on <SubTree ID=\"MySub\"> \(its <TreeNodesModel> "
                                         r"gives it no default\)"):
        load_tree(path, registries())


def test_subtree_names_are_unique_within_their_tree(tmp_path) -> None:
    # DuplicateSubTreeName_ErrorMessage, UniqueSubTreeNames_WorksCorrectly
    body = """<BehaviorTree ID="MainTree"><Sequence>
        <SubTree ID="Task" name="{a}"/><SubTree ID="Task" name="{b}"/>
      </Sequence></BehaviorTree>
      <BehaviorTree ID="Task"><AlwaysSuccess/></BehaviorTree>"""
    root = 'BTCPP_format="4" main_tree_to_execute="MainTree"'
    unique = load_tree(xml(tmp_path, body.format(a="w1", b="w2"), root), registries())
    assert [c.namespace for c in unique.root.children] == ["/subtrees/w1", "/subtrees/w2"]
    with pytest.raises(InputError, match=r"line 3: a SubTree name unique among the SubTrees of "
                                         r"its tree \(BT\.CPP: a duplicate SubTree path\), got "
                                         r"a second 'my_task'"):
        load_tree(xml(tmp_path, body.format(a="my_task", b="my_task"), root), registries())


@pytest.mark.parametrize(("body", "line", "expected"), [
    ('<BehaviorTree ID="MainTree"><Sequence><AlwaysSuccess/>\n<SubTree ID="MainTree"/>'
     "</Sequence></BehaviorTree>", 3, "subtrees without a cycle, got MainTree -> MainTree"),
    ('<BehaviorTree ID="MainTree"><SubTree ID="Doorclosed"/></BehaviorTree>\n'
     '<BehaviorTree ID="DoorClosed"><AlwaysSuccess/></BehaviorTree>', 2,
     "a BehaviorTree ID for <SubTree>, got 'Doorclosed' (did you mean 'DoorClosed'?)"),
    ('<BehaviorTree ID="MainTree"><SubTree ID="T" _autoremap="yes"/></BehaviorTree>\n'
     '<BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>', 2,
     "true or false for '_autoremap' of <SubTree>, got 'yes'"),
    ('<BehaviorTree ID="MainTree"><SubTree ID="T"><AlwaysSuccess/></SubTree></BehaviorTree>\n'
     '<BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>', 2,
     'no child nodes in <SubTree ID="T">'),
    ('<BehaviorTree ID="MainTree"><AlwaysSuccess/></BehaviorTree>\n'
     '<BehaviorTree ID="MainTree"><AlwaysFailure/></BehaviorTree>', 3,
     'one <BehaviorTree ID="MainTree">, got a second (the first: '),
])
def test_bad_subtrees_name_the_line(tmp_path, body, line, expected) -> None:
    path = xml(tmp_path, body, 'BTCPP_format="4" main_tree_to_execute="MainTree"')
    with pytest.raises(InputError) as caught:
        load_tree(path, registries())
    assert str(caught.value).startswith(f"{path}:line {line}: "), str(caught.value)
    assert expected in str(caught.value), str(caught.value)


# --- documents: includes, which tree, the format ------------------------------------------------

def test_includes_are_relative_to_the_including_file(monkeypatch, tmp_path) -> None:
    monkeypatch.chdir(tmp_path)  # not the files' folder
    door = Door(picks=-10)  # the lock holds: the included file's included Force smashes it
    t = ticker(Path("include") / "main.xml", door)
    statuses = t.tick()
    assert statuses[0] == "Sequence:S"
    assert "Sequence/Fallback/DoorClosed/Fallback/Force/SmashDoor:S" in statuses
    assert door.calls[-2:] == ["SmashDoor", "PassThroughDoor"]


def test_an_include_cycle_is_refused_naming_the_chain() -> None:
    with pytest.raises(InputError) as caught:
        load_tree(DATA / "include" / "cycle_a.xml", registries())
    assert str(caught.value) == (f"{DATA / 'include' / 'cycle_b.xml'}:line 2: includes without "
                                 "a cycle, got cycle_a.xml -> cycle_b.xml -> cycle_a.xml")


def test_a_missing_include_names_its_path(tmp_path) -> None:
    path = xml(tmp_path, '<include path="gone.xml"/>\n<BehaviorTree ID="A"><AlwaysSuccess/>'
                         "</BehaviorTree>")
    with pytest.raises(InputError, match=r"tree\.xml:line 2: a readable XML file for <include "
                                         r"path=\"gone\.xml\"> \("):
        load_tree(path, registries())


def test_main_tree_to_execute_and_tree_id_pick_the_tree() -> None:
    assert read_embodiment(DATA / "t05_crossdoor.xml") is None  # no tree chosen for that
    assert load_tree(DATA / "t06_subtree_remapping.xml", registries()).name == "MainTree"
    other = load_tree(DATA / "t06_subtree_remapping.xml", registries(), tree_id="MoveRobot")
    assert (other.name, type(other.root).__name__) == ("MoveRobot", "Fallback")
    with pytest.raises(InputError, match=r"^--tree-id: a BehaviorTree ID of .*t06_subtree_"
                                         r"remapping\.xml among MainTree, MoveRobot, got "
                                         r"'MoveRobt' \(did you mean 'MoveRobot'\?\)$"):
        load_tree(DATA / "t06_subtree_remapping.xml", registries(), tree_id="MoveRobt")
    with pytest.raises(InputError, match=r"t05_crossdoor\.xml:line 3: main_tree_to_execute on "
                                         r"<root> naming one of MainTree, DoorClosed \(or "
                                         r"--tree-id\)"):
        load_tree(DATA / "t05_crossdoor.xml", registries())
    with pytest.raises(InputError, match=r"^--tree-id: a BT\.CPP XML file to pick a tree of, "
                                         r"got the YAML file .*nav\.yaml \(one tree\)$"):
        load_tree(DATA / "nav.yaml", registries(), tree_id="nav")


def test_a_lone_tree_needs_no_id(tmp_path) -> None:
    loaded = load_tree(xml(tmp_path, "<BehaviorTree><AlwaysSuccess/></BehaviorTree>"),
                       registries())
    assert (loaded.name, type(loaded.root).__name__) == ("tree", "Success")
    with pytest.raises(InputError, match=r"line 3: an ID attribute on <BehaviorTree> \(a file "
                                         r"with several trees names each\)"):
        load_tree(xml(tmp_path, '<BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree>\n'
                                "<BehaviorTree><AlwaysSuccess/></BehaviorTree>"), registries())


def test_the_format_is_warned_about_not_refused(tmp_path) -> None:
    body = '<BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree>'
    with pytest.warns(FormatWarning, match=r"tree\.xml:line 1: <root> has no BTCPP_format "
                                           r"attribute; read as BT\.CPP 4 reads it"):
        load_tree(xml(tmp_path, body, root=""), registries())
    with pytest.warns(FormatWarning, match=r'BTCPP_format="3", read as format 4, as BT\.CPP 4 '
                                           r"reads it .*convert_v3_to_v4\.py"):
        load_tree(xml(tmp_path, body, root='BTCPP_format="3"'), registries())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_tree(xml(tmp_path, body), registries())
    v3 = '<BehaviorTree ID="A"><SequenceStar><AlwaysSuccess/></SequenceStar></BehaviorTree>'
    with pytest.raises(InputError, match=r"line 2: a BT\.CPP 4 node, got SequenceStar, BT\.CPP "
                                         r"3's name: BT\.CPP 4 \(and vtm-bt\) write "
                                         r"SequenceWithMemory"):
        load_tree(xml(tmp_path, v3), registries())


def test_the_blackboard_extension_reads_yaml_values(tmp_path) -> None:
    path = xml(tmp_path, '<BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree>\n<Blackboard>'
                         '<Entry key="/nav/path" value="kitchen"/><Entry key="/n" value="[1, 2]"/>'
                         "</Blackboard>")
    assert load_tree(path, registries()).blackboard == {"/nav/path": "kitchen", "/n": [1, 2]}


# --- Nav2's control nodes: a Nav2-shaped recovery ----------------------------------------------

@dataclass
class Clock:
    """The robot's clock (``driver.now()``), advanced by the test."""

    t: float = 0.0
    log: list[str] = field(default_factory=list)

    def now(self) -> float:
        return self.t


class Scripted(Behaviour):
    """Returns ``statuses`` one per tick, then ``then``; logs ``name@time`` each tick."""

    def __init__(self, name: str, statuses: tuple[str, ...] = (), then: str = "S") -> None:
        super().__init__(name)
        self.statuses, self.then = list(statuses), then

    def setup(self, **kwargs: Any) -> None:
        self.clock: Clock = kwargs["driver"]

    def update(self) -> Status:
        self.clock.log.append(f"{self.name}@{self.clock.t:g}")
        word = self.statuses.pop(0) if self.statuses else self.then
        return {"S": Status.SUCCESS, "F": Status.FAILURE, "R": Status.RUNNING}[word]


def nav2(follow: tuple[str, ...], then: str) -> tuple[Ticker, Clock]:
    leaves: dict[str, Any] = {name: Scripted for name in ("ComputePath", "ClearCostmap", "Spin",
                                                          "Wait")}
    leaves["FollowPath"] = partial(Scripted, statuses=follow, then=then)
    t = Ticker(load_tree(DATA / "nav2_recovery.xml", {"nao": leaves}))
    clock = Clock()
    t.tree.setup(driver=clock)
    return t, clock


def test_nav2_replans_at_its_rate_while_following_then_recovers() -> None:
    t, clock = nav2(("R", "R", "R", "F", "R"), "S")
    ticks = []
    for _ in range(5):  # 0.2 s apart
        ticks.append(t.tick())
        clock.t = round(clock.t + 0.2, 9)
    # ticks 1-3: RateController replans at once, then RUNNING without ticking ComputePath
    # while FollowPath runs (PipelineSequence goes past it: it is behind the running child)
    assert [s[:5] for s in ticks[:3]] == [[
        "NavigateRecovery:R", "NavigateRecovery/NavigateWithReplanning:R",
        f"NavigateRecovery/NavigateWithReplanning/RateController:{rc}",
        f"NavigateRecovery/NavigateWithReplanning/RateController/ComputePath:{cp}",
        "NavigateRecovery/NavigateWithReplanning/FollowPath:R"] for rc, cp in
        (("S", "S"), ("R", "S"), ("R", "S"))]
    # tick 4 (0.6 s: a period passed): replan, FollowPath fails -> the first recovery, then
    # the pipeline again from scratch (a reset RateController replans at once)
    assert clock.log[:4] == ["ComputePath@0", "FollowPath@0", "FollowPath@0.2", "FollowPath@0.4"]
    assert clock.log[4:] == ["ComputePath@0.6", "FollowPath@0.6", "ClearCostmap@0.6",
                             "ComputePath@0.6", "FollowPath@0.6", "FollowPath@0.8"]
    assert ticks[3][0] == "NavigateRecovery:R" and ticks[4][0] == "NavigateRecovery:S"


def test_nav2_recoveries_take_turns_until_the_retries_are_spent() -> None:
    t, clock = nav2((), "F")
    assert t.tick()[0] == "NavigateRecovery:F"
    assert clock.log == ["ComputePath@0", "FollowPath@0", "ClearCostmap@0", "ComputePath@0",
                         "FollowPath@0", "Spin@0", "ComputePath@0", "FollowPath@0"]
    clock.log.clear()
    t.tick()  # a new activation: the RoundRobin goes on where it stopped
    assert [e for e in clock.log if "Path" not in e] == ["Wait@0", "ClearCostmap@0"]
