"""The trace's header (docs/reports.md): every node with its uid, path, type, parameters and
the file and line it is written on, for YAML trees (with an included subtree file), XML trees
(with a SubTree) and trees built from a dict."""

from __future__ import annotations

import json
from pathlib import Path

from vtm_bt.embodiment.profiles import REGISTRIES
from vtm_bt.trace import NodeIndex, RunContext, trace_header
from vtm_bt.trees.loader import build_tree, load_tree

TREES = Path(__file__).resolve().parents[1] / "trees"
MAIN, SUB = "navigate_with_retry.yaml", "localise.yaml"

XML = """<root BTCPP_format="4" main_tree_to_execute="Main" embodiment="nao">
  <BehaviorTree ID="Main">
    <ReactiveFallback name="Navigate">
      <ObstacleAvoid range="0.3"/>
      <SubTree ID="Step" name="Visual step"/>
    </ReactiveFallback>
  </BehaviorTree>
  <BehaviorTree ID="Step">
    <Sequence>
      <Detect/>
      <RetryUntilSuccessful num_attempts="2">
        <StepForward step="{step_size}"/>
      </RetryUntilSuccessful>
    </Sequence>
  </BehaviorTree>
</root>
"""


def header_of(tree: Path | dict) -> tuple[dict, NodeIndex]:
    loaded = (load_tree(tree, REGISTRIES) if isinstance(tree, Path)
              else build_tree(tree, REGISTRIES))
    index = NodeIndex(loaded.root)
    header = trace_header(index, loaded, RunContext(seed=4, driver="sim"), 0.1)
    json.dumps(header)  # JSON-safe throughout
    return header, index


def line_of(node: dict) -> str:
    return Path(node["file"]).read_text(encoding="utf-8").splitlines()[node["line"] - 1]


def test_yaml_nodes_name_their_file_and_line_also_in_an_included_file() -> None:
    header, index = header_of(TREES / "navigate_with_retry.yaml")
    nodes = header["tree"]["nodes"]
    assert [(n["uid"], n["path"], n["type"]) for n in nodes] == [
        (info.uid, info.path, type(info.behaviour).__name__) for info in index]
    assert header["tree"]["name"] == "navigate-with-retry" and header["tree"]["tree_id"] is None
    assert (header["seed"], header["driver"], header["world"], header["map"]) == (4, "sim",
                                                                                 None, None)
    # Each node's line is the line of its key; the subtree's nodes are in localise.yaml.
    assert [(Path(n["file"]).name, line_of(n).strip()) for n in nodes] == [
        (MAIN, "selector:"), (MAIN, "- sequence:"), (MAIN, "- AtTarget: {}"),
        (MAIN, "- Stop: {}"), (MAIN, "- ObstacleAvoid: {}"), (MAIN, "- sequence:"),
        (MAIN, "- retry:"), (MAIN, "selector:"), (SUB, "sequence:"), (SUB, "- LookAround: {}"),
        (SUB, "- Detect: {}"), (SUB, "- EstimateLocation: {}"),
        (MAIN, "- success_is_failure:"), (MAIN, "Explore: {name: Nudge, turn: 20}"),
        (MAIN, "- CorrectOrientation: {}"), (MAIN, "- StepForward: {}"),
        (MAIN, "- Explore: {}")]
    assert [n["parent"] for n in nodes] == [None, 1, 2, 2, 1, 1, 6, 7, 8, 9, 9, 9, 8, 13, 6,
                                            6, 1]
    by_path = {n["path"]: n for n in nodes}
    retry = by_path["Navigate/Visual step/Retry localisation"]
    assert (retry["type"], retry["parameters"]) == ("Retry", {"times": 2})
    assert by_path["Navigate/Visual step"]["parameters"] == {"memory": True}
    assert by_path["Navigate/Visual step/Retry localisation/Localise or nudge/"
                   "SuccessIsFailure/Nudge"]["parameters"] == {"turn": 20.0}


def test_xml_nodes_name_their_line_types_and_parameters(tmp_path: Path) -> None:
    path = tmp_path / "navigate.xml"
    path.write_text(XML, encoding="utf-8")
    header, index = header_of(path)
    nodes = header["tree"]["nodes"]
    assert header["tree"]["tree_id"] == "Main" and header["tree"]["embodiment"] == "nao"
    assert [(n["uid"], n["path"], n["type"], n["parent"], n["line"]) for n in nodes] == [
        (1, "Navigate", "ReactiveFallback", None, 3),
        (2, "Navigate/ObstacleAvoid", "ObstacleAvoid", 1, 4),
        (3, "Navigate/Visual step", "SubTree", 1, 5),
        (4, "Navigate/Visual step/Sequence", "Sequence", 3, 9),
        (5, "Navigate/Visual step/Sequence/Detect", "Detect", 4, 10),
        (6, "Navigate/Visual step/Sequence/RetryUntilSuccessful", "RetryUntilSuccessful", 4, 11),
        (7, "Navigate/Visual step/Sequence/RetryUntilSuccessful/StepForward", "StepForward",
         6, 12)]
    assert [info.path for info in index] == [n["path"] for n in nodes]
    for node in nodes:
        assert node["file"] == str(path)
        assert line_of(node).strip().startswith(f"<{node['type']}"), node  # the tag's line
    assert nodes[1]["parameters"] == {"range": 0.3}
    assert nodes[2]["parameters"] == {"id": "Step", "ports": {}, "autoremap": False}
    assert nodes[5]["parameters"] == {"num_attempts": 2}
    assert nodes[6]["parameters"] == {"step": "{step_size}"}


def test_a_tree_built_from_a_dict_has_no_file_nor_line() -> None:
    header, _ = header_of({"name": "walker", "embodiment": "nao",
                           "root": {"sequence": {"name": "Walk", "children": [
                               {"StepForward": {"step": 0.1}}]}}})
    assert header["tree"]["file"] is None
    assert [(n["path"], n["file"], n["line"], n["parameters"]) for n in header["tree"]["nodes"]
            ] == [("Walk", None, None, {"memory": False}),
                  ("Walk/StepForward", None, None, {"step": 0.1})]
