"""Experiment framework: world changes, start sampling, the job runner and its progress bar,
and a ``--quick`` smoke test of every ``vtm-bt experiment`` into tmp_path (its figure redrawn
by ``vtm-bt experiment replot``)."""

from __future__ import annotations

import argparse
import io
import json
import math
from importlib.metadata import version

import numpy as np
import pytest

from vtm_bt.experiments.cli import NAMES, add_experiment_parser, parse_baselines
from vtm_bt.experiments.common import resolve_world, route_heading, sample_starts
from vtm_bt.experiments.navigation import BASELINES, kidnap_pose, running_limits
from vtm_bt.experiments.parallel import run_jobs
from vtm_bt.experiments.studies import add_people, occlude
from vtm_bt.geometry import wrap_angle
from vtm_bt.progress import Progress
from vtm_bt.world.free_space import clearance
from vtm_bt.world.loader import load_world


def test_occlusion_removes_a_seeded_fraction_and_moves_along_walls():
    world = load_world(resolve_world("u_maze"))
    n = len(world.landmarks)
    cut = occlude(world, 0.3, seed=4)
    assert len(cut.landmarks) == n - round(0.3 * n)
    assert occlude(world, 0.3, seed=4).landmarks == cut.landmarks
    assert {lm.name for lm in cut.landmarks} < {lm.name for lm in world.landmarks}
    moved = occlude(world, 0.5, seed=4, mode="move")
    before = {lm.name: lm for lm in world.landmarks}
    shifted = [lm for lm in moved.landmarks
               if not np.allclose(lm.segment, before[lm.name].segment)]
    assert shifted
    for lm in shifted:
        a, b = before[lm.name].segment
        d = lm.segment - before[lm.name].segment
        along = (b - a) / np.linalg.norm(b - a)
        assert 1.0 <= np.linalg.norm(d[0]) <= 2.0
        assert abs(along[0] * d[0][1] - along[1] * d[0][0]) < 1e-9  # along its own wall
    assert occlude(world, 0.0, 1).landmarks == world.landmarks
    with pytest.raises(ValueError):
        occlude(world, 1.5, 1)


def test_people_walk_toward_the_route_from_free_space():
    world = load_world(resolve_world("lounge"))
    path = world.path()
    crowded = add_people(world, path, 3, seed=2)
    people = crowded.obstacles[len(world.obstacles):]
    assert len(people) == 3
    for p in people:
        assert p.moving and clearance(world, *p.center) >= p.radius
        # velocity points toward the route: the distance to the route shrinks
        ahead = p.center + p.velocity
        assert _route_distance(path.route, ahead) < _route_distance(path.route, p.center)


def _route_distance(route: np.ndarray, point: np.ndarray) -> float:
    best = math.inf
    for a, b in zip(route[:-1], route[1:], strict=True):
        t = np.clip(np.dot(point - a, b - a) / np.dot(b - a, b - a), 0, 1)
        best = min(best, float(np.linalg.norm(a + t * (b - a) - point)))
    return best


def test_starts_are_free_inside_the_circle_and_face_the_route():
    world = load_world(resolve_world("lounge"))
    path = world.path()
    starts = sample_starts(world, path, 50, seed=3, margin=0.21)
    assert len(starts) == 50 and starts == sample_starts(world, path, 50, 3, 0.21)
    for s in starts:
        assert path.starts.contains(s.x, s.y) and clearance(world, s.x, s.y) >= 0.21
        assert abs(wrap_angle(s.theta - route_heading(path))) <= math.radians(20) + 1e-9
    xs = np.array([s.x for s in starts]) - path.starts.center[0]
    assert abs(xs.mean()) < 0.15     # spread over the whole circle, not one side


def test_kidnap_pose_lies_near_the_route_outside_the_target():
    world = load_world(resolve_world("lounge"))
    path = world.path()
    rng = np.random.default_rng(0)
    for _ in range(20):
        p = kidnap_pose(world, path, rng, 0.5, 0.21)
        assert _route_distance(path.route, np.array([p.x, p.y])) <= 0.5 + 1e-9
        assert not path.target.contains(p.x, p.y) and clearance(world, p.x, p.y) >= 0.21


def test_run_jobs_keeps_order_across_processes():
    assert run_jobs(math.factorial, [5, 3, 0, 4], workers=2, quiet=True) == [120, 6, 1, 24]
    assert run_jobs(math.factorial, [3], workers=4, quiet=True) == [6]
    with pytest.raises(ValueError):
        run_jobs(math.factorial, [2, -1], workers=2, quiet=True)


def test_progress_is_quiet_off_a_terminal_and_counts_on_one():
    quiet = io.StringIO()
    bar = Progress(3, "runs", stream=quiet)  # a StringIO is no terminal
    for _ in range(3):
        bar.advance()
    bar.close()
    assert (bar.enabled, bar.done, quiet.getvalue()) == (False, 3, "")
    shown = io.StringIO()
    bar = Progress(4, "navigation lounge", stream=shown, enabled=True)
    bar.advance()
    bar.advance(3)
    bar.close()
    text = shown.getvalue()
    assert "navigation lounge" in text and "4/4" in text and text.endswith("\n")
    silent = Progress(0, "nothing", stream=io.StringIO(), enabled=False)
    silent.close()
    assert silent.total == 1


def test_running_limits_after_each_run():
    ns, rates, lows, highs = running_limits([True, False, True])
    assert ns == [1, 2, 3] and rates == pytest.approx([1.0, 0.5, 2 / 3])
    assert lows[0] == pytest.approx(0.005) and highs[0] == 1.0


@pytest.fixture(scope="module")
def cache(tmp_path_factory: pytest.TempPathFactory) -> str:
    return str(tmp_path_factory.mktemp("maps"))


KEYS = {
    "path-formation": {"paths", "methods", "runs"},
    "location-estimation": {"neighbours", "rates", "baselines", "best_subset"},
    "navigation": {"runs", "successes", "rate", "ci_low", "ci_high", "runs_detail", "summary"},
    "occlusion": {"values", "rates", "ci_low", "ci_high", "runs_detail"},
    "lighting": {"values", "rates", "ci_low", "ci_high"},
    "moving-obstacles": {"values", "rates", "ci_low", "ci_high"},
    "kidnapped": {"values", "rates", "ci_low", "ci_high"},
}


QUICK_BASELINES = {"occlusion": "most-matches", "lighting": "bearnav"}
"""Studies whose smoke test also runs a baseline (they share the code; the bag of words, whose
k-means takes seconds per process, runs in the navigation smoke test)."""


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_quick_experiment_writes_json_and_plot(name, cache, tmp_path, capsys):
    parser = argparse.ArgumentParser()
    add_experiment_parser(parser.add_subparsers(dest="verb"))
    # navigation runs every baseline (one run each); two studies one (a smoke test, kept short)
    baselines = "all" if name == "navigation" else QUICK_BASELINES.get(name, "none")
    runs = ["--runs", "1"] if name == "navigation" else []
    args = parser.parse_args(["experiment", name, "--quick", "--cache", cache, "--workers", "1",
                              "--quiet", "--json", str(tmp_path / "r.json"),
                              "--plot", str(tmp_path / "r.png"), "--baselines", baselines,
                              *runs])
    assert args.func(args) == 0
    result = json.loads((tmp_path / "r.json").read_text())
    assert KEYS[name] <= result.keys()
    # what the numbers depend on, as installed here
    assert result["environment"]["opencv-contrib-python-headless"] == version(
        "opencv-contrib-python-headless") and result["environment"]["python"].startswith("3.")
    assert (tmp_path / "r.png").read_bytes().startswith(b"\x89PNG")
    assert (tmp_path / "r.png").stat().st_size > 1000
    # the figure again from the saved result, as a vector file, without running anything
    again = parser.parse_args(["experiment", "replot", str(tmp_path / "r.json"), "-o",
                               str(tmp_path / "r.pdf")])
    assert again.func(again) == 0
    assert (tmp_path / "r.pdf").read_bytes().startswith(b"%PDF")
    if name == "location-estimation":
        assert result["neighbours"] == [0, 1, 2, 3, 4]
        assert set(result["baselines"]) == {"random", "most matches", "bag of words"}
        assert all(0.0 <= r <= 1.0 for rates in result["rates"].values() for r in rates)
    if name == "path-formation":
        assert set(result["paths"]["u6"]["methods"]) == {"eq4.9", "bearnav"}
    if name == "navigation":
        assert result["runs"] == len(result["runs_detail"]) == 1
        assert result["ci_low"] <= result["rate"] <= result["ci_high"]
        assert list(result["baselines"]) == list(BASELINES)
        for baseline in result["baselines"].values():
            assert baseline["runs"] == len(baseline["runs_detail"]) == 1
            # same starts and seeds as the thesis' method
            assert [d["start_pose"] for d in baseline["runs_detail"]] == [
                d["start_pose"] for d in result["runs_detail"]]
    if name in QUICK_BASELINES:
        (baseline,) = result["baselines"].values()
        assert baseline["leaf_options"] == BASELINES[QUICK_BASELINES[name]]
        assert len(baseline["rates"]) == len(result["values"]) == 1
    assert name in capsys.readouterr().out


def test_baselines_option_names_the_known_peers():
    parser = argparse.ArgumentParser()
    add_experiment_parser(parser.add_subparsers(dest="verb"))
    from vtm_bt.errors import InputError

    for text, wanted in (("all", tuple(BASELINES)), ("none", ()),
                         ("bearnav,most-matches", ("bearnav", "most-matches"))):
        args = parser.parse_args(["experiment", "navigation", "--baselines", text])
        assert parse_baselines(args.baselines) == wanted
    # the method alone by default: 20 navigation runs stay within minutes
    assert parse_baselines(parser.parse_args(["experiment", "navigation"]).baselines) == ()
    with pytest.raises(InputError, match="--baselines.*most-matches, bag-of-words, bearnav.*"
                                         "'sift'"):
        parse_baselines("sift")
