"""Compiled pair energy of the DLVO potential (screened Coulomb + van der Waals).

Units are colloidkit's (docs/conventions_reference.md): length a (contact at r = 2), energy
density and stress 3 eps psi^2 / a^2, kappa in 1/a. The pair energy is measured in
4 pi eps psi^2 a = (3 eps psi^2 / a^2) (4 pi a^3 / 3), so that

    u(r) = e^{-kappa (r - 2)} / r  -  (A / 6) b(r),
    b(r) = 2 / (r^2 - 4) + 2 / r^2 + ln((r^2 - 4) / r^2)      (Hamaker, equal spheres, s = r/a)

with A the Hamaker constant in that same unit. colloidkit's lattice-sum driver
(``colloidkit.geometry.lattice_sums``) lifts ``dlvo_pair`` to V, n<xF> and G0 and cuts the sums
where the screened tail meets the tolerance. The van der Waals part decays only as r^-6, so it
is multiplied by a C^3 switch S(r) (1 below ``r_sw``, 0 above 2 ``r_sw``) and the rest,
u_vdW (1 - S), is added as its continuum integral phi n 4 pi int r^2 u_vdW (1 - S) dr
(``continuum_constant``). That integral is the k = 0 term of the Poisson sum of a smooth
function; the k != 0 terms, dropped, fall off with the smoothness of the switch over its width
r_sw. The continuum term is isotropic: it adds V_c to V and V_c I to n<xF> (the pair virial of a
uniform density) and nothing to G0 (shear keeps the density).
"""

from __future__ import annotations

import math

import numba
import numpy as np

#: Terms of the large-r series b = sum_{k>=3} (1/2 - 1/k) t^k, t = 4/r^2, used for r > 4.
_SERIES_TERMS = 32


@numba.njit(cache=True)
def hamaker_bracket(r: float) -> tuple[float, float, float]:
    """b(r) of the module docstring and its first two r-derivatives (r > 2).

    For r > 4 the closed form loses digits to cancellation (b ~ 32 / (3 r^6)), so the
    convergent series in t = 4 / r^2 <= 1/4 is summed instead.
    """
    r2 = r * r
    if r > 4.0:
        t = 4.0 / r2
        tk = t * t * t
        b = db = d2b = 0.0
        for k in range(3, 3 + _SERIES_TERMS):
            c = (0.5 - 1.0 / k) * tk
            b += c
            db += k * c
            d2b += k * (2 * k + 1) * c
            tk *= t
        return b, -2.0 * db / r, 2.0 * d2b / r2
    p = r2 - 4.0
    b = 2.0 / p + 2.0 / r2 + math.log(p / r2)
    db = -4.0 * r / (p * p) - 4.0 / (r2 * r) + 8.0 / (r * p)
    d2b = -20.0 / (p * p) + 16.0 * r2 / (p * p * p) + 12.0 / (r2 * r2) - 8.0 / (r2 * p)
    return b, db, d2b


@numba.njit(cache=True)
def switch(r: float, r_sw: float) -> tuple[float, float, float]:
    """C^3 switch S = 1 - x^4 (35 - 84 x + 70 x^2 - 20 x^3), x = (r - r_sw) / r_sw, and S', S''."""
    x = (r - r_sw) / r_sw
    if x <= 0.0:
        return 1.0, 0.0, 0.0
    if x >= 1.0:
        return 0.0, 0.0, 0.0
    s = 1.0 - x**4 * (35.0 - 84.0 * x + 70.0 * x * x - 20.0 * x**3)
    ds = -140.0 * x**3 * (1.0 - x) ** 3 / r_sw
    d2s = -420.0 * x * x * (1.0 - x) ** 2 * (1.0 - 2.0 * x) / (r_sw * r_sw)
    return s, ds, d2s


@numba.njit(cache=True)
def dlvo_pair(r: float, p: np.ndarray) -> tuple[float, float, float]:
    """u, u', u'' of the DLVO pair energy, p = (kappa, hamaker, r_sw): the screened term plus,
    for r < 2 r_sw, the switched van der Waals term -(A/6) b(r) S(r)."""
    kappa, hamaker, r_sw = p[0], p[1], p[2]
    inv = 1.0 / r
    u = math.exp(-kappa * (r - 2.0)) * inv
    du = -u * (kappa + inv)
    d2u = u * (kappa * kappa + 2.0 * kappa * inv + 2.0 * inv * inv)
    if hamaker != 0.0 and r < 2.0 * r_sw:
        c = -hamaker / 6.0
        hb, dhb, d2hb = hamaker_bracket(r)
        sw, dsw, d2sw = switch(r, r_sw)
        u += c * hb * sw
        du += c * (dhb * sw + hb * dsw)
        d2u += c * (d2hb * sw + 2.0 * dhb * dsw + hb * d2sw)
    return u, du, d2u


@numba.njit(cache=True)
def screened_log_pair(r: float, p: np.ndarray) -> tuple[float, float]:
    """log u and log(-u' r) of the screened term alone: the sums the tolerance refers to."""
    kappa = p[0]
    x = kappa * (r - 2.0)
    return -x - math.log(r), -x + math.log(kappa + 1.0 / r)


def continuum_constant(r_sw: float, nodes: int = 96) -> float:
    """C = 4 pi int_{r_sw}^inf r^2 b(r) (1 - S(r)) dr (per unit Hamaker, before the -1/6).

    Gauss-Legendre over the switch [r_sw, 2 r_sw] plus the term-by-term integral of the series
    of b beyond 2 r_sw: int_R^inf r^2 t^k dr = 4^k R^{3-2k} / (2k - 3).
    """
    z, wts = np.polynomial.legendre.leggauss(nodes)
    r = r_sw * (1.5 + 0.5 * z)
    inner = sum(wt * ri * ri * hamaker_bracket(ri)[0] * (1.0 - switch(ri, r_sw)[0])
                for ri, wt in zip(r, wts, strict=True))
    big_r = 2.0 * r_sw
    tail = sum((0.5 - 1.0 / k) * 4.0**k * big_r ** (3 - 2 * k) / (2 * k - 3)
               for k in range(3, 3 + _SERIES_TERMS))
    return 4.0 * math.pi * (0.5 * r_sw * inner + tail)
