"""Figures of a run or a sweep directory: PNG plus the data behind each as CSV (same stem).

``plot_directory(path)`` writes into ``path/figures/``. A run directory (summary.json +
timeseries.h5) gives stress vs time (paper Fig. 12), the lattice trajectory over the base layer
(Figs. 5-7), the stored-energy contours under it (Fig. 13) and N1, N2 vs time. A sweep directory
(results.csv + runs/) gives the rheology curves (Fig. 4), the viscosity decomposition (Fig. 14),
the collapsed curves (Figs. 8-10), the hydrodynamics ablation (Fig. 11) when
``hydrodynamics.kind`` is swept and the symmetry band when a symmetry-breaking level is; a sweep
whose runs all share one flow is an ablation, drawn as grouped bars. Every figure carries a
caption with its accuracy (one-sigma uncertainty of the plotted averages, energy-balance
residual) and cost (wall time, rhs evaluations).

The figure families live in ``runs`` (time plots), ``trajectory``, ``energy``, ``sweeps`` (the
sweep table), ``curves``, ``collapse``, ``ablation`` and ``symmetry``; ``common`` holds what they
share. This module is the entry point and also exports the helpers a plugin draws with
(``Plot``, ``new_figure``, ``log_ticks``, ``write_plot``, ``load_run``, ``load_sweep``).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

from colloidkit.plots.ablation import ablation_figure, is_ablation
from colloidkit.plots.collapse import collapse_scales, collapsed_figure, static_modulus
from colloidkit.plots.common import Plot, log_ticks, new_figure, write_plot
from colloidkit.plots.curves import hydrodynamics_figure, rheology_figure, viscosity_parts_figure
from colloidkit.plots.energy import energy_figure
from colloidkit.plots.runs import RunData, load_run, normal_stress_figure, stress_figure
from colloidkit.plots.structure import structure_figures
from colloidkit.plots.sweeps import SweepRow, load_sweep
from colloidkit.plots.symmetry import SYMMETRY_AXES, symmetry_band_figure
from colloidkit.plots.trajectory import base_layer, trajectory_figure

__all__ = ["Plot", "load_run", "load_sweep", "log_ticks", "new_figure", "plot_directory",
           "run_figures", "sweep_figures", "write_plot"]


def run_figures(run: RunData) -> list[Plot]:
    """Every figure that applies to one run."""
    plots = [stress_figure(run), normal_stress_figure(run)]
    layer = base_layer(run)
    if layer is not None:
        plots.append(trajectory_figure(run, layer))
        if run.config_path.exists():
            from colloidkit.config import build_components, load_config

            potential = build_components(load_config(run.config_path))[0]
            plots.append(energy_figure(run, layer, potential))
    plots += structure_figures(run)  # runs with particle positions: scattering, layers, order
    return plots


def sweep_figures(path: Path, rows: list[SweepRow]) -> list[Plot]:
    """Every figure that applies to a sweep: the ablation bars when all runs share one flow
    (``is_ablation``), otherwise the curves."""
    if not rows:
        raise ValueError(f"{path / 'results.csv'} has no rows")
    if is_ablation(rows):
        return [ablation_figure(rows)]
    plots = [rheology_figure(rows), viscosity_parts_figure(rows)]
    scales = collapse_scales(rows, static_modulus)
    if scales:
        plots.append(collapsed_figure(rows, scales))
    if any(k == "hydrodynamics.kind" for k, _ in rows[0].group):
        plots.append(hydrodynamics_figure(rows))
    for axis in SYMMETRY_AXES:
        if any(k == axis for k, _ in rows[0].group):
            plots.append(symmetry_band_figure(rows, axis))
    return plots


def _missing(path: Path, names: Sequence[str]) -> list[str]:
    return [n for n in names if not (path / n.rstrip("/")).exists()]


def plot_directory(path: Path) -> list[Path]:
    """Make every figure that applies to a run or sweep directory; return the PNGs written.

    Figures (PNG) and their data (CSV, same stem) go to ``path/figures/``, written atomically.
    Raises ValueError naming what is missing when ``path`` is neither kind of directory.
    """
    path = Path(path)
    run_missing = _missing(path, ("summary.json", "timeseries.h5"))
    sweep_missing = _missing(path, ("results.csv", "runs/"))
    if not run_missing:
        plots = run_figures(load_run(path))
    elif not sweep_missing:
        plots = sweep_figures(path, load_sweep(path))
    else:
        failed = ""
        if "summary.json" not in run_missing:
            reason = json.loads((path / "summary.json").read_text()).get("failed")
            failed = f" (the run failed: {reason})" if reason else ""
        raise ValueError(
            f"{path} is neither a run directory (missing {', '.join(run_missing)}){failed} nor "
            f"a sweep directory (missing {', '.join(sweep_missing)})")
    return [write_plot(p, path / "figures") for p in plots]
