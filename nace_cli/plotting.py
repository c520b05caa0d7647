"""Learning curves of evaluation CSV files: an image with matplotlib (the ``plot`` extra), or a
chart drawn in text for the terminal."""

from __future__ import annotations

from pathlib import Path

from nace_cli.errors import MissingExtraError, NaceError
from nace_cli.evaluation import CurvePoint

MARKERS = "*o+x#%&"
"""One marker per curve in the text chart, in the order the files were given."""


def save_png(curves: dict[str, list[CurvePoint]], path: Path, title: str = "") -> None:
    """Mean episode reward per bucket, one line per curve, its spread shaded."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise MissingExtraError("an image of the curves", "plot") from None
    figure, axes = plt.subplots(figsize=(8, 4.5))
    for label, points in curves.items():
        xs = [p.timestep for p in points]
        line, = axes.plot(xs, [p.mean for p in points], marker=".", label=label)
        axes.fill_between(xs, [p.low for p in points], [p.high for p in points],
                          color=line.get_color(), alpha=0.2, linewidth=0)
    axes.set_xlabel("timesteps")
    axes.set_ylabel("mean episode reward")
    axes.set_ylim(min([0.0] + [p.low for ps in curves.values() for p in ps]),
                  max([1.0] + [p.high for ps in curves.values() for p in ps]))
    axes.grid(alpha=0.3)
    axes.legend(loc="lower right")
    if title:
        axes.set_title(title)
    figure.tight_layout()
    try:
        figure.savefig(path, dpi=100)
    except OSError as error:
        raise NaceError(f"cannot write: {error.strerror}", path) from None
    finally:
        plt.close(figure)


def text_chart(curves: dict[str, list[CurvePoint]], height: int = 12,
               column_width: int = 4) -> list[str]:
    """The curves as lines of text: one column per bucket, the mean as the curve's marker and
    its spread (one standard deviation) as ``:``, where curves overlap the later one wins."""
    points = [p for ps in curves.values() for p in ps]
    if not points:
        return ["(no finished episodes to plot)"]
    low = min(0.0, min(p.low for p in points))
    high = max(1.0, max(p.high for p in points))
    stops = sorted({p.timestep for p in points})
    column = {stop: k for k, stop in enumerate(stops)}
    grid = [[" "] * (len(stops) * column_width) for _ in range(height)]

    def row_of(value: float) -> int:
        share = (value - low) / (high - low) if high > low else 0.0
        return min(height - 1, max(0, round((1.0 - share) * (height - 1))))

    for number, points_of in enumerate(curves.values()):
        marker = MARKERS[number % len(MARKERS)]
        offset = number % (column_width - 1)
        for p in points_of:
            x = column[p.timestep] * column_width + offset
            for y in range(row_of(p.high), row_of(p.low) + 1):
                if grid[y][x] == " ":
                    grid[y][x] = ":"
            grid[row_of(p.mean)][x] = marker
    lines = []
    for y, cells in enumerate(grid):
        value = high - (high - low) * y / (height - 1)
        label = f"{value:5.2f} |" if y % 3 == 0 or y == height - 1 else "      |"
        lines.append(label + "".join(cells).rstrip())
    lines.append("      +" + "-" * (len(stops) * column_width))
    axis = "".join(f"{stop:<{column_width}}" if k % 2 == 0 else " " * column_width
                   for k, stop in enumerate(stops))
    lines.append("       " + axis.rstrip() + "  timesteps")
    for number, label in enumerate(curves):
        lines.append(f"  {MARKERS[number % len(MARKERS)]} {label}")
    return lines
