"""Self block of the Ewald-summed far-field mobility: isolated sphere, Ewald self correction and
the lattice images of a particle itself.

Units: sphere radius a = 1, viscosity mu = 1; 11 generalised components per particle and the
symmetric-traceless basis ``basis`` (5, 3, 3) of ``_ewald_kernels``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._ewald_real import pair_scalars, radial_real

# unique components of a symmetric 3x3 tensor: (00, 01, 02, 11, 12, 22)
_I6 = (0, 0, 0, 1, 1, 2)
_J6 = (0, 1, 2, 1, 2, 2)


@njit(cache=True)
def sym_weights(basis: np.ndarray) -> np.ndarray:
    """(5, 6) map with s_a = d.B_a.d = sum_p bsym[a, p] u_p, u = unique components of d d^T."""
    bsym = np.empty((5, 6))
    for a in range(5):
        for p in range(6):
            i, j = _I6[p], _J6[p]
            bsym[a, p] = basis[a, i, j] * (1.0 if i == j else 2.0)
    return bsym


@njit(cache=True)
def accumulate_moments(
    u: np.ndarray,
    wts: np.ndarray,
    bsym: np.ndarray,
    mom: np.ndarray,
    ss: np.ndarray,
    sa: np.ndarray,
) -> None:
    """Add the even-block moments of one image: mom[c, p] += wts[c] * u_p (c = UF, OT, OD, ED),
    ss[a, b] += wts[4] * s_a s_b (a <= b), with u the 6 unique components of v v^T.
    sa (5) is scratch."""
    for c in range(4):
        wc = wts[c]
        for p in range(6):
            mom[c, p] += wc * u[p]
    for a in range(5):
        acc = 0.0
        for p in range(6):
            acc += bsym[a, p] * u[p]
        sa[a] = acc
    w4 = wts[4]
    for a in range(5):
        ta = w4 * sa[a]
        for b in range(a, 5):
            ss[a, b] += ta * sa[b]


@njit(cache=True)
def assemble_even(
    sc: np.ndarray, mom: np.ndarray, ss: np.ndarray, basis: np.ndarray, out: np.ndarray
) -> None:
    """out (11x11) += even blocks from the moments:
    UF = sc0 I + M_UF, OT = sc1 I + M_OT, OD_ib = eps_ijk B_b[k,l] M_OD[j,l] (ET = OD^T),
    ED_ab = sc2 delta_ab + B_a[i,j] B_b[i,l] M_ED[j,l] + ss_ab."""
    m = np.empty((4, 3, 3))
    for c in range(4):
        for p in range(6):
            i, j = _I6[p], _J6[p]
            m[c, i, j] = mom[c, p]
            m[c, j, i] = mom[c, p]
    for i in range(3):
        for j in range(3):
            out[i, j] += m[0, i, j]
            out[3 + i, 3 + j] += m[1, i, j]
        out[i, i] += sc[0]
        out[3 + i, 3 + i] += sc[1]
    # OD: X_b = B_b M_OD (X[k, j] = B_b[k,l] M[l, j]); OD_ib = eps_ijk X[k, j]
    for b in range(5):
        x = np.zeros((3, 3))
        for k in range(3):
            for j in range(3):
                for q in range(3):
                    x[k, j] += basis[b, k, q] * m[2, q, j]
        o0 = x[2, 1] - x[1, 2]
        o1 = x[0, 2] - x[2, 0]
        o2 = x[1, 0] - x[0, 1]
        out[3, 6 + b] += o0
        out[4, 6 + b] += o1
        out[5, 6 + b] += o2
        out[6 + b, 3] += o0
        out[6 + b, 4] += o1
        out[6 + b, 5] += o2
    # ED
    y = np.zeros((5, 3, 3))  # y_b = B_b M_ED
    for b in range(5):
        for i in range(3):
            for j in range(3):
                for q in range(3):
                    y[b, i, j] += basis[b, i, q] * m[3, q, j]
    for a in range(5):
        for b in range(a, 5):
            acc = ss[a, b]
            for i in range(3):
                for j in range(3):
                    acc += basis[a, i, j] * y[b, i, j]
            out[6 + a, 6 + b] += acc
            if b != a:
                out[6 + b, 6 + a] += acc
        out[6 + a, 6 + a] += sc[2]


@njit(cache=True)
def self_diag(xi: float) -> np.ndarray:
    """Isolated-sphere mobility + Ewald self correction (11 diagonal entries), a = mu = 1.

    Correction = -(smooth kernel at r = 0) = -int d^3k/(2 pi)^3 S(k):
    U-F -(xi - 20 xi^3/9)/pi^1.5 (Beenakker 1986), Omega-T -(5/3) xi^3/pi^1.5,
    E-S -(2 xi^3 - 126 xi^5/25)/pi^1.5; odd couplings vanish by isotropy.
    """
    p = math.pi**1.5
    x3 = xi * xi * xi
    out = np.empty(11)
    for i in range(3):
        out[i] = 1.0 / (6.0 * math.pi) - (xi - 20.0 * x3 / 9.0) / p
        out[3 + i] = 1.0 / (8.0 * math.pi) - (5.0 / 3.0) * x3 / p
    for i in range(5):
        out[6 + i] = 0.15 / math.pi - (2.0 * x3 - 126.0 * x3 * xi * xi / 25.0) / p
    return out


@njit(cache=True)
def self_real_moments(
    cell: np.ndarray,
    inv: np.ndarray,
    xi: float,
    rc: float,
    bsym: np.ndarray,
    mom: np.ndarray,
    ss: np.ndarray,
    sc: np.ndarray,
) -> None:
    """Add the real-space images n != 0 with |cell n| <= rc (each with its -n) to the moments
    mom (4, 6), ss (5, 5) and the isotropic parts sc (3) of ``assemble_even``."""
    u = np.empty(6)
    wts = np.empty(5)
    sa = np.empty(5)
    f = np.zeros(7)
    s = np.empty(11)
    rv = np.empty(3)
    rc2 = rc * rc
    hi = np.empty(3, np.int64)
    for i in range(3):
        rl = math.sqrt(inv[i, 0] ** 2 + inv[i, 1] ** 2 + inv[i, 2] ** 2)
        hi[i] = int(math.floor(rc * rl))
    for n0 in range(0, hi[0] + 1):
        for n1 in range(-hi[1] if n0 > 0 else 0, hi[1] + 1):
            for n2 in range(-hi[2] if (n0 > 0 or n1 > 0) else 1, hi[2] + 1):
                r2 = 0.0
                for i in range(3):
                    rv[i] = cell[i, 0] * n0 + cell[i, 1] * n1 + cell[i, 2] * n2
                    r2 += rv[i] * rv[i]
                if r2 > rc2:
                    continue
                r = math.sqrt(r2)
                radial_real(r, xi, f)
                pair_scalars(r, f, s)
                ir2 = 2.0 / r2  # factor 2: the -n image
                for p in range(6):
                    u[p] = rv[_I6[p]] * rv[_J6[p]]
                wts[0] = s[1] * ir2
                wts[1] = s[4] * ir2
                wts[2] = s[7] * ir2
                wts[3] = s[9] * ir2
                wts[4] = s[10] * ir2 / r2
                accumulate_moments(u, wts, bsym, mom, ss, sa)
                sc[0] += 2.0 * s[0]
                sc[1] += 2.0 * s[3]
                sc[2] += 2.0 * s[8]


@njit(cache=True)
def self_recip_moments(
    cell: np.ndarray,
    inv: np.ndarray,
    vol: float,
    xi: float,
    kc: float,
    bsym: np.ndarray,
    mom: np.ndarray,
    ss: np.ndarray,
    sc: np.ndarray,
) -> None:
    """Add the wave vectors k != 0 with |k| <= kc (each with its -k) to the moments mom (4, 6),
    ss (5, 5) and the isotropic parts sc (3) of ``assemble_even``; vol = |det cell|."""
    u = np.empty(6)
    wts = np.empty(5)
    sa = np.empty(5)
    kv = np.empty(3)
    kc2 = kc * kc
    twopi = 2.0 * math.pi
    fac = 2.0 / vol
    hi = np.empty(3, np.int64)
    for i in range(3):
        cl = math.sqrt(cell[0, i] ** 2 + cell[1, i] ** 2 + cell[2, i] ** 2)
        hi[i] = int(math.floor(kc * cl / twopi))
    i4x2 = 1.0 / (4.0 * xi * xi)
    for m0 in range(0, hi[0] + 1):
        for m1 in range(-hi[1] if m0 > 0 else 0, hi[1] + 1):
            for m2 in range(-hi[2] if (m0 > 0 or m1 > 0) else 1, hi[2] + 1):
                k2 = 0.0
                for i in range(3):
                    kv[i] = twopi * (inv[0, i] * m0 + inv[1, i] * m1 + inv[2, i] * m2)
                    k2 += kv[i] * kv[i]
                if k2 > kc2:
                    continue
                x = k2 * i4x2
                q = fac * (1.0 + x + 2.0 * x * x) * math.exp(-x) / k2
                cuf = (1.0 - k2 / 3.0) * q
                cot = 0.25 * q * k2
                ced = (1.0 - 0.2 * k2) * q
                for p in range(6):
                    u[p] = kv[_I6[p]] * kv[_J6[p]]
                ik2 = 1.0 / k2
                wts[0] = -cuf * ik2
                wts[1] = -cot * ik2
                wts[2] = 0.5 * q
                wts[3] = ced
                wts[4] = -ced * ik2
                accumulate_moments(u, wts, bsym, mom, ss, sa)
                sc[0] += cuf
                sc[1] += cot


@njit(cache=True)
def self_block(
    cell: np.ndarray,
    inv: np.ndarray,
    vol: float,
    xi: float,
    rc: float,
    kc: float,
    basis: np.ndarray,
    bsym: np.ndarray,
) -> np.ndarray:
    """Self block (11x11) of every particle: isolated sphere + Ewald self correction + sum over
    the lattice images n != 0 (real space) + all k != 0 (reciprocal), k = 0 excluded.

    Images come in +n/-n pairs (and +k/-k), so only the even blocks survive; each is accumulated
    as a few moments of d d^T (real) or k k^T (reciprocal) over a half space.
    """
    mom = np.zeros((4, 6))
    ss = np.zeros((5, 5))
    sc = np.zeros(3)
    self_real_moments(cell, inv, xi, rc, bsym, mom, ss, sc)
    self_recip_moments(cell, inv, vol, xi, kc, bsym, mom, ss, sc)
    out = np.zeros((11, 11))
    assemble_even(sc, mom, ss, basis, out)
    dg = self_diag(xi)
    for i in range(11):
        out[i, i] += dg[i]
    return out
