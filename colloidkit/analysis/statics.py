"""Statics of a lattice held at rest: the relaxed Hessian of the energy at fixed volume.

Energies in units 3 eps psi^2 a (the potential's ``energy``), deformations dimensionless.
"""

from __future__ import annotations

import numpy as np

#: Volume-preserving deformation generators of the relaxed Hessian: the imposed shear G12 and the
#: free motions of the base constraint (traceless diagonal, lateral sliding G32).
HESSIAN_GENERATORS = {
    "G12": np.array([[0, 1, 0], [0, 0, 0], [0, 0, 0]], dtype=float),
    "G11-G22": np.diag([1.0, -1.0, 0.0]),
    "G11+G22-2G33": np.diag([1.0, 1.0, -2.0]) / np.sqrt(3.0),
    "G32": np.array([[0, 0, 0], [0, 0, 0], [0, 1, 0]], dtype=float),
}


def relaxed_hessian(potential, lattice: np.ndarray, step: float = 1e-4) -> np.ndarray:
    """d^2 V / dq_i dq_j for X -> expm(sum q_k A_k) X over HESSIAN_GENERATORS (central FD).

    A negative eigenvalue means the lattice is mechanically unstable at fixed volume
    (CONVENTIONS.md: bcc at phi = 0.33 for kappa >~ 3.3, a Bain-type shear mixing G12 and G32).
    """
    from scipy.linalg import expm

    gens = list(HESSIAN_GENERATORS.values())
    n = len(gens)

    def energy(q: np.ndarray) -> float:
        return potential.energy(expm(sum(qk * a for qk, a in zip(q, gens, strict=True))) @ lattice)

    hess = np.empty((n, n))
    e = np.eye(n) * step
    for i in range(n):
        for j in range(i, n):
            hess[i, j] = hess[j, i] = (energy(e[i] + e[j]) - energy(e[i] - e[j])
                                       - energy(e[j] - e[i]) + energy(-e[i] - e[j])) / (4 * step**2)
    return hess
