"""``colloidkit reproduce``: the paper's Tables I-V and figures, each number beside the paper's.

Studies (full SD, base constraint, phi = 0.33, kappa = 2 unless stated):
- Table II static column: G0 of every row (exact lattice sums).
- static yield stress tau_sy of each lattice by flow/no-flow bisection on controlled-stress runs.
- controlled-rate flow curves of bcc, fcc1, fcc2 (Fig. 4): plateaus eta0, eta_inf, shear-thinning
  bounds (bcc, fcc1), the fcc2 stress maximum and minimum refined by golden-section search in
  the rate (``colloidkit.rheology``), time-averaged N1, N2 at both ends (Table I).
- the hydrodynamics ablation of Fig. 11 (fcc2, no_normal: stokesian, far_field, dilute).
- full mode only: flow curves of the other Table II rows, scaled as Tables III-V.
Every sweep is resumable (``colloidkit.sweep``); the report records the CPU time spent.
``--quick`` (what CI runs) takes a few rates at phi = 0.33 only.
"""

from __future__ import annotations

import copy
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from colloidkit import __version__
from colloidkit.config import parse_config
from colloidkit.io import write_json, write_text
from colloidkit.reference import paper_tables, table_ii_row
from colloidkit.rheology import (
    has_anomaly,
    plateau,
    refine_extremum,
    shear_thinning_bounds,
    stress_extrema,
)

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
FULL_RATES = [float(r) for r in np.geomspace(1e-4, 1.0, 17)]
QUICK_RATES = {"fcc2": [1e-3, 2.5e-3, 1e-2, 1.0], "bcc": [1e-3, 1.0], "fcc1": [1e-3, 1.0]}
LATTICES = ("bcc", "fcc1", "fcc2")


@dataclass
class Comparison:
    """One computed number set beside the paper's."""

    name: str
    computed: float | None
    paper: float | None
    uncertainty: float | None = None
    note: str = ""

    @property
    def rel_diff(self) -> float | None:
        if self.computed is None or not self.paper:
            return None
        return self.computed / self.paper - 1.0


@dataclass
class Report:
    rows: list[Comparison] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)
    cpu_seconds: float = 0.0

    def add(self, *args: Any, **kw: Any) -> None:
        self.rows.append(Comparison(*args, **kw))


def _scene(**updates: Any) -> dict[str, Any]:
    scene = copy.deepcopy(BASE_SCENE)
    for dotted, value in updates.items():
        section, key = dotted.split("__")
        scene[section][key] = value
    return scene


def _sweep(out: Path, name: str, base: dict, axes: dict, workers: int | None) -> list[dict]:
    from colloidkit.sweep import run_sweep

    path = out / "sweeps" / f"{name}.yaml"
    write_text(path, yaml.safe_dump({"base": base, "axes": axes, "out": f"../{name}"}))
    _, results = run_sweep(path, workers=workers, progress=False)
    return results


def _curve(results: list[dict]) -> tuple[np.ndarray, ...]:
    good = [r["summary"] for r in results if r["summary"].get("steady") and
            r["summary"].get("viscosity") is not None]
    good.sort(key=lambda s: s["shear_rate"])
    arr = {k: np.array([s[k] for s in good]) for k in
           ("shear_rate", "shear_stress", "viscosity", "N1", "N2")}
    unc = np.array([s["uncertainty"]["shear_stress"] or 0.0 for s in good])
    return arr["shear_rate"], arr["shear_stress"], arr["viscosity"], arr["N1"], arr["N2"], unc


def _cached_run(out: Path, scene: dict) -> dict:
    from colloidkit.io import write_run
    from colloidkit.runner import run

    config = parse_config(scene)
    rdir = out / "refine" / config.hash()
    if (rdir / "summary.json").exists():
        return json.loads((rdir / "summary.json").read_text())
    res = run(config)
    write_run(rdir, res.summary, None, config.resolved(), config.hash())
    return res.summary


def static_table(report: Report) -> None:
    """G0 of every Table II row (eq. 18) beside the paper's."""
    from colloidkit.properties import static_properties

    for row in paper_tables()["table_II"]:
        scene = _scene(lattice__kind=row["lattice"], lattice__phi=row["phi"],
                       potential__kappa=row["kappa"], hydrodynamics__kind="dilute")
        g0 = static_properties(parse_config(scene))["G0"]
        report.add(f"G0 {row['lattice']} phi={row['phi']} kappa={row['kappa']}", g0, row["G0"],
                   0.0, "exact lattice sum (tail < 1e-12)")


def yield_stresses(report: Report, out: Path, quick: bool) -> dict[str, float]:
    """tau_sy of each lattice at phi = 0.33, kappa = 2 with full SD (controlled stress)."""
    from colloidkit.properties import yield_stress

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


def flow_curves(report: Report, out: Path, quick: bool, workers: int | None) -> dict:
    """Controlled-rate curves at phi = 0.33, kappa = 2 and what they give (Fig. 4, Tables I, II)."""
    curves = {}
    table_i = paper_tables()["table_I"]
    for kind in LATTICES:
        rates = QUICK_RATES[kind] if quick else FULL_RATES
        results = _sweep(out, f"rate_{kind}", _scene(lattice__kind=kind),
                         {"flow.shear_rate": rates}, workers)
        r, tau, eta, n1, n2, unc = curves[kind] = _curve(results)
        row = table_ii_row(kind, 0.33, 2.0)
        hi = plateau(r, eta, "high", tol=0.03)
        if hi:
            report.add(f"eta_inf {kind} 0.33/2", hi.viscosity, row["eta_inf"], None,
                       f"plateau of {hi.points} points, rates {hi.rates[0]:.3g}-{hi.rates[1]:.3g}")
        elif len(r):
            report.add(f"eta_inf {kind} 0.33/2", eta[-1], row["eta_inf"], None,
                       f"single point at rate {r[-1]:.3g} (no plateau resolved)")
        lo = plateau(r, eta, "low", tol=0.05)
        if kind != "fcc2" and lo and hi:
            report.add(f"eta0 {kind} 0.33/2", lo.viscosity, row["eta0"], None,
                       f"{lo.points} points")
            report.add(f"eta0/eta_inf {kind}", lo.viscosity / hi.viscosity,
                       paper_tables()["text"]["controlled_rate_bcc_fcc1"]["eta0_over_eta_inf"][kind])
            start, end = shear_thinning_bounds(r, eta, lo.viscosity, hi.viscosity)
            report.add(f"rate1 (start of thinning) {kind}", start, row["rate1"], None,
                       "10% of the drop")
            report.add(f"rate2 (end of thinning) {kind}", end, row["rate2"], None,
                       "90% of the drop")
        if len(r):
            for end_name, i in (("low_shear", 0), ("high_shear", -1)):
                paper = table_i[end_name][kind]
                report.add(f"N1 {end_name} {kind}", n1[i], paper["N1"], None,
                           f"rate {r[i]:.3g}")
                report.add(f"N2 {end_name} {kind}", n2[i], paper["N2"], None,
                           f"rate {r[i]:.3g}")
        if kind == "fcc2":
            _fcc2_extrema(report, out, r, tau, row, quick)
        report.figures += _figures(out / f"rate_{kind}")
    return curves


def _fcc2_extrema(report: Report, out: Path, r, tau, row, quick: bool) -> None:
    ext = stress_extrema(r, tau)
    if ext is None:
        note = ("stress falls from the lowest rate: the maximum lies at or below it"
                if has_anomaly(r, tau) else "curve monotonic on the grid")
        report.add("fcc2 stress max tau1*", float(tau.max()) if len(tau) else None,
                   row["tau1"], None, note)
        return

    def stress_at(rate: float) -> float:
        return _cached_run(out, _scene(flow__shear_rate=rate))["shear_stress"]

    for kind, i, tau_key, rate_key in (("max", ext.i_max, "tau1", "rate1"),
                                       ("min", ext.i_min, "tau2", "rate2")):
        lo, hi = r[max(i - 1, 0)], r[min(i + 1, len(r) - 1)]
        if quick or not (lo < r[i] < hi):
            rate, value, evals = r[i], tau[i], 0
        else:
            rate, value, evals = refine_extremum(stress_at, lo, r[i], hi, kind, rel_tol=0.05)
        how = f"golden-section refinement, {evals} runs" if evals else "grid point"
        report.add(f"fcc2 stress {kind} {tau_key}*", value, row[tau_key], None, how)
        report.add(f"fcc2 rate at stress {kind} {rate_key}*", rate, row[rate_key], None, how)


def ablation(report: Report, out: Path, quick: bool, workers: int | None) -> None:
    """Fig. 11: fcc2, no_normal, three hydrodynamics models: is the curve monotonic?"""
    rates = [1e-3, 3e-3, 1e-2] if quick else [float(x) for x in np.geomspace(3e-4, 0.1, 9)]
    base = _scene(constraint__kind="no_normal")
    results = _sweep(out, "fig11", base, {"hydrodynamics.kind": ["stokesian", "far_field",
                                                                 "dilute"],
                                          "flow.shear_rate": rates}, workers)
    for kind in ("stokesian", "far_field", "dilute"):
        sub = [x for x in results if x["values"]["hydrodynamics.kind"] == kind]
        r, tau, *_ = _curve(sub)
        report.add(f"Fig. 11 {kind}: anomaly present", float(has_anomaly(r, tau)),
                   0.0 if kind == "dilute" else 1.0, None,
                   "1 = stress falls somewhere as the rate rises, 0 = monotonic; rates "
                   + ", ".join(f"{x:.3g}" for x in r))
    report.figures += _figures(out / "fig11")


def _figures(path: Path) -> list[Path]:
    from colloidkit.plots import plot_directory

    try:
        return plot_directory(path)
    except (ValueError, OSError) as exc:  # a figure must not lose the numbers
        write_text(path / "figures" / "ERROR.txt", f"{exc}\n")
        return []


def _fmt(x: float | None) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{x:.4g}"


def write_report(out: Path, report: Report, quick: bool, command: str) -> Path:
    lines = [
        f"# Reproduction of Gray & Bonnecaze (1998){' — quick' if quick else ''}",
        "",
        f"Made by `{command}` with colloidkit {__version__}; CPU time "
        f"{report.cpu_seconds:.0f} s ({report.cpu_seconds / 60:.1f} min).",
        "Every number is computed from scratch; the paper's value comes from "
        "`colloidkit/reference/paper_tables.yaml`. ± is the one-sigma uncertainty where known "
        "(cycle spread, truncation, bisection bracket).",
        "",
        "| quantity | computed | ± | paper | rel. diff | how |",
        "|---|---|---|---|---|---|",
    ]
    for c in report.rows:
        diff = "—" if c.rel_diff is None else f"{100 * c.rel_diff:+.1f}%"
        lines.append(f"| {c.name} | {_fmt(c.computed)} | {_fmt(c.uncertainty)} | "
                     f"{_fmt(c.paper)} | {diff} | {c.note} |")
    lines += ["", "## Figures", ""]
    for fig in report.figures:
        lines.append(f"![{fig.stem}]({os.path.relpath(fig, out)})")
    path = out / "report.md"
    write_text(path, "\n".join(lines) + "\n")
    return path


def reproduce(out: Path, quick: bool = False, workers: int | None = None,
              command: str = "colloidkit reproduce") -> Path:
    """Run every study, write ``out/report.md`` (+ figures and data) and return its path."""
    t_wall = time.perf_counter()
    t_cpu = time.process_time()
    report = Report()
    static_table(report)
    yield_stresses(report, out, quick)
    flow_curves(report, out, quick, workers)
    ablation(report, out, quick, workers)
    children = os.times()
    report.cpu_seconds = (time.process_time() - t_cpu) + children.children_user \
        + children.children_system
    path = write_report(out, report, quick, command)
    write_json(out / "reproduce.json", {
        "quick": quick, "wall_time_s": time.perf_counter() - t_wall,
        "cpu_time_s": report.cpu_seconds, "colloidkit_version": __version__,
        "rows": [{"name": c.name, "computed": c.computed, "paper": c.paper,
                  "uncertainty": c.uncertainty, "rel_diff": c.rel_diff, "note": c.note}
                 for c in report.rows]})
    return path
