"""Real-space part of the Ewald-summed far-field mobility: the pair kernel and its image sums.

Units: sphere radius a = 1, viscosity mu = 1; 11 generalised components per particle and the
symmetric-traceless basis ``basis`` (5, 3, 3) of ``_ewald_kernels``.  For a radial function
f(r), ``f[n] = ((1/r) d/dr)^n f`` (n = 1..6); ``pair_scalars`` turns those into the eleven
scalar functions of the pair kernel, which ``add_real_block`` assembles into its 11x11 block.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

INV8PI = 1.0 / (8.0 * math.pi)
TWO_OVER_SQRTPI = 2.0 / math.sqrt(math.pi)


@njit(cache=True)
def radial_real(r: float, xi: float, f: np.ndarray) -> None:
    """f[n] = ((1/r) d/dr)^n [r erfc(xi r)/(8 pi)] for n = 1..6 (f has length >= 7)."""
    u = 1.0 / (r * r)
    z = xi * xi
    c = math.erfc(xi * r) * INV8PI
    e = TWO_OVER_SQRTPI * xi * math.exp(-z * r * r) * INV8PI
    a1 = 1.0 / r
    a2 = -a1 * u
    a3 = -3.0 * a2 * u
    a4 = -5.0 * a3 * u
    a5 = -7.0 * a4 * u
    a6 = -9.0 * a5 * u
    q1 = -1.0
    q2 = 2.0 * z - u
    q3 = (-4.0 * z + 2.0 * u) * z + 3.0 * u * u
    q4 = ((8.0 * z - 4.0 * u) * z - 10.0 * u * u) * z - 15.0 * u * u * u
    q5 = (((-16.0 * z + 8.0 * u) * z + 28.0 * u * u) * z + 70.0 * u * u * u) * z + 105.0 * u**4
    q6 = (
        (((32.0 * z - 16.0 * u) * z - 72.0 * u * u) * z - 252.0 * u**3) * z - 630.0 * u**4
    ) * z - 945.0 * u**5
    f[1] = a1 * c + q1 * e
    f[2] = a2 * c + q2 * e
    f[3] = a3 * c + q3 * e
    f[4] = a4 * c + q4 * e
    f[5] = a5 * c + q5 * e
    f[6] = a6 * c + q6 * e


@njit(cache=True)
def radial_free(r: float, f: np.ndarray) -> None:
    """f[n] = ((1/r) d/dr)^n [r/(8 pi)] for n = 1..6: the unsplit (isolated-pair) kernel."""
    u = 1.0 / (r * r)
    f[1] = INV8PI / r
    f[2] = -f[1] * u
    f[3] = -3.0 * f[2] * u
    f[4] = -5.0 * f[3] * u
    f[5] = -7.0 * f[4] * u
    f[6] = -9.0 * f[5] * u


@njit(cache=True)
def pair_scalars(r: float, f: np.ndarray, s: np.ndarray) -> None:
    """Scalar functions (a1, a2, b, c1, c2, g1, g2, h, m1, m2, m3) from the radial derivatives f.

    Derived symbolically (sympy) from the reduced far-field operators (docs/ewald.md):
    UF = (1 + lap/3) G, UT = curl G/2, OT = curl curl G/4, UD = -(1 + 4 lap/15) grad G,
    OD = -curl grad G/2, ED = -(1 + lap/5) sym grad grad G.
    """
    r2 = r * r
    r4 = r2 * r2
    f2, f3, f4, f5, f6 = f[2], f[3], f[4], f[5], f[6]
    s[0] = 2.0 * f[1] + f2 * r2 + 10.0 * f2 / 3.0 + 3.0 * f3 * r2 + f4 * r4 / 3.0
    s[1] = -f2 * r2 - 7.0 * f3 * r2 / 3.0 - f4 * r4 / 3.0
    s[2] = r * (2.5 * f2 + 0.5 * f3 * r2)
    s[3] = -2.5 * f2 - 2.25 * f3 * r2 - 0.25 * f4 * r4
    s[4] = 1.75 * f3 * r2 + 0.25 * f4 * r4
    s[5] = r * (f3 * r2 + 2.4 * f4 * r2 + 4.0 * f5 * r4 / 15.0)
    s[6] = r * (-3.0 * f2 - f3 * r2 - 5.6 * f3 - 3.2 * f4 * r2 - 4.0 * f5 * r4 / 15.0)
    s[7] = -3.5 * f3 * r2 - 0.5 * f4 * r4
    s[8] = -3.0 * f2 - f3 * r2 - 4.2 * f3 - 2.4 * f4 * r2 - 0.2 * f5 * r4
    s[9] = -3.0 * f3 * r2 - f4 * r4 - 5.4 * f4 * r2 - 2.8 * f5 * r4 - 0.2 * f6 * r4 * r2
    s[10] = f4 * r4 + 2.2 * f5 * r4 + 0.2 * f6 * r4 * r2


@njit(cache=True)
def add_real_block(
    d: np.ndarray,
    s: np.ndarray,
    wgt: float,
    basis: np.ndarray,
    out: np.ndarray,
    w: np.ndarray,
    sv: np.ndarray,
) -> None:
    """out (11x11) += wgt * full pair kernel for unit separation d and scalars s.

    w (5, 3) and sv (5) are scratch arrays (w_b = B_b d, s_b = d.B_b.d).
    """
    for bb in range(5):
        for i in range(3):
            w[bb, i] = basis[bb, i, 0] * d[0] + basis[bb, i, 1] * d[1] + basis[bb, i, 2] * d[2]
        sv[bb] = d[0] * w[bb, 0] + d[1] * w[bb, 1] + d[2] * w[bb, 2]
    a1, a2, c1, c2 = s[0] * wgt, s[1] * wgt, s[3] * wgt, s[4] * wgt
    h = s[7] * wgt
    m1, m2, m3 = s[8] * wgt, s[9] * wgt, s[10] * wgt
    for i in range(3):
        for j in range(3):
            dd = d[i] * d[j]
            out[i, j] += a2 * dd
            out[3 + i, 3 + j] += c2 * dd
        out[i, i] += a1
        out[3 + i, 3 + i] += c1
    for bb in range(5):
        cx = d[1] * w[bb, 2] - d[2] * w[bb, 1]
        cy = d[2] * w[bb, 0] - d[0] * w[bb, 2]
        cz = d[0] * w[bb, 1] - d[1] * w[bb, 0]
        out[3, 6 + bb] += h * cx
        out[4, 6 + bb] += h * cy
        out[5, 6 + bb] += h * cz
        out[6 + bb, 3] += h * cx
        out[6 + bb, 4] += h * cy
        out[6 + bb, 5] += h * cz
        for aa in range(5):
            ww = w[aa, 0] * w[bb, 0] + w[aa, 1] * w[bb, 1] + w[aa, 2] * w[bb, 2]
            out[6 + aa, 6 + bb] += m2 * ww + m3 * sv[aa] * sv[bb]
        out[6 + bb, 6 + bb] += m1
    b = s[2] * wgt
    g1, g2 = s[5] * wgt, s[6] * wgt
    # UT = OF = b [d]x  with [d]x T = d x T
    out[0, 4] -= b * d[2]
    out[0, 5] += b * d[1]
    out[1, 3] += b * d[2]
    out[1, 5] -= b * d[0]
    out[2, 3] -= b * d[1]
    out[2, 4] += b * d[0]
    out[3, 1] -= b * d[2]
    out[3, 2] += b * d[1]
    out[4, 0] += b * d[2]
    out[4, 2] -= b * d[0]
    out[5, 0] -= b * d[1]
    out[5, 1] += b * d[0]
    for bb in range(5):
        for i in range(3):
            v = g1 * d[i] * sv[bb] + g2 * w[bb, i]
            out[i, 6 + bb] += v
            out[6 + bb, i] -= v


@njit(cache=True)
def pair_kernel_free(rv: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """Unsplit far-field pair kernel M_ab(rv), rv = x_a - x_b (11x11, no self terms)."""
    out = np.zeros((11, 11))
    f = np.zeros(7)
    s = np.empty(11)
    r = math.sqrt(rv[0] ** 2 + rv[1] ** 2 + rv[2] ** 2)
    d = rv / r
    radial_free(r, f)
    pair_scalars(r, f, s)
    add_real_block(d, s, 1.0, basis, out, np.empty((5, 3)), np.empty(5))
    return out


@njit(cache=True)
def real_image_sum(
    cell: np.ndarray,
    delta: np.ndarray,
    frac: np.ndarray,
    rowlen: np.ndarray,
    rc: float,
    xi: float,
    basis: np.ndarray,
    blk: np.ndarray,
) -> None:
    """blk (11x11) = real-space pair kernel summed over the images delta + cell n with r <= rc.

    delta is a minimum-image separation and frac its fractional coordinates; rowlen holds the
    row norms of cell^-1, which bound the image indices n_i.
    """
    rc2 = rc * rc
    f = np.zeros(7)
    s = np.empty(11)
    d = np.empty(3)
    rv = np.empty(3)
    w = np.empty((5, 3))
    sv = np.empty(5)
    lo0 = int(math.ceil(-frac[0] - rc * rowlen[0]))
    hi0 = int(math.floor(-frac[0] + rc * rowlen[0]))
    lo1 = int(math.ceil(-frac[1] - rc * rowlen[1]))
    hi1 = int(math.floor(-frac[1] + rc * rowlen[1]))
    lo2 = int(math.ceil(-frac[2] - rc * rowlen[2]))
    hi2 = int(math.floor(-frac[2] + rc * rowlen[2]))
    blk[:, :] = 0.0
    for n0 in range(lo0, hi0 + 1):
        for n1 in range(lo1, hi1 + 1):
            for n2 in range(lo2, hi2 + 1):
                r2 = 0.0
                for i in range(3):
                    rv[i] = delta[i] + cell[i, 0] * n0 + cell[i, 1] * n1 + cell[i, 2] * n2
                    r2 += rv[i] * rv[i]
                if r2 > rc2:
                    continue
                r = math.sqrt(r2)
                for i in range(3):
                    d[i] = rv[i] / r
                radial_real(r, xi, f)
                pair_scalars(r, f, s)
                add_real_block(d, s, 1.0, basis, blk, w, sv)


@njit(cache=True)
def add_real_pairs(
    cell: np.ndarray,
    inv: np.ndarray,
    pos: np.ndarray,
    xi: float,
    rc: float,
    basis: np.ndarray,
    out: np.ndarray,
) -> None:
    """out (11N x 11N) += real-space part of every distinct pair alpha < beta (upper blocks),
    all images of the separation x_alpha - x_beta within rc; inv = cell^-1."""
    npart = pos.shape[0]
    rowlen = np.empty(3)
    for i in range(3):
        rowlen[i] = math.sqrt(inv[i, 0] ** 2 + inv[i, 1] ** 2 + inv[i, 2] ** 2)
    blk = np.zeros((11, 11))
    delta = np.empty(3)
    frac = np.empty(3)
    for a in range(npart):
        for bta in range(a + 1, npart):
            for i in range(3):
                delta[i] = pos[a, i] - pos[bta, i]
            for i in range(3):
                frac[i] = inv[i, 0] * delta[0] + inv[i, 1] * delta[1] + inv[i, 2] * delta[2]
                frac[i] -= math.floor(frac[i] + 0.5)
            for i in range(3):
                delta[i] = cell[i, 0] * frac[0] + cell[i, 1] * frac[1] + cell[i, 2] * frac[2]
            real_image_sum(cell, delta, frac, rowlen, rc, xi, basis, blk)
            oa = 11 * a
            ob = 11 * bta
            for i in range(11):
                for j in range(11):
                    out[oa + i, ob + j] += blk[i, j]
