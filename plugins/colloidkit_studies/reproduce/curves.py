"""Flow curves of ``colloidkit reproduce``: run as sweeps (refined around the stress extrema)
and read: plateaus, stress extrema, onset and end of shear thinning, the reduced values of
Tables III-V. Rates 3 eps psi^2/(eta_s a^2), stresses 3 eps psi^2/a^2, viscosities eta_s.
"""

from __future__ import annotations

import math
from concurrent.futures import Executor
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from colloidkit.analysis.rheology import has_anomaly, plateau, shear_thinning_bounds, stress_extrema
from colloidkit.config import parse_config
from colloidkit.io.files import write_text
from colloidkit_studies.reproduce.records import Critical, Curve
from colloidkit_studies.reproduce.settings import REDUCED_KEYS, make_scene


def sweep(out: Path, name: str, base: dict, axes: dict, pool: Executor,
          combine: str = "product") -> list[dict]:
    """Run the sweep ``out/<name>`` on ``pool`` (its file in ``out/sweeps``, resumable)."""
    from colloidkit.workflows.sweep import run_sweep

    path = out / "sweeps" / f"{name}.yaml"
    write_text(path, yaml.safe_dump({"base": base, "axes": axes, "combine": combine,
                                     "out": f"../{name}"}))
    _, results = run_sweep(path, executor=pool, progress=False)
    return results


def curve_sweep(out: Path, name: str, base: dict, curves: list[Curve], pool: Executor
                ) -> None:
    """Run every point of every curve as one zipped sweep; give each curve its results."""
    keys = list(curves[0].settings)
    axes: dict[str, list] = {k: [] for k in [*keys, "flow.mode", "flow.shear_rate",
                                             "flow.shear_stress"]}
    for c in curves:
        for x in c.controls:
            for k in keys:
                axes[k].append(c.settings[k])
            axes["flow.mode"].append(c.mode)
            axes["flow.shear_rate"].append(x if c.mode == "rate" else None)
            axes["flow.shear_stress"].append(x if c.mode == "stress" else None)
    results = sweep(out, name, base, axes, pool, combine="zip")
    for c in curves:
        c.results = [r for r in results if c.matches(r["values"])]


def refinement_rates(rates: np.ndarray, stresses: np.ndarray) -> list[float]:
    """Geometric midpoints between each stress extremum of a curve and its neighbours (rates
    in units 3 eps psi^2/(eta_s a^2)); empty for a monotonic curve."""
    order = np.argsort(rates)
    r, tau = np.asarray(rates, float)[order], np.asarray(stresses, float)[order]
    ext = stress_extrema(r, tau)
    if ext is None:
        return []
    new = {math.sqrt(r[i] * r[j]) for i in (ext.i_max, ext.i_min) for j in (i - 1, i + 1)
           if 0 <= j < len(r)}
    return sorted(new)


def refined_sweep(out: Path, name: str, base: dict, curves: list[Curve], pool: Executor,
                  rounds: int) -> None:
    """``curve_sweep``, then up to ``rounds`` rounds of midpoints around the stress extrema of
    the curves marked ``refine`` (all curves of a round run in parallel, resumable)."""
    curve_sweep(out, name, base, curves, pool)
    for _ in range(rounds):
        added = False
        for c in curves:
            if not c.refine:
                continue
            r, tau, *_ = curve_arrays(c.results)
            extra = [x for x in refinement_rates(r, tau)
                     if not any(math.isclose(x, y, rel_tol=1e-9) for y in c.controls)]
            c.controls += extra
            added = added or bool(extra)
        if not added:
            return
        curve_sweep(out, name, base, curves, pool)


def curve_arrays(results: list[dict]) -> tuple[np.ndarray, ...]:
    """(rate, stress, viscosity, N1, N2, sigma(stress), steady) of the flowing runs, by rate.

    Runs stopped at ``run.max_cycles`` without a steady cycle (quasi-periodic fcc2 near its
    transition) count with their batch-mean averages and uncertainty; ``steady`` marks which.
    """
    good = [r["summary"] for r in results if "failed" not in r["summary"]
            and r["summary"].get("flowing") and r["summary"].get("viscosity") is not None]
    good.sort(key=lambda s: s["shear_rate"])
    arr = {k: np.array([s[k] for s in good]) for k in
           ("shear_rate", "shear_stress", "viscosity", "N1", "N2")}
    unc = np.array([s["uncertainty"]["shear_stress"] or 0.0 for s in good])
    steady = np.array([bool(s["steady"]) for s in good], dtype=bool)
    return (arr["shear_rate"], arr["shear_stress"], arr["viscosity"], arr["N1"], arr["N2"], unc,
            steady)


def initial_statics(lattice: str, phi: float, kappa: float, hydrodynamics: str = "stokesian"
             ) -> dict[str, Any]:
    """static_properties of a Table II row's initial lattice (G0, eta_hf, stability)."""
    from colloidkit.workflows.properties import static_properties

    scene = make_scene(lattice__kind=lattice, lattice__phi=phi, potential__kappa=kappa,
                       hydrodynamics__kind=hydrodynamics)
    return static_properties(parse_config(scene))


def scaled_rates(g0: float, eta_hf: float, low: float, high: float, num: int) -> list[float]:
    """Shear rates (G0 / eta_hf) x geomspace(low, high, num): a grid in the reduced rate
    gamma_dot eta / G0 (G0 in 3 eps psi^2/a^2, eta_hf in eta_s)."""
    return [float(x) for x in (g0 / eta_hf) * np.geomspace(low, high, num)]


def loglog_at(x: float | None, xs: np.ndarray, ys: np.ndarray) -> float | None:
    """ys at x by log-log interpolation (xs increasing), None outside or for x None."""
    if x is None or len(xs) < 2 or not xs[0] <= x <= xs[-1]:
        return None
    return float(np.exp(np.interp(math.log(x), np.log(xs), np.log(ys))))


def _half_bracket(r: np.ndarray, i: int) -> float:
    return float(r[min(i + 1, len(r) - 1)] - r[max(i - 1, 0)]) / 2.0


def eta_inf_estimate(r: np.ndarray, eta: np.ndarray) -> tuple[float | None, str]:
    """eta_inf of a curve (its high-rate plateau, else its highest rate) and how it was read."""
    hi = plateau(r, eta, "high", tol=0.03)
    if hi:
        return hi.viscosity, (f"plateau of {hi.points} points, rates "
                              f"{hi.rates[0]:.3g}-{hi.rates[1]:.3g}")
    if len(r):
        return float(eta[-1]), f"single point at rate {r[-1]:.3g} (no plateau resolved)"
    return None, "no steady run"


def fcc2_critical(results: list[dict]) -> Critical:
    """Stress maximum and minimum of an fcc2 controlled-rate curve, and its eta_inf."""
    r, tau, eta, _, _, unc, steady = curve_arrays(results)
    eta_inf, _ = eta_inf_estimate(r, eta)
    ext = stress_extrema(r, tau)
    if ext is None:
        note = ("stress falls from the lowest rate: the maximum lies at or below it"
                if has_anomaly(r, tau) else "curve monotonic on the grid")
        return Critical(eta_inf=eta_inf, note=note)
    i, j = ext.i_max, ext.i_min
    return Critical(float(tau[i]), float(r[i]), float(tau[j]), float(r[j]), eta_inf,
                    rate1_halfwidth=_half_bracket(r, i), rate2_halfwidth=_half_bracket(r, j),
                    tau1_sigma=float(unc[i]), tau2_sigma=float(unc[j]),
                    note=f"best of {len(r)} runs, {int((~steady).sum())} not steady"
                    + "".join(f"; {n} NOT steady (batch means)" for n, k in (("max", i), ("min", j))
                              if not steady[k]))


def thinning_critical(results: list[dict]) -> Critical:
    """Plateaus and start / end of shear thinning (10% / 90% of the drop, log-log
    interpolated) of a bcc or fcc1 controlled-rate curve, with the stress there."""
    r, tau, eta, *_ = curve_arrays(results)
    eta_inf, _ = eta_inf_estimate(r, eta)
    lo = plateau(r, eta, "low", tol=0.05)
    hi = plateau(r, eta, "high", tol=0.03)
    if not (lo and hi):
        return Critical(eta_inf=eta_inf, note="no low or high plateau resolved")
    start, end = shear_thinning_bounds(r, eta, lo.viscosity, hi.viscosity)
    return Critical(loglog_at(start, r, tau), start, loglog_at(end, r, tau), end, hi.viscosity,
                    lo.viscosity, note=f"plateaus of {lo.points} and {hi.points} points")


def reduced_values(g0: float, tau_sy: float | None, c: Critical) -> dict[str, float | None]:
    """The Table III-V columns of one row: stresses / G0, rates x eta_inf / G0, eta0/eta_inf."""
    def ratio(x: float | None, y: float | None) -> float | None:
        return None if x is None or not y else x / y

    def rate(x: float | None) -> float | None:
        return None if x is None or c.eta_inf is None else x * c.eta_inf / g0

    return {"tau_sy_over_G0": ratio(tau_sy, g0), "tau1_over_G0": ratio(c.tau1, g0),
            "rate1_eta_inf_over_G0": rate(c.rate1), "tau2_over_G0": ratio(c.tau2, g0),
            "rate2_eta_inf_over_G0": rate(c.rate2), "eta0_over_eta_inf": ratio(c.eta0, c.eta_inf)}


def paper_reduced(row: dict) -> dict[str, float | None]:
    """The same columns from a Table II row (comparison column only)."""
    c = Critical(row["tau1"], row["rate1"], row["tau2"], row["rate2"], row["eta_inf"], row["eta0"])
    return reduced_values(row["G0"], row["tau_sy"], c)


def table_average(rows: list[dict[str, float | None]]
                  ) -> dict[str, tuple[float, float | None, int]]:
    """Mean, sample standard deviation (ddof 1, the paper's ±) and count of each reduced
    column over the rows that have it."""
    out = {}
    for key in REDUCED_KEYS:
        values = [r[key] for r in rows if r.get(key) is not None]
        if values:
            spread = float(np.std(values, ddof=1)) if len(values) > 1 else None
            out[key] = (float(np.mean(values)), spread, len(values))
    return out
