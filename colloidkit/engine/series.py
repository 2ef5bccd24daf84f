"""The time series of a run: one row per stored accepted step (``output.every``)."""

from __future__ import annotations

import numpy as np

from colloidkit.model.particle_scene import positions_of
from colloidkit.model.scene import NQ, Instant

#: Stored per accepted step in the time series.
SERIES_FIELDS = ("t", "strain", "X", "S", "shear_rate", "viscosity", "viscosity_hydrodynamic",
                 "viscosity_electrostatic", "N1", "N2", "V", "W", "Phi", "dVdt",
                 "energy_balance_residual", "T12", "tau_el")


class Series:
    """Rows of ``SERIES_FIELDS`` (and ``positions`` with several particles per cell); stresses
    in units 3 eps psi^2/a^2, viscosities in eta_s, positions in a."""

    def __init__(self) -> None:
        self.rows: dict[str, list] = {k: [] for k in SERIES_FIELDS}

    def add(self, t: float, y: np.ndarray, inst: Instant) -> None:
        r = self.rows
        r["t"].append(t)
        r["strain"].append(y[9])
        r["X"].append(y[:9].reshape(3, 3).copy())
        if y.size > 9 + NQ:  # several particles per cell: their Cartesian positions (N, 3)
            r.setdefault("positions", []).append(positions_of(y).copy())
        s = inst.stress
        rate = inst.shear_rate
        r["S"].append(s)
        r["shear_rate"].append(rate)
        r["viscosity"].append(s[0, 1] / rate if rate != 0.0 else np.nan)
        r["viscosity_hydrodynamic"].append(
            inst.hydrodynamic_stress[0, 1] / rate if rate != 0.0 else np.nan)
        r["viscosity_electrostatic"].append(
            -inst.electrostatic_stress[0, 1] / rate if rate != 0.0 else np.nan)
        r["N1"].append(s[0, 0] - s[1, 1])
        r["N2"].append(s[1, 1] - s[2, 2])
        r["V"].append(inst.energy)
        r["W"].append(inst.work_rate)
        r["Phi"].append(inst.dissipation_rate)
        r["dVdt"].append(inst.energy_rate)
        r["energy_balance_residual"].append(
            inst.work_rate - inst.dissipation_rate - inst.energy_rate)
        r["T12"].append(inst.hydrodynamic_stress[0, 1])
        r["tau_el"].append(-inst.electrostatic_stress[0, 1])

    def arrays(self) -> dict[str, np.ndarray]:
        return {k: np.asarray(v, dtype=float) for k, v in self.rows.items()}
