"""The shipped YAML trees build exactly what they built before the BT.CPP built-ins came in.

Navigation results are measured on ``trees/*.yaml``; they must not move. ``SNAPSHOT`` was
written from the loader as it was before (every node of every shipped tree, on both
embodiments: its path, its class, and every attribute its constructor set, JSON-encoded), and
every node must still match it. Changed on purpose since: CorrectOrientation's ``sharp_turn``
(0 on the Nao, 45 degrees on the Pioneer; the navigation results were measured again), and
trees/go_to.yaml came in.
"""

from __future__ import annotations

import dataclasses
import enum
import json
from pathlib import Path
from typing import Any

import py_trees
import pytest

from vtm_bt.embodiment.profiles import REGISTRIES
from vtm_bt.trees import load_tree

TREES = Path(__file__).resolve().parents[1] / "trees"
GENERIC = {"id", "name", "blackboards", "qualified_name", "status", "iterator", "parent",
           "children", "logger", "feedback_message", "blackbox_level", "bb", "current_child",
           "decorated"}


def describe(value: Any) -> Any:
    """An attribute value as JSON: plain values, lists, dataclasses, enums, policies."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, enum.Enum):
        return value.name
    if isinstance(value, list | tuple):
        return [describe(v) for v in value]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: describe(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, py_trees.common.ParallelPolicy.Base):
        return {"policy": type(value).__name__, "synchronise": value.synchronise}
    return f"<{type(value).__name__}>"


def snapshot(root: py_trees.behaviour.Behaviour) -> list[tuple[str, str, str]]:
    """(path, module.Class, JSON of the node's own attributes) of every node, depth first."""
    rows = []

    def walk(node: py_trees.behaviour.Behaviour, prefix: str) -> None:
        path = f"{prefix}/{node.name}" if prefix else node.name
        attrs = {k: describe(v) for k, v in sorted(vars(node).items()) if k not in GENERIC}
        rows.append((path, f"{type(node).__module__}.{type(node).__qualname__}",
                     json.dumps(attrs, sort_keys=True, separators=(",", ":"))))
        for child in node.children:
            walk(child, path)

    walk(root, "")
    return rows


SNAPSHOT: dict[str, list[tuple[str, str, str]]] = {
    'go_to.yaml nao': [
        ('Go to',
         'py_trees.composites.Selector',
         '{"memory":false}'),
        ('Go to/Arrived',
         'py_trees.composites.Sequence',
         '{"memory":false}'),
        ('Go to/Arrived/AtTarget',
         'behaviours.localisation.AtTarget',
         '{"confirm":2,"min_shared":3,"misses":0}'),
        ('Go to/Arrived/Stop',
         'behaviours.motion.Stop',
         '{}'),
        ('Go to/ObstacleAvoid',
         'behaviours.safety.ObstacleAvoid',
         '{"max_evasions":10,"params":{"back_off":0.1,"clearance":0.15,"range":0.4,"turn":0.785'
         '3981633974483,"wait":4.0}}'),
        ('Go to/Visual step',
         'py_trees.composites.Sequence',
         '{"memory":true}'),
        ('Go to/Visual step/LookAround',
         'behaviours.perception.LookAround',
         '{"views":[[-1.0471975511965976,-0.17453292519943295],[-1.0471975511965976,0.174532925'
         '19943295],[-0.5235987755982988,0.17453292519943295],[-0.5235987755982988,-0.174532925'
         '19943295],[0.0,-0.17453292519943295],[0.0,0.17453292519943295],[0.5235987755982988,0.'
         '17453292519943295],[0.5235987755982988,-0.17453292519943295],[1.0471975511965976,-0.1'
         '7453292519943295],[1.0471975511965976,0.17453292519943295]]}'),
        ('Go to/Visual step/Detect',
         'behaviours.perception.Detect',
         '{"memory":"<DetectionMemory>","min_matches":7,"verify":true}'),
        ('Go to/Visual step/EstimateLocation',
         'behaviours.localisation.EstimateLocation',
         '{"method":"eq4.7","min_coverage":0.3,"min_shared":2,"min_shared_fraction":0.5,"proper'
         'ties":["cov_x","cov_y","cov_xy","bearing"],"prune":true,"scale":"log","track":0.0,"window":0.0}'),
        ('Go to/Visual step/FollowRoute',
         'behaviours.localisation.FollowRoute',
         '{"off_route":0.5}'),
        ('Go to/Visual step/CorrectOrientation',
         'behaviours.motion.CorrectOrientation',
         '{"dead_band":0.0,"max_turn":1.5707963267948966,"method":"eq4.9","sharp_turn":0.0,"ste'
         'p":0.0}'),
        ('Go to/Visual step/StepForward',
         'behaviours.motion.StepForward',
         '{"step":0.25}'),
        ('Go to/Explore',
         'behaviours.motion.Explore',
         '{"turn":0.7853981633974483}'),
    ],
    'go_to.yaml pioneer': [
        ('Go to',
         'py_trees.composites.Selector',
         '{"memory":false}'),
        ('Go to/Arrived',
         'py_trees.composites.Sequence',
         '{"memory":false}'),
        ('Go to/Arrived/AtTarget',
         'behaviours.localisation.AtTarget',
         '{"confirm":4,"min_shared":3,"misses":6}'),
        ('Go to/Arrived/Stop',
         'behaviours.motion.Stop',
         '{}'),
        ('Go to/ObstacleAvoid',
         'behaviours.safety.ObstacleAvoid',
         '{"max_evasions":10,"params":{"back_off":0.1,"clearance":0.15,"range":0.5,"turn":0.785'
         '3981633974483,"wait":4.0}}'),
        ('Go to/Visual step',
         'py_trees.composites.Sequence',
         '{"memory":true}'),
        ('Go to/Visual step/LookAround',
         'behaviours.perception.LookAround',
         '{"views":[[0.0,0.0]]}'),
        ('Go to/Visual step/Detect',
         'behaviours.perception.Detect',
         '{"memory":"<DetectionMemory>","min_matches":7,"verify":true}'),
        ('Go to/Visual step/EstimateLocation',
         'behaviours.localisation.EstimateLocation',
         '{"method":"eq4.7","min_coverage":0.3,"min_shared":2,"min_shared_fraction":0.5,"proper'
         'ties":["cov_x","cov_y","cov_xy"],"prune":true,"scale":"log","track":0.3,"window":1.5}'),
        ('Go to/Visual step/FollowRoute',
         'behaviours.localisation.FollowRoute',
         '{"off_route":0.5}'),
        ('Go to/Visual step/CorrectOrientation',
         'behaviours.motion.CorrectOrientation',
         '{"dead_band":0.08726646259971647,"max_turn":1.5707963267948966,"method":"eq4.9","shar'
         'p_turn":0.7853981633974483,"step":0.08726646259971647}'),
        ('Go to/Visual step/StepForward',
         'behaviours.motion.StepForward',
         '{"step":0.05}'),
        ('Go to/Explore',
         'behaviours.motion.Explore',
         '{"turn":0.5235987755982988}'),
    ],
    'localise.yaml nao': [
        ('Localise',
         'py_trees.composites.Sequence',
         '{"memory":true}'),
        ('Localise/LookAround',
         'behaviours.perception.LookAround',
         '{"views":[[-1.0471975511965976,-0.17453292519943295],[-1.0471975511965976,0.174532925'
         '19943295],[-0.5235987755982988,0.17453292519943295],[-0.5235987755982988,-0.174532925'
         '19943295],[0.0,-0.17453292519943295],[0.0,0.17453292519943295],[0.5235987755982988,0.'
         '17453292519943295],[0.5235987755982988,-0.17453292519943295],[1.0471975511965976,-0.1'
         '7453292519943295],[1.0471975511965976,0.17453292519943295]]}'),
        ('Localise/Detect',
         'behaviours.perception.Detect',
         '{"memory":"<DetectionMemory>","min_matches":7,"verify":true}'),
        ('Localise/EstimateLocation',
         'behaviours.localisation.EstimateLocation',
         '{"method":"eq4.7","min_coverage":0.3,"min_shared":2,"min_shared_fraction":0.5,"proper'
         'ties":["cov_x","cov_y","cov_xy","bearing"],"prune":true,"scale":"log","track":0.0,"window":0.0}'),
    ],
    'localise.yaml pioneer': [
        ('Localise',
         'py_trees.composites.Sequence',
         '{"memory":true}'),
        ('Localise/LookAround',
         'behaviours.perception.LookAround',
         '{"views":[[0.0,0.0]]}'),
        ('Localise/Detect',
         'behaviours.perception.Detect',
         '{"memory":"<DetectionMemory>","min_matches":7,"verify":true}'),
        ('Localise/EstimateLocation',
         'behaviours.localisation.EstimateLocation',
         '{"method":"eq4.7","min_coverage":0.3,"min_shared":2,"min_shared_fraction":0.5,"proper'
         'ties":["cov_x","cov_y","cov_xy"],"prune":false,"scale":"log","track":0.3,"window":1.5}'),
    ],
    'nao_navigate.yaml nao': [
        ('Navigate',
         'py_trees.composites.Selector',
         '{"memory":false}'),
        ('Navigate/Arrived',
         'py_trees.composites.Sequence',
         '{"memory":false}'),
        ('Navigate/Arrived/AtTarget',
         'behaviours.localisation.AtTarget',
         '{"confirm":2,"min_shared":3,"misses":0}'),
        ('Navigate/Arrived/Stop',
         'behaviours.motion.Stop',
         '{}'),
        ('Navigate/ObstacleAvoid',
         'behaviours.safety.ObstacleAvoid',
         '{"max_evasions":10,"params":{"back_off":0.1,"clearance":0.15,"range":0.4,"turn":0.785'
         '3981633974483,"wait":4.0}}'),
        ('Navigate/Visual step',
         'py_trees.composites.Sequence',
         '{"memory":true}'),
        ('Navigate/Visual step/LookAround',
         'behaviours.perception.LookAround',
         '{"views":[[-1.0471975511965976,-0.17453292519943295],[-1.0471975511965976,0.174532925'
         '19943295],[-0.5235987755982988,0.17453292519943295],[-0.5235987755982988,-0.174532925'
         '19943295],[0.0,-0.17453292519943295],[0.0,0.17453292519943295],[0.5235987755982988,0.'
         '17453292519943295],[0.5235987755982988,-0.17453292519943295],[1.0471975511965976,-0.1'
         '7453292519943295],[1.0471975511965976,0.17453292519943295]]}'),
        ('Navigate/Visual step/Detect',
         'behaviours.perception.Detect',
         '{"memory":"<DetectionMemory>","min_matches":7,"verify":true}'),
        ('Navigate/Visual step/EstimateLocation',
         'behaviours.localisation.EstimateLocation',
         '{"method":"eq4.7","min_coverage":0.3,"min_shared":2,"min_shared_fraction":0.5,"proper'
         'ties":["cov_x","cov_y","cov_xy","bearing"],"prune":true,"scale":"log","track":0.0,"window":0.0}'),
        ('Navigate/Visual step/CorrectOrientation',
         'behaviours.motion.CorrectOrientation',
         '{"dead_band":0.0,"max_turn":1.5707963267948966,"method":"eq4.9","sharp_turn":0.0,"ste'
         'p":0.0}'),
        ('Navigate/Visual step/StepForward',
         'behaviours.motion.StepForward',
         '{"step":0.25}'),
        ('Navigate/Explore',
         'behaviours.motion.Explore',
         '{"turn":0.7853981633974483}'),
    ],
    'nao_navigate.yaml pioneer': [
        ('Navigate',
         'py_trees.composites.Selector',
         '{"memory":false}'),
        ('Navigate/Arrived',
         'py_trees.composites.Sequence',
         '{"memory":false}'),
        ('Navigate/Arrived/AtTarget',
         'behaviours.localisation.AtTarget',
         '{"confirm":4,"min_shared":3,"misses":6}'),
        ('Navigate/Arrived/Stop',
         'behaviours.motion.Stop',
         '{}'),
        ('Navigate/ObstacleAvoid',
         'behaviours.safety.ObstacleAvoid',
         '{"max_evasions":10,"params":{"back_off":0.1,"clearance":0.15,"range":0.5,"turn":0.785'
         '3981633974483,"wait":4.0}}'),
        ('Navigate/Visual step',
         'py_trees.composites.Sequence',
         '{"memory":true}'),
        ('Navigate/Visual step/LookAround',
         'behaviours.perception.LookAround',
         '{"views":[[0.0,0.0]]}'),
        ('Navigate/Visual step/Detect',
         'behaviours.perception.Detect',
         '{"memory":"<DetectionMemory>","min_matches":7,"verify":true}'),
        ('Navigate/Visual step/EstimateLocation',
         'behaviours.localisation.EstimateLocation',
         '{"method":"eq4.7","min_coverage":0.3,"min_shared":2,"min_shared_fraction":0.5,"proper'
         'ties":["cov_x","cov_y","cov_xy"],"prune":false,"scale":"log","track":0.3,"window":1.5}'),
        ('Navigate/Visual step/CorrectOrientation',
         'behaviours.motion.CorrectOrientation',
         '{"dead_band":0.08726646259971647,"max_turn":1.5707963267948966,"method":"eq4.9","shar'
         'p_turn":0.7853981633974483,"step":0.08726646259971647}'),
        ('Navigate/Visual step/StepForward',
         'behaviours.motion.StepForward',
         '{"step":0.05}'),
        ('Navigate/Explore',
         'behaviours.motion.Explore',
         '{"turn":0.5235987755982988}'),
    ],
    'navigate_with_retry.yaml nao': [
        ('Navigate',
         'py_trees.composites.Selector',
         '{"memory":false}'),
        ('Navigate/Arrived',
         'py_trees.composites.Sequence',
         '{"memory":false}'),
        ('Navigate/Arrived/AtTarget',
         'behaviours.localisation.AtTarget',
         '{"confirm":2,"min_shared":3,"misses":0}'),
        ('Navigate/Arrived/Stop',
         'behaviours.motion.Stop',
         '{}'),
        ('Navigate/ObstacleAvoid',
         'behaviours.safety.ObstacleAvoid',
         '{"max_evasions":10,"params":{"back_off":0.1,"clearance":0.15,"range":0.4,"turn":0.785'
         '3981633974483,"wait":4.0}}'),
        ('Navigate/Visual step',
         'py_trees.composites.Sequence',
         '{"memory":true}'),
        ('Navigate/Visual step/Retry localisation',
         'py_trees.decorators.Retry',
         '{"failures":0,"num_failures":2}'),
        ('Navigate/Visual step/Retry localisation/Localise or nudge',
         'py_trees.composites.Selector',
         '{"memory":true}'),
        ('Navigate/Visual step/Retry localisation/Localise or nudge/Localise',
         'py_trees.composites.Sequence',
         '{"memory":true}'),
        ('Navigate/Visual step/Retry localisation/Localise or nudge/Localise/LookAround',
         'behaviours.perception.LookAround',
         '{"views":[[-1.0471975511965976,-0.17453292519943295],[-1.0471975511965976,0.174532925'
         '19943295],[-0.5235987755982988,0.17453292519943295],[-0.5235987755982988,-0.174532925'
         '19943295],[0.0,-0.17453292519943295],[0.0,0.17453292519943295],[0.5235987755982988,0.'
         '17453292519943295],[0.5235987755982988,-0.17453292519943295],[1.0471975511965976,-0.1'
         '7453292519943295],[1.0471975511965976,0.17453292519943295]]}'),
        ('Navigate/Visual step/Retry localisation/Localise or nudge/Localise/Detect',
         'behaviours.perception.Detect',
         '{"memory":"<DetectionMemory>","min_matches":7,"verify":true}'),
        ('Navigate/Visual step/Retry localisation/Localise or nudge/Localise/EstimateLocation',
         'behaviours.localisation.EstimateLocation',
         '{"method":"eq4.7","min_coverage":0.3,"min_shared":2,"min_shared_fraction":0.5,"proper'
         'ties":["cov_x","cov_y","cov_xy","bearing"],"prune":true,"scale":"log","track":0.0,"window":0.0}'),
        ('Navigate/Visual step/Retry localisation/Localise or nudge/SuccessIsFailure',
         'py_trees.decorators.SuccessIsFailure',
         '{}'),
        ('Navigate/Visual step/Retry localisation/Localise or nudge/SuccessIsFailure/Nudge',
         'behaviours.motion.Explore',
         '{"turn":0.3490658503988659}'),
        ('Navigate/Visual step/CorrectOrientation',
         'behaviours.motion.CorrectOrientation',
         '{"dead_band":0.0,"max_turn":1.5707963267948966,"method":"eq4.9","sharp_turn":0.0,"ste'
         'p":0.0}'),
        ('Navigate/Visual step/StepForward',
         'behaviours.motion.StepForward',
         '{"step":0.25}'),
        ('Navigate/Explore',
         'behaviours.motion.Explore',
         '{"turn":0.7853981633974483}'),
    ],
    'navigate_with_retry.yaml pioneer': [
        ('Navigate',
         'py_trees.composites.Selector',
         '{"memory":false}'),
        ('Navigate/Arrived',
         'py_trees.composites.Sequence',
         '{"memory":false}'),
        ('Navigate/Arrived/AtTarget',
         'behaviours.localisation.AtTarget',
         '{"confirm":4,"min_shared":3,"misses":6}'),
        ('Navigate/Arrived/Stop',
         'behaviours.motion.Stop',
         '{}'),
        ('Navigate/ObstacleAvoid',
         'behaviours.safety.ObstacleAvoid',
         '{"max_evasions":10,"params":{"back_off":0.1,"clearance":0.15,"range":0.5,"turn":0.785'
         '3981633974483,"wait":4.0}}'),
        ('Navigate/Visual step',
         'py_trees.composites.Sequence',
         '{"memory":true}'),
        ('Navigate/Visual step/Retry localisation',
         'py_trees.decorators.Retry',
         '{"failures":0,"num_failures":2}'),
        ('Navigate/Visual step/Retry localisation/Localise or nudge',
         'py_trees.composites.Selector',
         '{"memory":true}'),
        ('Navigate/Visual step/Retry localisation/Localise or nudge/Localise',
         'py_trees.composites.Sequence',
         '{"memory":true}'),
        ('Navigate/Visual step/Retry localisation/Localise or nudge/Localise/LookAround',
         'behaviours.perception.LookAround',
         '{"views":[[0.0,0.0]]}'),
        ('Navigate/Visual step/Retry localisation/Localise or nudge/Localise/Detect',
         'behaviours.perception.Detect',
         '{"memory":"<DetectionMemory>","min_matches":7,"verify":true}'),
        ('Navigate/Visual step/Retry localisation/Localise or nudge/Localise/EstimateLocation',
         'behaviours.localisation.EstimateLocation',
         '{"method":"eq4.7","min_coverage":0.3,"min_shared":2,"min_shared_fraction":0.5,"proper'
         'ties":["cov_x","cov_y","cov_xy"],"prune":false,"scale":"log","track":0.3,"window":1.5}'),
        ('Navigate/Visual step/Retry localisation/Localise or nudge/SuccessIsFailure',
         'py_trees.decorators.SuccessIsFailure',
         '{}'),
        ('Navigate/Visual step/Retry localisation/Localise or nudge/SuccessIsFailure/Nudge',
         'behaviours.motion.Explore',
         '{"turn":0.3490658503988659}'),
        ('Navigate/Visual step/CorrectOrientation',
         'behaviours.motion.CorrectOrientation',
         '{"dead_band":0.08726646259971647,"max_turn":1.5707963267948966,"method":"eq4.9","shar'
         'p_turn":0.7853981633974483,"step":0.08726646259971647}'),
        ('Navigate/Visual step/StepForward',
         'behaviours.motion.StepForward',
         '{"step":0.05}'),
        ('Navigate/Explore',
         'behaviours.motion.Explore',
         '{"turn":0.5235987755982988}'),
    ],
    'pioneer_navigate.yaml nao': [
        ('Navigate',
         'py_trees.composites.Selector',
         '{"memory":false}'),
        ('Navigate/Arrived',
         'py_trees.composites.Sequence',
         '{"memory":false}'),
        ('Navigate/Arrived/AtTarget',
         'behaviours.localisation.AtTarget',
         '{"confirm":2,"min_shared":3,"misses":0}'),
        ('Navigate/Arrived/Stop',
         'behaviours.motion.Stop',
         '{}'),
        ('Navigate/ObstacleAvoid',
         'behaviours.safety.ObstacleAvoid',
         '{"max_evasions":10,"params":{"back_off":0.1,"clearance":0.15,"range":0.4,"turn":0.785'
         '3981633974483,"wait":4.0}}'),
        ('Navigate/Visual step',
         'py_trees.composites.Sequence',
         '{"memory":true}'),
        ('Navigate/Visual step/LookAround',
         'behaviours.perception.LookAround',
         '{"views":[[-1.0471975511965976,-0.17453292519943295],[-1.0471975511965976,0.174532925'
         '19943295],[-0.5235987755982988,0.17453292519943295],[-0.5235987755982988,-0.174532925'
         '19943295],[0.0,-0.17453292519943295],[0.0,0.17453292519943295],[0.5235987755982988,0.'
         '17453292519943295],[0.5235987755982988,-0.17453292519943295],[1.0471975511965976,-0.1'
         '7453292519943295],[1.0471975511965976,0.17453292519943295]]}'),
        ('Navigate/Visual step/Detect',
         'behaviours.perception.Detect',
         '{"memory":"<DetectionMemory>","min_matches":7,"verify":true}'),
        ('Navigate/Visual step/EstimateLocation',
         'behaviours.localisation.EstimateLocation',
         '{"method":"eq4.7","min_coverage":0.3,"min_shared":2,"min_shared_fraction":0.5,"proper'
         'ties":["cov_x","cov_y","cov_xy","bearing"],"prune":true,"scale":"log","track":0.0,"window":0.0}'),
        ('Navigate/Visual step/CorrectOrientation',
         'behaviours.motion.CorrectOrientation',
         '{"dead_band":0.0,"max_turn":1.5707963267948966,"method":"eq4.9","sharp_turn":0.0,"ste'
         'p":0.0}'),
        ('Navigate/Visual step/StepForward',
         'behaviours.motion.StepForward',
         '{"step":0.25}'),
        ('Navigate/Explore',
         'behaviours.motion.Explore',
         '{"turn":0.7853981633974483}'),
    ],
    'pioneer_navigate.yaml pioneer': [
        ('Navigate',
         'py_trees.composites.Selector',
         '{"memory":false}'),
        ('Navigate/Arrived',
         'py_trees.composites.Sequence',
         '{"memory":false}'),
        ('Navigate/Arrived/AtTarget',
         'behaviours.localisation.AtTarget',
         '{"confirm":4,"min_shared":3,"misses":6}'),
        ('Navigate/Arrived/Stop',
         'behaviours.motion.Stop',
         '{}'),
        ('Navigate/ObstacleAvoid',
         'behaviours.safety.ObstacleAvoid',
         '{"max_evasions":10,"params":{"back_off":0.1,"clearance":0.15,"range":0.5,"turn":0.785'
         '3981633974483,"wait":4.0}}'),
        ('Navigate/Visual step',
         'py_trees.composites.Sequence',
         '{"memory":true}'),
        ('Navigate/Visual step/LookAround',
         'behaviours.perception.LookAround',
         '{"views":[[0.0,0.0]]}'),
        ('Navigate/Visual step/Detect',
         'behaviours.perception.Detect',
         '{"memory":"<DetectionMemory>","min_matches":7,"verify":true}'),
        ('Navigate/Visual step/EstimateLocation',
         'behaviours.localisation.EstimateLocation',
         '{"method":"eq4.7","min_coverage":0.3,"min_shared":2,"min_shared_fraction":0.5,"proper'
         'ties":["cov_x","cov_y","cov_xy"],"prune":false,"scale":"log","track":0.3,"window":1.5}'),
        ('Navigate/Visual step/CorrectOrientation',
         'behaviours.motion.CorrectOrientation',
         '{"dead_band":0.08726646259971647,"max_turn":1.5707963267948966,"method":"eq4.9","shar'
         'p_turn":0.7853981633974483,"step":0.08726646259971647}'),
        ('Navigate/Visual step/StepForward',
         'behaviours.motion.StepForward',
         '{"step":0.05}'),
        ('Navigate/Explore',
         'behaviours.motion.Explore',
         '{"turn":0.5235987755982988}'),
    ],
}


@pytest.mark.parametrize("case", sorted(SNAPSHOT))
def test_shipped_trees_build_what_they_built(case: str) -> None:
    tree_file, embodiment = case.split()
    built = snapshot(load_tree(TREES / tree_file, REGISTRIES, embodiment).root)
    assert built == SNAPSHOT[case]


def test_the_snapshot_covers_every_shipped_tree() -> None:
    assert {case.split()[0] for case in SNAPSHOT} == {p.name for p in TREES.glob("*.yaml")}


@pytest.mark.parametrize("embodiment", ["nao", "pioneer"])
def test_the_xml_twin_of_go_to_builds_the_same_tree(embodiment: str) -> None:
    xml = snapshot(load_tree(TREES / "go_to.xml", REGISTRIES, embodiment).root)
    assert xml == SNAPSHOT[f"go_to.yaml {embodiment}"]
