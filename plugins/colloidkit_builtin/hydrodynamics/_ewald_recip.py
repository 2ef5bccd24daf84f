"""Reciprocal-space part of the Ewald-summed far-field mobility (Beenakker's k-space sum).

Units: sphere radius a = 1, viscosity mu = 1; 11 generalised components per particle and the
symmetric-traceless basis ``basis`` (5, 3, 3) of ``_ewald_kernels``.  Wave vectors
k = 2 pi cell^-T m over the half space of m != 0 (each stands for +k and -k); k = 0 is excluded.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def recip_symbol(
    kv: np.ndarray,
    xi: float,
    basis: np.ndarray,
    se: np.ndarray,
    so: np.ndarray,
    w: np.ndarray,
    wk: np.ndarray,
) -> None:
    """Fourier symbol of the k-space part at wave vector kv: S(k) = se + i*so (11x11 each).

    se (even in k, real) and so (odd in k) are overwritten; w (5, 3), wk (5) are scratch.
    phi is Beenakker's (1 + x + 2x^2) exp(-x), x = k^2/(4 xi^2); q = phi/k^2.
    """
    k2 = kv[0] * kv[0] + kv[1] * kv[1] + kv[2] * kv[2]
    x = k2 / (4.0 * xi * xi)
    q = (1.0 + x + 2.0 * x * x) * math.exp(-x) / k2
    for bb in range(5):
        for i in range(3):
            w[bb, i] = basis[bb, i, 0] * kv[0] + basis[bb, i, 1] * kv[1] + basis[bb, i, 2] * kv[2]
        wk[bb] = (kv[0] * w[bb, 0] + kv[1] * w[bb, 1] + kv[2] * w[bb, 2]) / k2
    se[:, :] = 0.0
    so[:, :] = 0.0
    cuf = (1.0 - k2 / 3.0) * q
    cot = 0.25 * q * k2
    for i in range(3):
        for j in range(3):
            p = -kv[i] * kv[j] / k2
            if i == j:
                p += 1.0
            se[i, j] = cuf * p
            se[3 + i, 3 + j] = cot * p
    hq = 0.5 * q
    ced = (1.0 - k2 / 5.0) * q
    for bb in range(5):
        cx = kv[1] * w[bb, 2] - kv[2] * w[bb, 1]
        cy = kv[2] * w[bb, 0] - kv[0] * w[bb, 2]
        cz = kv[0] * w[bb, 1] - kv[1] * w[bb, 0]
        se[3, 6 + bb] = hq * cx
        se[4, 6 + bb] = hq * cy
        se[5, 6 + bb] = hq * cz
        se[6 + bb, 3] = hq * cx
        se[6 + bb, 4] = hq * cy
        se[6 + bb, 5] = hq * cz
        for aa in range(5):
            ww = w[aa, 0] * w[bb, 0] + w[aa, 1] * w[bb, 1] + w[aa, 2] * w[bb, 2]
            se[6 + aa, 6 + bb] = ced * (ww - wk[aa] * wk[bb] * k2)
    # UT = OF = (i/2) q [k]x
    so[0, 4] = -hq * kv[2]
    so[0, 5] = hq * kv[1]
    so[1, 3] = hq * kv[2]
    so[1, 5] = -hq * kv[0]
    so[2, 3] = -hq * kv[1]
    so[2, 4] = hq * kv[0]
    for i in range(3):
        for j in range(3):
            so[3 + i, j] = so[i, 3 + j]
    cud = -(1.0 - 4.0 * k2 / 15.0) * q
    for bb in range(5):
        for i in range(3):
            v = cud * (w[bb, i] - kv[i] * wk[bb])
            so[i, 6 + bb] = v
            so[6 + bb, i] = -v


@njit(cache=True)
def add_recip_term(
    kv: np.ndarray,
    pos: np.ndarray,
    fac: float,
    se: np.ndarray,
    so: np.ndarray,
    cs: np.ndarray,
    sn: np.ndarray,
    out: np.ndarray,
) -> None:
    """out upper blocks alpha < beta += fac [se cos(theta) - so sin(theta)] for the wave vector
    kv and its -kv, theta = kv.(x_alpha - x_beta); cs, sn (N) are scratch."""
    npart = pos.shape[0]
    for a in range(npart):
        ph = kv[0] * pos[a, 0] + kv[1] * pos[a, 1] + kv[2] * pos[a, 2]
        cs[a] = math.cos(ph)
        sn[a] = math.sin(ph)
    for a in range(npart):
        oa = 11 * a
        for bta in range(a + 1, npart):
            ob = 11 * bta
            c = fac * (cs[a] * cs[bta] + sn[a] * sn[bta])
            sm = -fac * (sn[a] * cs[bta] - cs[a] * sn[bta])
            for i in range(11):
                for j in range(11):
                    out[oa + i, ob + j] += c * se[i, j] + sm * so[i, j]


@njit(cache=True)
def add_recip_pairs(
    cell: np.ndarray,
    inv: np.ndarray,
    vol: float,
    pos: np.ndarray,
    xi: float,
    kc: float,
    basis: np.ndarray,
    out: np.ndarray,
) -> None:
    """out (11N x 11N) += reciprocal-space part of every distinct pair alpha < beta (upper
    blocks), all k != 0 with |k| <= kc; inv = cell^-1, vol = |det cell|."""
    npart = pos.shape[0]
    kc2 = kc * kc
    mhi = np.empty(3, np.int64)
    for i in range(3):
        cl = math.sqrt(cell[0, i] ** 2 + cell[1, i] ** 2 + cell[2, i] ** 2)
        mhi[i] = int(math.floor(kc * cl / (2.0 * math.pi)))
    se = np.empty((11, 11))
    so = np.empty((11, 11))
    kv = np.empty(3)
    w = np.empty((5, 3))
    wk = np.empty(5)
    twopi = 2.0 * math.pi
    fac = 2.0 / vol
    cs = np.empty(npart)
    sn = np.empty(npart)
    for m0 in range(0, mhi[0] + 1):
        for m1 in range(-mhi[1] if m0 > 0 else 0, mhi[1] + 1):
            for m2 in range(-mhi[2] if (m0 > 0 or m1 > 0) else 1, mhi[2] + 1):
                k2 = 0.0
                for i in range(3):
                    kv[i] = twopi * (inv[0, i] * m0 + inv[1, i] * m1 + inv[2, i] * m2)
                    k2 += kv[i] * kv[i]
                if k2 > kc2:
                    continue
                recip_symbol(kv, xi, basis, se, so, w, wk)
                add_recip_term(kv, pos, fac, se, so, cs, sn, out)
