"""What every figure shares: the Plot (figure + table), a captioned figure, log ticks, which
error bars are worth drawing, and writing PNG + CSV atomically.

Figures are built on ``matplotlib.figure.Figure`` directly (Agg canvas, no pyplot state).
"""

from __future__ import annotations

import csv
import io
import math
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from colloidkit.io.files import atomic_path, write_text

MARKERS = ("o", "s", "D", "^", "v", "<", ">", "p", "h", "*")
COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
          "tab:pink", "tab:olive", "tab:cyan")
GREY = "0.55"

Table = dict[str, Sequence[Any]]


@dataclass
class Plot:
    """One figure and the table behind it (equal-length columns)."""

    name: str
    figure: Figure
    table: Table


def log_ticks(ax) -> None:
    """Readable log axes: 1-2-5 labels on axes spanning under 2 decades, no minor labels."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    for axis, (lo, hi) in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        if axis.get_scale() != "log":
            continue
        if lo > 0 and math.log10(hi / lo) < 2.0:
            axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            axis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
        axis.set_minor_formatter(NullFormatter())


def log_axes(ax, xlabel: str, ylabel: str) -> None:
    """Log-log axes with their labels, a light grid on major and minor ticks, and
    ``log_ticks``."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both", lw=0.3, color="0.85")
    log_ticks(ax)


def fmt(value: float | None, digits: int = 4) -> str:
    """``value`` to ``digits`` significant digits for a caption; 'n/a' if missing or not finite."""
    return "n/a" if value is None or not math.isfinite(value) else f"{value:.{digits}g}"


def new_figure(title: str, caption: str, ncols: int = 1,
                size: tuple[float, float] = (6.4, 4.6), nrows: int = 1,
                **subplots: Any) -> tuple[Figure, list]:
    """A constrained-layout figure with a title and a wrapped caption under the axes."""
    fig = Figure(figsize=size, layout="constrained", dpi=110)
    FigureCanvasAgg(fig)
    axes = list(np.ravel(fig.subplots(nrows, ncols, squeeze=False, **subplots)))
    fig.suptitle(title, fontsize=10)
    wrapped = "\n".join(textwrap.wrap(caption, width=int(size[0] * 17)))
    fig.supxlabel(wrapped, x=0.01, ha="left", fontsize=6.5, color="0.25")
    return fig, axes


def _table_csv(table: Table) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(list(table))
    writer.writerows(zip(*table.values(), strict=True))
    return buf.getvalue()


def write_plot(plot: Plot, out: Path) -> Path:
    """Write ``plot`` as out/<name>.png and out/<name>.csv, each atomically."""
    png = out / f"{plot.name}.png"
    with atomic_path(png) as tmp:
        plot.figure.savefig(tmp, format="png")
    write_text(out / f"{plot.name}.csv", _table_csv(plot.table))
    return png


#: Smallest error bar drawn, relative to the value (log axes) or to the panel's largest |value|.
VISIBLE_ERROR = 2e-3


def visible_errors(values: Sequence[float], errors: Sequence[float],
                   scale: float | None = None) -> list[float] | None:
    """The one-sigma errors worth drawing: those above VISIBLE_ERROR times ``scale`` (default:
    each value's own magnitude, right for log axes), 0 otherwise; None if none is visible, so
    that no zero-length bars or caps are drawn (a controlled rate's 1e-16 spread, say)."""
    out = []
    for v, e in zip(values, errors, strict=True):
        ref = abs(v) if scale is None else scale
        out.append(float(e) if math.isfinite(e) and e > VISIBLE_ERROR * ref else 0.0)
    return out if any(out) else None


def positive(v: float) -> bool:
    """True for a finite value above zero (drawable on a log axis)."""
    return math.isfinite(v) and v > 0.0
