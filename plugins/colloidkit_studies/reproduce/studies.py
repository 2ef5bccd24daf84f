"""The smaller studies of ``colloidkit reproduce``: Table II's G0, the static yield stresses, the
Fig. 11 hydrodynamics ablation and the fcc2 transition against a break of its mirror symmetry.
"""

from __future__ import annotations

import json
from concurrent.futures import Executor
from pathlib import Path

import numpy as np

from colloidkit.analysis.rheology import has_anomaly
from colloidkit.config import parse_config
from colloidkit.io.files import write_json
from colloidkit_studies.reference import paper_tables, table_ii_row
from colloidkit_studies.reproduce.curves import (
    curve_arrays,
    curve_sweep,
    fcc2_critical,
    initial_statics,
    sweep,
)
from colloidkit_studies.reproduce.records import Curve, Report, critical_rows
from colloidkit_studies.reproduce.report import sweep_figures
from colloidkit_studies.reproduce.settings import LATTICES, make_scene, sweep_base


def static_table(report: Report) -> None:
    """G0 of every Table II row (eq. 18) beside the paper's."""
    report.section = "Table II: shear modulus G0 (static, eq. 18)"
    for row in paper_tables()["table_II"]:
        g0 = initial_statics(row["lattice"], row["phi"], row["kappa"], "dilute")["G0"]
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
            scene = make_scene(lattice__kind=kind)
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


def ablation(report: Report, out: Path, quick: bool, pool: Executor) -> None:
    """Fig. 11: fcc2, no_normal, three hydrodynamics models: is the curve monotonic?"""
    report.section = "Fig. 11: hydrodynamics ablation (fcc2, no_normal)"
    rates = [1e-3, 3e-3, 1e-2] if quick else [float(x) for x in np.geomspace(3e-4, 0.1, 9)]
    base = sweep_base(quick, constraint__kind="no_normal")
    results = sweep(out, "fig11", base, {"hydrodynamics.kind": ["stokesian", "far_field",
                                                                "dilute"],
                                         "flow.shear_rate": rates}, pool)
    for kind in ("stokesian", "far_field", "dilute"):
        sub = [x for x in results if x["values"]["hydrodynamics.kind"] == kind]
        r, tau, *_ = curve_arrays(sub)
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
    sweep_figures(report, out / "fig11", "fcc2, no_normal, three hydrodynamics models",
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
    base = sweep_base(quick, lattice__kind="fcc111", hydrodynamics__kind=hydro)
    settings = [{"lattice.shear_angle": 30.0 - a, "hydrodynamics.kind": hydro} for a in angles]
    if not quick:
        settings.append({"lattice.shear_angle": 30.0 - 1e-3, "hydrodynamics.kind": "dilute"})
    curves = [Curve(c, "rate", rates) for c in settings]
    curve_sweep(out, "symmetry", base, curves, pool)
    row = table_ii_row("fcc2", 0.33, 2.0)
    for c in curves:
        delta = 30.0 - c.settings["lattice.shear_angle"]
        tag = f"δ = {delta:g}°, {c.settings['hydrodynamics.kind']}"
        r, tau, *_ = curve_arrays(c.results)
        crit = fcc2_critical(c.results)
        report.add(f"{tag}: anomaly present", float(has_anomaly(r, tau)), None, None,
                   "1 = stress falls somewhere as the rate rises; rates "
                   + ", ".join(f"{x:.3g}" for x in r))
        critical_rows(report, tag, crit, row, "grid points of the extrema")
