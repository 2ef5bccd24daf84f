"""DLVO potential: screened-Coulomb repulsion plus van der Waals attraction (``kind: dlvo``).

Pair energy, in colloidkit's units (length a, pair energy 4 pi eps psi^2 a, which is the stress
unit 3 eps psi^2 / a^2 times the sphere volume 4 pi a^3 / 3):

    u(r) = e^{-kappa (r - 2)} / r - (A/6) [2/(r^2 - 4) + 2/r^2 + ln((r^2 - 4)/r^2)]

lifted to V = phi sum u, n<xF> = phi sum (-u'/r) y y^T and G0 = d^2 V / d gamma^2 exactly as the
built-in ``debye_huckel`` (colloidkit eqs. 3, 6, 18; no factor 1/2). ``hamaker = 0`` is
Debye-Hueckel. The kernels and their accuracy are described in :mod:`colloidkit_dlvo.kernels`.
"""

from __future__ import annotations

import math

import numpy as np
from colloidkit.core.interfaces import Params, Potential
from pydantic import Field

from colloidkit_dlvo.kernels import SPHERE_VOLUME, continuum_constant, lattice_sum, screened_cutoff


class DLVOParams(Params):
    """Parameters of the DLVO pair energy (dimensionless, colloidkit units)."""

    #: inverse Debye screening length, units 1/a
    kappa: float = Field(gt=0.0, allow_inf_nan=False, description="inverse Debye length (1/a)")
    #: Hamaker constant A in units of 4 pi eps psi^2 a (stress unit x sphere volume)
    hamaker: float = Field(default=0.0, ge=0.0, allow_inf_nan=False,
                           description="Hamaker constant A / (4 pi eps psi^2 a)")
    #: relative truncation error of the screened part of V, n<xF> and G0 (rigorous bound)
    tolerance: float = Field(default=1e-12, gt=0.0, lt=1e-2, allow_inf_nan=False,
                             description="relative cutoff error of the screened sums")
    #: van der Waals switch radius (units a): direct sum below 2 r_switch, continuum beyond
    r_switch: float = Field(default=16.0, ge=6.0, le=100.0, allow_inf_nan=False,
                            description="van der Waals switch radius (a)")


class DLVO(Potential):
    """Screened Coulomb + Hamaker van der Waals lattice energy, stress n<xF> and modulus G0."""

    name = "dlvo"
    Params = DLVOParams

    def __init__(self, params: DLVOParams) -> None:
        super().__init__(params)
        self._kappa = float(params.kappa)
        self._hamaker = float(params.hamaker)
        self._log_tol = math.log(params.tolerance)
        self._r_sw = float(params.r_switch)
        # X-independent: 4 pi int r^2 u_vdW (1 - S) dr, the continuum beyond the switch
        self._continuum = -self._hamaker / 6.0 * continuum_constant(self._r_sw)

    def lattice_sums(self, lattice: np.ndarray) -> tuple[float, np.ndarray, float]:
        """(V, n<xF>, G0) in units 3 eps psi^2 / a^2, from one pass over the lattice."""
        x = np.ascontiguousarray(lattice, dtype=np.float64)
        r_dh = screened_cutoff(self._kappa, self._log_tol, x)
        v, s, g0 = lattice_sum(self._kappa, self._hamaker, r_dh, self._r_sw, x)
        det = abs(float(np.linalg.det(x)))
        v_c = SPHERE_VOLUME / det**2 * self._continuum  # phi n C, isotropic
        return v + v_c, s + v_c * np.eye(3), g0

    def energy(self, lattice: np.ndarray) -> float:
        """V(X): energy per unit volume over every lattice point but the origin, no 1/2."""
        return self.lattice_sums(lattice)[0]

    def stress(self, lattice: np.ndarray) -> np.ndarray:
        """n<xF>(X): symmetric 3x3, not traceless; tau_el = -n<xF>_12."""
        return self.lattice_sums(lattice)[1]

    def energy_and_stress(self, lattice: np.ndarray) -> tuple[float, np.ndarray]:
        """(V, n<xF>) from one lattice sum."""
        v, s, _ = self.lattice_sums(lattice)
        return v, s

    def modulus(self, lattice: np.ndarray) -> float:
        """G0 = d^2 V / d gamma^2 at gamma = 0 under X -> (I + gamma e1 e2^T) X."""
        return self.lattice_sums(lattice)[2]
