"""Experiment figures (matplotlib): saved by extension, legends off the data, top views in world
metres, every experiment's ``plot`` a Figure, ``vtm-bt experiment replot``, and matplotlib kept
out of the core and of the experiments' worker start-up."""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from matplotlib.figure import Figure

from vtm_bt.drawing.charts import (
    Series,
    figure_path,
    legend_outside,
    line_plot,
    new_figure,
    pose_arrows,
    save_figure,
)
from vtm_bt.errors import InputError
from vtm_bt.experiments import location_estimation, navigation, path_formation, studies
from vtm_bt.experiments.cli import add_experiment_parser, plotter
from vtm_bt.experiments.common import resolve_world
from vtm_bt.experiments.stats import rate_with_limits
from vtm_bt.geometry import Pose
from vtm_bt.world.loader import load_world

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
MAGIC = {".png": b"\x89PNG", ".svg": b"<?xml", ".pdf": b"%PDF"}


def small_figure() -> Figure:
    fig, axes = new_figure(4, 3)
    handles = line_plot(axes[0, 0], [Series("a", [1, 2, 3], [0.5, 1.0, 1.0], [0.1, 0.4, 0.5],
                                            [0.9, 1.0, 1.0])], "runs N", "rate")
    legend_outside(fig, handles)
    return fig


@pytest.mark.parametrize("name", ["f.png", "f.svg", "f.pdf", "f.PNG", "f"])
def test_the_extension_picks_the_format(tmp_path, name):
    written = save_figure(small_figure(), tmp_path / "sub" / name)
    suffix = written.suffix.lower()
    assert written.name == (name if Path(name).suffix else name + ".png")
    assert written.read_bytes().startswith(MAGIC[suffix])


def test_the_same_figure_is_the_same_file(tmp_path):
    for suffix in MAGIC:
        a = save_figure(small_figure(), tmp_path / f"a{suffix}").read_bytes()
        assert save_figure(small_figure(), tmp_path / f"b{suffix}").read_bytes() == a


def test_other_extensions_are_refused_before_drawing(tmp_path):
    with pytest.raises(InputError, match=r"f\.jpg.*\.png, \.svg, \.pdf"):
        figure_path(tmp_path / "f.jpg")
    with pytest.raises(InputError):
        save_figure(small_figure(), tmp_path / "f.gif")
    assert not list(tmp_path.iterdir())


def test_line_plot_limits_as_band_or_error_bars():
    fig, axes = new_figure()
    ax = axes[0, 0]
    series = [Series("m", [0, 1], [1.0, 0.5], [0.6, 0.2], [1.0, 0.8]),
              Series("b", [0, 1], [1.0, 0.4], dashed=True)]
    handles = line_plot(ax, series, "x", "y")
    assert [label for _, label in handles] == ["m", "b"]
    assert isinstance(handles[0][0], tuple)  # the band under the line, one legend entry
    assert len(ax.collections) == 1  # one band: the series without limits has none
    fig, axes = new_figure()
    line_plot(axes[0, 0], series, "x", "y", limits="bars", dodge=0.1)
    assert len(axes[0, 0].containers) == 1
    with pytest.raises(ValueError):
        line_plot(axes[0, 0], series, "x", "y", limits="whiskers")


def test_the_top_view_lies_under_world_metres():
    world = load_world(resolve_world("u_maze"))
    fig, axes = new_figure(5, 5)
    ax = axes[0, 0]
    handles = pose_arrows(ax, world, world.path("u6"), [Pose(0.75, 1.5, math.pi / 2)],
                          {"m": [Pose(0.8, 1.5, 1.5)]})
    assert ax.get_xlim() == pytest.approx((-0.05, 3.05))
    assert ax.get_ylim() == pytest.approx((-0.05, 3.65))
    assert [label for _, label in handles] == ["taught route", "target area",
                                               "trained pose (numbered)", "m"]
    (image,) = ax.images
    pixels = image.get_array()
    left, right, bottom, top = image.get_extent()

    def shade(x: float, y: float) -> float:
        col = int((x - left) / (right - left) * pixels.shape[1])
        row = int((top - y) / (top - bottom) * pixels.shape[0])
        return float(pixels[row, col].mean())

    # the divider wall runs along x = 1.35 from y = 0 to 2.4; free floor at (0.75, 1.0)
    assert shade(1.35, 1.2) < 200 < 240 < shade(0.75, 1.0)
    assert shade(1.5, 2.4) < 200 < 240 < shade(1.5, 2.9)


def _navigation_result() -> dict:
    detail = [{"success": s} for s in [True] * 9 + [False]]
    worse = [{"success": s} for s in [True, False] * 5]
    return {"experiment": "navigation", "world": "/elsewhere/worlds/lounge.yaml",
            "path": "kitchen", "embodiment": "pioneer", "alpha": 0.01,
            **rate_with_limits([d["success"] for d in detail]), "runs_detail": detail,
            "baselines": {"bearnav": {**rate_with_limits([d["success"] for d in worse]),
                                      "runs_detail": worse}}}


def _study_result() -> dict:
    rates = {"rates": [1.0, 0.5], "ci_low": [0.59, 0.19], "ci_high": [1.0, 0.81],
             "successes": [10, 5]}
    return {"experiment": "occlusion", "study": "occlusion", "x": "fraction removed",
            "world": "lounge", "path": "kitchen", "embodiment": "nao", "runs": 10,
            "alpha": 0.01, "values": [0.0, 0.5], "mode": "move", **rates,
            "baselines": {"most-matches": dict(rates)}}


def _location_result() -> dict:
    return {"experiment": "location-estimation", "world": "maze9", "path": "maze9",
            "embodiment": "nao", "passes": 2, "observations": 18, "locations": 9,
            "neighbours": [0, 1, 2], "rates": {"all five": [0.7, 1.0, 1.0],
                                               "variances only": [0.9, 1.0, 1.0]},
            "baselines": {"random": [0.11, 0.31, 0.48], "bag of words": [0.8, 0.9, 0.9]}}


def _path_formation_result() -> dict:
    world = load_world(resolve_world("u_maze"))
    trained = [p.to_file() for p in world.path("u6").locations]
    per = [{"distance_mean_m": 0.05 * i, "distance_sd_m": 0.01} for i in range(len(trained))]
    method = {"per_location": per, "reached": [trained, trained]}
    return {"experiment": "path-formation", "world": "/gone/u_maze.yaml", "embodiment": "nao",
            "runs": 2, "restart": False,
            "paths": {"u6": {"locations": len(trained), "spacing_m": 0.81, "trained": trained,
                             "methods": {"eq4.9": method, "bearnav": method}}}}


RESULTS_MADE = {"navigation": _navigation_result, "occlusion": _study_result,
                "location-estimation": _location_result,
                "path-formation": _path_formation_result}


def assert_legends_off_the_data(fig: Figure) -> None:
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legends = [legend.get_window_extent(renderer) for legend in fig.legends]
    assert legends, "a figure legend"
    boxes = [ax.get_window_extent(renderer) for ax in fig.axes]
    boxes += [t.get_window_extent(renderer) for t in [fig._suptitle, *(ax.title for ax in
                                                                      fig.axes)]
              if t is not None and t.get_text()]
    for legend in legends:
        assert not any(legend.overlaps(box) for box in boxes)


@pytest.mark.parametrize("name", list(RESULTS_MADE))
def test_every_plot_is_a_figure_with_its_legend_outside(name):
    result = RESULTS_MADE[name]()
    fig = plotter(name)(result)
    assert isinstance(fig, Figure)
    assert_legends_off_the_data(fig)
    title = fig._suptitle.get_text()
    assert ("Nao" in title or "Pioneer" in title) and any(
        w in title for w in ("lounge", "maze9", "u_maze"))
    for ax in fig.axes:
        assert ax.get_xlabel() and ax.get_ylabel() or not ax.get_visible()


def test_the_plots_name_their_units_and_counts():
    fig = navigation.plot(_navigation_result())
    assert "10 runs" in fig._suptitle.get_text()
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == ["eq. 4.7 + 4.9: 9/10", "Bearnav: 5/10"]
    assert "99 % confidence" in fig.axes[0].get_title()
    fig = studies.plot(_study_result())
    assert "moved" in fig.axes[0].get_xlabel()
    fig = path_formation.plot(_path_formation_result())
    assert fig.axes[0].get_xlabel() == "x (m)" and fig.axes[1].get_ylabel().endswith("(m)")
    fig = location_estimation.plot(_location_result())
    assert "2 passes" in fig._suptitle.get_text()


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser()
    add_experiment_parser(parser.add_subparsers(dest="verb"))
    return parser


def test_replot_redraws_saved_results(tmp_path, capsys):
    files = []
    for name, make in RESULTS_MADE.items():
        files.append(tmp_path / f"{name}.json")
        files[-1].write_text(json.dumps(make()))
    args = _parser().parse_args(["experiment", "replot", str(files[0]), "-o",
                                 str(tmp_path / "nav.svg")])
    assert args.func(args) == 0
    assert (tmp_path / "nav.svg").read_bytes().startswith(b"<?xml")
    args = _parser().parse_args(["experiment", "replot", *map(str, files)])
    assert args.func(args) == 0  # each beside its result
    for f in files:
        assert f.with_suffix(".png").read_bytes().startswith(b"\x89PNG")
    assert "written to" in capsys.readouterr().out


def test_replot_refuses_what_is_not_a_result(tmp_path):
    (tmp_path / "other.json").write_text(json.dumps({"results": []}))
    (tmp_path / "broken.json").write_text("{")
    for name, wanted in (("other.json", "experiment"), ("broken.json", "line 1"),
                         ("missing.json", "readable")):
        args = _parser().parse_args(["experiment", "replot", str(tmp_path / name)])
        with pytest.raises(InputError, match=wanted):
            args.func(args)
    args = _parser().parse_args(["experiment", "replot", "a.json", "b.json", "-o", "f.png"])
    with pytest.raises(InputError, match="--output"):
        args.func(args)


def _experiment_results() -> list[str]:
    """The result files of experiments (benchmarks write others: no "experiment" key)."""
    return sorted(p.name for p in RESULTS.glob("*.json")
                  if "experiment" in json.loads(p.read_text()))


@pytest.mark.parametrize("result", _experiment_results())
def test_the_shipped_results_replot(result, tmp_path):
    args = _parser().parse_args(["experiment", "replot", str(RESULTS / result), "-o",
                                 str(tmp_path / "f.png")])
    assert args.func(args) == 0


def _modules_loaded(code: str) -> set[str]:
    done = subprocess.run([sys.executable, "-c", code + "\nimport sys\n"
                           "print(','.join(sorted({m.split('.')[0] for m in sys.modules})))"],
                          capture_output=True, text=True, cwd=ROOT, check=True)
    return set(done.stdout.strip().split(","))


def test_the_core_loads_no_plotting_and_no_progress_bar():
    code = ("import importlib, pkgutil\n"
            "for name in ('vtm_bt.vision', 'vtm_bt.mapping', 'vtm_bt.localisation', "
            "'vtm_bt.control'):\n"
            "    package = importlib.import_module(name)\n"
            "    for info in pkgutil.walk_packages(package.__path__, name + '.'):\n"
            "        importlib.import_module(info.name)")
    assert not _modules_loaded(code) & {"matplotlib", "tqdm", "scipy"}


def test_experiment_workers_start_without_matplotlib_or_scipy():
    # a worker process imports the job's module; the figures and the statistics load on use
    loaded = _modules_loaded("import vtm_bt.experiments.studies, "
                             "vtm_bt.experiments.location_estimation")
    assert not loaded & {"matplotlib", "scipy"}
