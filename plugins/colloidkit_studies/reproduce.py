"""``colloidkit reproduce``: the paper's Tables I-V and figures, each number beside the paper's.

Studies (full SD, base constraint, phi = 0.33, kappa = 2 unless stated):
- Table II static column: G0 of every row (exact lattice sums).
- static yield stress tau_sy of each lattice by flow/no-flow bisection on controlled-stress runs.
- Fig. 4 in both flow modes, one sweep: controlled-rate curves of bcc, fcc1, fcc2 (plateaus
  eta0, eta_inf, shear-thinning bounds; the fcc2 stress maximum and minimum refined by adding
  rate midpoints around them, ``REFINE_ROUNDS``) and controlled-stress curves from just above
  each computed tau_sy; time-averaged N1, N2 at both rate ends (Table I); run figures of chosen
  runs (Figs. 5-7, 12, 13) and the electrostatic stress peaks of fcc1 at rate 0.001 (Fig. 12).
- the hydrodynamics ablation of Fig. 11 (fcc2, no_normal: stokesian, far_field, dilute).
- Tables III-V (full mode): controlled-rate curves of the other Table II rows on rate grids
  scaled by G0 / eta_hf (both computed: exact lattice sum, high-frequency viscosity of the
  initial lattice), their critical values per row (Table II) and scaled by G0 and eta_inf
  (Tables III-V), and the mean and spread across rows beside the paper's (Figs. 8-10).
Every sweep is resumable (``colloidkit.workflows.sweep``); the report records the CPU time spent.
``--quick`` (what CI runs) takes a few rates at phi = 0.33, two fcc2 stresses and one extra fcc2
row with dilute hydrodynamics.
"""

from __future__ import annotations

import copy
import json
import math
import os
import time
from concurrent.futures import Executor, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from colloidkit import __version__
from colloidkit.analysis.rheology import has_anomaly, plateau, shear_thinning_bounds, stress_extrema
from colloidkit.config import parse_config
from colloidkit.io.files import write_json, write_text
from colloidkit_studies.reference import paper_tables, table_ii_row

BASE_SCENE: dict[str, Any] = {
    "lattice": {"kind": "fcc2", "phi": 0.33, "perturbation": 1e-3, "seed": 1},
    "potential": {"kind": "debye_huckel", "kappa": 2.0},
    "hydrodynamics": {"kind": "stokesian"},
    "constraint": {"kind": "base"},
    "flow": {"mode": "rate", "shear_rate": 0.01},
    "integrator": {"kind": "auto", "rtol": 1e-6, "atol": 1e-9},
    "run": {"max_cycles": 150},
    "output": {"timeseries": True},
}
FULL_RATES = [float(r) for r in np.geomspace(1e-4, 1.0, 13)]
QUICK_RATES = {"fcc2": [1e-3, 2.5e-3, 1e-2, 1.0], "bcc": [1e-3, 1.0], "fcc1": [1e-3, 1.0]}
LATTICES = ("bcc", "fcc1", "fcc2")
#: Controlled-stress curves of Fig. 4: multiples of each lattice's computed tau_sy.
STRESS_FACTORS = (1.02, 1.05, 1.1, 1.2, 1.5, 2.0, 4.0, 10.0)
QUICK_STRESS_FACTORS = {"fcc2": (1.5, 10.0)}
#: Scaled rate grids (gamma_dot eta_hf / G0: low, high, points) of the Table III-V rows.
ROW_GRIDS = {"fcc2": (3e-3, 3.0, 9), "bcc": (5e-3, 10.0, 9), "fcc1": (5e-3, 10.0, 9)}
QUICK_GRID = (0.1, 0.3, 2)
QUICK_ROW = ("fcc2", 0.2, 2.0)
#: Quick mode stops a run after this many cycles (steady or not: then batch means).
QUICK_MAX_CYCLES = 40
#: Rounds of midpoint refinement around the fcc2 stress extrema (the phi = 0.33, kappa = 2
#: curve of Fig. 4; the other rows). Each round halves the local spacing in log(rate).
REFINE_ROUNDS = {"fig4": 2, "rows": 1}
#: Study names (report and reproduce.json ``study_wall_time_s``).
FIG4_STUDY = "Fig. 4 flow curves, Table I, run figures"
ABLATION_STUDY = "Fig. 11 hydrodynamics ablation"
SYMMETRY_STUDY = "fcc2 symmetry breaking"
#: Lattices with Table III-V rows computed (quick mode: fcc2's QUICK_ROW only).
ROW_LATTICES = ("fcc2", "bcc", "fcc1")
#: The reduced columns of Tables III-V (names as in paper_tables.yaml ``reduced_averages``).
REDUCED_KEYS = ("tau_sy_over_G0", "tau1_over_G0", "rate1_eta_inf_over_G0", "tau2_over_G0",
                "rate2_eta_inf_over_G0", "eta0_over_eta_inf")
REDUCED_LABELS = dict(zip(REDUCED_KEYS, ("τ_sy/G0", "τ1*/G0", "γ̇1*η∞/G0", "τ2*/G0",
                                         "γ̇2*η∞/G0", "η0/η∞"), strict=True))
#: Runs shown with their run figures (Figs. 5-7, 12, 13): rates per lattice.
FIGURE_RATES = {"bcc": (1e-3, 1.0), "fcc1": (1e-3, 1.0), "fcc2": (1e-3, 1e-2, 1.0)}
TRAJECTORY_FIG = {"bcc": "Fig. 5", "fcc1": "Fig. 6", "fcc2": "Fig. 7"}
COLLAPSE_FIG = {"bcc": "Fig. 8", "fcc1": "Fig. 9", "fcc2": "Fig. 10"}


@dataclass
class Comparison:
    """One computed number set beside the paper's."""

    name: str
    computed: float | None
    paper: float | None
    uncertainty: float | None = None
    note: str = ""
    section: str = ""

    @property
    def rel_diff(self) -> float | None:
        if self.computed is None or not self.paper:
            return None
        return self.computed / self.paper - 1.0


@dataclass
class Figure:
    """One figure of the report: what it reproduces and where its PNG is."""

    label: str
    path: Path


@dataclass
class Report:
    rows: list[Comparison] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    tables: list[str] = field(default_factory=list)
    cpu_seconds: float = 0.0
    section: str = ""
    #: (study, wall seconds of this invocation) in the order run
    study_seconds: list[tuple[str, float]] = field(default_factory=list)

    def add(self, *args: Any, **kw: Any) -> None:
        self.rows.append(Comparison(*args, **kw, section=self.section))

    def extend(self, other: Report) -> None:
        """Append another study's rows, tables and figures (their sections kept)."""
        self.rows += other.rows
        self.tables += other.tables
        self.figures += other.figures


@dataclass
class Curve:
    """One flow curve inside a sweep: fixed dotted settings, flow mode and controlled values."""

    settings: dict[str, Any]
    mode: str
    controls: list[float]
    refine: bool = False
    results: list[dict] = field(default_factory=list)

    def matches(self, values: dict[str, Any]) -> bool:
        return values.get("flow.mode") == self.mode and all(
            values.get(k) == v for k, v in self.settings.items())


@dataclass(frozen=True)
class Critical:
    """Critical values of one controlled-rate curve (stresses, rates, viscosities).

    fcc2: the stress maximum (tau1, rate1) and the minimum after it (tau2, rate2); bcc, fcc1:
    start and end of shear thinning. ``*_halfwidth`` bound the rate (half the bracket of
    neighbouring grid points); ``*_sigma`` are the runs' one-sigma stress uncertainties.
    """

    tau1: float | None = None
    rate1: float | None = None
    tau2: float | None = None
    rate2: float | None = None
    eta_inf: float | None = None
    eta0: float | None = None
    rate1_halfwidth: float | None = None
    rate2_halfwidth: float | None = None
    tau1_sigma: float | None = None
    tau2_sigma: float | None = None
    note: str = ""


def _tag(lattice: str, phi: float, kappa: float) -> str:
    return f"{lattice} {phi:g}/{kappa:g}"


def _scene(**updates: Any) -> dict[str, Any]:
    scene = copy.deepcopy(BASE_SCENE)
    for dotted, value in updates.items():
        section, key = dotted.split("__")
        scene[section][key] = value
    return scene


def _base(quick: bool, **updates: Any) -> dict[str, Any]:
    """The base scene of a sweep; quick mode caps run.max_cycles (QUICK_MAX_CYCLES)."""
    if quick:
        updates["run__max_cycles"] = QUICK_MAX_CYCLES
    return _scene(**updates)


def _sweep(out: Path, name: str, base: dict, axes: dict, pool: Executor,
           combine: str = "product") -> list[dict]:
    from colloidkit.workflows.sweep import run_sweep

    path = out / "sweeps" / f"{name}.yaml"
    write_text(path, yaml.safe_dump({"base": base, "axes": axes, "combine": combine,
                                     "out": f"../{name}"}))
    _, results = run_sweep(path, executor=pool, progress=False)
    return results


def _curve_sweep(out: Path, name: str, base: dict, curves: list[Curve], pool: Executor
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
    results = _sweep(out, name, base, axes, pool, combine="zip")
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


def _refined_sweep(out: Path, name: str, base: dict, curves: list[Curve], pool: Executor,
                   rounds: int) -> None:
    """``_curve_sweep``, then up to ``rounds`` rounds of midpoints around the stress extrema of
    the curves marked ``refine`` (all curves of a round run in parallel, resumable)."""
    _curve_sweep(out, name, base, curves, pool)
    for _ in range(rounds):
        added = False
        for c in curves:
            if not c.refine:
                continue
            r, tau, *_ = _curve(c.results)
            extra = [x for x in refinement_rates(r, tau)
                     if not any(math.isclose(x, y, rel_tol=1e-9) for y in c.controls)]
            c.controls += extra
            added = added or bool(extra)
        if not added:
            return
        _curve_sweep(out, name, base, curves, pool)


def _curve(results: list[dict]) -> tuple[np.ndarray, ...]:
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


def _statics(lattice: str, phi: float, kappa: float, hydrodynamics: str = "stokesian"
             ) -> dict[str, Any]:
    """static_properties of a Table II row's initial lattice (G0, eta_hf, stability)."""
    from colloidkit.workflows.properties import static_properties

    scene = _scene(lattice__kind=lattice, lattice__phi=phi, potential__kappa=kappa,
                   hydrodynamics__kind=hydrodynamics)
    return static_properties(parse_config(scene))


def scaled_rates(g0: float, eta_hf: float, low: float, high: float, num: int) -> list[float]:
    """Shear rates (G0 / eta_hf) x geomspace(low, high, num): a grid in the reduced rate
    gamma_dot eta / G0 (G0 in 3 eps psi^2/a^2, eta_hf in eta_s)."""
    return [float(x) for x in (g0 / eta_hf) * np.geomspace(low, high, num)]


def _loglog(x: float | None, xs: np.ndarray, ys: np.ndarray) -> float | None:
    """ys at x by log-log interpolation (xs increasing), None outside or for x None."""
    if x is None or len(xs) < 2 or not xs[0] <= x <= xs[-1]:
        return None
    return float(np.exp(np.interp(math.log(x), np.log(xs), np.log(ys))))


def _half_bracket(r: np.ndarray, i: int) -> float:
    return float(r[min(i + 1, len(r) - 1)] - r[max(i - 1, 0)]) / 2.0


def _eta_inf(r: np.ndarray, eta: np.ndarray) -> tuple[float | None, str]:
    hi = plateau(r, eta, "high", tol=0.03)
    if hi:
        return hi.viscosity, (f"plateau of {hi.points} points, rates "
                              f"{hi.rates[0]:.3g}-{hi.rates[1]:.3g}")
    if len(r):
        return float(eta[-1]), f"single point at rate {r[-1]:.3g} (no plateau resolved)"
    return None, "no steady run"


def fcc2_critical(results: list[dict]) -> Critical:
    """Stress maximum and minimum of an fcc2 controlled-rate curve, and its eta_inf."""
    r, tau, eta, _, _, unc, steady = _curve(results)
    eta_inf, _ = _eta_inf(r, eta)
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
    r, tau, eta, *_ = _curve(results)
    eta_inf, _ = _eta_inf(r, eta)
    lo = plateau(r, eta, "low", tol=0.05)
    hi = plateau(r, eta, "high", tol=0.03)
    if not (lo and hi):
        return Critical(eta_inf=eta_inf, note="no low or high plateau resolved")
    start, end = shear_thinning_bounds(r, eta, lo.viscosity, hi.viscosity)
    return Critical(_loglog(start, r, tau), start, _loglog(end, r, tau), end, hi.viscosity,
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


# ------------------------------------------------------------------------------- studies ---

def static_table(report: Report) -> None:
    """G0 of every Table II row (eq. 18) beside the paper's."""
    report.section = "Table II: shear modulus G0 (static, eq. 18)"
    for row in paper_tables()["table_II"]:
        g0 = _statics(row["lattice"], row["phi"], row["kappa"], "dilute")["G0"]
        report.add(f"G0 {row['lattice']} phi={row['phi']} kappa={row['kappa']}", g0, row["G0"],
                   0.0, "exact lattice sum (tail bounded by potential.tolerance)")


def yield_stresses(report: Report, out: Path, quick: bool) -> dict[str, float]:
    """tau_sy of each lattice at phi = 0.33, kappa = 2 with full SD (controlled stress)."""
    from colloidkit.workflows.properties import yield_stress

    report.section = "Static yield stress τ_sy (controlled stress, φ = 0.33, κ = 2)"
    found = {}
    for kind in LATTICES:
        cache = out / "yield" / f"{kind}.json"
        if cache.exists():
            data = json.loads(cache.read_text())
        else:
            scene = _scene(lattice__kind=kind)
            if quick:
                scene["hydrodynamics"] = {"kind": "dilute"}
            ys = yield_stress(parse_config(scene), rel_tol=5e-3 if quick else 2e-3)
            data = {"yield_stress": ys.yield_stress, "half_width": (ys.upper - ys.lower) / 2,
                    "hydrodynamics": scene["hydrodynamics"]["kind"]}
            write_json(cache, data)
        found[kind] = data["yield_stress"]
        note = f"bisection, {data['hydrodynamics']} hydrodynamics"
        if data["hydrodynamics"] == "dilute":
            note += " (quick mode; CONVENTIONS.md: dilute gives less than full SD)"
        report.add(f"tau_sy {kind} 0.33/2", data["yield_stress"],
                   table_ii_row(kind, 0.33, 2.0)["tau_sy"], data["half_width"], note)
    return found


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
    _refined_sweep(out, "fig4", _base(quick), list(curves.values()), pool,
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
    _sweep_figures(report, out / "fig4", "φ = 0.33, κ = 2, both flow modes",
                   {"rheology": "Fig. 4", "viscosity_parts": "Fig. 14",
                    "collapsed": "Figs. 8-10 (the φ = 0.33, κ = 2 row of each lattice)"})
    _run_figures(report, out / "fig4", curves, critical, quick)
    return critical


def _rate_curve_rows(report: Report, kind: str, results: list[dict]) -> Critical:
    row = table_ii_row(kind, 0.33, 2.0)
    r, tau, eta, *_ = _curve(results)
    eta_inf, how = _eta_inf(r, eta)
    report.add(f"eta_inf {kind} 0.33/2", eta_inf, row["eta_inf"], None, how)
    if kind == "fcc2":
        c = fcc2_critical(results)
        _critical_rows(report, "fcc2 0.33/2", c, row, "midpoint refinement around the extrema")
        if c.rate2 is not None and eta_inf:
            _fcc2_text_rows(report, r, tau, eta, eta_inf, c)
        return c
    c = thinning_critical(results)
    if c.eta0 is not None:
        report.add(f"eta0 {kind} 0.33/2", c.eta0, row["eta0"], None, c.note)
        report.add(f"eta0/eta_inf {kind}", c.eta0 / c.eta_inf,
                   paper_tables()["text"]["controlled_rate_bcc_fcc1"]["eta0_over_eta_inf"][kind])
        _critical_rows(report, f"{kind} 0.33/2", c, row, "10% / 90% of the viscosity drop")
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


def _critical_rows(report: Report, tag: str, c: Critical, row: dict, how: str) -> None:
    """tau1*, rate1*, tau2*, rate2* of one row beside Table II."""
    if c.tau1 is None:
        report.add(f"tau1* {tag}", None, row["tau1"], None, c.note)
        return
    for i in ("1", "2"):
        report.add(f"tau{i}* {tag}", getattr(c, f"tau{i}"), row[f"tau{i}"],
                   getattr(c, f"tau{i}_sigma"), f"{how}; {c.note}")
        report.add(f"rate{i}* {tag}", getattr(c, f"rate{i}"), row[f"rate{i}"],
                   getattr(c, f"rate{i}_halfwidth"),
                   how + ("; ± half the bracket of grid neighbours"
                          if getattr(c, f"rate{i}_halfwidth") is not None else ""))


def _table_i(report: Report, results: dict[str, list[dict]]) -> None:
    report.section = "Table I: time-averaged normal stress differences (controlled rate)"
    table_i = paper_tables()["table_I"]
    agree = total = 0
    for kind, res in results.items():
        r, _, _, n1, n2, *_ = _curve(res)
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
        rr, rtau, *_ = _curve(rate_results[kind])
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
                on_rate = _loglog(s["shear_rate"], rr, rtau)
                mismatch = None if on_rate is None else on_rate / t - 1.0
                tau.append(t)
                rate.append(s["shear_rate"])
                eta.append(s["viscosity"])
            lines.append(f"| {kind} | {t / tau_sy[kind]:.3g} | {_fmt(t)} "
                         f"| {_fmt(s.get('shear_rate'))} | {_fmt(s.get('viscosity'))} "
                         f"| {_fmt(slope)} | {_fmt(mismatch)} | {state} |")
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
            for png in _figures(sweep_dir / "runs" / key):
                label = labels.get(png.stem, png.stem).format(fig=TRAJECTORY_FIG[kind])
                report.figures.append(Figure(f"{label}: {kind}, {control} {value:.3g}", png))
            if (kind, control) == ("fcc1", "rate") and math.isclose(value, 1e-3):
                _fig12_peaks(report, sweep_dir / "runs" / key)


def ablation(report: Report, out: Path, quick: bool, pool: Executor) -> None:
    """Fig. 11: fcc2, no_normal, three hydrodynamics models: is the curve monotonic?"""
    report.section = "Fig. 11: hydrodynamics ablation (fcc2, no_normal)"
    rates = [1e-3, 3e-3, 1e-2] if quick else [float(x) for x in np.geomspace(3e-4, 0.1, 9)]
    base = _base(quick, constraint__kind="no_normal")
    results = _sweep(out, "fig11", base, {"hydrodynamics.kind": ["stokesian", "far_field",
                                                                 "dilute"],
                                          "flow.shear_rate": rates}, pool)
    for kind in ("stokesian", "far_field", "dilute"):
        sub = [x for x in results if x["values"]["hydrodynamics.kind"] == kind]
        r, tau, *_ = _curve(sub)
        report.add(f"Fig. 11 {kind}: anomaly present", float(has_anomaly(r, tau)),
                   0.0 if kind == "dilute" else 1.0, None,
                   "1 = stress falls somewhere as the rate rises, 0 = monotonic; rates "
                   + ", ".join(f"{x:.3g}" for x in r))
        if len(r) >= 2:
            k = int(np.argmin(np.diff(np.log(tau))))
            if tau[k + 1] < tau[k]:
                report.add(f"Fig. 11 {kind}: largest stress drop, tau after / before",
                           float(tau[k + 1] / tau[k]), None, None,
                           f"between rates {r[k]:.3g} and {r[k + 1]:.3g}")
    _sweep_figures(report, out / "fig11", "fcc2, no_normal, three hydrodynamics models",
                   {"hydrodynamics": "Fig. 11"})


#: Misalignments (degrees) of the shear direction from fcc2's <211> in the symmetry study, and
#: its rates; quick mode takes the first angle at two rates.
MISALIGNMENTS = (1e-4, 1e-3, 1e-2, 1e-1)
MISALIGNED_RATES = (1e-3, 1.5e-3, 2.2e-3, 3.3e-3, 4.7e-3, 6.8e-3, 1e-2)


def symmetry_breaking(report: Report, out: Path, quick: bool, pool: Executor) -> None:
    """The fcc2 transition against a persistent break of its mirror symmetry.

    Exact fcc2 leaves the symmetric centre-line path only by the growth of an unstable lateral
    mode from whatever seeds it; an orientation 30 - delta degrees (lattice.kind fcc111) seeds it
    every cycle. Full SD, and the dilute model at delta = 1e-3 degrees (Fig. 11's claim that
    dilute hydrodynamics gives no anomaly).
    """
    report.section = ("fcc2 transition against symmetry breaking (fcc111 sheared at 30 - δ "
                      "degrees; controlled rate)")
    angles = MISALIGNMENTS[:1] if quick else MISALIGNMENTS
    rates = [1e-3, 3.3e-3] if quick else list(MISALIGNED_RATES)
    hydro = "dilute" if quick else "stokesian"
    base = _base(quick, lattice__kind="fcc111", hydrodynamics__kind=hydro)
    settings = [{"lattice.shear_angle": 30.0 - a, "hydrodynamics.kind": hydro} for a in angles]
    if not quick:
        settings.append({"lattice.shear_angle": 30.0 - 1e-3, "hydrodynamics.kind": "dilute"})
    curves = [Curve(c, "rate", rates) for c in settings]
    _curve_sweep(out, "symmetry", base, curves, pool)
    row = table_ii_row("fcc2", 0.33, 2.0)
    for c in curves:
        delta = 30.0 - c.settings["lattice.shear_angle"]
        tag = f"δ = {delta:g}°, {c.settings['hydrodynamics.kind']}"
        r, tau, *_ = _curve(c.results)
        crit = fcc2_critical(c.results)
        report.add(f"{tag}: anomaly present", float(has_anomaly(r, tau)), None, None,
                   "1 = stress falls somewhere as the rate rises; rates "
                   + ", ".join(f"{x:.3g}" for x in r))
        _critical_rows(report, tag, crit, row, "grid points of the extrema")


@dataclass
class RowCurves:
    """The Table II rows of one lattice other than phi = 0.33, kappa = 2, and their curves."""

    kind: str
    rows: list[dict]
    statics: dict[tuple[float, float], dict]
    curves: list[Curve]
    grid: tuple[float, float, int]


def row_curves(out: Path, quick: bool, pool: Executor, kind: str) -> RowCurves:
    """Run the controlled-rate curves of one lattice's other Table II rows (Tables III-V) on
    rate grids scaled by G0 / eta_hf (fcc2 rows refined around their extrema)."""
    rows = [r for r in paper_tables()["table_II"] if r["lattice"] == kind
            and (r["phi"], r["kappa"]) != (0.33, 2.0)]
    if quick:
        rows = [r for r in rows if (r["lattice"], r["phi"], r["kappa"]) == QUICK_ROW]
    hydro = "dilute" if quick else "stokesian"
    statics = {(r["phi"], r["kappa"]): _statics(kind, r["phi"], r["kappa"], hydro) for r in rows}
    grid = QUICK_GRID if quick else ROW_GRIDS[kind]
    curves = [Curve({"lattice.phi": r["phi"], "potential.kappa": r["kappa"]}, "rate",
                    scaled_rates(s["G0"], s["viscosity_high_frequency"], *grid),
                    refine=kind == "fcc2")
              for r, s in zip(rows, statics.values(), strict=True)]
    base = _base(quick, lattice__kind=kind, hydrodynamics__kind=hydro)
    _refined_sweep(out, f"rows_{kind}", base, curves, pool,
                   0 if quick else REFINE_ROUNDS["rows"])
    return RowCurves(kind, rows, statics, curves, grid)


def table_rows(report: Report, out: Path, quick: bool, computed: list[RowCurves],
               main: dict[str, Critical], tau_sy: dict[str, float]) -> None:
    """Tables III-V: the other Table II rows (``row_curves``), per row and averaged."""
    for study in computed:
        kind, grid = study.kind, study.grid
        report.section = (f"Table II, {kind}: the other rows (controlled rate, scaled grid "
                          f"γ̇ η_hf/G0 = {grid[0]:g}-{grid[1]:g}, {grid[2]} points"
                          + (", refined" if kind == "fcc2" and not quick else "") + ")")
        reduced, papers, tags = [], [], []
        for row, curve in zip(study.rows, study.curves, strict=True):
            s = study.statics[row["phi"], row["kappa"]]
            tag = _tag(kind, row["phi"], row["kappa"])
            c = _row_rows(report, tag, row, s, curve)
            clean = c is not None and not any("failed" in x["summary"] for x in curve.results)
            reduced.append(reduced_values(s["G0"], None, c if clean else Critical()))
            papers.append(paper_reduced(row))
            tags.append(tag if clean else f"{tag} (failed runs: left out)")
        main_row = table_ii_row(kind, 0.33, 2.0)
        g0 = _statics(kind, 0.33, 2.0)["G0"]
        reduced.insert(0, reduced_values(g0, tau_sy[kind], main[kind]))
        papers.insert(0, paper_reduced(main_row))
        tags.insert(0, _tag(kind, 0.33, 2.0) + " (Fig. 4 curve)")
        _reduced_table(report, kind, tags, reduced, papers, quick)
        _sweep_figures(report, out / f"rows_{kind}", f"{kind}, other Table II rows",
                       {"collapsed": COLLAPSE_FIG[kind]})


def _row_rows(report: Report, tag: str, row: dict, statics: dict, curve: Curve
              ) -> Critical | None:
    """One row's comparison rows; its Critical, or None when no run flowed."""
    failed = [x["summary"]["failed"] for x in curve.results if "failed" in x["summary"]]
    if failed:
        first = failed[0]
        cause = first[first.find("; particles"):] if "; particles" in first else ""
        report.add(f"{tag}: runs failed", float(len(failed)), None, None,
                   f"of {len(curve.results)}; first: {first[:100]}... {cause}")
    if not len(_curve(curve.results)[0]):
        report.add(f"eta_inf {tag}", None, row["eta_inf"], None, "no run flowed")
        return None
    c = fcc2_critical(curve.results) if row["lattice"] == "fcc2" else \
        thinning_critical(curve.results)
    stable = "" if statics["mechanically_stable"] else "; initial lattice mechanically UNSTABLE"
    report.add(f"eta_inf {tag}", c.eta_inf, row["eta_inf"], None,
               f"eta_hf = {statics['viscosity_high_frequency']:.4g} sets the grid{stable}")
    if c.eta0 is not None:
        report.add(f"eta0 {tag}", c.eta0, row["eta0"], None, c.note)
    how = "midpoint refinement" if row["lattice"] == "fcc2" else "10% / 90% of the drop"
    _critical_rows(report, tag, c, row, how)
    return c


def _reduced_table(report: Report, kind: str, tags: list[str],
                   reduced: list[dict[str, float | None]], papers: list[dict[str, float | None]],
                   quick: bool) -> None:
    """Per-row reduced values and their mean ± spread beside Tables III-V."""
    table = {"bcc": "III", "fcc1": "IV", "fcc2": "V"}[kind]
    paper_avg = paper_tables()["reduced_averages"][kind]
    keys = [k for k in REDUCED_KEYS if k in paper_avg]
    lines = [f"### Table {table} ({kind}): reduced values, computed (paper)", "",
             "| row | " + " | ".join(REDUCED_LABELS[k] for k in keys) + " |",
             "|---" * (len(keys) + 1) + "|"]
    for tag, ours, theirs in zip(tags, reduced, papers, strict=True):
        lines.append(f"| {tag} | " + " | ".join(f"{_fmt(ours[k])} ({_fmt(theirs[k])})"
                                                for k in keys) + " |")
    avg = table_average(reduced)
    cells = []
    report.section = f"Table {table} ({kind}): reduced averages over rows"
    for k in keys:
        mean, spread = paper_avg[k]
        if k not in avg:
            cells.append(f"— ({mean:g} ± {spread:g})")
            continue
        m, s, n = avg[k]
        inside = sum(abs(r[k] - mean) <= spread for r in reduced if r[k] is not None)
        cells.append(f"{_fmt(m)} ± {_fmt(s)} ({mean:g} ± {spread:g})")
        note = (f"mean of {n} rows; ± is their sample std (paper's spread {spread:g}); "
                f"{inside} of {n} rows within the paper's mean ± spread")
        if s is not None and m:
            note += f"; relative spread {s / abs(m):.2f} (paper {spread / mean:.2f})"
        report.add(f"Table {table} mean {REDUCED_LABELS[k]}", m, mean, s,
                   note + ("; quick mode: dilute hydrodynamics" if quick else ""))
    lines.append("| mean ± spread | " + " | ".join(cells) + " |")
    report.tables.append("\n".join(lines))


# -------------------------------------------------------------------------------- report ---

def _figures(path: Path) -> list[Path]:
    from colloidkit.plots.figures import plot_directory

    try:
        return plot_directory(path)
    except (ValueError, OSError) as exc:  # a figure must not lose the numbers
        write_text(path / "figures" / "ERROR.txt", f"{exc}\n")
        return []


def _sweep_figures(report: Report, path: Path, what: str, paper: dict[str, str]) -> None:
    """The figures of a sweep directory, each labelled with the paper figure it reproduces."""
    names = {"rheology": "rheology (τ vs γ̇, η vs τ)", "viscosity_parts": "viscosity parts",
             "collapsed": "collapsed rheology", "hydrodynamics": "hydrodynamics ablation"}
    for png in _figures(path):
        fig = paper.get(png.stem, "no paper counterpart")
        report.figures.append(Figure(f"{fig}: {names.get(png.stem, png.stem)}, {what}", png))


def _fmt(x: float | None) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{x:.4g}"


def _accuracy(c: Comparison) -> str:
    if c.uncertainty is None or c.computed is None:
        return "—"
    if c.computed == 0.0:
        return _fmt(c.uncertainty)
    return f"{_fmt(c.uncertainty)} ({100 * abs(c.uncertainty / c.computed):.2g}%)"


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
            lines.append(f"| {c.name} | {_fmt(c.computed)} | {_accuracy(c)} | "
                         f"{_fmt(c.paper)} | {diff} | {c.note} |")
    for table in report.tables:
        lines += ["", table]
    lines += ["", "## Figures", ""]
    for fig in report.figures:
        lines += [f"**{fig.label}**", "", f"![{fig.label}]({os.path.relpath(fig.path, out)})",
                  ""]
    path = out / "report.md"
    write_text(path, "\n".join(lines) + "\n")
    return path


def reproduce(out: Path, quick: bool = False, workers: int | None = None,
              command: str = "colloidkit reproduce") -> Path:
    """Run every study, write ``out/report.md`` (+ figures and data) and return its path.

    After the statics and yield stresses (which the Fig. 4 stress curves need), the studies run
    concurrently, each in a thread feeding one shared pool of ``workers`` processes, so no
    worker idles while one study waits for its last run; their reports are merged in a fixed
    order.
    """
    from colloidkit.workflows.sweep import local_pool

    out = Path(out)
    t_wall = time.perf_counter()
    t_cpu = time.process_time()
    report = Report()
    seconds: dict[str, float] = {}

    def timed(study: str, fn, *args):
        t0 = time.perf_counter()
        value = fn(*args)
        seconds[study] = time.perf_counter() - t0
        return value

    timed("Table II statics", static_table, report)
    tau_sy = timed("static yield stresses", yield_stresses, report, out, quick)
    parts = {name: Report() for name in (FIG4_STUDY, ABLATION_STUDY, SYMMETRY_STUDY)}
    kinds = ROW_LATTICES[:1] if quick else ROW_LATTICES
    with local_pool(workers) as pool, ThreadPoolExecutor(len(parts) + len(kinds)) as threads:
        main = threads.submit(timed, FIG4_STUDY, flow_curves, parts[FIG4_STUDY], out, quick,
                              pool, tau_sy)
        others = [threads.submit(timed, name, fn, parts[name], out, quick, pool)
                  for name, fn in ((ABLATION_STUDY, ablation),
                                   (SYMMETRY_STUDY, symmetry_breaking))]
        rows = [threads.submit(timed, f"Tables III-V runs, {kind}", row_curves, out, quick,
                               pool, kind) for kind in kinds]
        critical = main.result()
        for job in others:
            job.result()
        computed = [job.result() for job in rows]
    for part in parts.values():
        report.extend(part)
    timed("Tables III-V report", table_rows, report, out, quick, computed, critical, tau_sy)
    report.study_seconds = list(seconds.items())
    children = os.times()
    report.cpu_seconds = (time.process_time() - t_cpu) + children.children_user \
        + children.children_system
    wall = time.perf_counter() - t_wall
    path = write_report(out, report, quick, command, wall)
    write_json(out / "reproduce.json", {
        "quick": quick, "command": command, "wall_time_s": wall,
        "cpu_time_s": report.cpu_seconds, "run_time_s": run_seconds(out),
        "study_wall_time_s": dict(report.study_seconds),
        "colloidkit_version": __version__,
        "rows": [{"section": c.section, "name": c.name, "computed": c.computed,
                  "paper": c.paper, "uncertainty": c.uncertainty, "rel_diff": c.rel_diff,
                  "note": c.note} for c in report.rows],
        "figures": [{"label": f.label, "path": os.path.relpath(f.path, out)}
                    for f in report.figures]})
    return path
