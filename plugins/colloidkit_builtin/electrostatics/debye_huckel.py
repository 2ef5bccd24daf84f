"""Debye-Hueckel (screened Coulomb) repulsion, eqs. 3-6 and 18 of Gray & Bonnecaze (1998).

Dimensionless (CONVENTIONS.md, "Units and electrostatics"): length a (contact at r = 2), energy
density and stress 3 eps psi^2 / a^2, kappa in 1/a. The pair energy of eq. 4 becomes
u(r) = e^{-kappa (r - 2)} / r, and

    V      = phi sum_{i != 0} e^{-kappa (r_i - 2)} / r_i                      (eq. 3, no 1/2)
    n<xF>  = phi sum_{i != 0} e^{-kappa (r_i - 2)} (kappa + 1/r_i) x_i x_i^T / r_i^2   (eq. 6)
    G0     = phi sum e^{-kappa (r - 2)} [(x1 x2)^2 (kappa^2/r^3 + 3 kappa/r^4 + 3/r^5)
                                         - x2^2 (kappa/r^2 + 1/r^3)]            (eq. 18)

lifted by the lattice-sum driver ``colloidkit.geometry.lattice_sums``.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from pydantic import Field

from colloidkit.geometry.lattice_sums import PairParams, PairPotential, TailBound


@numba.njit(cache=True)
def debye_huckel_pair(r: float, p: np.ndarray) -> tuple[float, float, float]:
    """u, u', u'' of Debye-Hueckel (eq. 4): u = e^{-kappa (r-2)} / r, p = (kappa,)."""
    kappa = p[0]
    inv = 1.0 / r
    u = math.exp(-kappa * (r - 2.0)) * inv
    return u, -u * (kappa + inv), u * (kappa * kappa + 2.0 * kappa * inv + 2.0 * inv * inv)


@numba.njit(cache=True)
def debye_huckel_log_pair(r: float, p: np.ndarray) -> tuple[float, float]:
    """log u and log(-u' r), without underflow for large kappa (r - 2)."""
    kappa = p[0]
    x = kappa * (r - 2.0)
    return -x - math.log(r), -x + math.log(kappa + 1.0 / r)


class ScreenedParams(PairParams):
    """Parameters of the screened pair potentials (dimensionless, length unit a)."""

    kappa: float = Field(gt=0.0, allow_inf_nan=False,
                         description="inverse Debye screening length, units 1/a (eq. 5)")


class DebyeHuckel(PairPotential):
    """Screened-Coulomb lattice energy, stress n<xF> and shear modulus G0 (eqs. 3, 4, 6, 18)."""

    name = "debye_huckel"
    pair = debye_huckel_pair
    log_pair = debye_huckel_log_pair

    class Params(ScreenedParams):
        """``kappa``: inverse screening length (1/a, eq. 5); ``tolerance``: cutoff error."""

    def pair_parameters(self) -> tuple[float]:
        return (self.params.kappa,)

    def tail_bound(self) -> TailBound:
        """|u| <= e^{-kappa (r-2)} / r; |u' r| = e^{..} (kappa + 1/r); the G0 term
        r^2 ((u'' - u'/r)/4 - u'/r) = e^{..} (kappa^2 r/4 + 7 kappa/4 + 7/(4 r))."""
        k = float(self.params.kappa)
        return TailBound(k, (1.0, 0.0, 0.0, 0.0), (1.0, k, 0.0, 0.0),
                         (1.75, 1.75 * k, 0.25 * k * k, 0.0))
