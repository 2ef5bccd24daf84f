"""DLVO potential: screened-Coulomb repulsion plus van der Waals attraction (``kind: dlvo``).

Pair energy, in colloidkit's units (length a, pair energy 4 pi eps psi^2 a, which is the stress
unit 3 eps psi^2 / a^2 times the sphere volume 4 pi a^3 / 3):

    u(r) = e^{-kappa (r - 2)} / r - (A/6) [2/(r^2 - 4) + 2/r^2 + ln((r^2 - 4)/r^2)]

lifted to V = phi sum u, n<xF> = phi sum (-u'/r) y y^T and G0 = d^2 V / d gamma^2 by colloidkit's
lattice-sum driver, exactly as the built-in ``debye_huckel`` (colloidkit eqs. 3, 6, 18; no
factor 1/2). ``hamaker = 0`` is Debye-Hueckel. The pair function and the van der Waals switch
are described in :mod:`colloidkit_dlvo.kernels`.
"""

from __future__ import annotations

import numpy as np
from colloidkit.geometry.lattice_sums import (
    SPHERE_VOLUME,
    PairParams,
    PairPotential,
    TailBound,
)
from pydantic import Field

from colloidkit_dlvo.kernels import continuum_constant, dlvo_pair, screened_log_pair


class DLVOParams(PairParams):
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


class DLVO(PairPotential):
    """Screened Coulomb + Hamaker van der Waals lattice energy, stress n<xF> and modulus G0."""

    name = "dlvo"
    Params = DLVOParams
    pair = dlvo_pair
    log_pair = screened_log_pair  # the tolerance refers to the screened sums

    def __init__(self, params: DLVOParams) -> None:
        super().__init__(params)
        # X-independent: 4 pi int r^2 u_vdW (1 - S) dr, the continuum beyond the switch
        self._continuum = -params.hamaker / 6.0 * continuum_constant(params.r_switch)

    def pair_parameters(self) -> tuple[float, float, float]:
        p = self.params
        return p.kappa, p.hamaker, p.r_switch

    def tail_bound(self) -> TailBound:
        """Beyond 2 r_switch only the screened term is left: Debye-Hueckel's majorants."""
        p = self.params
        k = p.kappa
        return TailBound(k, (1.0, 0.0, 0.0, 0.0), (1.0, k, 0.0, 0.0),
                         (1.75, 1.75 * k, 0.25 * k * k, 0.0),
                         r_min=2.0 * p.r_switch if p.hamaker > 0.0 else 0.0)

    def lattice_sums(self, lattice: np.ndarray, with_modulus: bool = True
                     ) -> tuple[float, np.ndarray, float]:
        """(V, n<xF>, G0) in units 3 eps psi^2 / a^2: the pair sums plus the isotropic
        continuum of the switched-off van der Waals tail."""
        v, s, g0 = super().lattice_sums(lattice, with_modulus)
        det = abs(float(np.linalg.det(lattice)))
        v_c = SPHERE_VOLUME / det**2 * self._continuum  # phi n C, isotropic
        return v + v_c, s + v_c * np.eye(3), g0
