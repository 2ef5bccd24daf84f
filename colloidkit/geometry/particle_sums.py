"""Pair sums of N particles in a periodic cell: energy, per-particle forces and n<xF>.

N particles at Cartesian positions r_i (units a, contact at distance 2) in the triclinic cell X
(columns = cell vectors), with copies at r_j + X n for every n in Z^3. With d = r_j + X n - r_i
and the pair function pair(r) = (u, u', u'') of ``lattice_sums`` (units 3 eps psi^2 / a^2 per
volume fraction), over every ordered pair and image (j, n) != (i, 0) with |d| < r_cut:

    V      = (4 pi / 3) / vol  sum_i sum_(j,n) u(|d|)                   (eq. 3, no factor 1/2)
    F_i    = -d(vol V)/d r_i = 2 (4 pi / 3) sum_(j,n) u'(|d|) d / |d|   (force on i, 3 eps psi^2)
    n<xF>  = (4 pi / 3) / vol  sum_i sum_(j,n) (-u'(r)/r) d d^T          (eq. 6, 3x3)

vol = |det X|. One particle at the origin gives exactly ``lattice_sum``'s V and n<xF> (the same
terms: every lattice point 0 < |X n| < r_cut). Like there, n<xF> is the derivative at fixed
volume, -dV/dE for traceless E; for any E, n<xF> : E = -(1/vol) d(vol V)/d eps under the affine
map (I + eps E) of the cell and the positions together.

Enumeration. Positions are reduced into the cell first (fractional coordinates f in [0, 1)).
Each unordered pair i <= j is visited once, for the fractional offset g = f_j - f_i: |d| < r_cut
needs |g_k + n_k| <= r_cut |row k of X^-1| (for any basis), which bounds n_1 and n_2, and along
n_3 only the images inside the sphere are visited (as in ``lattice_sum``, whose bound
|n_k| <= r_cut |row k of X^-1| this is, shifted by the offset). The pair (j, i, -n) has the
opposite d: it doubles V and n<xF> and gives the opposite force. A particle's own images add no
force (their sum vanishes by inversion), so they are left out of F.

Cutoff (``converged_particle_sum``). The tail bound of ``lattice_sums`` holds for every shifted
lattice {g + X n} alike: it needs only disjoint balls of radius rho <= p (half the shortest
vector of X) about the points beyond r_cut, which any translate of the lattice of X has. So the
dropped part of each of the N^2 ordered-pair sums is below the N = 1 tail of the cell X at the
same r_cut, with no allowance for the in-cell offset. The N = 1 targets bound from below the
particle sums as well, N times over: the self-image terms 0 < |X n| <= 1.5 l alone give
N phi_X sum u and N phi_X sum (-u') r (positive terms of a repulsion). Hence the cutoff is
``cutoff_radius`` of the cell X at tolerance ``tolerance / N``: N^2 tails below
(tolerance / N) N-fold targets, i.e. the relative truncation error of V and of |n<xF>|_F stays
below ``tolerance``, as for N = 1 (for N = 1 the radius is the same). For a supercell this is
conservative (its self images lie farther than the nearest neighbours): r_cut exceeds the
primitive cell's by about the growth of the shortest cell vector plus ln(N) / kappa. Forces
have no sign-definite scale; |dropped part of F_i| <= (2 vol / r_cut) times particle i's share
of the dropped part of tr n<xF> (its terms with that i), whose bound is 1/N of the trace's.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from colloidkit.geometry.lattice_kernels import cell_volume
from colloidkit.geometry.lattice_sums import MAX_LATTICE_POINTS, SPHERE_VOLUME, cutoff_radius


@numba.njit(cache=True)
def _fractional(inv: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Fractional coordinates X^-1 r of each row of ``positions``, reduced into [0, 1)."""
    n = positions.shape[0]
    f = np.empty((n, 3))
    for i in range(n):
        for k in range(3):
            c = inv[k, 0] * positions[i, 0] + inv[k, 1] * positions[i, 1] \
                + inv[k, 2] * positions[i, 2]
            f[i, k] = c - math.floor(c)
    return f


@numba.njit(cache=True)
def _images(pair, x: np.ndarray, g: np.ndarray, reach: np.ndarray, r_cut: float,
            self_pair: bool, acc: np.ndarray) -> None:
    """Add to ``acc`` the images d = X (g + n), 0 < |d| < r_cut, of one fractional offset g:
    acc[0] += u, acc[1:7] += (-u'/r) (d1 d1, d2 d2, d3 d3, d1 d2, d1 d3, d2 d3),
    acc[7:10] += u' d / r. ``reach`` = r_cut |rows of X^-1|. d = 0 (n = 0) is skipped for a
    particle's own images; for two particles it means they coincide: FloatingPointError."""
    rc2 = r_cut * r_cut
    x3 = x[:, 2]
    c33 = x3[0] * x3[0] + x3[1] * x3[1] + x3[2] * x3[2]
    for n0 in range(int(math.ceil(-g[0] - reach[0])), int(math.floor(-g[0] + reach[0])) + 1):
        for n1 in range(int(math.ceil(-g[1] - reach[1])),
                        int(math.floor(-g[1] + reach[1])) + 1):
            s0, s1 = g[0] + n0, g[1] + n1
            a0 = s0 * x[0, 0] + s1 * x[0, 1] + g[2] * x3[0]
            a1 = s0 * x[1, 0] + s1 * x[1, 1] + g[2] * x3[1]
            a2 = s0 * x[2, 0] + s1 * x[2, 1] + g[2] * x3[2]
            b = a0 * x3[0] + a1 * x3[1] + a2 * x3[2]
            disc = b * b - c33 * (a0 * a0 + a1 * a1 + a2 * a2 - rc2)
            if disc <= 0.0:
                continue
            half = math.sqrt(disc) / c33
            lo = int(math.ceil(-b / c33 - half))
            hi = int(math.floor(-b / c33 + half))
            for n2 in range(lo, hi + 1):
                d0 = a0 + n2 * x3[0]
                d1 = a1 + n2 * x3[1]
                d2 = a2 + n2 * x3[2]
                r2 = d0 * d0 + d1 * d1 + d2 * d2
                if r2 >= rc2:
                    continue
                if r2 == 0.0:
                    if self_pair:
                        continue
                    raise FloatingPointError("particle sums: two particles coincide")
                r = math.sqrt(r2)
                u, du, _ = pair(r)
                f = -du / r
                acc[0] += u
                acc[1] += f * d0 * d0
                acc[2] += f * d1 * d1
                acc[3] += f * d2 * d2
                acc[4] += f * d0 * d1
                acc[5] += f * d0 * d2
                acc[6] += f * d1 * d2
                acc[7] -= f * d0
                acc[8] -= f * d1
                acc[9] -= f * d2


@numba.njit(cache=True)
def particle_sum(pair, x: np.ndarray, positions: np.ndarray, r_cut: float
                 ) -> tuple[float, np.ndarray, np.ndarray]:
    """(V, F (N, 3), n<xF> (3x3)) of the pair function ``pair`` (a spec: pair(r) = (u, u', u''))
    for N particles at ``positions`` (N, 3) in the cell X, over images with |d| < r_cut
    (module docstring). FloatingPointError for more than ~1e8 images inside the cutoff."""
    n = positions.shape[0]
    inv = np.linalg.inv(x)
    vol = cell_volume(x)
    reach = np.empty(3)
    for k in range(3):
        reach[k] = r_cut * math.sqrt(inv[k, 0] ** 2 + inv[k, 1] ** 2 + inv[k, 2] ** 2)
    pairs = 0.5 * n * (n + 1)
    columns = (2.0 * reach[0] + 2.0) * (2.0 * reach[1] + 2.0)
    if not pairs * (columns + SPHERE_VOLUME * r_cut ** 3 / vol) <= MAX_LATTICE_POINTS:
        raise FloatingPointError("particle sums: more than 1e8 images or columns inside the "
                                 "cutoff (a degenerate cell, or a potential too long-ranged)")
    f = _fractional(inv, positions)
    total = np.zeros(7)
    forces = np.zeros((n, 3))
    acc = np.empty(10)
    for i in range(n):
        for j in range(i, n):
            acc[:] = 0.0
            _images(pair, x, f[j] - f[i], reach, r_cut, i == j, acc)
            if i == j:
                total += acc[:7]
            else:
                total += 2.0 * acc[:7]
                forces[i] += acc[7:]
                forces[j] -= acc[7:]
    w = SPHERE_VOLUME / vol
    stress = np.empty((3, 3))
    stress[0, 0], stress[1, 1], stress[2, 2] = w * total[1], w * total[2], w * total[3]
    stress[0, 1] = stress[1, 0] = w * total[4]
    stress[0, 2] = stress[2, 0] = w * total[5]
    stress[1, 2] = stress[2, 1] = w * total[6]
    return w * total[0], 2.0 * SPHERE_VOLUME * forces, stress


@numba.njit(cache=True)
def converged_particle_sum(x: np.ndarray, positions: np.ndarray, pair, log_pair, kappa: float,
                           log_tol: float, coef: np.ndarray, r_min: float
                           ) -> tuple[float, np.ndarray, np.ndarray, float]:
    """``particle_sum`` at the cell's ``cutoff_radius`` for tolerance / N (module docstring):
    (V, F, n<xF>, r_cut); the arguments after ``positions`` are ``PairPotential.sum_arguments``."""
    n = positions.shape[0]
    r_cut = cutoff_radius(x, False, pair, log_pair, kappa, log_tol - math.log(n), coef, r_min)
    v, forces, stress = particle_sum(pair, x, positions, r_cut)
    return v, forces, stress, r_cut
