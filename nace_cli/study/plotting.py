"""Learning curves of evaluation CSV files: an image with matplotlib (the ``plot`` extra), or a
chart drawn in text for the terminal."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

from nace_cli.atomic import check_output, write_atomic
from nace_cli.errors import MissingExtraError, NaceError

if TYPE_CHECKING:  # the evaluation imports the agent; only its curves' type is needed here
    from nace_cli.study.evaluation import CurvePoint

MARKERS = "*o+x#%&"
"""One marker per curve in the text chart, in the order the files were given."""
IMAGE_SUFFIXES = (".png", ".svg", ".pdf")
"""The image formats `nace plot --out` writes, by file name suffix."""
Y_LABEL = "reward (mean per episode; per bucket without episodes)"


def check_image_output(path: Path) -> None:
    """Refuse, before reading any CSV, an image path of a format not written or one that
    cannot be written."""
    path = Path(path)
    if path.is_dir():
        raise NaceError("is a directory; give an image file name", path)
    if path.suffix.lower() not in IMAGE_SUFFIXES:
        raise NaceError(f"unsupported image format '{path.suffix or '(none)'}'; the file name "
                        f"must end in {', '.join(IMAGE_SUFFIXES)}", path)
    check_output(path)


LOG_RATIO = 10
"""Curves whose budgets differ this many times or more are drawn on a log timestep axis."""


def log_timesteps(curves: dict[str, list[CurvePoint]]) -> bool:
    """Whether the longest curve runs ``LOG_RATIO`` times as far as the shortest, as a
    baseline's 100,000 timesteps beside NACE's 1,000 do."""
    ends = [points[-1].timestep for points in curves.values() if points]
    return len(ends) > 1 and max(ends) >= LOG_RATIO * min(ends)


def save_image(curves: dict[str, list[CurvePoint]], path: Path, title: str = "") -> None:
    """Mean reward per bucket, one line per curve, its spread shaded; the format is the
    suffix's. Drawn on a figure of its own (no pyplot, no global backend) and written
    atomically."""
    path = Path(path)
    check_image_output(path)
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise MissingExtraError("an image of the curves", "plot") from None
    figure = Figure(figsize=(8, 4.5))
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    for label, points in curves.items():
        xs = [p.timestep for p in points]
        line, = axes.plot(xs, [p.mean for p in points], marker=".", label=label)
        axes.fill_between(xs, [p.low for p in points], [p.high for p in points],
                          color=line.get_color(), alpha=0.2, linewidth=0)
    if log_timesteps(curves):
        axes.set_xscale("log")
        axes.set_xlabel("timesteps (log scale: the budgets differ by orders of magnitude)")
    else:
        axes.set_xlabel("timesteps")
    axes.set_ylabel(Y_LABEL)
    axes.grid(alpha=0.3)
    if curves:
        axes.legend(loc="lower right")
    if title:
        axes.set_title(title)
    figure.tight_layout()
    write_atomic(path, lambda stream: figure.savefig(stream, format=path.suffix.lower()[1:],
                                                     dpi=100), binary=True)


def _axis_range(points: list[CurvePoint]) -> tuple[float, float]:
    """The y range of the chart: the data's, a little widened, never empty."""
    low = min(p.low for p in points)
    high = max(p.high for p in points)
    if high - low < 1e-9:
        pad = max(abs(high) * 0.05, 0.05)
        return low - pad, high + pad
    pad = (high - low) * 0.05
    return low - pad, high + pad


def text_chart(curves: dict[str, list[CurvePoint]], height: int = 12, column_width: int = 4,
               width: int = 80) -> list[str]:
    """The curves as lines of text, at most ``width`` characters each: one column per bucket
    (every k-th bucket where they would not fit), the mean as the curve's marker and its spread
    (one standard deviation) as ``:``; where curves overlap the later one wins. The y axis
    spans the data."""
    points = [p for ps in curves.values() for p in ps]
    if not points:
        return ["(no finished episodes to plot)"]
    low, high = _axis_range(points)
    stops = sorted({p.timestep for p in points})
    digits = max(0, min(4, 2 - math.floor(math.log10(high - low))))
    values = [high - (high - low) * y / (height - 1) for y in range(height)]
    texts = [f"{value:.{digits}f}" for value in values]
    label_width = max(len(text) for text in texts)
    margin = label_width + 2  # "0.95 |"
    room = max(1, width - margin)
    step = max(1, math.ceil(len(stops) / room))
    shown = stops[::step]
    column_width = max(1, min(column_width, room // len(shown)))
    column = {stop: k // step for k, stop in enumerate(stops) if k % step == 0}
    cells_wide = len(shown) * column_width
    grid = [[" "] * cells_wide for _ in range(height)]

    def row_of(value: float) -> int:
        share = (value - low) / (high - low)
        return min(height - 1, max(0, round((1.0 - share) * (height - 1))))

    for number, points_of in enumerate(curves.values()):
        marker = MARKERS[number % len(MARKERS)]
        offset = number % (column_width - 1) if column_width > 1 else 0
        for p in points_of:
            if p.timestep not in column:
                continue
            x = column[p.timestep] * column_width + offset
            for y in range(row_of(p.high), row_of(p.low) + 1):
                if grid[y][x] == " ":
                    grid[y][x] = ":"
            grid[row_of(p.mean)][x] = marker
    lines = []
    for y, cells in enumerate(grid):
        shown_label = texts[y] if y % 3 == 0 or y == height - 1 else ""
        lines.append(f"{shown_label:>{label_width}} |" + "".join(cells).rstrip())
    lines.append(" " * (label_width + 1) + "+" + "-" * cells_wide)
    axis = [" "] * cells_wide
    free = 0
    for k, stop in enumerate(shown):
        text = str(stop)
        at = k * column_width
        if at >= free and at + len(text) <= cells_wide:
            axis[at:at + len(text)] = text
            free = at + len(text) + 1
    lines.append(" " * margin + "".join(axis).rstrip() + "  timesteps")
    for number, label in enumerate(curves):
        lines.append(f"  {MARKERS[number % len(MARKERS)]} {label}")
    return [line[:width] for line in lines]
