"""Shear stress against the level of what breaks a symmetric orbit: at each rate the band between
the smallest and largest stress over the swept levels (run.symmetry_breaking, lattice.noise).
"""

from __future__ import annotations

from colloidkit.plots.common import (
    COLORS,
    MARKERS,
    Plot,
    log_axes,
    new_figure,
    positive,
    visible_errors,
)
from colloidkit.plots.sweeps import SweepRow, axis_name, number, sweep_caption, sweep_table

#: Sweep axes that set what breaks a symmetric orbit (the band figure spans their values).
SYMMETRY_AXES = ("run.symmetry_breaking", "lattice.noise")


def symmetry_band_figure(rows: list[SweepRow], axis: str) -> Plot:
    """Stress vs rate at controlled rate: at each rate the band between the smallest and largest
    stress over the values of ``axis`` (a symmetry-breaking level), each level's points on it.
    Where the band is wide the averages depend on what breaks the symmetry."""
    rated = [r for r in rows if r.mode == "rate" and positive(r.get("shear_stress"))]
    levels = sorted({dict(r.group)[axis] for r in rated}, key=number)
    others = tuple(a for a, _ in rows[0].group if a != axis)
    caption = (f"Band: the range of the shear stress over {axis_name(axis)} = "
               f"{', '.join(levels)} at each rate (one-sigma error bars on the points). "
               + sweep_caption(rated, ("shear_stress",)))
    fig, axes = new_figure(f"Shear stress against the symmetry-breaking level ({axis})",
                           caption, size=(6.4, 4.8))
    ax = axes[0]
    curves: dict[tuple, list[SweepRow]] = {}
    for r in rated:
        curves.setdefault(tuple(v for a, v in r.group if a in others), []).append(r)
    for i, members in enumerate(curves.values()):
        by_rate: dict[float, list[float]] = {}
        for r in members:
            by_rate.setdefault(r.get("shear_rate"), []).append(r.get("shear_stress"))
        x = sorted(by_rate)
        ax.fill_between(x, [min(by_rate[v]) for v in x], [max(by_rate[v]) for v in x],
                        color=COLORS[i % len(COLORS)], alpha=0.25, lw=0)
    for j, level in enumerate(levels):
        pts = sorted((r for r in rated if dict(r.group)[axis] == level),
                     key=lambda r: r.get("shear_rate"))
        ys = [r.get("shear_stress") for r in pts]
        ax.errorbar([r.get("shear_rate") for r in pts], ys,
                    yerr=visible_errors(ys, [r.get("uncertainty.shear_stress") for r in pts]),
                    ls="none", marker=MARKERS[j % len(MARKERS)], ms=5, capsize=2,
                    color="0.2", mfc="white", label=f"{axis_name(axis)} = {level}")
    log_axes(ax, r"shear rate $\dot\gamma$", r"shear stress $\tau$")
    ax.legend(fontsize=7, loc="best")
    return Plot("symmetry_band", fig, sweep_table(rated, ("shear_stress",), {}))
