"""Dilute hydrodynamics: no hydrodynamic interactions, n S = 5 phi E (Einstein).

R_TE = 2 (1 + 5 phi / 2) P, the constant isotropic resistance of the paper's Fig. 11 ablation;
in the 5x5 basis of ``colloidkit.geometry.tensors`` this is a multiple of the identity.
"""

from __future__ import annotations

import numpy as np

from colloidkit.core.interfaces import Hydrodynamics, Params
from colloidkit.geometry.lattice import volume_fraction


class DiluteParams(Params):
    """No parameters: the resistance follows from the volume fraction alone."""


class Dilute(Hydrodynamics):
    """Constant resistance R_TE = 2(1 + 5 phi/2) I5 (viscosity 1 + 5 phi / 2)."""

    name = "dilute"
    Params = DiluteParams
    constant = True
    default = True

    def resistance(self, lattice: np.ndarray) -> np.ndarray:
        return 2.0 * (1.0 + 2.5 * volume_fraction(lattice)) * np.eye(5)
