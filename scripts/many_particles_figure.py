"""The figure of docs/many_particles.md: the controlled-rate flow curve of fcc2 (phi = 0.33,
kappa = 2, full SD) with free layers (sweeps of configs/sweeps/fcc2_free_layers*.yaml) beside the
one-particle base-constraint curve of the reproduction (docs/reproduction_run/fig4), with one-sigma
error bars; writes the PNG and the CSV behind it.

    python scripts/many_particles_figure.py runs docs/reproduction_run/fig4 docs/img/many_particles
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

from colloidkit.plots.common import Plot, log_axes, new_figure, write_plot

SWEEPS = {"fcc2_free_layers": "3 free layers [1, 1, 3]",
          "fcc2_free_layers_check": "3 free layers, seed 2, rtol 1e-7, 120 cycles",
          "fcc2_free_layers_more": None}  # labelled by its cells


def _rows(path: Path) -> list[dict]:
    with (path / "results.csv").open() as f:
        return [r for r in csv.DictReader(f) if r.get("shear_stress")]


def _curves(runs: Path, one_particle: Path) -> dict[str, list[tuple[float, float, float]]]:
    curves: dict[str, list[tuple[float, float, float]]] = {}
    for name, label in SWEEPS.items():
        if not (runs / name / "results.csv").exists():
            continue
        for r in _rows(runs / name):
            key = label or f"free particles {r['lattice.cells']}"
            curves.setdefault(key, []).append((float(r["shear_rate"]), float(r["shear_stress"]),
                                               float(r["uncertainty.shear_stress"] or 0.0)))
    curves["one particle per cell, base constraint"] = [
        (float(r["shear_rate"]), float(r["shear_stress"]),
         float(r["uncertainty.shear_stress"] or 0.0))
        for r in _rows(one_particle)
        if r["lattice.kind"] == "fcc2" and r["flow.mode"] == "rate"]
    return {k: sorted(v) for k, v in curves.items()}


def main(runs: Path, one_particle: Path, out: Path) -> None:
    curves = _curves(runs, one_particle)
    fig, (ax,) = new_figure(
        "fcc2, phi 0.33, kappa 2, full SD: free layers against one particle per cell",
        "Error bars: one sigma of the cycle averages (most free-layer runs are not steady and "
        "are smooth-weighted averages of their second half). Free: constraint free, the cell "
        "follows the shear and every particle moves with the N-body mobility problem.")
    for label, points in curves.items():
        rate, tau, err = zip(*points, strict=True)
        ax.errorbar(rate, tau, yerr=err, marker="o", ms=4, capsize=2, label=label)
    log_axes(ax, "shear rate (3 eps psi^2 / eta_s a^2)", "shear stress (3 eps psi^2 / a^2)")
    ax.legend(fontsize=7)
    table = {"curve": [], "shear_rate": [], "shear_stress": [], "uncertainty": []}
    for label, points in curves.items():
        for r, t, e in points:
            for key, value in zip(table, (label, r, t, e), strict=True):
                table[key].append(value)
    out.mkdir(parents=True, exist_ok=True)
    write_plot(Plot("flow_curves", fig, table), out)

if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3]))
