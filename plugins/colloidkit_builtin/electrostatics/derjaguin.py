"""Derjaguin (constant surface potential, equal spheres) repulsion in place of eq. 4.

The pair energy 2 pi eps a psi^2 ln(1 + e^{-kappa xi}) (gap xi = r - 2) becomes, in the units of
CONVENTIONS.md (length a, energy density 3 eps psi^2 / a^2), u(r) = (1/2) ln(1 + e^{-kappa xi}),
lifted to V (eq. 3), n<xF> (eq. 6) and G0 (eq. 18) by the same lattice-sum driver as
Debye-Hueckel. It matches e^{-kappa xi} / r only where both r -> 2 and kappa xi >> 1: the ratio
of the two pair energies is (r/2) ln(1 + e^{-kappa xi}) e^{kappa xi} -> r/2 as
kappa xi -> infinity.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from colloidkit.geometry.lattice_sums import PairPotential, TailBound
from colloidkit_builtin.electrostatics.debye_huckel import ScreenedParams


@numba.njit(cache=True)
def derjaguin_pair(r: float, p: np.ndarray) -> tuple[float, float, float]:
    """u, u', u'' of u = (1/2) ln(1 + e^{-kappa (r-2)}), p = (kappa,)."""
    kappa = p[0]
    e = math.exp(-kappa * (r - 2.0))
    q = e / (1.0 + e)
    return 0.5 * math.log1p(e), -0.5 * kappa * q, 0.5 * kappa * kappa * q * (1.0 - q)


@numba.njit(cache=True)
def derjaguin_log_pair(r: float, p: np.ndarray) -> tuple[float, float]:
    """log u and log(-u' r), without underflow for large kappa (r - 2)."""
    kappa = p[0]
    x = kappa * (r - 2.0)
    ex = math.exp(-x)
    log_u = math.log(0.5) - x if x > 40.0 else math.log(0.5 * math.log1p(ex))
    return log_u, math.log(0.5 * kappa * r) - x - math.log1p(ex)


class Derjaguin(PairPotential):
    """Derjaguin-approximation lattice energy, stress n<xF> and shear modulus G0."""

    name = "derjaguin"
    pair = derjaguin_pair
    log_pair = derjaguin_log_pair

    class Params(ScreenedParams):
        """``kappa``: inverse screening length (1/a, eq. 5); ``tolerance``: cutoff error."""

    def pair_parameters(self) -> tuple[float]:
        return (self.params.kappa,)

    def tail_bound(self) -> TailBound:
        """u <= e^{-kappa (r-2)} / 2; |u' r| <= kappa r e^{..} / 2; the G0 term
        <= e^{..} (5 kappa r / 8 + kappa^2 r^2 / 8)."""
        k = float(self.params.kappa)
        return TailBound(k, (0.0, 0.5, 0.0, 0.0), (0.0, 0.0, 0.5 * k, 0.0),
                         (0.0, 0.0, 0.625 * k, k * k / 8))
