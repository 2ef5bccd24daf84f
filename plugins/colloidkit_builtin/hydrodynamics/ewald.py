"""Periodic far-field grand mobility (FTS level), Ewald summed, for a triclinic cell.

Conventions (docs/ewald.md, reference/CONVENTIONS.md "Hydrodynamics"): radius a = 1, viscosity 1.
Per particle the generalised velocity is v = (U - U_inf [3], Omega - Omega_inf [3], -E_inf [5]) and
the generalised force f = (F [3], T [3], -S [5]), with F, T exerted by the particle on the fluid and
S the Batchelor stresslet; 5-vectors are symmetric-traceless tensors in
``colloidkit.geometry.tensors.BASIS``.
Vectors of length 11N are particle-major.  ``v = M f``; the isolated sphere has
M = diag(1/(6 pi) I3, 1/(8 pi) I3, 3/(20 pi) I5).

The pair model is the leading multipole ("far-field", Durlofsky, Brady & Bossis 1987) mobility:
force, torque and stresslet singularities with their finite-size (Faxen) corrections,
Rotne-Prager for the U-F block.  The lattice sum uses Beenakker's (1986) splitting for all
couplings (Brady, Phillips, Lester & Bossis 1988), with the k = 0 Fourier term omitted: the net
force per cell is balanced by a mean pressure gradient and E_inf is the average rate of strain.

Public API: :class:`EwaldParameters`, :func:`ewald_parameters`, :func:`grand_mobility`,
:func:`grand_mobility_numpy`, :func:`pair_mobility`, :func:`single_sphere_mobility`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.special import erfc

from colloidkit.geometry.tensors import BASIS

from . import _ewald_kernels as _k

__all__ = [
    "DEFAULT_TOL",
    "EwaldParameters",
    "ewald_parameters",
    "ewald_self_correction",
    "grand_mobility",
    "grand_mobility_numpy",
    "pair_mobility",
    "single_sphere_mobility",
]

DEFAULT_TOL = 1e-8
#: isolated-sphere mobility diagonal (U-F, Omega-T, E-S), a = mu = 1
SINGLE_DIAG = np.array(
    [1.0 / (6.0 * math.pi)] * 3 + [1.0 / (8.0 * math.pi)] * 3 + [0.15 / math.pi] * 5
)
_BASIS = np.ascontiguousarray(BASIS, dtype=np.float64)
_BSYM = _k.sym_weights(_BASIS)
#: balance real/reciprocal work: xi = XI_FACTOR * sqrt(pi) / V^(1/3) for one particle per cell;
#: with several, the real-space pair kernel dominates and XI_FACTOR_MANY moves work to k-space
#: (fcc2 supercells at tol 1e-8, one core: Ewald time -38%, -36%, -32% at N = 4, 32, 108
#: against XI_FACTOR; the mobility moves by ~1e-10 relative, within tol)
XI_FACTOR = 1.0
XI_FACTOR_MANY = 1.2


def xi_factor(particles: int) -> float:
    """XI_FACTOR for one particle per cell, XI_FACTOR_MANY for several."""
    return XI_FACTOR if particles == 1 else XI_FACTOR_MANY


@dataclass(frozen=True)
class EwaldParameters:
    """Ewald splitting xi [1/a], real-space cutoff r_cut [a], reciprocal cutoff k_cut [1/a]."""

    xi: float
    r_cut: float
    k_cut: float
    tol: float


# Measured cutoff scales s(tol) (docs/ewald.md): the smallest s such that the worst relative error
# of any entry, over fcc/triclinic cells with N = 1..3 and xi from 0.6 to 1.7 times the default,
# stays below tol for all larger s; plus a 0.1 safety margin.  Columns: -log10(tol), s_r, s_k.
_S_TABLE = np.array(
    [
        [4.0, 4.5, 4.8],
        [6.0, 5.1, 5.3],
        [8.0, 5.4, 5.8],
        [10.0, 6.0, 6.2],
        [12.0, 6.4, 6.5],
    ]
)
_S_MARGIN = 0.1


@functools.lru_cache(maxsize=64)
def _cutoff_scales(tol: float) -> tuple[float, float]:
    """(s_r, s_k) for relative tolerance tol; linear in -log10(tol), extrapolated at the ends."""
    if not 0.0 < tol < 1.0:
        raise ValueError(f"tol must be in (0, 1), got {tol}")
    t = -math.log10(tol)
    out = []
    for col in (1, 2):
        x, y = _S_TABLE[:, 0], _S_TABLE[:, col]
        if t <= x[0]:
            v = y[0] + (t - x[0]) * (y[1] - y[0]) / (x[1] - x[0])
        elif t >= x[-1]:
            v = y[-1] + (t - x[-1]) * (y[-1] - y[-2]) / (x[-1] - x[-2])
        else:
            v = float(np.interp(t, x, y))
        out.append(max(v, 2.0) + _S_MARGIN)
    return out[0], out[1]


def ewald_parameters(
    cell: np.ndarray, tol: float = DEFAULT_TOL, xi: float | None = None, particles: int = 1
) -> EwaldParameters:
    """Splitting and cutoffs for a requested relative accuracy ``tol`` of the mobility entries.

    xi defaults to sqrt(pi)/V^(1/3) (balances the real and reciprocal image counts), times
    XI_FACTOR_MANY for several ``particles`` per cell; the real-space
    terms decay as (xi r)^p exp(-(xi r)^2) and the reciprocal ones as x^p exp(-x), x = k^2/4xi^2,
    so r_cut = s_r/xi and k_cut = 2 xi s_k with s(tol) from a measured table (docs/ewald.md).
    Any triclinic cell is accepted; images are bounded using the rows of cell^-1.
    """
    cell = np.asarray(cell, dtype=float)
    vol = abs(np.linalg.det(cell))
    if xi is None:
        xi = xi_factor(particles) * math.sqrt(math.pi) / vol ** (1.0 / 3.0)
    s_r, s_k = _cutoff_scales(tol)
    return EwaldParameters(
        xi=float(xi), r_cut=float(s_r / xi), k_cut=float(2.0 * xi * s_k), tol=float(tol)
    )


def ewald_self_correction(xi: float) -> np.ndarray:
    """Diagonal (11) of minus the smooth part of the kernel at r = 0, for splitting xi.

    -int d^3k/(2pi)^3 S(k): U-F -(xi - 20 xi^3/9)/pi^1.5 (Beenakker's 1 - 6 xi/sqrt(pi) +
    40 xi^3/(3 sqrt(pi)) in units of 1/(6 pi)), Omega-T -(5/3) xi^3/pi^1.5,
    E-S -(2 xi^3 - 126 xi^5/25)/pi^1.5; the odd couplings vanish by isotropy.
    """
    return _k.self_diag(float(xi)) - SINGLE_DIAG


def single_sphere_mobility() -> np.ndarray:
    """Isolated-sphere grand mobility (11x11): diag(1/6pi I3, 1/8pi I3, 3/20pi I5)."""
    return np.diag(SINGLE_DIAG)


def _prepare(cell, positions, tol, xi):
    cell = np.ascontiguousarray(cell, dtype=np.float64)
    pos = np.ascontiguousarray(np.atleast_2d(positions), dtype=np.float64)
    if cell.shape != (3, 3) or pos.shape[1] != 3:
        raise ValueError("cell must be 3x3 (columns = lattice vectors), positions (N, 3)")
    par = ewald_parameters(cell, tol, xi, len(pos))
    diag = SINGLE_DIAG + ewald_self_correction(par.xi)
    return cell, pos, par, diag


def kernel_arguments(cell: np.ndarray, positions: np.ndarray, tol: float = DEFAULT_TOL,
                     xi: float | None = None) -> tuple:
    """The arguments (cell, pos, xi, s_r, s_k, basis, bsym) of ``_ewald_kernels.ewald_mobility``
    for these inputs (checked and made contiguous)."""
    cell = np.ascontiguousarray(cell, dtype=np.float64)
    pos = np.ascontiguousarray(positions, dtype=np.float64)
    if pos.ndim == 1:
        pos = pos[None, :]
    if cell.shape != (3, 3) or pos.shape[1] != 3:
        raise ValueError("cell must be 3x3 (columns = lattice vectors), positions (N, 3)")
    s_r, s_k = _cutoff_scales(float(tol))
    xi_arg = -xi_factor(pos.shape[0]) if xi is None else float(xi)
    return cell, pos, xi_arg, s_r, s_k, _BASIS, _BSYM


def grand_mobility(
    cell: np.ndarray, positions: np.ndarray, tol: float = DEFAULT_TOL, xi: float | None = None
) -> np.ndarray:
    """Periodic far-field FTS grand mobility M (11N x 11N, symmetric positive definite).

    cell: 3x3, columns = lattice vectors [a]; positions: (N, 3) Cartesian [a]; tol: relative
    accuracy target; xi: optional explicit Ewald splitting (result independent of it).
    """
    return _k.ewald_mobility(*kernel_arguments(cell, positions, tol, xi))


def pair_mobility(rvec: np.ndarray) -> np.ndarray:
    """Far-field grand mobility of two isolated spheres (22x22), same model as the lattice sum.

    rvec = x_2 - x_1 [a].  Diagonal blocks are the isolated-sphere mobility (the model has no
    two-body self terms); the off-diagonal block M_12 is the unsplit pair kernel at x_1 - x_2.
    """
    rv = np.asarray(rvec, dtype=np.float64)
    m = np.zeros((22, 22))
    m[:11, :11] = m[11:, 11:] = np.diag(SINGLE_DIAG)
    m12 = _k.pair_kernel_free(np.ascontiguousarray(-rv), _BASIS)
    m[:11, 11:] = m12
    m[11:, :11] = m12.T
    return m


# ----------------------------------------------------------------------------------------------
# pure-numpy reference implementation (benchmark baseline; same formulas, vectorised)


def _np_radial_real(r: np.ndarray, xi: float) -> np.ndarray:
    """Array version of ``radial_real``: rows f[n](r), n = 0..6 (row 0 unused)."""
    u = 1.0 / (r * r)
    z = xi * xi
    c = erfc(xi * r) / (8 * math.pi)
    e = 2.0 / math.sqrt(math.pi) * xi * np.exp(-z * r * r) / (8 * math.pi)
    a = np.empty((7,) + r.shape)
    a[1] = 1.0 / r
    for n in range(2, 7):
        a[n] = -(2 * n - 3) * a[n - 1] * u
    q = np.empty_like(a)
    q[1] = -1.0
    q[2] = 2 * z - u
    q[3] = -4 * z**2 + 2 * z * u + 3 * u**2
    q[4] = 8 * z**3 - 4 * z**2 * u - 10 * z * u**2 - 15 * u**3
    q[5] = -16 * z**4 + 8 * z**3 * u + 28 * z**2 * u**2 + 70 * z * u**3 + 105 * u**4
    q[6] = (
        32 * z**5
        - 16 * z**4 * u
        - 72 * z**3 * u**2
        - 252 * z**2 * u**3
        - 630 * z * u**4
        - 945 * u**5
    )
    f = a * c + q * e
    f[0] = 0.0
    return f


def _np_scalars(r: np.ndarray, f: np.ndarray) -> np.ndarray:
    r2, r4 = r * r, r**4
    f1, f2, f3, f4, f5, f6 = f[1], f[2], f[3], f[4], f[5], f[6]
    return np.array(
        [
            2 * f1 + f2 * r2 + 10 * f2 / 3 + 3 * f3 * r2 + f4 * r4 / 3,
            -f2 * r2 - 7 * f3 * r2 / 3 - f4 * r4 / 3,
            r * (2.5 * f2 + 0.5 * f3 * r2),
            -2.5 * f2 - 2.25 * f3 * r2 - 0.25 * f4 * r4,
            1.75 * f3 * r2 + 0.25 * f4 * r4,
            r * (f3 * r2 + 2.4 * f4 * r2 + 4 * f5 * r4 / 15),
            r * (-3 * f2 - f3 * r2 - 5.6 * f3 - 3.2 * f4 * r2 - 4 * f5 * r4 / 15),
            -3.5 * f3 * r2 - 0.5 * f4 * r4,
            -3 * f2 - f3 * r2 - 4.2 * f3 - 2.4 * f4 * r2 - 0.2 * f5 * r4,
            -3 * f3 * r2 - f4 * r4 - 5.4 * f4 * r2 - 2.8 * f5 * r4 - 0.2 * f6 * r4 * r2,
            f4 * r4 + 2.2 * f5 * r4 + 0.2 * f6 * r4 * r2,
        ]
    )


def _cross_mat(v: np.ndarray) -> np.ndarray:
    """[v]x for a stack of vectors (..., 3) -> (..., 3, 3), [v]x T = v x T."""
    z = np.zeros(v.shape[:-1])
    return np.stack(
        [
            np.stack([z, -v[..., 2], v[..., 1]], -1),
            np.stack([v[..., 2], z, -v[..., 0]], -1),
            np.stack([-v[..., 1], v[..., 0], z], -1),
        ],
        -2,
    )


def _np_real_blocks(rv: np.ndarray, xi: float | None) -> np.ndarray:
    """Sum over separations rv (M, 3) of the real-space (or unsplit if xi is None) 11x11 kernel."""
    r = np.linalg.norm(rv, axis=1)
    d = rv / r[:, None]
    if xi is None:
        f = np.zeros((7, r.size))
        f[1] = 1.0 / (8 * math.pi * r)
        for n in range(2, 7):
            f[n] = -(2 * n - 3) * f[n - 1] / (r * r)
    else:
        f = _np_radial_real(r, xi)
    a1, a2, b, c1, c2, g1, g2, h, m1, m2, m3 = _np_scalars(r, f)
    w = np.einsum("bij,mj->mbi", _BASIS, d)
    sv = np.einsum("mbi,mi->mb", w, d)
    dd = d[:, :, None] * d[:, None, :]
    eye3 = np.eye(3)
    out = np.zeros((11, 11))
    out[:3, :3] = np.einsum("m,ij->ij", a1, eye3) + np.einsum("m,mij->ij", a2, dd)
    out[3:6, 3:6] = np.einsum("m,ij->ij", c1, eye3) + np.einsum("m,mij->ij", c2, dd)
    od = np.einsum("m,mbi->ib", h, np.cross(d[:, None, :], w))
    out[3:6, 6:] = od
    out[6:, 3:6] = od.T
    out[6:, 6:] = (
        np.sum(m1) * np.eye(5)
        + np.einsum("m,mai,mbi->ab", m2, w, w)
        + np.einsum("m,ma,mb->ab", m3, sv, sv)
    )
    ut = np.einsum("m,mij->ij", b, _cross_mat(d))
    out[:3, 3:6] = ut
    out[3:6, :3] = ut
    ud = np.einsum("m,mi,mb->ib", g1, d, sv) + np.einsum("m,mbi->ib", g2, w)
    out[:3, 6:] = ud
    out[6:, :3] = -ud.T
    return out


def _np_recip_symbols(kv: np.ndarray, xi: float) -> tuple[np.ndarray, np.ndarray]:
    """Even (real) and odd (imaginary) parts of the k-space symbol, stacks (M, 11, 11)."""
    k2 = np.einsum("mi,mi->m", kv, kv)
    x = k2 / (4 * xi * xi)
    q = (1 + x + 2 * x * x) * np.exp(-x) / k2
    p = np.eye(3)[None] - kv[:, :, None] * kv[:, None, :] / k2[:, None, None]
    w = np.einsum("bij,mj->mbi", _BASIS, kv)
    pw = np.einsum("mij,mbj->mbi", p, w)
    m = kv.shape[0]
    se = np.zeros((m, 11, 11))
    so = np.zeros((m, 11, 11))
    se[:, :3, :3] = ((1 - k2 / 3) * q)[:, None, None] * p
    se[:, 3:6, 3:6] = (0.25 * q * k2)[:, None, None] * p
    od = (0.5 * q)[:, None, None] * np.swapaxes(np.cross(kv[:, None, :], w), 1, 2)
    se[:, 3:6, 6:] = od
    se[:, 6:, 3:6] = np.swapaxes(od, 1, 2)
    se[:, 6:, 6:] = ((1 - k2 / 5) * q)[:, None, None] * np.einsum("mai,mbi->mab", w, pw)
    ut = (0.5 * q)[:, None, None] * _cross_mat(kv)
    so[:, :3, 3:6] = ut
    so[:, 3:6, :3] = ut
    ud = (-(1 - 4 * k2 / 15) * q)[:, None, None] * np.swapaxes(pw, 1, 2)
    so[:, :3, 6:] = ud
    so[:, 6:, :3] = -np.swapaxes(ud, 1, 2)
    return se, so


def _np_lattice(cell: np.ndarray, bound: np.ndarray) -> np.ndarray:
    """Integer triples with |n_i| <= bound_i, shape (M, 3)."""
    rng = [np.arange(-b, b + 1) for b in bound]
    return np.stack(np.meshgrid(*rng, indexing="ij"), -1).reshape(-1, 3)


def grand_mobility_numpy(
    cell: np.ndarray, positions: np.ndarray, tol: float = DEFAULT_TOL, xi: float | None = None
) -> np.ndarray:
    """Pure-numpy (vectorised, no numba) version of :func:`grand_mobility`; same result."""
    cell, pos, par, diag = _prepare(cell, positions, tol, xi)
    npart = pos.shape[0]
    inv = np.linalg.inv(cell)
    vol = abs(np.linalg.det(cell))
    out = np.zeros((11 * npart, 11 * npart))
    # real space
    rowlen = np.linalg.norm(inv, axis=1)
    nb = np.floor(par.r_cut * rowlen + 1.0).astype(int)
    ints = _np_lattice(cell, nb)
    img = ints @ cell.T
    for a in range(npart):
        for b in range(a, npart):
            delta = pos[a] - pos[b]
            frac = inv @ delta
            delta = cell @ (frac - np.floor(frac + 0.5))
            rv = delta[None, :] + img
            r2 = np.einsum("mi,mi->m", rv, rv)
            keep = (r2 <= par.r_cut**2) & (r2 > 0.0)
            blk = _np_real_blocks(rv[keep], par.xi)
            out[11 * a : 11 * a + 11, 11 * b : 11 * b + 11] += blk
    # reciprocal space (all k != 0; the sum of +k and -k is real)
    collen = np.linalg.norm(cell, axis=0)
    mb = np.floor(par.k_cut * collen / (2 * math.pi)).astype(int)
    mm = _np_lattice(cell, mb)
    kv = 2 * math.pi * mm @ inv
    k2 = np.einsum("mi,mi->m", kv, kv)
    kv = kv[(k2 > 0) & (k2 <= par.k_cut**2)]
    se, so = _np_recip_symbols(kv, par.xi)
    ph = kv @ pos.T  # (M, N)
    cs, sn = np.cos(ph), np.sin(ph)
    for a in range(npart):
        for b in range(a, npart):
            c = cs[:, a] * cs[:, b] + sn[:, a] * sn[:, b]
            s = sn[:, a] * cs[:, b] - cs[:, a] * sn[:, b]
            blk = (np.einsum("m,mij->ij", c, se) - np.einsum("m,mij->ij", s, so)) / vol
            out[11 * a : 11 * a + 11, 11 * b : 11 * b + 11] += blk
    for a in range(npart):
        o = 11 * a
        out[o : o + 11, o : o + 11] += np.diag(diag)
        for b in range(a + 1, npart):
            out[11 * b : 11 * b + 11, o : o + 11] = out[o : o + 11, 11 * b : 11 * b + 11].T
    return out
