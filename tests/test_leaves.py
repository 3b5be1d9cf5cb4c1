"""The leaves tick by tick against the simulator, in py_trees' own testing style.

Each test builds a small tree, ticks it and asserts the status of every relevant node after
every tick; the expected statuses per tick are written as a comment above the asserts, and a
failing assert prints the tree with its statuses. Tick counts follow from the robot specs
(vtm_bt/robots.py) and the harness' 0.05 s tick: a motion of T seconds that starts in tick
1 keeps the leaf RUNNING for ceil(T / 0.05) ticks and ends it in the tick after.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from py_trees.blackboard import Blackboard
from py_trees.common import Status

from behaviours.perception import Detect
from vtm_bt import keys
from vtm_bt.embodiment.profiles import embodiment
from vtm_bt.errors import DriverError, VtmError
from vtm_bt.geometry import Pose, wrap_angle
from vtm_bt.localisation.estimate import Estimate
from vtm_bt.localisation.pruning import SearchSpace
from vtm_bt.mapping.field import training_locations
from vtm_bt.mapping.model import Location
from vtm_bt.robots import NAO
from vtm_bt.teaching import look_around
from vtm_bt.testing import TreeHarness
from vtm_bt.vision import model_bank
from vtm_bt.vision.model import Frame
from vtm_bt.world.spec import Circle, FieldSpec

NAO_NAVIGATE = Path(__file__).resolve().parents[1] / "trees" / "nao_navigate.yaml"
S, F, R, INV = Status.SUCCESS, Status.FAILURE, Status.RUNNING, Status.INVALID

NAO_VIEWS_DEG = [(-60, -10), (-60, 10), (-30, 10), (-30, -10), (0, -10), (0, 10), (30, 10),
                 (30, -10), (60, -10), (60, 10)]
"""Section 4.3.4's 10 views: yaw -60..60 in 30-degree steps, pitch -10 and +10, the pitch order
alternating so that the head never jumps back."""

CENTRE = 7
"""small_map location 7 stands at (1.6, 1.5) facing +x; its four neighbours one field spacing
(0.4 m) away are 4 (behind), 6 (right), 8 (left) and 10 (ahead)."""
NEAR_CENTRE = [4, 6, 7, 8, 10]


def tree(root: dict, embodiment_name: str = "nao") -> dict:
    return {"name": "test", "embodiment": embodiment_name, "root": root}


def queue(name: str, statuses: list[str], eventually: str) -> dict:
    """A scripted py_trees StatusQueue leaf standing in for a real branch."""
    return {"Queue": {"class": "py_trees.behaviours.StatusQueue", "name": name,
                      "queue": statuses, "eventually": eventually}}


def reactive(*children: dict) -> dict:
    return {"selector": {"name": "Root", "memory": False, "children": list(children)}}


def sequence(*children: dict) -> dict:
    return {"sequence": {"name": "Seq", "memory": True, "children": list(children)}}


def expect(h, tick: int, **statuses: Status) -> None:
    """Assert the status of the named nodes (``Root_Guard`` stands for path ``Root/Guard``)."""
    got = {name: h.status(name.replace("_", "/")) for name in statuses}
    want = {name: status for name, status in statuses.items()}
    assert got == want, f"tick {tick}\n{h.draw()}"


def shifted(location: Location, degrees: float) -> list:
    """The detections stored at ``location`` seen ``degrees`` further counter-clockwise."""
    return [replace(d, body_x=d.body_x + math.radians(degrees))
            for d in location.detections.values()]


def heading_change_deg(h, start: Pose) -> float:
    return math.degrees(wrap_angle(h.true_pose.theta - start.theta))


def blank_frame() -> Frame:
    return Frame(image=np.full((480, 640), 128, np.uint8), camera="top", yaw=0.0, pitch=0.0,
                 focal_px=NAO.cameras[0].focal_px, time=0.0)


# --- LookAround ------------------------------------------------------------------------------

def test_nao_look_around_scans_ten_views_while_running(harness) -> None:
    h = harness(tree({"LookAround": {}}))
    # Head travel is max(|d yaw|, |d pitch|) at 120 deg/s, then 0.5 s settling: the first view
    # (60 deg) takes 1.0 s = 20 ticks, each pitch flip (20 deg) 0.667 s = 14 ticks, each
    # 30 deg yaw step 0.75 s = 15 ticks. A frame is captured in the tick after a move ends,
    # which also sends the head on.
    # ticks 1-150: LookAround RUNNING; captures in ticks 21, 35, 50, 64, 79, 93, 108, 122, 137
    # tick 151: the tenth capture, LookAround SUCCESS
    captured = []
    for tick in range(1, 152):
        before = len(h.driver.calls)
        h.tick()
        if "capture" in h.driver.calls[before:]:
            captured.append(tick)
        expect(h, tick, LookAround=R if tick < 151 else S)
    assert captured == [21, 35, 50, 64, 79, 93, 108, 122, 137, 151]
    frames = h.blackboard(keys.FRAMES)
    assert len(frames) == 10
    got = np.array([(f.yaw, f.pitch) for f in frames])
    assert got == pytest.approx(np.radians(NAO_VIEWS_DEG), abs=1e-9)
    assert [f.camera for f in frames] == ["top"] * 10
    assert all(f.image.shape == (480, 640) for f in frames)
    assert h.node("LookAround").feedback_message == "10 frames"


def test_nao_look_around_reverses_the_sweep_on_the_next_scan(harness) -> None:
    h = harness(tree({"LookAround": {}}))
    h.tick_until(lambda h: h.status("LookAround") == S, max_ticks=400)
    first = [(f.yaw, f.pitch) for f in h.blackboard("/perception/frames")]
    end = h.driver.head()
    h.tick_until(lambda h: h.status("LookAround") == S, max_ticks=400)
    second = [(f.yaw, f.pitch) for f in h.blackboard("/perception/frames")]
    # the head stays where the first scan ended and the second scan starts there
    assert first[-1] == pytest.approx(end)
    assert second == first[::-1]


def test_pioneer_look_around_grabs_both_cameras_in_one_tick(harness) -> None:
    h = harness(tree({"LookAround": {}}, "pioneer"))
    # tick 1: LookAround SUCCESS with one frame per fixed camera, no head command
    h.tick()
    expect(h, 1, LookAround=S)
    frames = h.blackboard(keys.FRAMES)
    assert [(f.camera, round(math.degrees(f.yaw), 6)) for f in frames] == [("left", 25.0),
                                                                          ("right", -25.0)]
    assert "set_head" not in h.driver.calls


@pytest.mark.parametrize("guard", ["success", "running"])
def test_preempted_look_around_stops_the_head(harness, guard: str) -> None:
    h = harness(tree(reactive(queue("Guard", ["failure", "failure", guard], guard),
                              {"LookAround": {}})))
    # ticks 1-2: Root RUNNING, Guard FAILURE, LookAround RUNNING (head moving to -60, -10)
    for tick in (1, 2):
        h.tick()
        expect(h, tick, Root=R, Root_Guard=F, Root_LookAround=R)
    assert "stop" not in h.driver.calls
    # tick 3: Guard SUCCESS / RUNNING preempts: LookAround INVALID, driver.stop called
    h.tick()
    expect(h, 3, Root=Status(guard.upper()), Root_Guard=Status(guard.upper()),
           Root_LookAround=INV)
    assert h.driver.calls.count("stop") == 1
    # The head stopped where 0.1 s of travel at 120 deg/s left it: 12 deg of 60 (and 2 of 10).
    h.tick(3)
    yaw, pitch = h.driver.head()
    assert (math.degrees(yaw), math.degrees(pitch)) == pytest.approx((-12.0, -2.0))
    assert not h.driver.sim.busy()


# --- Detect ----------------------------------------------------------------------------------

def test_detect_matches_one_frame_per_tick_at_a_training_location(harness, small_map) -> None:
    location = small_map.locations[CENTRE]
    h = harness(tree({"Detect": {}}), taught=small_map, start=location.pose)
    Blackboard.set(keys.FRAMES, look_around(h.driver.sim, embodiment("nao").views))
    # ticks 1-9: Detect RUNNING (one frame each), nothing written yet
    for tick in range(1, 10):
        h.tick()
        expect(h, tick, Detect=R)
        assert h.blackboard(keys.DETECTIONS) is None
    # tick 10: the tenth frame, Detect SUCCESS with the detections written
    h.tick()
    expect(h, 10, Detect=S)
    detections = h.blackboard(keys.DETECTIONS)
    models = [d.model for d in detections]
    assert len(models) == len(set(models))  # one (the best view) per model
    assert all(d.matches >= 7 for d in detections)
    stored = set(location.detections)
    # Same pose, same views, no noise: what is seen is what was stored there.
    assert len(set(models) & stored) >= 0.9 * len(stored)


class RealTimeClock:
    """A driver in real time (no ``advance``): all Detect asks of one is the time (s)."""

    def __init__(self, now: float) -> None:
        self.time = now

    def now(self) -> float:
        return self.time


@pytest.fixture
def busy_builder() -> Iterator[threading.Event]:
    """The model banks' builder thread held busy until the event is set: an index queued
    behind it stays unbuilt (``ModelBank.ready`` False) until then."""
    gate = threading.Event()
    model_bank._BUILDER.submit(gate.wait)
    yield gate
    gate.set()


def detect_at_centre(harness, small_map) -> TreeHarness:
    """A Detect tree at small_map's centre location, two of its look-around's frames on the
    blackboard, and the map's index queued behind the busy builder."""
    h = harness(tree({"Detect": {}}), taught=small_map, start=small_map.locations[CENTRE].pose)
    Blackboard.set(keys.FRAMES, look_around(h.driver.sim, embodiment("nao").views)[4:6])
    h.indexed_map.bank = model_bank.ModelBank(small_map.models, binary=False, background=True)
    assert not h.indexed_map.bank.ready
    return h


def test_detect_on_a_robot_stays_running_while_its_index_builds(harness, small_map,
                                                               busy_builder) -> None:
    h = detect_at_centre(harness, small_map)
    detect = Detect()
    detect.setup(driver=RealTimeClock(h.driver.now()), indexed_map=h.indexed_map)
    # ticks 1-3: the index is not built: RUNNING, no frame matched, nothing written
    for _ in range(3):
        detect.tick_once()
        assert detect.status == R and detect.feedback_message == "waiting for the matcher index"
        assert h.blackboard(keys.DETECTIONS) is None
    busy_builder.set()
    h.indexed_map.bank.index  # noqa: B018 - wait for the build, as the robot's next ticks would
    # tick 4: the first frame, RUNNING; tick 5: the second, SUCCESS with the detections
    detect.tick_once()
    assert detect.status == R and h.blackboard(keys.DETECTIONS) is None
    detect.tick_once()
    assert detect.status == S and len(h.blackboard(keys.DETECTIONS)) >= 7


def test_detect_in_the_simulator_waits_for_its_index_within_the_tick(harness, small_map,
                                                                    busy_builder) -> None:
    """A simulated clock stands still while the index builds: the ticks do not depend on
    how long that takes."""
    h = detect_at_centre(harness, small_map)
    h.node("Detect").setup(driver=h.driver, indexed_map=h.indexed_map)
    threading.Timer(0.3, busy_builder.set).start()
    # tick 1: waits for the index, then the first frame: RUNNING; tick 2: SUCCESS
    h.tick()
    expect(h, 1, Detect=R)
    h.tick()
    expect(h, 2, Detect=S)
    assert len(h.blackboard(keys.DETECTIONS)) >= 7


def test_detect_fails_on_blank_frames(harness, small_map) -> None:
    h = harness(tree(sequence({"LookAround": {}}, {"Detect": {}})), taught=small_map)
    h.driver.frames = [blank_frame()]
    # ticks 1-150: Seq RUNNING, LookAround RUNNING (head moves as above), Detect INVALID
    for tick in range(1, 151):
        h.tick()
        expect(h, tick, Seq=R, Seq_LookAround=R, Seq_Detect=INV)
    # tick 151: LookAround SUCCESS (10 blank frames); Detect starts on the first, RUNNING
    # ticks 152-159: Detect RUNNING on frames 2-9
    for tick in range(151, 160):
        h.tick()
        expect(h, tick, Seq=R, Seq_LookAround=S, Seq_Detect=R)
    # tick 160: nothing detected in any frame -> Detect FAILURE ("not enough information")
    h.tick()
    expect(h, 160, Seq=F, Seq_LookAround=S, Seq_Detect=F)
    assert h.blackboard(keys.DETECTIONS) == []
    assert h.node("Detect").feedback_message == "0 in view, 0 remembered"


def test_camera_fault_in_look_around_propagates(harness) -> None:
    h = harness(tree({"LookAround": {}}))
    h.driver.faults["capture"] = DriverError("camera 'top' returned no image")
    # ticks 1-20: LookAround RUNNING (the head moves to the first view)
    for tick in range(1, 21):
        h.tick()
        expect(h, tick, LookAround=R)
    # tick 21: the capture fails: the exception leaves the tick
    with pytest.raises(DriverError, match="returned no image"):
        h.tick()


# --- EstimateLocation ------------------------------------------------------------------------

def test_estimate_location_near_the_true_pose(harness, small_map) -> None:
    # 6 cm and 5 degrees off training location 7 (1.6, 1.5, 0).
    start = Pose.from_degrees(1.65, 1.53, 5.0)
    h = harness(tree({"sequence": {"name": "Localise", "memory": True, "children": [
        {"LookAround": {}}, {"Detect": {}}, {"EstimateLocation": {"prune": True}}]}}),
        taught=small_map, start=start)
    # ticks 1-150: LookAround RUNNING; 151-159: Detect RUNNING (frames 1-9)
    # tick 160: Detect SUCCESS, EstimateLocation SUCCESS, Localise SUCCESS
    for tick in range(1, 161):
        h.tick()
        look = R if tick < 151 else S
        detect = INV if tick < 151 else R if tick < 160 else S
        expect(h, tick, Localise=S if tick == 160 else R, Localise_LookAround=look,
               Localise_Detect=detect, Localise_EstimateLocation=S if tick == 160 else INV)
    estimate = h.blackboard(keys.ESTIMATE)
    assert estimate.ok and estimate.reason == "ok" and estimate.candidates == 19
    pose = small_map.locations[estimate.location].pose
    assert pose.distance_to(h.true_pose) < 0.2, (estimate, h.true_pose)
    assert estimate.location == CENTRE
    # Pruning: the next Detect searches only the objects of the ceil(19 / 4) = 5 locations
    # nearest location 7: itself and its four neighbours at 0.4 m.
    near = [loc for loc in small_map.locations if loc.pose.distance_to(pose) < 0.41]
    assert sorted(loc.index for loc in near) == NEAR_CENTRE
    assert h.blackboard(keys.OBJECTS) == {m for loc in near for m in loc.detections}


@pytest.mark.parametrize("prune", [True, False])
def test_estimate_location_from_stored_detections(harness, small_map, prune: bool) -> None:
    h = harness(tree({"EstimateLocation": {"prune": prune}}), taught=small_map)
    Blackboard.set(keys.DETECTIONS, list(small_map.locations[CENTRE].detections.values()))
    # tick 1: the full search (19 locations): location 7 at distance 0, SUCCESS
    h.tick()
    expect(h, 1, EstimateLocation=S)
    first = h.blackboard(keys.ESTIMATE)
    assert (first.location, first.distance, first.candidates) == (CENTRE, 0.0, 19)
    # tick 2: pruned to the 5 nearest location 7 (or again all 19 without pruning), SUCCESS
    h.tick()
    expect(h, 2, EstimateLocation=S)
    second = h.blackboard(keys.ESTIMATE)
    assert second is not first
    assert (second.location, second.candidates) == (CENTRE, 5 if prune else 19)
    near = {m for i in NEAR_CENTRE for m in small_map.locations[i].detections}
    assert h.blackboard(keys.OBJECTS) == (near if prune else None)


def test_the_odometry_track_keeps_the_estimate_moving_with_the_robot(harness,
                                                                     small_map) -> None:
    # The robot keeps seeing exactly what location 7 stores, but odometry says it walked 1 m
    # on along 7's view heading: with the track, 7 is no candidate any more.
    h = harness(tree({"EstimateLocation": {"prune": True, "track": 0.3}}), taught=small_map)
    Blackboard.set(keys.DETECTIONS, list(small_map.locations[CENTRE].detections.values()))
    h.tick()
    expect(h, 1, EstimateLocation=S)
    assert h.blackboard(keys.ESTIMATE).location == CENTRE
    odometry = h.session.driver.odometry()
    moved = odometry.compose(1.0, 0.0)  # 1 m straight ahead in the odometry frame
    h.session.driver.teleport(moved, reset_odometry=True)
    h.tick()
    expect(h, 2, EstimateLocation=S)
    second = h.blackboard(keys.ESTIMATE)
    view = small_map.locations[CENTRE]
    ahead = (view.pose.x + math.cos(view.view_heading), view.pose.y + math.sin(view.view_heading))
    radius = 2 * math.sqrt(0.09 + 0.25 ** 2 + 0.09)  # the gate: 2 sd of prediction + estimate
    inside = [loc.index for loc in small_map.locations
              if math.hypot(loc.pose.x - ahead[0], loc.pose.y - ahead[1]) <= radius]
    # the pruned candidates (the five nearest 7) inside the gate: only 10, 0.4 m ahead of 7
    assert CENTRE not in inside and set(inside) & set(NEAR_CENTRE) == {10}
    assert (second.location, second.candidates) == (10, 1)


def test_estimate_location_fails_without_detections(harness, small_map) -> None:
    h = harness(tree({"EstimateLocation": {}}), taught=small_map)
    # tick 1: nothing on /perception/detections -> FAILURE, "no detections"
    h.tick()
    expect(h, 1, EstimateLocation=F)
    estimate = h.blackboard(keys.ESTIMATE)
    assert (estimate.location, estimate.reason) == (None, "no detections")
    assert h.node("EstimateLocation").feedback_message == "no detections"
    assert h.blackboard(keys.OBJECTS) is None
    # tick 2: detections of a model no location stores -> FAILURE, "no shared objects"
    alien = replace(next(iter(small_map.locations[CENTRE].detections.values())), model=10_000)
    Blackboard.set(keys.DETECTIONS, [alien])
    h.tick()
    expect(h, 2, EstimateLocation=F)
    assert h.blackboard(keys.ESTIMATE).reason == "no shared objects"


@pytest.mark.parametrize("prune", [True, False])
def test_most_matches_estimate_from_stored_detections(harness, small_map, prune: bool) -> None:
    h = harness(tree({"EstimateLocation": {"method": "most-matches", "prune": prune}}),
                taught=small_map)
    seen = list(small_map.locations[CENTRE].detections.values())
    Blackboard.set(keys.DETECTIONS, seen)
    # the location whose stored objects sum the most of the matches seen now, by hand
    matches = {d.model: d.matches for d in seen}
    scores = {loc.index: sum(matches.get(m, 0) for m in loc.detections)
              for loc in small_map.locations}
    best = max(scores.values())
    # tick 1: the full search (19 locations), SUCCESS
    h.tick()
    expect(h, 1, EstimateLocation=S)
    first = h.blackboard(keys.ESTIMATE)
    assert (first.distance, first.candidates) == (-best, 19)
    assert scores[first.location] == best
    # tick 2: pruned around the first estimate (ceil(19 / 4) = 5 locations) or all 19 again
    h.tick()
    expect(h, 2, EstimateLocation=S)
    assert h.blackboard(keys.ESTIMATE).candidates == (5 if prune else 19)


def test_bag_of_words_estimate_after_a_look_around(harness, small_map) -> None:
    # 6 cm and 5 degrees off training location 7 (1.6, 1.5, 0), as the eq. 4.7 test above
    start = Pose.from_degrees(1.65, 1.53, 5.0)
    h = harness(tree({"sequence": {"name": "Localise", "memory": True, "children": [
        {"LookAround": {}}, {"Detect": {}}, {"EstimateLocation": {"method": "bag-of-words"}}]}}),
        taught=small_map, start=start)
    # ticks 1-150: LookAround RUNNING; 151-159: Detect RUNNING; tick 160: all SUCCESS
    for tick in range(1, 161):
        h.tick()
        expect(h, tick, Localise=S if tick == 160 else R,
               Localise_EstimateLocation=S if tick == 160 else INV)
    assert len(h.blackboard(keys.FEATURES)) == 10  # one per view of the look-around
    estimate = h.blackboard(keys.ESTIMATE)
    assert estimate.ok and estimate.candidates == 19
    assert 0.0 <= estimate.distance < 1.0  # 1 - cosine similarity
    pose = small_map.locations[estimate.location].pose
    assert pose.distance_to(h.true_pose) < 0.45, (estimate, h.true_pose)


def test_the_peers_need_a_map_with_taught_views(harness, small_map) -> None:
    bare = replace(small_map, locations=tuple(replace(loc, views=())
                                              for loc in small_map.locations))
    with pytest.raises(VtmError, match="'EstimateLocation'.*teach the path again"):
        harness(tree({"EstimateLocation": {"method": "bag-of-words"}}), taught=bare)
    with pytest.raises(VtmError, match="'CorrectOrientation'.*teach the path again"):
        harness(tree({"CorrectOrientation": {"method": "bearnav"}}), taught=bare)


def test_pruned_search_reaches_the_location_ahead(small_world) -> None:
    # The small path with a 0.5 m field: 5 stations x 3 rows + 1 target = 16 locations, so
    # ceil(16 / 4) = 4 are searched; a centre location has 4 neighbours at 0.5 m.
    path = replace(small_world.path(), field=FieldSpec(0.5, 0.5, 0.5),
                   target=Circle(np.array([2.8, 1.5]), 0.5))
    field = training_locations(path)
    assert len(field) == 16
    space = SearchSpace([Location(t.index, t.pose, t.is_target) for t in field])
    index = {(round(t.pose.x, 2), round(t.pose.y, 2)): t.index for t in field}
    here, ahead = index[(1.3, 1.5)], index[(1.8, 1.5)]
    last = Estimate(here, 0.1, False, 10, 16, "ok")
    assert ahead in space.candidates(last)


# --- AtTarget --------------------------------------------------------------------------------

def estimate(is_target: bool, shared: int = 20, location: int = 16) -> Estimate:
    # the small map's targets: 13 (2.4, 1.5), 15-17 (2.8, 1.1 | 1.5 | 1.9), 18 (3.2, 1.5), all
    # facing +x; their centroid, the goal, is (2.8, 1.5) = location 16 (0 m to go)
    return Estimate(location, 0.3, is_target, shared, 19, "ok")


def test_at_target_needs_consecutive_fresh_target_estimates(harness, small_map) -> None:
    h = harness(tree({"AtTarget": {}}), taught=small_map)  # confirm 2, shared 3
    script = [
        (None, F, "0/2"),                  # tick 1: no estimate yet -> FAILURE
        (estimate(True), F, "1/2"),        # tick 2: a target estimate -> FAILURE (1 of 2)
        ("same", F, "1/2"),                # tick 3: the same estimate again is not fresh
        (estimate(True), S, "2/2"),        # tick 4: a second fresh target -> SUCCESS
        (estimate(False), F, "0/2"),       # tick 5: a non-target resets the streak
        (estimate(True, shared=2), F, "0/2"),  # tick 6: target sharing 2 < 3 objects: no
        (estimate(True), F, "1/2"),        # tick 7
        (estimate(True), S, "2/2"),        # tick 8
    ]
    for tick, (value, status, streak) in enumerate(script, start=1):
        if value is not None and value != "same":
            Blackboard.set(keys.ESTIMATE, value)
        h.tick()
        expect(h, tick, AtTarget=status)
        assert h.node("AtTarget").feedback_message.startswith(f"{streak} target estimates")


def test_at_target_walks_on_to_the_predicted_goal(harness, small_map) -> None:
    # Nao: confirm 2. Location 13 lies 0.4 m before the goal along its heading, so each
    # estimate of it predicts the goal 0.4 m further on than where the robot was then.
    h = harness(tree({"AtTarget": {}}), taught=small_map)
    # ticks 1-2: two fresh estimates of 13 while standing still -> FAILURE, 0.40 m to go
    for tick in (1, 2):
        Blackboard.set(keys.ESTIMATE, estimate(True, location=13))
        h.tick()
        expect(h, tick, AtTarget=F)
    assert h.node("AtTarget").feedback_message == "2/2 target estimates, 0.40 m to go"

    def walk(metres: float) -> None:
        h.driver.sim.walk(metres)
        h.tick_until(lambda h: not h.driver.sim.busy(), max_ticks=200)

    walk(0.25)  # odometry path 0.25 m; a fresh estimate of 16 predicts the goal at 0.25 m
    Blackboard.set(keys.ESTIMATE, estimate(True, location=16))
    h.tick()  # median of (0.40, 0.40, 0.25) = 0.40 m: 0.15 m to go -> FAILURE
    assert h.status("AtTarget") == F
    assert h.node("AtTarget").feedback_message == "3/2 target estimates, 0.15 m to go"
    walk(0.2)  # 0.45 m walked, past the predicted 0.40 m -> SUCCESS on the next tick
    h.tick()
    assert h.status("AtTarget") == S, h.draw()


def test_pioneer_at_target_needs_four(harness, small_map) -> None:
    h = harness(tree({"AtTarget": {}}, "pioneer"), taught=small_map)
    # ticks 1-3: FAILURE (1/4 .. 3/4); tick 4: SUCCESS
    for tick in range(1, 5):
        Blackboard.set(keys.ESTIMATE, estimate(True))
        h.tick()
        expect(h, tick, AtTarget=S if tick == 4 else F)


def test_pioneer_tolerated_misses_vote_on_the_goal(harness, small_map) -> None:
    # Pioneer: confirm 4, up to 6 misses. Location 7 (1.6, 1.5) is no target and lies 1.2 m
    # before the goal (2.8, 1.5); 16 is the goal. T N N N N T T T: four target estimates, and
    # the goal predictions 0, 1.2 x 4, 0, 0, 0 have the median 0.6 m: the misses keep a robot
    # that saw a few early target estimates walking.
    h = harness(tree({"AtTarget": {}}, "pioneer"), taught=small_map)
    for tick, target in enumerate([True, False, False, False, False, True, True, True], 1):
        Blackboard.set(keys.ESTIMATE, estimate(target, location=16 if target else 7))
        h.tick()
        expect(h, tick, AtTarget=F)
    assert h.node("AtTarget").feedback_message == "4/4 target estimates, 0.60 m to go"


# --- CorrectOrientation ----------------------------------------------------------------------

@pytest.mark.parametrize(("shift", "turn", "running"), [
    (10.0, 10.0, 7),      # 10 deg at 30 deg/s = 0.333 s -> 7 ticks
    (-120.0, -90.0, 60),  # clipped to max_turn 90 deg: 3 s -> 60 ticks
])
def test_nao_turns_by_the_correction(harness, small_map, shift: float, turn: float,
                                     running: int) -> None:
    location = small_map.locations[CENTRE]
    h = harness(tree({"CorrectOrientation": {}}), taught=small_map, start=location.pose)
    Blackboard.set(keys.ESTIMATE, Estimate(CENTRE, 0.1, False, len(location.detections), 19,
                                           "ok"))
    Blackboard.set(keys.DETECTIONS, shifted(location, shift))
    # tick 1 .. running: CorrectOrientation RUNNING (turning); tick running + 1: SUCCESS
    for tick in range(1, running + 2):
        h.tick()
        expect(h, tick, CorrectOrientation=R if tick <= running else S)
    # Eq. 4.9: landmarks further left (CCW) than stored -> the robot turned right: turn left.
    assert math.degrees(h.blackboard(keys.CORRECTION)) == pytest.approx(shift)
    assert h.driver.calls.count("turn") == 1
    # The true turn differs from the commanded by the turn noise (8 %, 3 sigma).
    assert heading_change_deg(h, location.pose) == pytest.approx(turn, rel=0.25)


@pytest.mark.parametrize(("shift", "turn", "ticks"), [
    (10.0, 5.0, 3),    # a fixed 5 deg toward it: 0.083 s at 60 deg/s -> RUNNING 2 ticks
    (-30.0, -5.0, 3),
    (4.0, 0.0, 1),     # inside the +-5 deg dead band: no turn, SUCCESS at once
    (-4.0, 0.0, 1),
])
def test_pioneer_turns_fixed_steps_outside_the_dead_band(harness, small_map, shift: float,
                                                         turn: float, ticks: int) -> None:
    location = small_map.locations[CENTRE]
    h = harness(tree({"CorrectOrientation": {}}, "pioneer"), taught=small_map,
                start=location.pose)
    Blackboard.set(keys.ESTIMATE, Estimate(CENTRE, 0.1, False, 30, 19, "ok"))
    Blackboard.set(keys.DETECTIONS, shifted(location, shift))
    # ticks before the last: RUNNING; the last: SUCCESS
    for tick in range(1, ticks + 1):
        h.tick()
        expect(h, tick, CorrectOrientation=S if tick == ticks else R)
    assert h.driver.calls.count("turn") == (1 if turn else 0)
    assert heading_change_deg(h, location.pose) == pytest.approx(turn, abs=0.2)


def test_correct_orientation_without_shared_objects_does_not_turn(harness, small_map) -> None:
    h = harness(tree({"CorrectOrientation": {}}), taught=small_map)
    Blackboard.set(keys.ESTIMATE, Estimate(CENTRE, 0.1, False, 3, 19, "ok"))
    alien = replace(next(iter(small_map.locations[CENTRE].detections.values())), model=10_000)
    Blackboard.set(keys.DETECTIONS, [alien])
    # tick 1: nothing shared with location 7 -> SUCCESS without turning
    h.tick()
    expect(h, 1, CorrectOrientation=S)
    assert h.blackboard(keys.CORRECTION) is None and "turn" not in h.driver.calls


@pytest.mark.parametrize("turned", [-10.0, 12.0])
def test_bearnav_corrects_the_heading_from_the_image_shift(harness, small_map,
                                                          turned: float) -> None:
    # At training location 7 (taught facing +x), turned by `turned` degrees: Bearnav's mode
    # shift against the views taught there must turn it back, like eq. 4.9.
    location = small_map.locations[CENTRE]
    start = Pose(location.pose.x, location.pose.y, math.radians(turned))
    h = harness(tree({"sequence": {"name": "Fix", "memory": True, "children": [
        {"LookAround": {}}, {"Detect": {}}, {"CorrectOrientation": {"method": "bearnav"}}]}}),
        taught=small_map, start=start)
    Blackboard.set(keys.ESTIMATE, Estimate(CENTRE, 0.1, False, len(location.detections), 19,
                                           "ok"))
    # ticks 1-160: look around and detect; then CorrectOrientation RUNNING while it turns
    for tick in range(1, 161):
        h.tick()
        expect(h, tick, Fix=R, Fix_CorrectOrientation=R if tick == 160 else INV)
    assert math.degrees(h.blackboard(keys.CORRECTION)) == pytest.approx(-turned, abs=2.0)
    # the turn of about 10 deg at 30 deg/s takes some 7 ticks, then SUCCESS
    ticks = h.tick_until(lambda h: h.node("Fix").status != R, max_ticks=20)
    assert 5 <= ticks <= 10
    expect(h, 160 + ticks, Fix=S, Fix_CorrectOrientation=S)
    assert math.degrees(h.true_pose.theta) == pytest.approx(0.0, abs=3.0)


# --- StepForward -----------------------------------------------------------------------------

@pytest.mark.parametrize(("robot", "step", "running"), [
    ("nao", 0.25, 50),      # 0.25 m at 0.1 m/s = 2.5 s -> 50 ticks
    ("pioneer", 0.05, 4),   # 0.05 m at 0.3 m/s = 0.167 s -> 4 ticks
])
def test_step_forward_walks_one_step(harness, robot: str, step: float, running: int) -> None:
    h = harness(tree({"StepForward": {}}, robot))
    start = h.true_pose
    # ticks 1 .. running: StepForward RUNNING, /nav/steps 0; tick running + 1: SUCCESS, steps 1
    for tick in range(1, running + 2):
        h.tick()
        done = tick > running
        expect(h, tick, StepForward=S if done else R)
        assert h.blackboard(keys.STEPS) == (1 if done else 0)
    assert h.driver.odometry().x - start.x == pytest.approx(step)
    assert h.true_pose.distance_to(start) == pytest.approx(step, rel=0.35)  # 10 % walk noise


def test_preempted_step_forward_stops_the_robot(harness) -> None:
    h = harness(tree(reactive(queue("Guard", ["failure"] * 5, "success"),
                              {"StepForward": {}})))
    start = h.driver.odometry()
    # ticks 1-5: Root RUNNING, Guard FAILURE, StepForward RUNNING (walking)
    for tick in range(1, 6):
        h.tick()
        expect(h, tick, Root=R, Root_Guard=F, Root_StepForward=R)
    # tick 6: Guard SUCCESS preempts: StepForward INVALID, stop called, no step counted
    h.tick()
    expect(h, 6, Root=S, Root_Guard=S, Root_StepForward=INV)
    assert h.driver.calls.count("stop") == 1 and h.blackboard(keys.STEPS) == 0
    stopped = h.true_pose
    # ticks 7-10: Guard SUCCESS, StepForward INVALID; the robot stands still
    for tick in range(7, 11):
        h.tick()
        expect(h, tick, Root=S, Root_Guard=S, Root_StepForward=INV)
    assert h.true_pose == stopped
    # It walked 5 ticks of 0.05 s at 0.1 m/s before being stopped: 2.5 cm by odometry.
    assert h.driver.odometry().x - start.x == pytest.approx(0.025)


# --- ObstacleAvoid ---------------------------------------------------------------------------

def test_obstacle_avoid_fails_when_clear(harness) -> None:
    h = harness(tree({"ObstacleAvoid": {}}))
    # tick 1: nearest reading above 0.4 m, no bump -> FAILURE
    h.tick()
    expect(h, 1, ObstacleAvoid=F)
    assert h.blackboard(keys.NEAREST) > 0.4 and h.blackboard(keys.AVOIDING) is False
    assert not {"walk", "turn", "stop"} & set(h.driver.calls)


def test_obstacle_avoid_waits_then_turns_away_from_the_near_side(harness) -> None:
    h = harness(tree({"ObstacleAvoid": {"wait": 1.02}}))
    walking_into_it(h)
    start = h.true_pose
    h.driver.ranges_override = {"sonar_left": 0.3, "sonar_right": 2.0}
    # tick 1: walking, blocked at 0.3 m on the left: stop, wait -> RUNNING, avoiding, full search
    # ticks 2-21: still blocked, waiting (up to 1.02 s) -> RUNNING
    for tick in range(1, 22):
        h.tick()
        expect(h, tick, ObstacleAvoid=R)
    assert h.blackboard(keys.AVOIDING) is True and h.blackboard(keys.OBJECTS, "unset") is None
    assert "turn" not in h.driver.calls and h.true_pose == start
    # tick 22: waited 1.05 s -> turn right 45 deg, RUNNING; the turn clears the way
    h.tick()
    expect(h, 22, ObstacleAvoid=R)
    assert h.driver.calls.count("turn") == 1
    h.driver.ranges_override = {"sonar_left": 2.0, "sonar_right": 2.0}
    # ticks 23-51: turning (1.5 s) RUNNING; tick 52: walk 0.15 m starts, RUNNING;
    # ticks 53-81: walking (1.5 s) RUNNING; tick 82: SUCCESS, no longer avoiding
    for tick in range(23, 83):
        h.tick()
        expect(h, tick, ObstacleAvoid=S if tick == 82 else R)
    assert h.blackboard(keys.AVOIDING) is False
    assert h.node("ObstacleAvoid").feedback_message == "evaded"
    assert heading_change_deg(h, start) == pytest.approx(-45.0, rel=0.25)  # right = CW
    assert h.true_pose.distance_to(start) == pytest.approx(0.15, rel=0.35)


def walking_into_it(h) -> None:
    """Start a walk outside the tree: ObstacleAvoid only acts on a robot that moves."""
    h.driver.sim.walk(1.0)
    h.driver.sim.advance(0.1)


def test_obstacle_avoid_leaves_a_robot_that_stands_still_alone(harness) -> None:
    h = harness(tree({"ObstacleAvoid": {}}))
    h.driver.ranges_override = {"sonar_left": 0.3, "sonar_right": 0.3}
    # ticks 1-3: something near, but the robot stands (looking around): FAILURE, no command
    for tick in range(1, 4):
        h.tick()
        expect(h, tick, ObstacleAvoid=F)
    assert not {"stop", "walk", "turn"} & set(h.driver.calls)


def test_obstacle_avoid_succeeds_when_the_way_clears(harness) -> None:
    h = harness(tree({"ObstacleAvoid": {}}))
    walking_into_it(h)
    h.driver.ranges_override = {"sonar_left": 2.0, "sonar_right": 0.3}
    # ticks 1-3: blocked, waiting -> RUNNING
    for tick in range(1, 4):
        h.tick()
        expect(h, tick, ObstacleAvoid=R)
    # tick 4: the person walked away -> SUCCESS without any evasion
    h.driver.ranges_override = None
    h.tick()
    expect(h, 4, ObstacleAvoid=S)
    assert h.node("ObstacleAvoid").feedback_message == "the way cleared"
    assert not {"walk", "turn"} & set(h.driver.calls)


def test_obstacle_avoid_preempts_the_visual_step(harness, small_map) -> None:
    h = harness(NAO_NAVIGATE, taught=small_map)
    h.tick_until(lambda h: h.status("Navigate/Visual step/StepForward") == R, max_ticks=400)
    walking = h.true_pose
    # that tick: Navigate RUNNING, Arrived FAILURE, ObstacleAvoid FAILURE, Visual step RUNNING
    expect(h, 0, Navigate=R, Navigate_Arrived=F, Navigate_ObstacleAvoid=F,
           **{"Navigate_Visual step": R, "Navigate_Visual step_StepForward": R})
    stops = h.driver.calls.count("stop")
    h.driver.ranges_override = {"sonar_left": 0.3, "sonar_right": 2.0}
    # next tick: ObstacleAvoid RUNNING; Visual step and StepForward INVALID; the robot stops
    h.tick()
    expect(h, 1, Navigate=R, Navigate_Arrived=F, Navigate_ObstacleAvoid=R,
           **{"Navigate_Visual step": INV, "Navigate_Visual step_StepForward": INV})
    assert h.driver.calls.count("stop") > stops
    stopped = h.true_pose
    assert stopped.distance_to(walking) < 0.01
    # while it waits for the obstacle to go: ObstacleAvoid RUNNING, the robot still
    for tick in range(2, 6):
        h.tick()
        expect(h, tick, Navigate_ObstacleAvoid=R, **{"Navigate_Visual step": INV})
    assert h.true_pose == stopped


CLEAR = {"sonar_left": 2.0, "sonar_right": 2.0}
"""Sonar readings that see nothing: the body hits what the sonars miss."""
FACING_THE_WALL = Pose(3.6, 1.5, 0.0)
"""0.4 m from the small room's east wall, facing it."""


def motion_calls(h, since: int) -> list[str]:
    return [c for c in h.driver.calls[since:] if c in ("walk", "turn", "stop", "set_head")]


def test_a_bump_during_step_forward_keeps_the_back_off(harness) -> None:
    h = harness(tree(reactive({"ObstacleAvoid": {"turn": 90}}, {"StepForward": {"step": 1.0}})),
                start=FACING_THE_WALL)
    h.driver.ranges_override = CLEAR
    # until the body hits the wall: Root RUNNING, ObstacleAvoid FAILURE, StepForward RUNNING
    h.tick_until(lambda h: h.status("Root/StepForward") == R)
    h.tick_until(lambda h: h.status("Root/ObstacleAvoid") != F, max_ticks=100)
    # the bump tick: ObstacleAvoid RUNNING stops and backs off; the preempted StepForward is
    # INVALID and does not stop the back-off (it no longer owns the body)
    expect(h, 0, Root=R, Root_ObstacleAvoid=R, Root_StepForward=INV)
    calls = len(h.driver.calls)
    assert h.session.actuators.latest("body").command == "walk -0.100"
    hit = h.true_pose
    # ticks 1-19: backing off 0.1 m at 0.1 m/s (1 s from the bump tick) -> RUNNING,
    # StepForward INVALID
    for tick in range(1, 20):
        h.tick()
        expect(h, tick, Root=R, Root_ObstacleAvoid=R, Root_StepForward=INV)
    assert motion_calls(h, calls) == []
    assert hit.x - h.true_pose.x == pytest.approx(0.1, rel=0.35)
    # tick 20: the sonars read clear, yet it turns once: 90 deg CCW (no side nearer)
    h.tick()
    expect(h, 20, Root_ObstacleAvoid=R)
    assert motion_calls(h, calls) == ["turn"]
    assert h.session.actuators.latest("body").command == f"turn {math.radians(90):+.4f}"
    # ticks 21-79: turning (3 s); tick 80: walk 0.15 m clear, along the wall; ticks 81-109
    # walking; tick 110: SUCCESS "evaded"
    for tick in range(21, 111):
        h.tick()
        expect(h, tick, Root_ObstacleAvoid=S if tick == 110 else R)
    assert motion_calls(h, calls) == ["turn", "walk"]
    assert h.node("ObstacleAvoid").feedback_message == "evaded"
    assert heading_change_deg(h, hit) == pytest.approx(90.0, rel=0.25)


def test_a_bump_the_sonars_miss_does_not_loop(harness) -> None:
    """The old fault: back-off cancelled, no turn, 0.15 m straight back into the wall."""
    h = harness(tree(reactive({"ObstacleAvoid": {}}, {"StepForward": {"step": 0.25}})),
                start=FACING_THE_WALL)
    h.driver.ranges_override = CLEAR
    body = h.session.actuators
    evasions: list[tuple[Pose, float]] = []  # (pose at the bump, heading when walking clear)
    for _ in range(600):  # 30 s
        before = body.latest("body")
        h.tick()
        after = body.latest("body")
        if after is not before and after is not None and after.owner == "ObstacleAvoid":
            if after.command == "walk -0.100":
                evasions.append((h.true_pose, math.nan))
            elif after.command == "walk +0.150":
                evasions[-1] = (evasions[-1][0], h.true_pose.theta)
    assert len(evasions) >= 2
    for bumped_at, walked_clear in evasions:
        if not math.isnan(walked_clear):  # every clearance walk after a turn of >= 45 deg
            assert abs(math.degrees(wrap_angle(walked_clear - bumped_at.theta))) > 35.0
    headings = {round(math.degrees(p.theta) / 45.0) for p, _ in evasions}
    assert len(headings) == len(evasions), "two bumps facing the same way: a loop"


def test_boxed_in_is_failure_with_a_reason(harness) -> None:
    h = harness(tree({"ObstacleAvoid": {"wait": 0.5}}))
    walking_into_it(h)
    start = h.true_pose
    h.driver.ranges_override = {"sonar_left": 0.2, "sonar_right": 0.3}  # near on every side
    # tick 1: walking, blocked: stop, wait -> RUNNING; ticks 2-10: waiting (0.5 s)
    for tick in range(1, 11):
        h.tick()
        expect(h, tick, ObstacleAvoid=R)
    # ticks 11 .. 11 + 8 * 30 - 1: eight 45-degree turns CW (the left side is nearer), RUNNING
    for tick in range(11, 11 + 8 * 30):
        h.tick()
        expect(h, tick, ObstacleAvoid=R)
    assert h.driver.calls.count("turn") == 8 and h.driver.calls.count("walk") == 0
    # the tick after the last turn: still blocked all round -> FAILURE, with the reason
    h.tick()
    expect(h, 251, ObstacleAvoid=F)
    assert h.node("ObstacleAvoid").feedback_message == "boxed in: blocked after 8 turns of 45 deg"
    assert h.blackboard(keys.AVOIDING) is False
    assert h.driver.calls.count("walk") == 0 and h.true_pose.distance_to(start) < 0.02
    assert abs(heading_change_deg(h, start)) < 0.25 * 360  # a whole circle, within turn noise


# --- Explore, Stop ---------------------------------------------------------------------------

def test_explore_turns_and_widens_the_search(harness) -> None:
    h = harness(tree({"Explore": {"turn": 45}}))
    start = h.true_pose
    Blackboard.set(keys.OBJECTS, {1, 2, 3})
    # tick 1: turn 45 deg CCW starts, /localisation/objects = None (all models), RUNNING
    # ticks 2-30: turning (1.5 s) RUNNING; tick 31: SUCCESS
    for tick in range(1, 32):
        h.tick()
        expect(h, tick, Explore=S if tick == 31 else R)
        assert h.blackboard(keys.OBJECTS, "unset") is None
    assert heading_change_deg(h, start) == pytest.approx(45.0, rel=0.25)


def test_stop_stops_and_records_arrival(harness) -> None:
    h = harness(tree({"Stop": {}}))
    h.driver.walk(1.0)
    # tick 1: Stop SUCCESS, driver.stop called, /nav/arrived True
    h.tick()
    expect(h, 1, Stop=S)
    assert h.driver.calls.count("stop") == 1 and h.blackboard(keys.ARRIVED) is True
    assert h.session.arrived
    stopped = h.true_pose
    h.driver.advance(1.0)
    assert h.true_pose == stopped and not h.driver.sim.busy()
