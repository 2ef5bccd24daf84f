"""Numba kernels of the Ewald-summed far-field grand mobility (see ``ewald.py``, docs/ewald.md).

Units: sphere radius a = 1, viscosity mu = 1.  Generalised velocity per particle
(U, Omega, -E) and generalised force (F, T, D = -S) on the fluid, 11 components each, with
symmetric-traceless tensors as 5-vectors in the orthonormal basis
``colloidkit.geometry.tensors.BASIS`` (passed in as the array ``basis``, shape (5, 3, 3)).

Every coupling of the far-field model is a constant-coefficient differential operator L applied
to the scalar B(r) = r/(8 pi) (Oseen tensor G = (I lap - grad grad) B).  Beenakker's splitting
B = B_r + B_k with B_r = r erfc(xi r)/(8 pi) gives the real-space part; in Fourier space
B_k -> -phi(k)/k^4, phi = (1 + x + 2x^2) exp(-x), x = k^2/(4 xi^2).

For a radial function f(r), ``f[n] = ((1/r) d/dr)^n f`` (n = 1..6) is all the real-space part needs;
``pair_scalars`` turns those into the eleven scalar functions of the pair kernel

    UF = a1 I + a2 dd          UT = OF = b [d]x       OT = c1 I + c2 dd
    UD_ib = g1 d_i s_b + g2 (w_b)_i  (EF = -UD^T)      OD_ib = h (d x w_b)_i  (ET = OD^T)
    ED_ab = m1 delta_ab + m2 w_a.w_b + m3 s_a s_b

with d the unit separation (x_alpha - x_beta)/r, w_b = B_b d, s_b = d.B_b.d.
All functions are pure: arrays in, arrays out (or accumulated into an ``out`` argument).  This
module assembles the grand mobility from the kernels beside it: ``_ewald_real`` (pair kernel and
real-space image sums), ``_ewald_recip`` (Fourier symbol and reciprocal-space sums) and
``_ewald_self`` (self block).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._ewald_real import add_real_pairs, pair_kernel_free
from ._ewald_recip import add_recip_pairs
from ._ewald_self import self_block, self_diag, sym_weights

__all__ = ["ewald_mobility", "pair_kernel_free", "self_diag", "sym_weights"]


@njit(cache=True)
def ewald_mobility(
    cell: np.ndarray,
    pos: np.ndarray,
    xi: float,
    s_r: float,
    s_k: float,
    basis: np.ndarray,
    bsym: np.ndarray,
) -> np.ndarray:
    """Periodic far-field grand mobility (11N x 11N), Ewald summed, k = 0 excluded.

    cell: columns are lattice vectors; pos: (N, 3) Cartesian; xi > 0 is the splitting, xi < 0
    selects |xi| * sqrt(pi)/V^(1/3); cutoffs r_cut = s_r/xi, k_cut = 2 xi s_k; basis (5, 3, 3)
    and bsym = sym_weights(basis) are cell-independent constants precomputed by the caller.
    """
    npart = pos.shape[0]
    nn = 11 * npart
    inv = np.linalg.inv(cell)
    vol = abs(np.linalg.det(cell))
    if xi < 0.0:
        xi = -xi * math.sqrt(math.pi) / vol ** (1.0 / 3.0)
    rc = s_r / xi
    kc = 2.0 * xi * s_k
    blk0 = self_block(cell, inv, vol, xi, rc, kc, basis, bsym)
    out = np.zeros((nn, nn))
    for a in range(npart):
        o = 11 * a
        for i in range(11):
            for j in range(11):
                out[o + i, o + j] = blk0[i, j]
    if npart == 1:
        return out
    add_real_pairs(cell, inv, pos, xi, rc, basis, out)
    add_recip_pairs(cell, inv, vol, pos, xi, kc, basis, out)
    # ---- lower triangle by symmetry
    for a in range(npart):
        for bta in range(a + 1, npart):
            oa = 11 * a
            ob = 11 * bta
            for i in range(11):
                for j in range(11):
                    out[ob + j, oa + i] = out[oa + i, ob + j]
    return out
