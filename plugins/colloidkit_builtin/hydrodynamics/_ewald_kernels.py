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
All functions are pure: arrays in, arrays out (or accumulated into an ``out`` argument).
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
    kc2 = kc * kc
    twopi = 2.0 * math.pi
    fac = 2.0 / vol
    kv = np.empty(3)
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
    out = np.zeros((11, 11))
    assemble_even(sc, mom, ss, basis, out)
    dg = self_diag(xi)
    for i in range(11):
        out[i, i] += dg[i]
    return out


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
    rowlen = np.empty(3)
    collen = np.empty(3)
    for i in range(3):
        rowlen[i] = math.sqrt(inv[i, 0] ** 2 + inv[i, 1] ** 2 + inv[i, 2] ** 2)
        collen[i] = math.sqrt(cell[0, i] ** 2 + cell[1, i] ** 2 + cell[2, i] ** 2)
    rc2 = rc * rc
    kc2 = kc * kc
    f = np.zeros(7)
    s = np.empty(11)
    d = np.empty(3)
    rv = np.empty(3)
    w = np.empty((5, 3))
    sv = np.empty(5)
    blk = np.zeros((11, 11))
    delta = np.empty(3)
    frac = np.empty(3)
    # ---- real space, distinct pairs alpha < beta: all images
    for a in range(npart):
        for bta in range(a + 1, npart):
            for i in range(3):
                delta[i] = pos[a, i] - pos[bta, i]
            for i in range(3):
                frac[i] = inv[i, 0] * delta[0] + inv[i, 1] * delta[1] + inv[i, 2] * delta[2]
                frac[i] -= math.floor(frac[i] + 0.5)
            for i in range(3):
                delta[i] = cell[i, 0] * frac[0] + cell[i, 1] * frac[1] + cell[i, 2] * frac[2]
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
            oa = 11 * a
            ob = 11 * bta
            for i in range(11):
                for j in range(11):
                    out[oa + i, ob + j] += blk[i, j]
    # ---- reciprocal space, distinct pairs: half space of m != 0, k = 2 pi inv^T m
    mhi = np.empty(3, np.int64)
    for i in range(3):
        mhi[i] = int(math.floor(kc * collen[i] / (2.0 * math.pi)))
    se = np.empty((11, 11))
    so = np.empty((11, 11))
    kv = np.empty(3)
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
                for a in range(npart):
                    ph = kv[0] * pos[a, 0] + kv[1] * pos[a, 1] + kv[2] * pos[a, 2]
                    cs[a] = math.cos(ph)
                    sn[a] = math.sin(ph)
                for a in range(npart):
                    oa = 11 * a
                    for bta in range(a + 1, npart):
                        ob = 11 * bta
                        # theta = k.(x_a - x_b): (2/V) [se cos(theta) - so sin(theta)]
                        c = fac * (cs[a] * cs[bta] + sn[a] * sn[bta])
                        sm = -fac * (sn[a] * cs[bta] - cs[a] * sn[bta])
                        for i in range(11):
                            for j in range(11):
                                out[oa + i, ob + j] += c * se[i, j] + sm * so[i, j]
    # ---- lower triangle by symmetry
    for a in range(npart):
        for bta in range(a + 1, npart):
            oa = 11 * a
            ob = 11 * bta
            for i in range(11):
                for j in range(11):
                    out[ob + j, oa + i] = out[oa + i, ob + j]
    return out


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
