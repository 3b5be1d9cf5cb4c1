"""Search-space pruning (section 5.3.2) on 20 locations along a line, 1 m apart."""

from __future__ import annotations

import math

import pytest

from vtm_bt.geometry import Pose
from vtm_bt.localisation.estimate import Estimate
from vtm_bt.localisation.pruning import PrunedChain, SearchSpace
from vtm_bt.localisation.tracking import OdometryTrack
from vtm_bt.mapping.model import Location
from vtm_bt.vision.detection import Detection


def det(model: int) -> Detection:
    return Detection(model=model, matches=10, centroid=(0.0, 0.0), body_x=0.0, body_y=0.0,
                     cov_x=1.0, cov_y=1.0, cov_xy=0.0, box=(0.0, 0.0, 1.0, 1.0))


def line(targets: set[int]) -> list[Location]:
    # Location i sits at x = i metres facing along the line (east) and stores models i and
    # i + 100.
    return [Location(i, Pose(float(i), 0.0, 0.0), i in targets,
                     {i: det(i), i + 100: det(i + 100)}) for i in range(20)]


def at(index: int | None) -> Estimate:
    if index is None:
        return Estimate(None, math.inf, False, 0, 20, "no detections")
    return Estimate(index, 0.1, False, 3, 20, "ok")


def test_first_all_then_a_quarter_nearest() -> None:
    space = SearchSpace(line({18, 19}))
    assert space.candidates(None) == list(range(20))
    assert space.candidates(at(None)) == list(range(20))
    assert space.candidates(at(5)) == [3, 4, 5, 6, 7]
    assert space.candidates(at(0)) == [0, 1, 2, 3, 4]
    assert space.candidates(at(15)) == [13, 14, 15, 16, 17]


def test_target_among_nearest_adds_half_and_all_targets() -> None:
    space = SearchSpace(line({13, 19}))
    # Nearest 5 of 11: 9..13 holds target 13 -> nearest 10 of 11: 11, 10, 12, 9, 13, 8, 14,
    # 7, 15 and both of 6 / 16, tied at 5 m with the tenth; plus every target (19).
    assert space.candidates(at(11)) == [6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 19]
    assert space.candidates(at(8)) == [6, 7, 8, 9, 10]   # no target within the nearest 5


def test_objects_of_the_candidates() -> None:
    space = SearchSpace(line(set()))
    assert space.objects([3, 4]) == {3, 4, 103, 104}
    assert space.objects(space.candidates(at(None))) == set(range(20)) | set(range(100, 120))
    assert space.objects([]) == set()


def test_fractions_and_bad_input() -> None:
    space = SearchSpace(line(set()), fraction=0.1)
    assert space.candidates(at(10)) == [9, 10, 11]      # 9 and 11 tie for the second place
    small = SearchSpace(line(set())[:3])                 # ceil(3 / 4) = 1: only the estimate
    assert small.candidates(at(1)) == [1]
    with pytest.raises(ValueError, match="not in the search space"):
        space.candidates(at(42))
    with pytest.raises(ValueError, match="fraction"):
        SearchSpace(line(set()), fraction=0.0)
    with pytest.raises(ValueError, match="unique"):
        SearchSpace(line(set()) + line(set())[:1])


def test_pruned_chain_follows_and_breaks() -> None:
    # every location stores 2 objects; min_coverage 0.3 needs 0.6 of them: 1 shared chains
    chain = PrunedChain(SearchSpace(line({18, 19})), min_coverage=0.3)
    assert chain.candidates() == list(range(20))  # nothing to chain from yet
    assert chain.follow(Estimate(5, 0.1, False, 1, 20, "ok")) == {
        i for i in (3, 4, 5, 6, 7) for i in (i, i + 100)}
    assert chain.candidates() == [3, 4, 5, 6, 7]
    # a restart (an evasion cleared /localisation/objects) searches everything once
    assert chain.candidates(restart=True) == list(range(20))
    chain.follow(Estimate(5, 0.1, False, 2, 20, "ok"))
    # an estimate without a location breaks the chain
    assert chain.follow(at(None)) is None and chain.candidates() == list(range(20))
    # so does a winner that shares too few of its stored objects (0 of 2 < 0.3 * 2)
    chain.follow(Estimate(9, 0.1, False, 2, 20, "ok"))
    assert chain.follow(Estimate(9, 0.1, False, 0, 20, "ok")) is None
    assert chain.candidates() == list(range(20))


def test_the_odometry_track_gates_the_candidates() -> None:
    # track: estimates 0.3 m off, gate 2 sd; locations 1 m apart along x
    chain = PrunedChain(SearchSpace(line(set())), min_coverage=0.3, track=OdometryTrack(0.3))
    assert chain.candidates(odometry=Pose(0.0, 0.0, 0.0)) == list(range(20))  # no track yet
    chain.follow(Estimate(5, 0.1, False, 2, 20, "ok"), Pose(0.0, 0.0, 0.0), heading=0.0)
    # gate radius 2 sqrt(0.09 + 0.09) = 0.85 m around (5, 0): of 3..7 only 5
    assert chain.candidates(odometry=Pose(0.0, 0.0, 0.0)) == [5]
    # 1 m on: around (6, 0), radius 2 sqrt(0.09 + 0.25^2 + 0.09) = 0.98 m
    assert chain.candidates(odometry=Pose(1.0, 0.0, 0.0)) == [6]
    # a restart (an evasion) searches every location, still inside the gate
    assert chain.candidates(restart=True, odometry=Pose(1.0, 0.0, 0.0)) == [6]
    # turned round on the spot: no location there faces that way; those in the disc then
    assert chain.candidates(odometry=Pose(1.0, 0.0, math.pi)) == [6]
    assert chain.track.active
    # odometry puts the robot 1.5 m off the line (gate radius 2 sqrt(0.09 + 0.375^2 + 0.09)
    # = 1.13 m): no candidate inside; the track is reset
    assert chain.candidates(odometry=Pose(1.0, 1.5, 0.0)) == list(range(20))
    assert not chain.track.active
    chain.follow(Estimate(9, 0.1, False, 2, 20, "ok"), Pose(0.0, 0.0, 0.0), heading=0.0)
    assert chain.candidates(odometry=Pose(0.0, 0.0, 0.0)) == [9]
    # a winner sharing too few of its objects breaks the chain (a full search, in the gate);
    # the third in a row resets the track too
    for _ in range(2):
        assert chain.follow(Estimate(9, 0.1, False, 0, 20, "ok"), Pose(0.0, 0.0, 0.0)) is None
        assert chain.track.active
        assert chain.candidates(odometry=Pose(0.0, 0.0, 0.0)) == [9]
    assert chain.follow(Estimate(9, 0.1, False, 0, 20, "ok"), Pose(0.0, 0.0, 0.0)) is None
    assert not chain.track.active and chain.candidates() == list(range(20))
    # a failed estimate breaks the chain but keeps the track (odometry goes on)
    chain.follow(Estimate(9, 0.1, False, 2, 20, "ok"), Pose(0.0, 0.0, 0.0), heading=0.0)
    assert chain.follow(at(None), Pose(0.0, 0.0, 0.0)) is None and chain.track.active
    assert chain.candidates(odometry=Pose(-1.0, 0.0, 0.0)) == [8]
    # kidnapped: the gated candidates share nothing with what the robot sees, estimate after
    # estimate; the third failure in a row resets the track and the search covers everything
    assert chain.follow(at(None), Pose(-1.0, 0.0, 0.0)) is None and chain.track.active
    assert chain.candidates(odometry=Pose(-1.0, 0.0, 0.0)) == [8]
    assert chain.follow(at(None), Pose(-1.0, 0.0, 0.0)) is None and not chain.track.active
    assert chain.candidates(odometry=Pose(-1.0, 0.0, 0.0)) == list(range(20))
    # a chained estimate in between starts the count again
    chain.follow(Estimate(9, 0.1, False, 2, 20, "ok"), Pose(0.0, 0.0, 0.0), heading=0.0)
    for _ in range(2):
        chain.follow(at(None), Pose(0.0, 0.0, 0.0))
        chain.follow(Estimate(9, 0.1, False, 2, 20, "ok"), Pose(0.0, 0.0, 0.0), heading=0.0)
    assert chain.track.active


def test_the_track_predicts_with_odometry_and_corrects_by_gain() -> None:
    track = OdometryTrack(measurement_sd=0.3, odometry_sd=0.25, gate_sds=2.0,
                          heading_gain=0.3)
    assert track.predict(Pose(0.0, 0.0, 0.0)) is None and track.gate(Pose(0, 0, 0)) is None
    # robot at (1, 2) facing +y in the map while odometry says heading 0 at (10, 0)
    track.update((1.0, 2.0), math.pi / 2, Pose(10.0, 0.0, 0.0))
    xy, var = track.predict(Pose(10.4, 0.0, 0.0))  # 0.4 m along odometry x = map +y
    assert xy == pytest.approx([1.0, 2.4]) and var == pytest.approx(0.09 + 0.1 ** 2)
    gate = track.gate(Pose(10.4, 0.0, 0.0))
    assert gate.radius == pytest.approx(2 * math.sqrt(0.10 + 0.09))
    assert gate.holds(1.0, 3.27, math.pi / 2) and not gate.holds(1.0, 3.28, math.pi / 2)
    # headings within 60 degrees of the predicted one (+y)
    assert gate.heading == pytest.approx(math.pi / 2)
    assert gate.holds(1.0, 2.4, math.radians(149)) and not gate.holds(1.0, 2.4, math.radians(151))
    # an estimate 0.2 m further: gain 0.10 / 0.19
    track.update((1.0, 2.6), math.pi / 2 + 0.1, Pose(10.4, 0.0, 0.0))
    xy, var = track.predict(Pose(10.4, 0.0, 0.0))
    assert xy == pytest.approx([1.0, 2.4 + 0.2 * 0.10 / 0.19])
    assert var == pytest.approx(0.10 * (1 - 0.10 / 0.19))
    # the heading offset moved 0.3 of the way to the measured 0.1 rad more
    xy2, _ = track.predict(Pose(11.4, 0.0, 0.0))
    assert xy2 - xy == pytest.approx([-math.sin(0.03), math.cos(0.03)])
    # an estimate whose heading disagrees by more than 60 degrees is not folded in
    assert not track.update((5.0, 5.0), -math.pi / 2, Pose(10.4, 0.0, 0.0))
    assert track.predict(Pose(11.4, 0.0, 0.0))[0] == pytest.approx(xy2)
    assert track.heading(Pose(10.4, 0.0, 0.5)) == pytest.approx(math.pi / 2 + 0.03 + 0.5)
    with pytest.raises(ValueError, match="heading_gain"):
        OdometryTrack(heading_gain=0.0)
    with pytest.raises(ValueError, match="measurement_sd"):
        OdometryTrack(measurement_sd=0.0)
    with pytest.raises(ValueError, match="heading_tolerance"):
        OdometryTrack(heading_tolerance=0.0)


def test_the_gate_keeps_the_locations_taught_facing_the_robots_way() -> None:
    # the same corridor spot taught both ways: 0 facing east, 1 facing west, 0.1 m apart
    both = [Location(0, Pose(0.0, 0.0, 0.0), False, {1: det(1), 2: det(2)}),
            Location(1, Pose(0.0, 0.1, math.pi), False, {3: det(3), 4: det(4)}),
            Location(2, Pose(5.0, 0.0, 0.0), False, {5: det(5), 6: det(6)})]
    chain = PrunedChain(SearchSpace(both, fraction=1.0), min_coverage=0.3,
                        track=OdometryTrack(0.3))
    chain.follow(Estimate(0, 0.1, False, 2, 3, "ok"), Pose(0.0, 0.0, 0.0), heading=0.1)
    assert chain.candidates(odometry=Pose(0.0, 0.0, 0.0)) == [0]
    # turned round on the spot (odometry says so): the west-facing one
    assert chain.candidates(odometry=Pose(0.0, 0.0, math.pi)) == [1]
