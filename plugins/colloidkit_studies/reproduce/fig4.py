"""Fig. 4 at phi = 0.33, kappa = 2 in both flow modes, and what it gives: Table II's critical
values, Table I's normal stress differences, the controlled-stress curves and the run figures
(Figs. 5-7, 12, 13).
"""

from __future__ import annotations

import math
from concurrent.futures import Executor
from pathlib import Path

import numpy as np

from colloidkit_studies.reference import paper_tables, table_ii_row
from colloidkit_studies.reproduce.curves import (
    curve_arrays,
    eta_inf_estimate,
    fcc2_critical,
    loglog_at,
    refined_sweep,
    thinning_critical,
)
from colloidkit_studies.reproduce.records import Critical, Curve, Figure, Report, critical_rows
from colloidkit_studies.reproduce.report import directory_figures, fmt, sweep_figures
from colloidkit_studies.reproduce.settings import (
    FIGURE_RATES,
    FULL_RATES,
    LATTICES,
    QUICK_RATES,
    QUICK_STRESS_FACTORS,
    REFINE_ROUNDS,
    STRESS_FACTORS,
    TRAJECTORY_FIG,
    sweep_base,
)


def flow_curves(report: Report, out: Path, quick: bool, pool: Executor,
                tau_sy: dict[str, float]) -> dict[str, Critical]:
    """Fig. 4 in both flow modes at phi = 0.33, kappa = 2, and what it gives (Tables I, II)."""
    curves = {}
    for kind in LATTICES:
        rates = QUICK_RATES[kind] if quick else FULL_RATES
        curves[kind, "rate"] = Curve({"lattice.kind": kind}, "rate", list(rates),
                                     refine=kind == "fcc2" and not quick)
        factors = QUICK_STRESS_FACTORS.get(kind, ()) if quick else STRESS_FACTORS
        if factors:
            curves[kind, "stress"] = Curve({"lattice.kind": kind}, "stress",
                                           [f * tau_sy[kind] for f in factors])
    refined_sweep(out, "fig4", sweep_base(quick), list(curves.values()), pool,
                  0 if quick else REFINE_ROUNDS["fig4"])
    critical = {}
    report.section = "Fig. 4, Table II: controlled-rate curves (φ = 0.33, κ = 2)"
    for kind in LATTICES:
        critical[kind] = _rate_curve_rows(report, kind, curves[kind, "rate"].results)
    _table_i(report, {k: curves[k, "rate"].results for k in LATTICES})
    report.section = "Fig. 4: controlled-stress curves (φ = 0.33, κ = 2)"
    _stress_curves(report, {k: curves[k, "stress"].results for k in LATTICES
                            if (k, "stress") in curves},
                   {k: curves[k, "rate"].results for k in LATTICES}, tau_sy)
    sweep_figures(report, out / "fig4", "φ = 0.33, κ = 2, both flow modes",
                  {"rheology": "Fig. 4", "viscosity_parts": "Fig. 14",
                   "collapsed": "Figs. 8-10 (the φ = 0.33, κ = 2 row of each lattice)"})
    _run_figures(report, out / "fig4", curves, critical, quick)
    return critical


def _rate_curve_rows(report: Report, kind: str, results: list[dict]) -> Critical:
    row = table_ii_row(kind, 0.33, 2.0)
    r, tau, eta, *_ = curve_arrays(results)
    eta_inf, how = eta_inf_estimate(r, eta)
    report.add(f"eta_inf {kind} 0.33/2", eta_inf, row["eta_inf"], None, how)
    if kind == "fcc2":
        c = fcc2_critical(results)
        critical_rows(report, "fcc2 0.33/2", c, row, "midpoint refinement around the extrema")
        if c.rate2 is not None and eta_inf:
            _fcc2_text_rows(report, r, tau, eta, eta_inf, c)
        return c
    c = thinning_critical(results)
    if c.eta0 is not None:
        report.add(f"eta0 {kind} 0.33/2", c.eta0, row["eta0"], None, c.note)
        report.add(f"eta0/eta_inf {kind}", c.eta0 / c.eta_inf,
                   paper_tables()["text"]["controlled_rate_bcc_fcc1"]["eta0_over_eta_inf"][kind])
        critical_rows(report, f"{kind} 0.33/2", c, row, "10% / 90% of the viscosity drop")
    return c


def _fcc2_text_rows(report: Report, r: np.ndarray, tau: np.ndarray, eta: np.ndarray,
                    eta_inf: float, c: Critical) -> None:
    """The text's statements on the fcc2 curve: tau ~ rate^0.5 below rate1*, the viscosity
    ratio at the extrema, Newtonian above rate2*."""
    text = paper_tables()["text"]
    low = r <= 0.5 * c.rate1
    if low.sum() >= 2:
        slope = float(np.polyfit(np.log(r[low]), np.log(tau[low]), 1)[0])
        report.add("fcc2 d ln(tau)/d ln(rate) below rate1*/2", slope, 0.5, None,
                   f"least squares over {int(low.sum())} rates; text: "
                   f"'{text['controlled_rate_fcc2']['stress_vs_rate_low']}'")
    ratio = (c.tau1 / c.rate1) / (c.tau2 / c.rate2)
    report.add("fcc2 eta1*/eta2* (viscosity at the stress max / at the min)", ratio,
               text["fcc2_viscosity_ratio_at_extrema"]["eta1_over_eta2"], None,
               "grid points of the extrema")
    above = eta[r >= 2.0 * c.rate2]
    if len(above):
        report.add("fcc2 Newtonian above 2 rate2*: max |eta/eta_inf - 1|",
                   float(np.max(np.abs(above / eta_inf - 1.0))), None, None,
                   f"{len(above)} rates up to {r[-1]:.3g}; the paper: Newtonian above rate2*")


def _table_i(report: Report, results: dict[str, list[dict]]) -> None:
    report.section = "Table I: time-averaged normal stress differences (controlled rate)"
    table_i = paper_tables()["table_I"]
    agree = total = 0
    for kind, res in results.items():
        r, _, _, n1, n2, *_ = curve_arrays(res)
        if not len(r):
            continue
        for end_name, i in (("low_shear", 0), ("high_shear", -1)):
            paper = table_i[end_name][kind]
            for name, value in (("N1", n1[i]), ("N2", n2[i])):
                report.add(f"{name} {end_name} {kind}", value, paper[name], None,
                           f"rate {r[i]:.3g}")
                agree += int(np.sign(value) == np.sign(paper[name]))
                total += 1
    report.add("Table I: entries with the paper's sign", agree, total, None,
               "N1 > 0 all; N2 > 0 bcc, < 0 fcc1 and fcc2")


def _stress_curves(report: Report, results: dict[str, list[dict]],
                   rate_results: dict[str, list[dict]], tau_sy: dict[str, float]) -> None:
    """Controlled-stress curves: eta at each stress; the high-stress eta against Table II's
    eta_inf; the stress range of shear thinning; whether d ln(rate) / d ln(stress) steepens
    again above the onset of flow (a jump); agreement with the controlled-rate curve."""
    lines = ["### Controlled-stress curves (Fig. 4, closed symbols)", "",
             "slope = d ln γ̇ / d ln τ from the previous flowing stress; τ_rate = the "
             "controlled-rate curve's stress at this γ̇ (log-log interpolated).", "",
             "| lattice | τ/τ_sy | τ | γ̇ | η | slope | τ_rate/τ − 1 | state |",
             "|---|---|---|---|---|---|---|---|"]
    for kind, res in results.items():
        rr, rtau, *_ = curve_arrays(rate_results[kind])
        runs = sorted(res, key=lambda x: x["values"]["flow.shear_stress"])
        tau, rate, eta = [], [], []
        for x in runs:
            s, t = x["summary"], x["values"]["flow.shear_stress"]
            state = ("failed" if s.get("failed") else "at rest" if not s.get("flowing")
                     else "steady" if s.get("steady") else "not steady")
            slope = mismatch = None
            if state in ("steady", "not steady"):
                if rate:
                    slope = math.log(s["shear_rate"] / rate[-1]) / math.log(t / tau[-1])
                on_rate = loglog_at(s["shear_rate"], rr, rtau)
                mismatch = None if on_rate is None else on_rate / t - 1.0
                tau.append(t)
                rate.append(s["shear_rate"])
                eta.append(s["viscosity"])
            lines.append(f"| {kind} | {t / tau_sy[kind]:.3g} | {fmt(t)} "
                         f"| {fmt(s.get('shear_rate'))} | {fmt(s.get('viscosity'))} "
                         f"| {fmt(slope)} | {fmt(mismatch)} | {state} |")
        report.add(f"stress curve {kind}: runs at rest or failed", float(len(runs) - len(tau)),
                   None, None, f"of {len(runs)} stresses from "
                   f"{runs[0]['values']['flow.shear_stress'] / tau_sy[kind]:.3g} tau_sy")
        if not tau:
            continue
        top = table_ii_row(kind, 0.33, 2.0)["eta_inf"]
        report.add(f"eta at {tau[-1] / tau_sy[kind]:.3g} tau_sy {kind} (stress)", eta[-1], top,
                   None, "controlled stress vs the controlled-rate eta_inf of Table II")
        if len(tau) < 3:
            continue
        thin = next(t for t, e in zip(tau, eta, strict=True) if e <= 1.1 * eta[-1])
        report.add(f"stress curve {kind}: thinning ends at tau/tau_sy", thin / tau_sy[kind],
                   10 ** 0.5, None, "first stress with eta within 10% of the highest stress's; "
                   "paper text: thins over half an order of magnitude of stress")
        slopes = np.diff(np.log(rate)) / np.diff(np.log(tau))
        steepens = [k for k in range(1, len(slopes)) if slopes[k] > slopes[k - 1]]
        report.add(f"stress curve {kind}: slope steepens again above the onset",
                   float(bool(steepens)), None, None,
                   "1 = a jump: d ln(rate)/d ln(tau) rises again between successive stresses; "
                   "0 = it falls monotonically from the onset of flow to 1 (Newtonian); slopes "
                   + ", ".join(f"{x:.3g}" for x in slopes))
    report.tables.append("\n".join(lines))


def _fig12_peaks(report: Report, run_dir: Path) -> None:
    """Fig. 12: extreme electrostatic shear stress over the averaged cycles of one run."""
    from colloidkit.plots.figures import load_run

    run = load_run(run_dir)
    tau_el = run.series["tau_el"][run.window()]
    text = paper_tables()["text"]["fig12_fcc1_rate_0.001"]
    report.section = "Fig. 12: electrostatic shear stress, fcc1 at rate 0.001"
    report.add("Fig. 12 fcc1 rate 0.001: max tau_el", float(tau_el.max()),
               text["tau_el_peak_positive"], None, "over the averaged cycles")
    report.add("Fig. 12 fcc1 rate 0.001: min tau_el", float(tau_el.min()),
               text["tau_el_peak_negative"], None, "over the averaged cycles")


def _figure_picks(kind: str, curve: Curve, critical: Critical, quick: bool
                  ) -> dict[str, tuple[str, float]]:
    """Runs of a curve to draw run figures of: key -> (control name, value)."""
    done = [x for x in curve.results if "failed" not in x["summary"]
            and x["summary"].get("flowing", True)]
    control = "flow.shear_rate" if curve.mode == "rate" else "flow.shear_stress"
    if not done or (quick and (kind, curve.mode) != ("fcc1", "rate")):
        return {}
    if curve.mode == "stress":
        ends = sorted(done, key=lambda x: x["values"][control])
        return {x["key"]: ("stress", x["values"][control]) for x in (ends[0], ends[-1])}
    targets = [1e-3] if quick else list(FIGURE_RATES[kind])
    if kind == "fcc2" and not quick:
        targets += [x for x in (critical.rate1, critical.rate2) if x]
    picks = {}
    for target in targets:
        best = min(done, key=lambda x: abs(math.log(x["values"][control] / target)))
        picks[best["key"]] = ("rate", best["values"][control])
    return picks


def _run_figures(report: Report, sweep_dir: Path, curves: dict[tuple[str, str], Curve],
                 critical: dict[str, Critical], quick: bool) -> None:
    """Run figures (Figs. 5-7, 12, 13) of chosen runs of the Fig. 4 sweep; Fig. 12's peaks."""
    labels = {"trajectory": "{fig} trajectory", "energy_contours": "Fig. 13 stored energy",
              "stress_time": "Fig. 12 stress vs time", "normal_stresses": "N1, N2 vs time"}
    for (kind, _), curve in curves.items():
        for key, (control, value) in _figure_picks(kind, curve, critical[kind], quick).items():
            for png in directory_figures(sweep_dir / "runs" / key):
                label = labels.get(png.stem, png.stem).format(fig=TRAJECTORY_FIG[kind])
                report.figures.append(Figure(f"{label}: {kind}, {control} {value:.3g}", png))
            if (kind, control) == ("fcc1", "rate") and math.isclose(value, 1e-3):
                _fig12_peaks(report, sweep_dir / "runs" / key)
