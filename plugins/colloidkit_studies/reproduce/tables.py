"""Tables III-V: controlled-rate curves of the other Table II rows on rate grids scaled by
G0 / eta_hf, their critical values per row, and the reduced values averaged over rows.
"""

from __future__ import annotations

from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

from colloidkit_studies.reference import paper_tables, table_ii_row
from colloidkit_studies.reproduce.curves import (
    curve_arrays,
    fcc2_critical,
    initial_statics,
    paper_reduced,
    reduced_values,
    refined_sweep,
    scaled_rates,
    table_average,
    thinning_critical,
)
from colloidkit_studies.reproduce.records import Critical, Curve, Report, critical_rows
from colloidkit_studies.reproduce.report import fmt, sweep_figures
from colloidkit_studies.reproduce.settings import (
    COLLAPSE_FIG,
    QUICK_GRID,
    QUICK_ROW,
    REDUCED_KEYS,
    REDUCED_LABELS,
    REFINE_ROUNDS,
    ROW_GRIDS,
    row_tag,
    sweep_base,
)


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
    statics = {(r["phi"], r["kappa"]): initial_statics(kind, r["phi"], r["kappa"], hydro)
               for r in rows}
    grid = QUICK_GRID if quick else ROW_GRIDS[kind]
    curves = [Curve({"lattice.phi": r["phi"], "potential.kappa": r["kappa"]}, "rate",
                    scaled_rates(s["G0"], s["viscosity_high_frequency"], *grid),
                    refine=kind == "fcc2")
              for r, s in zip(rows, statics.values(), strict=True)]
    base = sweep_base(quick, lattice__kind=kind, hydrodynamics__kind=hydro)
    refined_sweep(out, f"rows_{kind}", base, curves, pool,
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
            tag = row_tag(kind, row["phi"], row["kappa"])
            c = _row_rows(report, tag, row, s, curve)
            clean = c is not None and not any("failed" in x["summary"] for x in curve.results)
            reduced.append(reduced_values(s["G0"], None, c if clean else Critical()))
            papers.append(paper_reduced(row))
            tags.append(tag if clean else f"{tag} (failed runs: left out)")
        main_row = table_ii_row(kind, 0.33, 2.0)
        g0 = initial_statics(kind, 0.33, 2.0)["G0"]
        reduced.insert(0, reduced_values(g0, tau_sy[kind], main[kind]))
        papers.insert(0, paper_reduced(main_row))
        tags.insert(0, row_tag(kind, 0.33, 2.0) + " (Fig. 4 curve)")
        _reduced_table(report, kind, tags, reduced, papers, quick)
        sweep_figures(report, out / f"rows_{kind}", f"{kind}, other Table II rows",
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
    if not len(curve_arrays(curve.results)[0]):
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
    critical_rows(report, tag, c, row, how)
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
        lines.append(f"| {tag} | " + " | ".join(f"{fmt(ours[k])} ({fmt(theirs[k])})"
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
        cells.append(f"{fmt(m)} ± {fmt(s)} ({mean:g} ± {spread:g})")
        note = (f"mean of {n} rows; ± is their sample std (paper's spread {spread:g}); "
                f"{inside} of {n} rows within the paper's mean ± spread")
        if s is not None and m:
            note += f"; relative spread {s / abs(m):.2f} (paper {spread / mean:.2f})"
        report.add(f"Table {table} mean {REDUCED_LABELS[k]}", m, mean, s,
                   note + ("; quick mode: dilute hydrodynamics" if quick else ""))
    lines.append("| mean ± spread | " + " | ".join(cells) + " |")
    report.tables.append("\n".join(lines))
