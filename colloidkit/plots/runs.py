"""A run directory's data and its time plots: stress with its hydrodynamic and electrostatic
parts (paper Fig. 12) and N1, N2 vs time, each over the last cycles of the averaging window.

Stress in 3εψ²/a², time in η_s a²/3εψ²; averages ± one sigma as summary.json gives them.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from colloidkit.plots.common import COLORS, Plot, fmt, new_figure

#: Cycles drawn in the time plots (ending where the averaging window ends).
SHOWN_CYCLES = 4


@dataclass
class RunData:
    """What the run figures read: summary.json, the time series and the resolved config."""

    path: Path
    summary: dict[str, Any]
    series: dict[str, np.ndarray]
    config_path: Path

    def window(self) -> np.ndarray:
        """Boolean mask of the stored steps inside the averaging window (whole cycles)."""
        return _cycles_mask(self.series["strain"], self.summary, self.summary.get("cycles") or 0)

    def shown(self) -> np.ndarray:
        """Mask of the steps drawn in time plots: the last SHOWN_CYCLES cycles."""
        return _cycles_mask(self.series["strain"], self.summary, SHOWN_CYCLES)


def _cycles_mask(strain: np.ndarray, summary: dict[str, Any], cycles: int) -> np.ndarray:
    """Steps in the last ``cycles`` whole cycles before the averaging window ends; all if none."""
    period = summary.get("strain_period")
    if not period or not summary.get("cycles"):
        return np.ones(len(strain), bool)
    end = math.floor(summary["final_strain"] / period + 1e-9) * period
    start = max(end - cycles * period, 0.0)
    tol = 1e-9 * period
    return (strain >= start - tol) & (strain <= end + tol)


def load_run(path: Path) -> RunData:
    """A run directory's data; InconsistentRun (a ValueError) when its files carry different
    config hashes."""
    import h5py

    from colloidkit.io.files import check_run_files

    check_run_files(path)
    summary = json.loads((path / "summary.json").read_text())
    with h5py.File(path / "timeseries.h5", "r") as h5:
        series = {name: np.asarray(h5[name]) for name in h5}
    return RunData(path, summary, series, path / "config.resolved.yaml")


def run_caption(summary: dict[str, Any], keys: Sequence[str]) -> str:
    """Accuracy and cost line of a run figure: averages ± 1 sigma, residual, cost, provenance."""
    unc = summary.get("uncertainty") or {}
    cycles = summary.get("cycles") or 0
    state = "steady" if summary.get("steady") and summary.get("flowing") else (
        "at rest" if not summary.get("flowing", True) else "NOT steady")
    parts = [f"Averages over the last {cycles} cycle(s) ({state}; period x"
             f"{summary.get('period_multiplicity', 1)}): "
             + ", ".join(f"<{k}> = {fmt(summary.get(k))} ± {fmt(unc.get(k), 2)}" for k in keys)
             + " (1 sigma)."]
    parts.append(f"Energy-balance residual {fmt(summary.get('energy_balance_error'), 2)}.")
    parts.append(f"Cost: wall time {fmt(summary.get('wall_time_s'), 3)} s, "
                 f"{summary.get('rhs_evals', 'n/a')} rhs evals, {summary.get('steps', 'n/a')} "
                 "steps.")
    parts.append(f"colloidkit {summary.get('colloidkit_version', '?')}, "
                 f"config {summary.get('config_hash', '?')}.")
    parts += [f"Flag: {f}." for f in summary.get("flags") or []]
    return " ".join(parts)


def _mean_of(summary: dict[str, Any], key: str) -> float:
    """Window average of a plotted series: S12 and N1, N2 from the summary, T12 and tau_el as
    their viscosity times the mean shear rate (exact in both flow modes)."""
    rate = summary.get("shear_rate")
    viscosity = {"T12": "viscosity_hydrodynamic", "tau_el": "viscosity_electrostatic"}
    if key in viscosity:
        eta = summary.get(viscosity[key])
        value = None if eta is None or rate is None else eta * rate
    else:
        value = summary.get("shear_stress" if key == "S12" else key)
    return math.nan if value is None else float(value)


def _time_plot(run: RunData, curves: dict[str, np.ndarray], title: str, ylabel: str,
               caption_keys: Sequence[str], name: str, floor: float = 0.0) -> Plot:
    """Series vs time over the shown cycles, their window averages dashed.

    Curves that all stay below ``floor`` in magnitude are round-off: the axis then spans
    +-floor and says so, instead of magnifying the noise.
    """
    shown, window = run.shown(), run.window()
    inside = shown & window
    t = run.series["t"]
    caption = (f"Last {SHOWN_CYCLES} cycles shown (shaded: averaging window, where shorter). "
               + run_caption(run.summary, caption_keys))
    fig, (ax,) = new_figure(title, caption, size=(7.4, 4.6))
    table: dict[str, Sequence[Any]] = {"t": t[shown], "strain": run.series["strain"][shown]}
    for (label, values), color in zip(curves.items(), COLORS, strict=False):
        mean = _mean_of(run.summary, label)
        ax.plot(t[shown], values[shown], color=color, lw=1.2, label=label)
        if math.isfinite(mean) and inside.any():
            ax.plot(t[inside][[0, -1]], [mean, mean], color=color, ls="--", lw=1,
                    label=f"<{label}> = {mean:.4g}")
        table[label] = values[shown]
        table[f"mean_{label}"] = np.full(shown.sum(), mean)
    table["in_window"] = window[shown]
    if inside.any() and (shown & ~window).any():
        ax.axvspan(*t[inside][[0, -1]], color="0.93", zorder=0, label="averaging window")
    ax.axhline(0.0, color="0.7", lw=0.6)
    largest = max(float(np.max(np.abs(v[shown]), initial=0.0)) for v in curves.values())
    if largest < floor:
        ax.set_ylim(-floor, floor)
        ax.text(0.5, 0.6, f"zero to round-off: all |values| <= {largest:.1g}",
                transform=ax.transAxes, ha="center", fontsize=8, color="0.3")
    ax.set_xlabel(r"time $t$  [$\eta_s a^2/3\epsilon\psi^2$]")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    return Plot(name, fig, table)


def stress_figure(run: RunData) -> Plot:
    """Shear stress with its hydrodynamic and electrostatic parts vs time (paper Fig. 12)."""
    s = run.series
    curves = {"S12": s["S"][:, 0, 1], "T12": s["T12"], "tau_el": s["tau_el"]}
    return _time_plot(run, curves, "Shear stress vs time: total, hydrodynamic T12, "
                      "electrostatic tau_el (cf. paper Fig. 12)",
                      r"stress  [$3\epsilon\psi^2/a^2$]",
                      ("shear_stress", "viscosity_hydrodynamic", "viscosity_electrostatic"),
                      "stress_time")


def normal_stress_figure(run: RunData) -> Plot:
    """First and second normal stress differences vs time."""
    curves = {"N1": run.series["N1"], "N2": run.series["N2"]}
    floor = 1e-9 * float(np.max(np.abs(run.series["S"]), initial=0.0))
    return _time_plot(run, curves, "Normal stress differences N1 = S11-S22, N2 = S22-S33",
                      r"$N_1, N_2$  [$3\epsilon\psi^2/a^2$]", ("N1", "N2"), "normal_stresses",
                      floor)
