"""Scenes, rate grids and study names of ``colloidkit reproduce``.

Units: rates 3 eps psi^2/(eta_s a^2), stresses 3 eps psi^2/a^2 (Gray & Bonnecaze 1998).
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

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


def row_tag(lattice: str, phi: float, kappa: float) -> str:
    """A Table II row's name in the report: ``fcc2 0.33/2``."""
    return f"{lattice} {phi:g}/{kappa:g}"


def make_scene(**updates: Any) -> dict[str, Any]:
    """BASE_SCENE with ``section__key=value`` updates (a fresh copy)."""
    scene = copy.deepcopy(BASE_SCENE)
    for dotted, value in updates.items():
        section, key = dotted.split("__")
        scene[section][key] = value
    return scene


def sweep_base(quick: bool, **updates: Any) -> dict[str, Any]:
    """The base scene of a sweep; quick mode caps run.max_cycles (QUICK_MAX_CYCLES)."""
    if quick:
        updates["run__max_cycles"] = QUICK_MAX_CYCLES
    return make_scene(**updates)
