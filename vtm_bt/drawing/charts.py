"""Experiment figures drawn with OpenCV (no matplotlib): line plots with confidence bands,
grouped bar charts, trained-vs-reached pose arrows over a top view, and panels side by side.

Every function returns a BGR uint8 image; data are plain lists of numbers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import cv2
import numpy as np

from vtm_bt.drawing.topview import TopViewCanvas, draw_top_view
from vtm_bt.geometry import Pose
from vtm_bt.world.spec import WorldSpec

Color = tuple[int, int, int]
PALETTE: tuple[Color, ...] = ((180, 90, 30), (40, 40, 200), (40, 150, 40), (0, 140, 255),
                              (160, 60, 160), (120, 120, 40), (90, 90, 90))
FONT = cv2.FONT_HERSHEY_SIMPLEX
INK: Color = (30, 30, 30)
GRID: Color = (225, 225, 225)
SIZE = (640, 440)  # width, height of a plot, pixels
MARGINS = (70, 20, 50, 60)  # left, right, top, bottom, pixels


def _ticks(lo: float, hi: float, count: int = 5) -> list[float]:
    """Round tick values covering [lo, hi]."""
    if hi <= lo:
        return [lo]
    raw = (hi - lo) / count
    mag = 10 ** math.floor(math.log10(raw))
    step = min((m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw), default=10 * mag)
    first = math.ceil(lo / step - 1e-9) * step
    return [first + i * step for i in range(int((hi - first) / step + 1e-9) + 1)]


def _label(v: float) -> str:
    return f"{v:g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.1e}"


class _Axes:
    """Data-to-pixel mapping of one plot, with its frame, grid, ticks and labels drawn."""

    def __init__(self, title: str, xlabel: str, ylabel: str, xlim: tuple[float, float],
                 ylim: tuple[float, float], xticks: Sequence[float] | None = None,
                 xticklabels: Sequence[str] | None = None) -> None:
        self.image = np.full((SIZE[1], SIZE[0], 3), 255, np.uint8)
        left, right, top, bottom = MARGINS
        self.box = (left, top, SIZE[0] - right, SIZE[1] - bottom)
        self.xlim = xlim if xlim[1] > xlim[0] else (xlim[0] - 0.5, xlim[0] + 0.5)
        self.ylim = ylim if ylim[1] > ylim[0] else (ylim[0] - 0.5, ylim[0] + 0.5)
        x0, y0, x1, y1 = self.box
        for v in _ticks(*self.ylim):
            _, py = self.px(self.xlim[0], v)
            cv2.line(self.image, (x0, py), (x1, py), GRID, 1)
            cv2.putText(self.image, _label(v), (6, py + 4), FONT, 0.4, INK, 1, cv2.LINE_AA)
        ticks = list(xticks) if xticks is not None else _ticks(*self.xlim)
        labels = list(xticklabels) if xticklabels is not None else [_label(v) for v in ticks]
        for v, text in zip(ticks, labels, strict=True):
            px, _ = self.px(v, self.ylim[0])
            cv2.line(self.image, (px, y1), (px, y1 + 4), INK, 1)
            width = cv2.getTextSize(text, FONT, 0.4, 1)[0][0]
            cv2.putText(self.image, text, (px - width // 2, y1 + 18), FONT, 0.4, INK, 1,
                        cv2.LINE_AA)
        cv2.rectangle(self.image, (x0, y0), (x1, y1), INK, 1)
        cv2.putText(self.image, title, (x0, 30), FONT, 0.55, INK, 1, cv2.LINE_AA)
        width = cv2.getTextSize(xlabel, FONT, 0.45, 1)[0][0]
        cv2.putText(self.image, xlabel, ((x0 + x1 - width) // 2, SIZE[1] - 14), FONT, 0.45, INK,
                    1, cv2.LINE_AA)
        cv2.putText(self.image, ylabel, (6, y0 - 8), FONT, 0.45, INK, 1, cv2.LINE_AA)

    def px(self, x: float, y: float) -> tuple[int, int]:
        x0, y0, x1, y1 = self.box
        fx = (x - self.xlim[0]) / (self.xlim[1] - self.xlim[0])
        fy = (y - self.ylim[0]) / (self.ylim[1] - self.ylim[0])
        return int(round(x0 + fx * (x1 - x0))), int(round(y1 - fy * (y1 - y0)))

    def legend(self, entries: Sequence[tuple[str, Color]]) -> None:
        """Names and colours at the top right, on a white panel over the lines."""
        x0, y0, x1, _ = self.box
        if entries:
            widest = max(cv2.getTextSize(t, FONT, 0.42, 1)[0][0] for t, _ in entries)
            top, bottom = (x1 - widest - 46, y0 + 4), (x1 - 2, y0 + 24 + 18 * (len(entries) - 1))
            panel = self.image[top[1]:bottom[1], top[0]:bottom[0]]
            panel[:] = (0.15 * panel + 0.85 * 255).astype(np.uint8)
        for i, (text, color) in enumerate(entries):
            y = y0 + 18 + 18 * i
            width = cv2.getTextSize(text, FONT, 0.42, 1)[0][0]
            cv2.line(self.image, (x1 - width - 40, y - 4), (x1 - width - 14, y - 4), color, 2)
            cv2.putText(self.image, text, (x1 - width - 8, y), FONT, 0.42, color, 1, cv2.LINE_AA)


def line_plot(series: Mapping[str, tuple[Sequence[float], Sequence[float]]], title: str,
              xlabel: str, ylabel: str, ylim: tuple[float, float] | None = (0.0, 1.0),
              bands: Mapping[str, tuple[Sequence[float], Sequence[float]]] | None = None,
              dashed: Sequence[str] = ()) -> np.ndarray:
    """Lines (name -> (xs, ys)) with markers; ``bands`` (name -> (lows, highs)) draws
    confidence limits as error bars at the series' xs; names in ``dashed`` are drawn dashed."""
    xs_all = [x for xs, _ in series.values() for x in xs]
    ys_all = [y for _, ys in series.values() for y in ys]
    for lo, hi in (bands or {}).values():
        ys_all += list(lo) + list(hi)
    if not xs_all:
        xs_all, ys_all = [0.0, 1.0], [0.0, 1.0]
    pad = 0.04 * (max(xs_all) - min(xs_all) or 1.0)
    if ylim is None:
        ylim = (min(0.0, min(ys_all)), max(ys_all) * 1.1 if max(ys_all) > 0 else 1.0)
    ax = _Axes(title, xlabel, ylabel, (min(xs_all) - pad, max(xs_all) + pad), ylim)
    entries = []
    for i, (name, (xs, ys)) in enumerate(series.items()):
        color = PALETTE[i % len(PALETTE)]
        points = [ax.px(x, y) for x, y in zip(xs, ys, strict=True)]
        for a, b in zip(points, points[1:], strict=False):
            if name in dashed:
                _dashed(ax.image, a, b, color)
            else:
                cv2.line(ax.image, a, b, color, 2, cv2.LINE_AA)
        for p in points:
            cv2.circle(ax.image, p, 4, color, -1, cv2.LINE_AA)
        if bands and name in bands:
            for x, lo, hi in zip(xs, *bands[name], strict=True):
                a, b = ax.px(x, lo), ax.px(x, hi)
                cv2.line(ax.image, a, b, color, 1, cv2.LINE_AA)
                for p in (a, b):
                    cv2.line(ax.image, (p[0] - 5, p[1]), (p[0] + 5, p[1]), color, 1)
        entries.append((name, color))
    ax.legend(entries)
    return ax.image


def _dashed(image: np.ndarray, a: tuple[int, int], b: tuple[int, int], color: Color) -> None:
    length = math.hypot(b[0] - a[0], b[1] - a[1])
    pieces = max(int(length / 8), 1)
    for k in range(0, pieces, 2):
        t0, t1 = k / pieces, min((k + 1) / pieces, 1.0)
        p = (int(a[0] + t0 * (b[0] - a[0])), int(a[1] + t0 * (b[1] - a[1])))
        q = (int(a[0] + t1 * (b[0] - a[0])), int(a[1] + t1 * (b[1] - a[1])))
        cv2.line(image, p, q, color, 2, cv2.LINE_AA)


def bar_plot(groups: Sequence[str], bars: Mapping[str, Sequence[float]], title: str,
             ylabel: str, errors: Mapping[str, tuple[Sequence[float], Sequence[float]]] | None
             = None, ylim: tuple[float, float] | None = None) -> np.ndarray:
    """Grouped bars: one group per label in ``groups``, one bar per series (name -> values,
    one per group); ``errors`` (name -> (lows, highs)) draws error bars."""
    values = [v for vs in bars.values() for v in vs]
    for lo, hi in (errors or {}).values():
        values += list(lo) + list(hi)
    top = max(values, default=1.0)
    ylim = ylim or (0.0, top * 1.15 if top > 0 else 1.0)
    n = max(len(bars), 1)
    ax = _Axes(title, "", ylabel, (-0.5, len(groups) - 0.5), ylim,
               xticks=list(range(len(groups))), xticklabels=list(groups))
    width = 0.8 / n
    entries = []
    for i, (name, vs) in enumerate(bars.items()):
        color = PALETTE[i % len(PALETTE)]
        for g, v in enumerate(vs):
            left = g - 0.4 + i * width
            a, b = ax.px(left + 0.05 * width, ylim[0]), ax.px(left + 0.95 * width, v)
            cv2.rectangle(ax.image, (a[0], b[1]), (b[0], a[1]), color, -1)
            if errors and name in errors:
                lo, hi = errors[name][0][g], errors[name][1][g]
                c = ax.px(left + width / 2, lo)
                d = ax.px(left + width / 2, hi)
                cv2.line(ax.image, c, d, INK, 1)
        entries.append((name, color))
    ax.legend(entries)
    return ax.image


def pose_arrows(world: WorldSpec, path: str, trained: Sequence[Pose],
                reached: Mapping[str, Sequence[Pose]], title: str,
                px_per_m: float = 150.0) -> np.ndarray:
    """Trained poses (thick grey arrows) and reached poses (one colour per method) over the
    top view, as figures 5.2-5.3 draw them."""

    def overlay(canvas: TopViewCanvas) -> None:
        for pose in trained:
            canvas.draw_pose(pose, (150, 150, 150), length=0.22, thickness=4)
        entries = []
        for i, (name, poses) in enumerate(reached.items()):
            color = PALETTE[i % len(PALETTE)]
            for pose in poses:
                canvas.draw_pose(pose, color, length=0.16, thickness=1)
            entries.append((name, color))
        cv2.putText(canvas.image, title, (8, 18), FONT, 0.5, INK, 1, cv2.LINE_AA)
        for i, (name, color) in enumerate([("trained", (150, 150, 150)), *entries]):
            cv2.putText(canvas.image, name, (8 + 110 * i, canvas.image.shape[0] - 10), FONT,
                        0.45, color, 1, cv2.LINE_AA)

    return draw_top_view(world, path, px_per_m, extra=[overlay])


def side_by_side(images: Sequence[np.ndarray], columns: int = 2) -> np.ndarray:
    """Panels in a grid, row by row, each cell the size of the largest panel (white fill)."""
    if not images:
        raise ValueError("no panels")
    h = max(im.shape[0] for im in images)
    w = max(im.shape[1] for im in images)
    rows = math.ceil(len(images) / columns)
    sheet = np.full((rows * h, min(columns, len(images)) * w, 3), 255, np.uint8)
    for k, im in enumerate(images):
        r, c = divmod(k, columns)
        sheet[r * h:r * h + im.shape[0], c * w:c * w + im.shape[1]] = im
    return sheet
