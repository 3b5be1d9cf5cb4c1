"""Experiment figures with matplotlib (Agg, no pyplot): rates with confidence limits, grouped
bars, trained-vs-reached pose arrows over a world's top view, and saving by file extension.

``new_figure`` makes a Figure (constrained layout, on an Agg canvas, no global pyplot state);
``line_plot``, ``bar_plot`` and ``pose_arrows`` draw into one of its Axes and return the legend
handles they made; ``legend_outside`` puts one legend beside or below the plots, never on the
data; ``save_figure`` writes .png (the default), .svg or .pdf by the file's extension.

matplotlib stays in this front-end module: the core (vision, mapping, localisation, control)
never imports it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import rc_context
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.legend_handler import HandlerTuple
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch

from vtm_bt.drawing.topview import MARGIN_PX, draw_top_view
from vtm_bt.errors import InputError
from vtm_bt.geometry import Pose
from vtm_bt.world.spec import PathSpec, WorldSpec

FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
"""File extension -> the format ``save_figure`` writes."""
DPI = 150
COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
          "#7f7f7f", "#bcbd22", "#17becf")
"""matplotlib's tab10 colours, for callers that want a fixed colour per method."""
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
GRID = {"color": "#dddddd", "linewidth": 0.6}
METADATA = {"png": {"Software": None}, "svg": {"Date": None},
            "pdf": {"CreationDate": None, "ModDate": None}}
"""No dates or versions in the files: a figure redrawn from the same result is the same file."""

Handles = list[tuple[Any, str]]
"""Legend entries: (artist or tuple of artists, label)."""


@dataclass(frozen=True)
class Series:
    """One curve of ``line_plot``.

    Attributes:
        label: its legend entry.
        x, y: the points.
        low, high: confidence limits at each point (drawn as a band or as error bars).
        color: a matplotlib colour (default: the next of ``COLORS``).
        dashed: draw the line dashed (baselines); dashed lines at the same height interleave
            their dashes, so none hides another.
        marker: a matplotlib marker, or None for a bare line.
        marker_size: points; give series that may coincide decreasing sizes, so every marker
            shows around the next.
        width: line width, points.
        fill: with ``limits="band"``, shade the band (else only its dotted edges).
    """

    label: str
    x: Sequence[float]
    y: Sequence[float]
    low: Sequence[float] | None = None
    high: Sequence[float] | None = None
    color: str | None = None
    dashed: bool = False
    marker: str | None = "o"
    marker_size: float = 5.0
    width: float = 1.6
    fill: bool = True


def new_figure(width: float = 7.0, height: float = 4.0, rows: int = 1, columns: int = 1,
               **subplots: Any) -> tuple[Figure, np.ndarray]:
    """A Figure of ``width`` x ``height`` inches with a rows x columns array of Axes."""
    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, columns, squeeze=False, **subplots)
    return fig, axes


def line_plot(ax: Axes, series: Sequence[Series], xlabel: str, ylabel: str,
              title: str | None = None, limits: str = "band",
              ylim: tuple[float, float] | None = (-0.03, 1.03),
              xticks: Sequence[float] | None = None,
              xticklabels: Sequence[str] | None = None, dodge: float = 0.0) -> Handles:
    """Curves with markers, and their confidence limits where a series has them.

    Args:
        limits: "band" (the limits dotted, the band between them shaded unless the series
            says not) or "bars" (error bars with caps).
        ylim: the y range (default: rates, 0..1 with a little room so a rate of 1 stays off
            the frame); None lets matplotlib choose.
        dodge: shift series i by (i - (count - 1) / 2) * dodge along x, so error bars at the
            same x stay apart.

    Returns:
        Legend entries: each series' line, over its band when it has one.
    """
    if limits not in ("band", "bars"):
        raise ValueError(f"limits must be 'band' or 'bars', not {limits!r}")
    handles: Handles = []
    dashes = 0
    for i, s in enumerate(series):
        color = s.color or COLORS[i % len(COLORS)]
        xs = np.asarray(s.x, float) + (i - (len(series) - 1) / 2) * dodge
        ys = np.asarray(s.y, float)
        linestyle: Any = "-"
        if s.dashed:  # dashes of 2.6 line widths, 3 series' dashes to a period
            linestyle, dashes = (2.6 * (dashes % 3), (2.6, 5.2)), dashes + 1
        style = {"color": color, "linewidth": s.width, "linestyle": linestyle,
                 "marker": s.marker, "markersize": s.marker_size if s.marker else 0,
                 "markeredgecolor": "white", "markeredgewidth": 0.6, "zorder": 3 + i}
        has_limits = s.low is not None and s.high is not None
        if has_limits and limits == "bars":
            low, high = np.asarray(s.low, float), np.asarray(s.high, float)
            bars = ax.errorbar(xs, ys, yerr=[ys - low, high - ys], capsize=3, elinewidth=1.0,
                               capthick=1.0, **style)
            handles.append((bars, s.label))
            continue
        (line,) = ax.plot(xs, ys, **style)
        if has_limits:
            for edge in (s.low, s.high):
                ax.plot(xs, edge, color=color, linewidth=0.9, linestyle=":", zorder=2)
        if has_limits and s.fill:
            band = ax.fill_between(xs, s.low, s.high, color=color, alpha=0.15, linewidth=0,
                                   zorder=1)
            handles.append(((band, line), s.label))
        else:
            handles.append((line, s.label))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    if ylim is not None:
        ax.set_ylim(*ylim)
    if xticks is not None:
        ax.set_xticks(list(xticks), list(xticklabels) if xticklabels is not None else None)
    ax.grid(True, **GRID)
    ax.set_axisbelow(True)
    return handles


def bar_plot(ax: Axes, groups: Sequence[str], bars: Mapping[str, Sequence[float]],
             xlabel: str, ylabel: str, title: str | None = None,
             errors: Mapping[str, Sequence[float]] | None = None,
             colors: Mapping[str, str] | None = None) -> Handles:
    """Grouped bars: one group per label in ``groups``, one bar per series (label -> one value
    per group); ``errors`` (label -> one half-length per group) draws symmetric error bars.

    Returns:
        Legend entries, one per series.
    """
    count = max(len(bars), 1)
    width = 0.8 / count
    at = np.arange(len(groups), dtype=float)
    handles: Handles = []
    for i, (label, values) in enumerate(bars.items()):
        color = (colors or {}).get(label, COLORS[i % len(COLORS)])
        err = (errors or {}).get(label)
        drawn = ax.bar(at - 0.4 + (i + 0.5) * width, values, width * 0.92, color=color,
                       yerr=err, capsize=2 if err is not None else 0,
                       error_kw={"elinewidth": 0.8, "capthick": 0.8, "ecolor": "#333333"},
                       zorder=2)
        handles.append((drawn, label))
    ax.set_xticks(at, list(groups))
    ax.set_xlim(-0.6, len(groups) - 0.4)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, axis="y", **GRID)
    ax.set_axisbelow(True)
    return handles


def top_view(ax: Axes, world: WorldSpec, px_per_m: float = 250.0, pad: float = 0.05,
             fade: float = 0.5) -> None:
    """The world's OpenCV top view (walls, landmarks, obstacles; no paths and no start pose,
    which the caller draws in matplotlib) under the Axes, in world metres, x right and y up,
    cropped to the world's extent plus ``pad`` metres and blended ``fade`` of the way to white,
    so the data drawn over it stand out."""
    bare = replace(world, paths={}, start=Pose(-1e3, -1e3, 0.0))  # the start: off the canvas
    image = draw_top_view(bare, None, px_per_m)[..., ::-1].astype(float)
    image = (image + fade * (255.0 - image)).round().astype(np.uint8)
    rows, cols = image.shape[:2]
    m, k = MARGIN_PX, px_per_m
    # pixel (col, row) centres sit at x = (col - m) / k, y = Y - (row - m) / k (topview.world_to_px)
    extent = ((-0.5 - m) / k, (cols - 0.5 - m) / k,
              world.size[1] - (rows - 0.5 - m) / k, world.size[1] + (0.5 + m) / k)
    ax.imshow(image, extent=extent, origin="upper", interpolation="antialiased", zorder=0)
    ax.set_xlim(-pad, world.size[0] + pad)
    ax.set_ylim(-pad, world.size[1] + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _arrows(ax: Axes, poses: Sequence[Pose], length: float, color: str, width: float,
            alpha: float, zorder: int) -> Artist:
    xy = np.array([[p.x, p.y] for p in poses], float).reshape(-1, 2)
    theta = np.array([p.theta for p in poses], float)
    return ax.quiver(xy[:, 0], xy[:, 1], length * np.cos(theta), length * np.sin(theta),
                     angles="xy", scale_units="xy", scale=1.0, color=color, width=width,
                     headwidth=3.5, headlength=4.0, headaxislength=3.5, alpha=alpha,
                     zorder=zorder)


def pose_arrows(ax: Axes, world: WorldSpec, path: PathSpec | None, trained: Sequence[Pose],
                reached: Mapping[str, Sequence[Pose]], colors: Mapping[str, str] | None = None,
                title: str | None = None, px_per_m: float = 250.0) -> Handles:
    """Trained poses (wide outlined arrows, numbered) and reached poses (thin, one colour per
    method) over the world's top view, as figures 5.2-5.3 draw them, with the path's route and
    target circle.

    Returns:
        Legend entries: route, target, trained poses, then one per method.
    """
    top_view(ax, world, px_per_m)
    handles: Handles = []
    if path is not None:
        route = np.asarray(path.route, float)
        (line,) = ax.plot(route[:, 0], route[:, 1], color="#888888", linewidth=1.0,
                          linestyle=(0, (4, 3)), zorder=1)
        ax.add_patch(Circle(tuple(path.target.center), path.target.radius, fill=False,
                            edgecolor="#222222", linewidth=1.0, linestyle="-", zorder=1))
        handles += [(line, "taught route"),
                    (Line2D([], [], color="#222222", marker="o", markersize=9,
                            markerfacecolor="none", linestyle="none"), "target area")]
    for i, (label, poses) in enumerate(reached.items()):
        color = (colors or {}).get(label, COLORS[i % len(COLORS)])
        if poses:
            _arrows(ax, poses, 0.16, color, 0.0035, 0.75, 3 + i)
        handles.append((Line2D([], [], color=color, linewidth=1.5), label))
    if trained:
        # outlined, over the reached poses, which show through
        arrows = _arrows(ax, trained, 0.26, "none", 0.011, 1.0, 20)
        arrows.set_edgecolor("#111111")
        arrows.set_linewidth(0.9)
        handles.insert(2 if path is not None else 0,
                       (Patch(facecolor="none", edgecolor="#111111", linewidth=0.9),
                        "trained pose (numbered)"))
        for i, pose in enumerate(trained):
            # the location's number to the left of its heading, 0.13 m off the pose
            side = pose.theta + math.pi / 2
            ax.annotate(str(i), (pose.x + 0.13 * math.cos(side), pose.y + 0.13 * math.sin(side)),
                        ha="center", va="center", fontsize=7, color="#111111", zorder=10,
                        bbox={"boxstyle": "circle,pad=0.15", "facecolor": "white",
                              "edgecolor": "#999999", "linewidth": 0.5, "alpha": 0.9})
    if title:
        ax.set_title(title)
    return handles


def legend_outside(fig: Figure, handles: Handles, where: str = "right",
                   title: str | None = None, columns: int = 1) -> None:
    """One legend for the whole figure, outside the plots (``where``: "right" or "bottom")."""
    loc = {"right": "outside right upper", "bottom": "outside lower center"}[where]
    fig.legend([h for h, _ in handles], [label for _, label in handles], loc=loc,
               frameon=False, title=title, ncols=columns, alignment="left", handlelength=3.2,
               handler_map={tuple: HandlerTuple(ndivide=1, pad=0.0)}, fontsize="small",
               title_fontsize="small")


def figure_path(path: str | Path) -> Path:
    """The file a figure goes to: ``path``, with ".png" added when it has no extension.

    Raises:
        InputError: an extension other than .png, .svg or .pdf.
    """
    path = Path(path)
    if not path.suffix:
        path = path.with_suffix(".png")
    if path.suffix.lower() not in FORMATS:
        raise InputError(path, None, f"a figure file name ending in {', '.join(FORMATS)}")
    return path


def save_figure(fig: Figure, path: str | Path) -> Path:
    """Write the figure in the format its extension names: .png (also for a name without an
    extension, which gets ".png"), .svg or .pdf; the folder is created.

    Returns:
        The path written.

    Raises:
        InputError: another extension, or a file that cannot be written.
    """
    path = figure_path(path)
    fmt = FORMATS[path.suffix.lower()]
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with rc_context({"svg.hashsalt": "vtm-bt"}):  # the SVG's ids: the same every time
            fig.savefig(path, format=fmt, dpi=DPI, metadata=METADATA[fmt])
    except OSError as exc:
        raise InputError(path, None, f"a writable file ({exc.strerror or exc})") from None
    return path
