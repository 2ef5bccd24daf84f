"""Collapsed rheology (paper Figs. 8-10): each curve's stress scaled by the static modulus G0 of
its lattice and its viscosity by eta_inf, estimated as the viscosity at its highest rate.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from colloidkit.plots.common import MARKERS, Plot, new_figure, positive
from colloidkit.plots.curves import RHEOLOGY_KEYS, Panel, rheology_axes, row_value
from colloidkit.plots.sweeps import SweepRow, curve_label, sweep_caption, sweep_table


@dataclass(frozen=True)
class Scale:
    """Per-curve scales of the collapse: G0 of its lattice and eta_inf at its highest rate."""

    g0: float
    eta_inf: float
    rate: float


def collapse_scales(rows: list[SweepRow],
                    modulus: Callable[[Path], float]) -> dict[tuple, Scale]:
    """Scales of every group with at least two steady runs (``modulus`` maps a config to G0)."""
    scales = {}
    for group in dict.fromkeys(r.group for r in rows):
        good = [r for r in rows if r.group == group and r.status == "ok"
                and positive(r.get("shear_rate")) and positive(r.get("viscosity"))]
        if len(good) >= 2 and good[0].config_path.exists():
            top = max(good, key=lambda r: r.get("shear_rate"))
            scales[group] = Scale(modulus(top.config_path), top.get("viscosity"),
                                  top.get("shear_rate"))
    return scales


def static_modulus(config_path: Path) -> float:
    """G0 of a run's resolved config, as ``colloidkit properties`` reports it."""
    from colloidkit.config import load_config
    from colloidkit.workflows.properties import static_properties

    return float(static_properties(load_config(config_path))["G0"])


def collapsed_figure(rows: list[SweepRow], scales: dict[tuple, Scale]) -> Plot:
    """Stress/G0 vs rate eta_inf/G0 and eta/eta_inf vs stress/G0 (paper Figs. 8-10)."""
    shown = [r for r in rows if r.group in scales]

    def s(r: SweepRow) -> Scale:
        return scales[r.group]

    def label(group: tuple) -> str:
        sc = scales[group]
        return (f"{curve_label(group)}: G0={sc.g0:.3g}, eta_inf~{sc.eta_inf:.3g} "
                f"(rate {sc.rate:.3g})")

    panels = (
        Panel(row_value("shear_rate", lambda r: s(r).eta_inf / s(r).g0),
              row_value("shear_stress", lambda r: 1.0 / s(r).g0),
              row_value("uncertainty.shear_rate", lambda r: s(r).eta_inf / s(r).g0),
              row_value("uncertainty.shear_stress", lambda r: 1.0 / s(r).g0),
              r"$\dot\gamma\,\eta_\infty/G_0$", r"$\tau/G_0$"),
        Panel(row_value("shear_stress", lambda r: 1.0 / s(r).g0),
              row_value("viscosity", lambda r: 1.0 / s(r).eta_inf),
              row_value("uncertainty.shear_stress", lambda r: 1.0 / s(r).g0),
              row_value("uncertainty.viscosity", lambda r: 1.0 / s(r).eta_inf),
              r"$\tau/G_0$", r"$\eta/\eta_\infty$"))
    left_out = len(rows) - len(shown)
    caption = ("eta_inf is ESTIMATED as the viscosity of the steady run at the highest shear "
               "rate of each curve (not an extrapolated limit); G0 from the static properties "
               "of the resolved config. "
               + (f"{left_out} runs of curves with < 2 steady runs left out. " if left_out else "")
               + sweep_caption(shown, ("shear_stress", "viscosity")))
    fig, axes = new_figure("Collapsed rheology, scaled by G0 and eta_inf (cf. paper Figs. 8-10)",
                            caption, ncols=2, size=(9.0, 4.8))
    rheology_axes(axes, shown, panels, lambda r: r.group, label,
                  lambda _g, i: MARKERS[i % len(MARKERS)])
    extra = {"G0": [s(r).g0 for r in shown], "eta_inf": [s(r).eta_inf for r in shown],
             "reduced_rate": [panels[0].x(r) for r in shown],
             "reduced_stress": [panels[0].y(r) for r in shown],
             "reduced_viscosity": [panels[1].y(r) for r in shown]}
    return Plot("collapsed", fig, sweep_table(shown, RHEOLOGY_KEYS, extra))
