"""numba kernels of the Stokesian-dynamics assembly: the pairwise lubrication correction, the
torque-free reduction to R_TE, and both fused with the Ewald mobility into one call per R_TE.

For N particles in a periodic cell (columns of ``cell``, radius 1), every ordered pair
(alpha, beta, image n) with centre distance 2 < r < s_cut contributes the two-body correction
dR = R2B(r) - R2B_inf(r) (eq. 10) from alpha's side: its 11x11 self block to (alpha, alpha) and
its coupling block to (alpha, beta). dR is assembled from the difference of the exact two-sphere
scalars and the same scalars of the far-field two-body model, both interpolated from tables.

``far_field_kernel`` and ``stokesian_kernel`` are the models' compiled kernels
(``colloidkit.core.compiled``): R_TE of a lattice X with the X-independent arguments bound.
"""

from __future__ import annotations

import numba
import numpy as np

from colloidkit.core.compiled import kernel
from colloidkit_builtin.hydrodynamics._ewald_kernels import ewald_mobility
from colloidkit_builtin.hydrodynamics.stokesian import OverlapError
from colloidkit_builtin.hydrodynamics.twosphere.assemble import (
    add_sphere_one_blocks,
    pair_scratch,
)
from colloidkit_builtin.hydrodynamics.twosphere.table import interpolate_scalars_into


@numba.njit(cache=True)
def far_field_scalars_into(s: float, out: np.ndarray, s0: float, inv_h: float,
                           coef: np.ndarray) -> None:
    """Cubic-spline value of the 22 far-field two-body scalars at s (coef (n-1, 4, 22))."""
    u = (s - s0) * inv_h
    i = int(u)
    if i >= coef.shape[0]:
        i = coef.shape[0] - 1
    d = (u - i) / inv_h
    for j in range(22):
        out[j] = ((coef[i, 0, j] * d + coef[i, 1, j]) * d + coef[i, 2, j]) * d + coef[i, 3, j]


#: Inversion parity of the 11 generalised components (U odd; Omega, E even).
_PARITY = np.array([-1.0, -1.0, -1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])


@numba.njit(cache=True)
def lubrication_correction(cell, positions, s_cut, x0, inv_dx, coef, lub, contact, afar, s_max,
                           ff_s0, ff_inv_h, ff_coef):
    """Sum of R2B - R2B_inf over pairs within s_cut (11N x 11N) and the closest distance.

    Returns (dR, r_min), r_min the closest centre distance of those pairs (inf if none);
    r_min <= 2 means two spheres overlap (dR is then meaningless).
    A particle's own images n and -n add P C P and C (P the inversion parity of the
    components), so only the images with n lexicographically positive are visited for them.
    """
    n = positions.shape[0]
    out = np.zeros((11 * n, 11 * n))
    inv = np.linalg.inv(cell)
    reach = np.empty(3)
    for i in range(3):
        reach[i] = s_cut * np.sqrt(inv[i, 0] ** 2 + inv[i, 1] ** 2 + inv[i, 2] ** 2)
    x3 = cell[:, 2]
    c33 = x3[0] * x3[0] + x3[1] * x3[1] + x3[2] * x3[2]
    centre = np.empty(3)
    base = np.empty(3)
    exact = np.empty(22)
    far = np.empty(22)
    rvec = np.empty(3)
    r_min = np.inf
    scratch = pair_scratch()
    for a in range(n):
        own = np.zeros((11, 11))
        diagonal = out[11 * a:11 * a + 11, 11 * a:11 * a + 11]
        for b in range(n):
            coupling = out[11 * a:11 * a + 11, 11 * b:11 * b + 11]
            # image n of b is within s_cut of a only if |n - centre|_i <= reach_i, and along
            # n3 only inside the sphere (a quadratic in n3)
            for i in range(3):
                centre[i] = 0.0
                for c in range(3):
                    centre[i] += inv[i, c] * (positions[a, c] - positions[b, c])
            for i in range(int(np.ceil(centre[0] - reach[0])),
                           int(np.floor(centre[0] + reach[0])) + 1):
                if a == b and i < 0:
                    continue
                for j in range(int(np.ceil(centre[1] - reach[1])),
                               int(np.floor(centre[1] + reach[1])) + 1):
                    if a == b and i == 0 and j < 0:
                        continue
                    for c in range(3):
                        base[c] = (positions[b, c] - positions[a, c] + cell[c, 0] * i
                                   + cell[c, 1] * j)
                    bb = base[0] * x3[0] + base[1] * x3[1] + base[2] * x3[2]
                    disc = bb * bb - c33 * (base[0] ** 2 + base[1] ** 2 + base[2] ** 2
                                            - s_cut * s_cut)
                    if disc < 0.0:
                        continue
                    half = np.sqrt(disc) / c33
                    k_lo = int(np.ceil(-bb / c33 - half))
                    if a == b and i == 0 and j == 0:
                        k_lo = max(k_lo, 1)
                    for k in range(k_lo, int(np.floor(-bb / c33 + half)) + 1):
                        for c in range(3):
                            rvec[c] = base[c] + cell[c, 2] * k
                        r = np.sqrt(rvec[0] ** 2 + rvec[1] ** 2 + rvec[2] ** 2)
                        if r < r_min:
                            r_min = r
                        if r >= s_cut:
                            continue
                        if r <= 2.0:
                            return out, r_min
                        interpolate_scalars_into(r, exact, x0, inv_dx, coef, lub, contact, afar,
                                                 s_max)
                        far_field_scalars_into(r, far, ff_s0, ff_inv_h, ff_coef)
                        for m in range(22):
                            exact[m] -= far[m]
                        if a == b:
                            add_sphere_one_blocks(rvec, exact, True, own, own, scratch)
                        else:
                            add_sphere_one_blocks(rvec, exact, False, diagonal, coupling,
                                                  scratch)
        for p in range(11):
            for q in range(11):
                out[11 * a + p, 11 * a + q] += own[p, q] * (1.0 + _PARITY[p] * _PARITY[q])
    return out, r_min


@numba.njit(cache=True)
def stress_resistance(grand, volume):
    """R_TE (5x5) = 2 I + (1/V) sum_ab Schur_ab, the Schur complement of the grand resistance
    (11N x 11N) over the translational and rotational velocities (force- and torque-free)."""
    n = grand.shape[0] // 11
    nu = 6 * n
    ne = 5 * n
    u_idx = np.empty(nu, dtype=np.int64)
    e_idx = np.empty(ne, dtype=np.int64)
    for a in range(n):
        for k in range(6):
            u_idx[6 * a + k] = 11 * a + k
        for k in range(5):
            e_idx[5 * a + k] = 11 * a + 6 + k
    r_uu = np.empty((nu, nu))
    r_ue = np.empty((nu, ne))
    for i in range(nu):
        for j in range(nu):
            r_uu[i, j] = grand[u_idx[i], u_idx[j]]
        for j in range(ne):
            r_ue[i, j] = grand[u_idx[i], e_idx[j]]
    x = np.linalg.solve(r_uu, r_ue)
    out = np.zeros((5, 5))
    for i in range(ne):
        for j in range(ne):
            acc = grand[e_idx[i], e_idx[j]]
            for m in range(nu):
                acc -= r_ue[m, i] * x[m, j]
            out[i % 5, j % 5] += acc
    for i in range(5):
        for j in range(i + 1, 5):
            sym = 0.5 * (out[i, j] + out[j, i])
            out[i, j] = sym
            out[j, i] = sym
    for i in range(5):
        for j in range(5):
            out[i, j] /= volume
        out[i, i] += 2.0
    return out


@numba.njit(cache=True)
def far_field_resistance_te(cell, positions, xi, s_r, s_k, basis, bsym):
    """R_TE (5x5) of R = M^-1, the Ewald far-field model, in one compiled call."""
    grand = np.linalg.inv(ewald_mobility(cell, positions, xi, s_r, s_k, basis, bsym))
    return stress_resistance(grand, abs(np.linalg.det(cell)))


@numba.njit(cache=True)
def stokesian_resistance_te(cell, positions, xi, s_r, s_k, basis, bsym, s_cut, x0, inv_dx,
                            coef, lub, contact, afar, s_max, ff_s0, ff_inv_h, ff_coef):
    """(R_TE, r_min) of R = M^-1 + sum (R2B - R2B_inf) in one compiled call; R_TE is NaN when
    two spheres overlap (r_min <= 2)."""
    grand = np.linalg.inv(ewald_mobility(cell, positions, xi, s_r, s_k, basis, bsym))
    correction, r_min = lubrication_correction(cell, positions, s_cut, x0, inv_dx, coef, lub,
                                               contact, afar, s_max, ff_s0, ff_inv_h, ff_coef)
    if r_min <= 2.0:
        return np.full((5, 5), np.nan), r_min
    return stress_resistance(grand + correction, abs(np.linalg.det(cell))), r_min


@kernel
def far_field_kernel(x: np.ndarray, args: tuple) -> np.ndarray:
    """R_TE of ``far_field_resistance_te`` for lattice X; ``args`` = (positions, *Ewald
    arguments)."""
    return far_field_resistance_te(x, *args)


@kernel
def stokesian_kernel(x: np.ndarray, args: tuple) -> np.ndarray:
    """R_TE of ``stokesian_resistance_te`` for lattice X, OverlapError on contact; ``args`` =
    (positions, *Ewald arguments, *lubrication arguments)."""
    r5, r_min = stokesian_resistance_te(x, *args)
    if r_min <= 2.0:
        raise OverlapError("spheres overlap: centre distance <= 2")
    return r5
