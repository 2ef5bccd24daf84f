"""Rheology curves of a sweep: stress vs rate and viscosity vs stress (paper Fig. 4), one curve
per hydrodynamics kind (Fig. 11) and the viscosity with its hydrodynamic and electrostatic parts
(Fig. 14). Log-log; steady runs joined with one-sigma error bars, the rest grey.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from matplotlib.lines import Line2D

from colloidkit.plots.common import (
    COLORS,
    GREY,
    MARKERS,
    Plot,
    log_axes,
    log_ticks,
    new_figure,
    positive,
    visible_errors,
)
from colloidkit.plots.sweeps import SweepRow, curve_label, sweep_caption, sweep_table


@dataclass(frozen=True)
class Panel:
    """What one rheology panel plots: x and y (with their 1-sigma) as functions of a row."""

    x: Callable[[SweepRow], float]
    y: Callable[[SweepRow], float]
    xerr: Callable[[SweepRow], float]
    yerr: Callable[[SweepRow], float]
    xlabel: str
    ylabel: str


def row_value(name: str, scale: Callable[[SweepRow], float] = lambda r: 1.0
              ) -> Callable[[SweepRow], float]:
    """A getter of column ``name`` of a row, times ``scale`` of that row."""
    return lambda r: r.get(name) * scale(r)


def _draw_curve(ax, rows: list[SweepRow], panel: Panel, color: str, marker: str) -> None:
    """One curve: steady runs joined in the order of the controlled value, with error bars; the
    rest grey and hollow, or an x on the axis of the one coordinate they have."""
    filled = rows[0].mode == "stress"
    control = "shear_stress" if filled else "shear_rate"
    good = sorted((r for r in rows if r.status == "ok" and positive(panel.x(r))
                   and positive(panel.y(r))), key=lambda r: r.get(control))
    if good:
        xs, ys = [panel.x(r) for r in good], [panel.y(r) for r in good]
        ax.errorbar(xs, ys, xerr=visible_errors(xs, [panel.xerr(r) for r in good]),
                    yerr=visible_errors(ys, [panel.yerr(r) for r in good]), color=color,
                    marker=marker, ms=5, lw=1, capsize=2, mfc=color if filled else "white")
    for r in rows:
        if r.status == "ok":
            continue
        x, y = panel.x(r), panel.y(r)
        if positive(x) and positive(y):
            ax.plot(x, y, marker=marker, ls="none", ms=6, mec=GREY, mfc="none", mew=1.2)
        elif positive(x):
            ax.plot(x, 0.0, "x", color=GREY, ms=6, transform=ax.get_xaxis_transform(),
                    clip_on=False)
        elif positive(y):
            ax.plot(0.0, y, "x", color=GREY, ms=6, transform=ax.get_yaxis_transform(),
                    clip_on=False)


def _curves(rows: list[SweepRow], by: Callable[[SweepRow], Any]) -> dict[Any, list[SweepRow]]:
    out: dict[Any, list[SweepRow]] = {}
    for r in rows:
        out.setdefault((by(r), r.mode), []).append(r)
    return out


def rheology_axes(axes: list, rows: list[SweepRow], panels: Sequence[Panel],
                  by: Callable[[SweepRow], Any], label: Callable[[Any], str],
                  marker_of: Callable[[Any, int], str]) -> None:
    """Draw every curve on every panel, log-log, with one legend for groups and modes."""
    groups = list(dict.fromkeys(by(r) for r in rows))
    for (group, _mode), members in _curves(rows, by).items():
        i = groups.index(group)
        for ax, panel in zip(axes, panels, strict=True):
            _draw_curve(ax, members, panel, COLORS[i % len(COLORS)], marker_of(group, i))
    for ax, panel in zip(axes, panels, strict=True):
        log_axes(ax, panel.xlabel, panel.ylabel)
    handles = [Line2D([], [], color=COLORS[i % len(COLORS)], marker=marker_of(g, i), ms=5,
                      label=label(g)) for i, g in enumerate(groups)]
    axes[-1].legend(handles=handles + _status_handles(rows), fontsize=6.5, loc="best")


def _status_handles(rows: list[SweepRow]) -> list[Line2D]:
    """Legend entries for the modes (when both occur) and the runs drawn grey."""
    handles = []
    if len({r.mode for r in rows}) == 2:
        handles += [Line2D([], [], ls="none", marker="o", mfc="white", mec="k", label="rate"),
                    Line2D([], [], ls="none", marker="o", mfc="k", mec="k", label="stress")]
    if any(r.status == "unsteady" for r in rows):
        handles.append(Line2D([], [], ls="none", marker="o", mfc="none", mec=GREY,
                              label="not steady"))
    if any(r.status in ("failed", "at_rest") for r in rows):
        handles.append(Line2D([], [], ls="none", marker="x", color=GREY,
                              label="failed / at rest"))
    return handles


RATE_STRESS = Panel(row_value("shear_rate"), row_value("shear_stress"),
                    row_value("uncertainty.shear_rate"), row_value("uncertainty.shear_stress"),
                    r"shear rate $\dot\gamma$", r"shear stress $\tau$")
STRESS_VISCOSITY = Panel(row_value("shear_stress"), row_value("viscosity"),
                         row_value("uncertainty.shear_stress"),
                         row_value("uncertainty.viscosity"),
                         r"shear stress $\tau$", r"viscosity $\eta$")
RHEOLOGY_KEYS = ("shear_rate", "shear_stress", "viscosity")


def rheology_figure(rows: list[SweepRow]) -> Plot:
    """Stress vs rate and viscosity vs stress, log-log, one curve per group (paper Fig. 4)."""
    fig, axes = new_figure("Rheology: (a) stress vs rate, (b) viscosity vs stress; open = "
                            "controlled rate, closed = controlled stress (cf. paper Fig. 4)",
                            sweep_caption(rows, ("shear_stress", "viscosity")), ncols=2,
                            size=(9.0, 4.6))
    rheology_axes(axes, rows, (RATE_STRESS, STRESS_VISCOSITY), lambda r: r.group, curve_label,
                  lambda _g, i: MARKERS[i % len(MARKERS)])
    return Plot("rheology", fig, sweep_table(rows, RHEOLOGY_KEYS, {}))


def hydrodynamics_figure(rows: list[SweepRow]) -> Plot:
    """The rheology curves with one curve per ``hydrodynamics.kind`` (paper Fig. 11); each kind
    has its marker, by the sorted order of the kinds in the sweep, and the curves of one kind
    (other axes) their colours."""
    def kind(r: SweepRow) -> tuple:
        return tuple(sorted(r.group, key=lambda kv: kv[0] != "hydrodynamics.kind"))

    kinds = sorted({str(dict(r.group)["hydrodynamics.kind"]) for r in rows})

    def marker_of(group: tuple, _i: int) -> str:
        return MARKERS[kinds.index(str(dict(group)["hydrodynamics.kind"])) % len(MARKERS)]

    fig, axes = new_figure("Effect of the hydrodynamic approximation (cf. paper Fig. 11)",
                            sweep_caption(rows, ("shear_stress", "viscosity")), ncols=2,
                            size=(9.0, 4.6))
    rheology_axes(axes, rows, (RATE_STRESS, STRESS_VISCOSITY), kind, curve_label, marker_of)
    return Plot("hydrodynamics", fig, sweep_table(rows, RHEOLOGY_KEYS, {}))


VISCOSITY_PARTS = {"viscosity": "total", "viscosity_hydrodynamic": "hydrodynamic",
                   "viscosity_electrostatic": "electrostatic"}


def viscosity_parts_figure(rows: list[SweepRow]) -> Plot:
    """Total, hydrodynamic and electrostatic viscosity vs shear rate, a panel per group
    (paper Fig. 14)."""
    groups = list(dict.fromkeys(r.group for r in rows))
    ncols = min(len(groups), 3)
    nrows = -(-len(groups) // ncols)
    fig, axes = new_figure("Viscosity and its hydrodynamic and electrostatic parts "
                            "(cf. paper Fig. 14)", sweep_caption(rows, tuple(VISCOSITY_PARTS)),
                            ncols=ncols, nrows=nrows, size=(4.0 + 2.6 * ncols, 1.6 + 3.2 * nrows),
                            sharex=True, sharey=True)
    values = [r.get(n) for r in rows if r.status in ("ok", "unsteady") for n in VISCOSITY_PARTS]
    log_y = all(v > 0.0 for v in values if math.isfinite(v))
    for ax, group in zip(axes, groups, strict=False):
        for (_g, _mode), members in _curves([r for r in rows if r.group == group],
                                            lambda r: r.group).items():
            for name, color in zip(VISCOSITY_PARTS, COLORS, strict=False):
                panel = Panel(row_value("shear_rate"), row_value(name),
                              row_value("uncertainty.shear_rate"),
                              row_value(f"uncertainty.{name}"), "", "")
                _draw_curve(ax, members, panel, color, "o")
        ax.set_xscale("log")
        ax.set_yscale("log" if log_y else "linear")
        ax.set_title(curve_label(group), fontsize=8)
        ax.set_xlabel(r"shear rate $\dot\gamma$")
        ax.grid(True, which="both", lw=0.3, color="0.85")
    for ax in axes[len(groups):]:
        ax.set_visible(False)
    axes[0].set_ylabel(r"viscosity  [$\eta_s$]")
    handles = [Line2D([], [], color=c, marker="o", label=lbl)
               for lbl, c in zip(VISCOSITY_PARTS.values(), COLORS, strict=False)]
    axes[0].legend(handles=handles + _status_handles(rows), fontsize=7, loc="best")
    for ax in axes:
        log_ticks(ax)
    return Plot("viscosity_parts", fig, sweep_table(rows, tuple(VISCOSITY_PARTS), {}))
