"""``report.md`` of ``colloidkit reproduce``: one table of comparisons per section, the extra
tables, then the figures, each labelled with the paper figure it reproduces.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

from colloidkit import __version__
from colloidkit.io.files import write_text
from colloidkit_studies.reproduce.records import Comparison, Figure, Report


def directory_figures(path: Path) -> list[Path]:
    """The figures of a run or sweep directory; ERROR.txt there instead when they fail."""
    from colloidkit.plots.figures import plot_directory

    try:
        return plot_directory(path)
    except (ValueError, OSError) as exc:  # a figure must not lose the numbers
        write_text(path / "figures" / "ERROR.txt", f"{exc}\n")
        return []


def sweep_figures(report: Report, path: Path, what: str, paper: dict[str, str]) -> None:
    """The figures of a sweep directory, each labelled with the paper figure it reproduces."""
    names = {"rheology": "rheology (τ vs γ̇, η vs τ)", "viscosity_parts": "viscosity parts",
             "collapsed": "collapsed rheology", "hydrodynamics": "hydrodynamics ablation"}
    for png in directory_figures(path):
        fig = paper.get(png.stem, "no paper counterpart")
        report.figures.append(Figure(f"{fig}: {names.get(png.stem, png.stem)}, {what}", png))


def fmt(x: float | None) -> str:
    """A number to four significant digits; a dash for None and non-finite values."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{x:.4g}"


def _accuracy(c: Comparison) -> str:
    if c.uncertainty is None or c.computed is None:
        return "—"
    if c.computed == 0.0:
        return fmt(c.uncertainty)
    return f"{fmt(c.uncertainty)} ({100 * abs(c.uncertainty / c.computed):.2g}%)"


def run_seconds(out: Path) -> float:
    """Summed wall time of every stored run under ``out`` (cached ones included), s."""
    total = 0.0
    for path in out.glob("*/runs/*/summary.json"):
        total += json.loads(path.read_text()).get("wall_time_s") or 0.0
    return total


def write_report(out: Path, report: Report, quick: bool, command: str,
                 wall_seconds: float) -> Path:
    """``out/report.md``: one table per section, extra tables, then the figures."""
    lines = [
        f"# Reproduction of Gray & Bonnecaze (1998){' — quick' if quick else ''}",
        "",
        f"Made by `{command}` with colloidkit {__version__}; wall time {wall_seconds:.0f} s "
        f"({wall_seconds / 60:.1f} min), CPU time {report.cpu_seconds:.0f} s "
        f"({report.cpu_seconds / 60:.1f} min; this invocation, workers included). Stored runs "
        f"took {run_seconds(out):.0f} s of run time in all (read-back runs included).",
        "Every number is computed from scratch; the paper's value comes from "
        "`plugins/colloidkit_studies/reference/paper_tables.yaml`. ± is the one-sigma "
        "uncertainty where known "
        "(cycle spread, truncation, bisection bracket, half the rate bracket of an extremum).",
    ]
    if report.study_seconds:
        lines += ["", "Studies after the yield stresses run concurrently on one pool of workers: "
                  "their wall times overlap.", "",
                  "| study | wall time (this invocation) |", "|---|---|"]
        lines += [f"| {name} | {sec:.0f} s ({sec / 60:.1f} min) |"
                  for name, sec in report.study_seconds]
    sections = list(dict.fromkeys(c.section for c in report.rows))
    for section in sections:
        lines += ["", f"## {section}", "",
                  "| quantity | computed | ± (rel.) | paper | rel. diff | how |",
                  "|---|---|---|---|---|---|"]
        for c in report.rows:
            if c.section != section:
                continue
            diff = "—" if c.rel_diff is None else f"{100 * c.rel_diff:+.1f}%"
            lines.append(f"| {c.name} | {fmt(c.computed)} | {_accuracy(c)} | "
                         f"{fmt(c.paper)} | {diff} | {c.note} |")
    for table in report.tables:
        lines += ["", table]
    lines += ["", "## Figures", ""]
    for fig in report.figures:
        lines += [f"**{fig.label}**", "", f"![{fig.label}]({os.path.relpath(fig.path, out)})",
                  ""]
    path = out / "report.md"
    write_text(path, "\n".join(lines) + "\n")
    return path
