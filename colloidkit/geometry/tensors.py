"""Symmetric-traceless tensors as 5-vectors, and fourth-order maps on them as 5x5 matrices.

Orthonormal basis under the Frobenius product A:B = sum_ij A_ij B_ij:

    B0 = (e1e2 + e2e1)/sqrt2      (the 12 shear component)
    B1 = (e1e3 + e3e1)/sqrt2
    B2 = (e2e3 + e3e2)/sqrt2
    B3 = (e1e1 - e2e2)/sqrt2
    B4 = (e1e1 + e2e2 - 2 e3e3)/sqrt6

With it, the idem tensor P (eq. 11) is the 5x5 identity, T:E is a dot product, and a fourth-order
tensor R with T = R:E is a 5x5 matrix R5 with t = R5 @ e.  Pure Newtonian solvent: R5 = 2 I.
"""

from __future__ import annotations

import numpy as np

_S2 = np.sqrt(2.0)
_S6 = np.sqrt(6.0)

BASIS = np.zeros((5, 3, 3))
BASIS[0, 0, 1] = BASIS[0, 1, 0] = 1.0 / _S2
BASIS[1, 0, 2] = BASIS[1, 2, 0] = 1.0 / _S2
BASIS[2, 1, 2] = BASIS[2, 2, 1] = 1.0 / _S2
BASIS[3, 0, 0], BASIS[3, 1, 1] = 1.0 / _S2, -1.0 / _S2
BASIS[4, 0, 0] = BASIS[4, 1, 1] = 1.0 / _S6
BASIS[4, 2, 2] = -2.0 / _S6


#: to_vec5 as a matrix acting on a.ravel() (row-major), for hot loops.
VEC5 = BASIS.reshape(5, 9)


def deviator(a: np.ndarray) -> np.ndarray:
    """Symmetric traceless part of a 3x3 tensor (or a stack of them, shape (..., 3, 3))."""
    s = 0.5 * (a + np.swapaxes(a, -1, -2))
    tr = np.trace(s, axis1=-2, axis2=-1)[..., None, None]
    return s - tr * np.eye(3) / 3.0


def to_vec5(a: np.ndarray) -> np.ndarray:
    """3x3 tensor(s) -> 5-vector(s) of the symmetric traceless part (shape (..., 5))."""
    return np.einsum("kij,...ij->...k", BASIS, a)


def from_vec5(v: np.ndarray) -> np.ndarray:
    """5-vector(s) -> symmetric traceless 3x3 tensor(s)."""
    return np.einsum("...k,kij->...ij", v, BASIS)


def to_mat5(r4: np.ndarray) -> np.ndarray:
    """Fourth-order tensor R_ijkl (T_ij = R_ijkl E_kl) -> 5x5 matrix on the basis above."""
    return np.einsum("aij,ijkl,bkl->ab", BASIS, r4, BASIS)


def from_mat5(r5: np.ndarray) -> np.ndarray:
    """5x5 matrix -> fourth-order tensor acting on symmetric traceless tensors."""
    return np.einsum("ab,aij,bkl->ijkl", r5, BASIS, BASIS)


def rotate_mat5(r5: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Rotate a 5x5 map by the 3x3 rotation q: R'_ijkl = q_ia q_jb q_kc q_ld R_abcd."""
    qq = np.einsum("aij,ik,jl,bkl->ab", BASIS, q, q, BASIS)
    return qq @ r5 @ qq.T


def rotation_about_e2(theta: float) -> np.ndarray:
    """Rotation by angle theta (radians) about the gradient axis e2 (right-handed)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
