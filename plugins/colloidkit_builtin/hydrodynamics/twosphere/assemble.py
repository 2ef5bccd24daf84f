"""Two-sphere FTS resistance matrix (22 x 22) from the Kim & Karrila scalar functions.

Units: viscosity 1, sphere radius a = 1.  Per particle the generalized velocity is
v = (U - U∞(x) [3], Ω - Ω∞ [3], -E∞ [5]) and the generalized force is f = (F [3], T [3], -S [5]),
with F, T exerted by the particle on the fluid and S the (Batchelor) stresslet, 5-vectors in the
orthonormal basis `colloidkit.geometry.tensors.BASIS`.
f = R v, ordered [sphere 1: U Ω E, sphere 2: U Ω E],
R symmetric positive definite; as s → ∞, R → diag(6π I3, 8π I3, (20/3)π I5) per sphere.

This is K&K's grand resistance matrix (their (F, T, S) = R (U∞-U, Ω∞-Ω, E∞) with hydrodynamic
F, T on the particle, multiplied through by -1).  With d = (x2 - x1)/r (same d for every block):

    A_ij = X^A d_i d_j + Y^A (δ_ij - d_i d_j)                    (F from U, ×6π)
    B_ij = Y^B ε_ijk d_k                                          (T from U, ×4π)
    C_ij = X^C d_i d_j + Y^C (δ_ij - d_i d_j)                    (T from Ω, ×8π)
    G_ijk = X^G (d_i d_j - δ_ij/3) d_k + Y^G (d_i δ_jk + d_j δ_ik - 2 d_i d_j d_k)
                                                                 (S_ij from U_k, ×4π)
    H_ijk = Y^H (ε_ikl d_l d_j + ε_jkl d_l d_i)                  (S_ij from Ω_k, ×8π)
    M_ijkl = X^M d0 + Y^M d1 + Z^M d2                             (S from E, ×(20/3)π; K&K 7.?)

and the reciprocal blocks B̃^{αβ} = (B^{βα})ᵀ, G̃^{αβ}_{ijk} = G^{βα}_{jki}, H̃ likewise (F from E,
etc.).  For equal spheres the (2,2) and (2,1) scalars equal the (1,1) and (1,2) ones for the
tensors even in d (A, C, H, M; H = ε d d is even) and are their negatives for the odd ones B, G
(K&K: Y^B_{3-α,3-β}(λ) = -Y^B_{αβ}(1/λ), Y^H_{3-α,3-β}(λ) = +Y^H_{αβ}(1/λ)).
"""

from __future__ import annotations

import numba
import numpy as np

from colloidkit.geometry.tensors import BASIS

__all__ = [
    "add_sphere_one_blocks",
    "pair_resistance_matrix",
    "pair_resistance_matrix_nb",
    "pair_scratch",
    "scalar_blocks",
    "sphere_one_blocks_nb",
]

_SCALE = (6.0 * np.pi, 4.0 * np.pi, 8.0 * np.pi, 4.0 * np.pi, 8.0 * np.pi, 20.0 * np.pi / 3.0)
_EPS = np.zeros((3, 3, 3))
_EPS[0, 1, 2] = _EPS[1, 2, 0] = _EPS[2, 0, 1] = 1.0
_EPS[0, 2, 1] = _EPS[2, 1, 0] = _EPS[1, 0, 2] = -1.0
_BASIS = np.ascontiguousarray(BASIS)  # frozen into the njit kernel as a constant


def scalar_blocks(d: np.ndarray, sc: np.ndarray) -> tuple[np.ndarray, ...]:
    """Dimensional blocks (A, B, C, G5, H5, M5) for one (α, β) pair of K&K scalars.

    sc = (XA, YA, YB, XC, YC, XG, YG, YH, XM, YM, ZM) for that pair; G5, H5 are 5x3 (stresslet
    5-vector from U or Ω), M5 is 5x5.
    """
    xa, ya, yb, xc, yc, xg, yg, yh, xm, ym, zm = sc
    dd = np.outer(d, d)
    eye = np.eye(3)
    a = _SCALE[0] * (xa * dd + ya * (eye - dd))
    b = _SCALE[1] * yb * np.einsum("ijk,k->ij", _EPS, d)
    c = _SCALE[2] * (xc * dd + yc * (eye - dd))
    g = xg * np.einsum("ij,k->ijk", dd - eye / 3.0, d) + yg * (
        np.einsum("i,jk->ijk", d, eye) + np.einsum("j,ik->ijk", d, eye)
        - 2.0 * np.einsum("i,j,k->ijk", d, d, d)
    )
    h = yh * (np.einsum("ikl,l,j->ijk", _EPS, d, d) + np.einsum("jkl,l,i->ijk", _EPS, d, d))
    dt = dd - eye / 3.0
    d0 = 1.5 * np.einsum("ij,kl->ijkl", dt, dt)
    dddd = np.einsum("i,j,k,l->ijkl", d, d, d, d)
    t1 = (
        np.einsum("i,jl,k->ijkl", d, eye, d) + np.einsum("j,il,k->ijkl", d, eye, d)
        + np.einsum("i,jk,l->ijkl", d, eye, d) + np.einsum("j,ik,l->ijkl", d, eye, d)
    )
    d1 = 0.5 * (t1 - 4.0 * dddd)
    d2 = 0.5 * (
        np.einsum("ik,jl->ijkl", eye, eye) + np.einsum("jk,il->ijkl", eye, eye)
        - np.einsum("ij,kl->ijkl", eye, eye) + np.einsum("ij,kl->ijkl", dd, eye)
        + np.einsum("ij,kl->ijkl", eye, dd) - t1 + dddd
    )
    m4 = xm * d0 + ym * d1 + zm * d2
    g5 = _SCALE[3] * np.einsum("aij,ijk->ak", _BASIS, g)
    h5 = _SCALE[4] * np.einsum("aij,ijk->ak", _BASIS, h)
    m5 = _SCALE[5] * np.einsum("aij,ijkl,bkl->ab", _BASIS, m4, _BASIS)
    return a, b, c, g5, h5, m5


def _block(p: tuple[np.ndarray, ...], q: tuple[np.ndarray, ...]) -> np.ndarray:
    """11x11 block R^{αβ} from the (α, β) blocks p and the (β, α) blocks q."""
    a, b, c, g5, h5, m5 = p
    _, bq, _, gq, hq, _ = q
    r = np.zeros((11, 11))
    r[0:3, 0:3] = a
    r[0:3, 3:6] = bq.T
    r[0:3, 6:11] = gq.T
    r[3:6, 0:3] = b
    r[3:6, 3:6] = c
    r[3:6, 6:11] = hq.T
    r[6:11, 0:3] = g5
    r[6:11, 3:6] = h5
    r[6:11, 6:11] = m5
    return r


_ODD = np.array([1.0, 1.0, -1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 1.0, 1.0, 1.0])
_IDX11 = [0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20]  # XA11 YA11 YB11 XC11 YC11 XG11 YG11 YH11 XM11..


def pair_resistance_matrix(rvec: np.ndarray, scalars: np.ndarray | None = None) -> np.ndarray:
    """22x22 resistance of two unit spheres, rvec = x2 - x1 (radii), scalars from the table.

    Reference (einsum) implementation; `pair_resistance_matrix_nb` is the fast twin.
    """
    rvec = np.asarray(rvec, dtype=float)
    r = float(np.linalg.norm(rvec))
    if scalars is None:
        from colloidkit_builtin.hydrodynamics.twosphere.table import resistance_scalars

        scalars = resistance_scalars(np.array([r]))[0]
    d = rvec / r
    s11 = scalars[_IDX11]
    s12 = scalars[[i + 1 for i in _IDX11]]
    b11 = scalar_blocks(d, s11)
    b12 = scalar_blocks(d, s12)
    b22 = scalar_blocks(d, s11 * _ODD)
    b21 = scalar_blocks(d, s12 * _ODD)
    out = np.zeros((22, 22))
    out[:11, :11] = _block(b11, b11)
    out[:11, 11:] = _block(b12, b21)
    out[11:, :11] = _block(b21, b12)
    out[11:, 11:] = _block(b22, b22)
    return out


@numba.njit(cache=True)
def _structures_into(d: np.ndarray, v: np.ndarray, w: np.ndarray, dxw: np.ndarray,
                     ww: np.ndarray) -> None:
    """Basis projections that every block is a combination of (B_a: orthonormal basis).

    v_a = B_a:dd, w_a = B_a·d.  Then (B_a contracted on the first two indices)
      (dd - δ/3) d_k -> v_a d_k;  d_i δ_jk + d_j δ_ik - 2 d_i d_j d_k -> 2 w_ak - 2 v_a d_k;
      ε_ikl d_l d_j + ε_jkl d_l d_i -> 2 (d × w_a)_k;
      B_a:d0:B_b = 1.5 v_a v_b, B_a:d1:B_b = 2 (w_a·w_b - v_a v_b),
      B_a:d2:B_b = δ_ab - 2 w_a·w_b + v_a v_b / 2.
    Writes v (5,), w (5, 3), dxw (5, 3) and ww (5, 5).
    """
    for a in range(5):
        va = 0.0
        for i in range(3):
            wi = 0.0
            for j in range(3):
                wi += _BASIS[a, i, j] * d[j]
            w[a, i] = wi
            va += wi * d[i]
        v[a] = va
    for a in range(5):
        dxw[a, 0] = d[1] * w[a, 2] - d[2] * w[a, 1]
        dxw[a, 1] = d[2] * w[a, 0] - d[0] * w[a, 2]
        dxw[a, 2] = d[0] * w[a, 1] - d[1] * w[a, 0]
    for a in range(5):
        for b in range(5):
            ww[a, b] = w[a, 0] * w[b, 0] + w[a, 1] * w[b, 1] + w[a, 2] * w[b, 2]


@numba.njit(cache=True)
def _add_block(
    out: np.ndarray,
    r0: int,
    c0: int,
    d: np.ndarray,
    sc: np.ndarray,
    sq: np.ndarray,
    v: np.ndarray,
    w: np.ndarray,
    dxw: np.ndarray,
    ww: np.ndarray,
) -> None:
    """Add R^{αβ} (11x11) to out[r0:, c0:]; sc: 11 scalars of (α, β), sq: of (β, α)."""
    pi = np.pi
    xa, ya, yb, xc, yc = sc[0], sc[1], sc[2], sc[3], sc[4]
    xg, yg, yh, xm, ym, zm = sc[5], sc[6], sc[7], sc[8], sc[9], sc[10]
    ybq, xgq, ygq, yhq = sq[2], sq[5], sq[6], sq[7]
    for i in range(3):
        for j in range(3):
            dd = d[i] * d[j]
            delta = 1.0 if i == j else 0.0
            out[r0 + i, c0 + j] += 6.0 * pi * (xa * dd + ya * (delta - dd))
            out[r0 + 3 + i, c0 + 3 + j] += 8.0 * pi * (xc * dd + yc * (delta - dd))
    for i in range(3):
        for j in range(3):
            # ε_ijk d_k
            if i == j:
                epsd = 0.0
            else:
                k = 3 - i - j
                epsd = d[k] if (j - i) % 3 == 1 else -d[k]
            out[r0 + 3 + i, c0 + j] += 4.0 * pi * yb * epsd  # T_i from U_j
            out[r0 + j, c0 + 3 + i] += 4.0 * pi * ybq * epsd  # F_j from Ω_i: (B^βα)ᵀ
    for a in range(5):
        for k in range(3):
            tx = v[a] * d[k]
            ty = 2.0 * (w[a, k] - v[a] * d[k])
            th = 2.0 * dxw[a, k]
            out[r0 + 6 + a, c0 + k] += 4.0 * pi * (xg * tx + yg * ty)
            out[r0 + k, c0 + 6 + a] += 4.0 * pi * (xgq * tx + ygq * ty)
            out[r0 + 6 + a, c0 + 3 + k] += 8.0 * pi * yh * th
            out[r0 + 3 + k, c0 + 6 + a] += 8.0 * pi * yhq * th
    for a in range(5):
        for b in range(5):
            vv = v[a] * v[b]
            m0 = 1.5 * vv
            m1 = 2.0 * (ww[a, b] - vv)
            m2 = (1.0 if a == b else 0.0) - 2.0 * ww[a, b] + 0.5 * vv
            out[r0 + 6 + a, c0 + 6 + b] += 20.0 * pi / 3.0 * (xm * m0 + ym * m1 + zm * m2)


@numba.njit(cache=True)
def _split_scalars_into(scalars22: np.ndarray, split: np.ndarray) -> None:
    """The 11 scalars of each block pair (1,1), (1,2), (2,1), (2,2) (rows of split, (4, 11))
    from the 22 in K&K order (equal spheres: the (2,2) and (2,1) ones differ from (1,1), (1,2)
    only in the sign of the scalars odd in d)."""
    for k in range(11):
        sign = -1.0 if (k == 2 or k == 5 or k == 6) else 1.0  # Y^B, X^G, Y^G are odd in d
        split[0, k] = scalars22[2 * k]
        split[1, k] = scalars22[2 * k + 1]
        split[2, k] = sign * split[1, k]
        split[3, k] = sign * split[0, k]


@numba.njit(cache=True)
def pair_scratch() -> tuple[np.ndarray, ...]:
    """Work arrays of ``add_sphere_one_blocks`` (allocate once, reuse for every pair)."""
    return (np.empty(3), np.empty((4, 11)), np.empty((2, 11)), np.empty(5), np.empty((5, 3)),
            np.empty((5, 3)), np.empty((5, 5)))


@numba.njit(cache=True)
def _prepare(rvec: np.ndarray, scalars22: np.ndarray, scratch: tuple) -> None:
    d, split, _, v, w, dxw, ww = scratch
    r = np.sqrt(rvec[0] ** 2 + rvec[1] ** 2 + rvec[2] ** 2)
    for i in range(3):
        d[i] = rvec[i] / r
    _split_scalars_into(scalars22, split)
    _structures_into(d, v, w, dxw, ww)


@numba.njit(cache=True)
def pair_resistance_matrix_nb(rvec: np.ndarray, scalars22: np.ndarray) -> np.ndarray:
    """njit twin of `pair_resistance_matrix`: rvec = x2 - x1 (radii), scalars22 in K&K order."""
    scratch = pair_scratch()
    _prepare(rvec, scalars22, scratch)
    d, split, _, v, w, dxw, ww = scratch
    out = np.zeros((22, 22))
    _add_block(out, 0, 0, d, split[0], split[0], v, w, dxw, ww)
    _add_block(out, 0, 11, d, split[1], split[2], v, w, dxw, ww)
    _add_block(out, 11, 0, d, split[2], split[1], v, w, dxw, ww)
    _add_block(out, 11, 11, d, split[3], split[3], v, w, dxw, ww)
    return out


@numba.njit(cache=True)
def add_sphere_one_blocks(rvec: np.ndarray, scalars22: np.ndarray, self_image: bool,
                          first: np.ndarray, second: np.ndarray, scratch: tuple) -> None:
    """Add sphere 1's rows of `pair_resistance_matrix_nb` to first (R^11) and second (R^12),
    each 11x11, allocation-free (``scratch`` from ``pair_scratch``).

    With ``self_image`` sphere 2 is a periodic image of sphere 1, so both blocks act on the
    same velocities: adds R^11 + R^12 to first (second untouched) from one block fill (the
    blocks are linear in the scalars, and R^12's transposed entries use the (2, 1) scalars).
    """
    _prepare(rvec, scalars22, scratch)
    d, split, sums, v, w, dxw, ww = scratch
    if self_image:
        for k in range(11):
            sums[0, k] = split[0, k] + split[1, k]
            sums[1, k] = split[0, k] + split[2, k]
        _add_block(first, 0, 0, d, sums[0], sums[1], v, w, dxw, ww)
    else:
        _add_block(first, 0, 0, d, split[0], split[0], v, w, dxw, ww)
        _add_block(second, 0, 0, d, split[1], split[2], v, w, dxw, ww)


@numba.njit(cache=True)
def sphere_one_blocks_nb(rvec: np.ndarray, scalars22: np.ndarray, self_image: bool
                         ) -> tuple[np.ndarray, np.ndarray]:
    """Sphere 1's rows of `pair_resistance_matrix_nb`: (R^11, R^12), each 11x11; with
    ``self_image`` (R^11 + R^12, zeros) (``add_sphere_one_blocks``)."""
    first = np.zeros((11, 11))
    second = np.zeros((11, 11))
    add_sphere_one_blocks(rvec, scalars22, self_image, first, second, pair_scratch())
    return first, second
