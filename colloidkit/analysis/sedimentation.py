"""Sedimentation drag and high-frequency resistance of a periodic array of spheres (Hasimoto
1959; Sangani & Acrivos 1982), from ``Hydrodynamics.particle_motion``.

Hydrodynamic units of ``Hydrodynamics.particle_motion``: radius a = 1, viscosity eta = 1, so a
force F [eta a U] and a velocity U give the drag coefficient K = F / (6 pi eta a U), K = 1 for an
isolated sphere. Every particle of the cell carries the same force F e_j, is torque-free and
sees no imposed strain; U_j is the mean over the cell's particles of their velocity along e_j.
The models that sum their periodic mobility by Ewald with the k = 0 term omitted balance the net
force by a mean pressure gradient, so their U is the velocity relative to zero volume flux
(the cell-averaged suspension velocity is zero), the frame of Hasimoto's
1/K = 1 - 1.7601 phi^(1/3) + phi - ... for a simple cubic array.
The particles keep their positions (a fixed array): K is an instantaneous property of the
configuration, whether or not equal forces would move the particles of a non-Bravais cell
apart.
"""

from __future__ import annotations

import numpy as np

from colloidkit.core.interfaces import Hydrodynamics


def drag_coefficients(hydrodynamics: Hydrodynamics, cell: np.ndarray, positions: np.ndarray
                      ) -> np.ndarray:
    """(K_1, K_2, K_3): K_j = F / (6 pi U_j) for the force F e_j on every particle.

    cell: 3x3, columns the lattice vectors [a]; positions: (N, 3) Cartesian [a]. K_j > 1 for
    a hindered array; the three differ only for an anisotropic one (cubic arrays: all equal).
    """
    pos = np.atleast_2d(np.asarray(positions, dtype=np.float64))
    out = np.empty(3)
    for j in range(3):
        forces = np.zeros_like(pos)
        forces[:, j] = 1.0
        vel = hydrodynamics.particle_motion(cell, pos, forces, np.zeros(5))[0]
        out[j] = 1.0 / (6.0 * np.pi * vel[:, j].mean())
    return out


def high_frequency_resistance(hydrodynamics: Hydrodynamics, cell: np.ndarray,
                              positions: np.ndarray) -> np.ndarray:
    """R_TE (5x5) of the fixed array: T = 2 E + (1/vol) sum_i S_i = R_TE E for force- and
    torque-free particles held where they are (eq. 11; the high-frequency limit, no time for
    the particles to move relative to the affine flow).

    Column k is 2 e_k + (1/vol) sum_i S_i(E = e_k), the stresslets of ``particle_motion`` with
    zero forces in the imposed rate of strain e_k (``colloidkit.geometry.tensors.BASIS``),
    vol = |det cell|. One particle at the origin gives ``hydrodynamics.resistance(cell)`` (to
    the model's Ewald tolerance); any cell describing the same crystal gives the same matrix.
    cell: 3x3, columns the lattice vectors [a]; positions: (N, 3) Cartesian [a].
    """
    pos = np.atleast_2d(np.asarray(positions, dtype=np.float64))
    vol = abs(float(np.linalg.det(cell)))
    zero = np.zeros_like(pos)
    out = np.empty((5, 5))
    for k in range(5):
        strain = np.zeros(5)
        strain[k] = 1.0
        stresslets = np.asarray(hydrodynamics.particle_motion(cell, pos, zero, strain)[2])
        out[:, k] = 2.0 * strain + stresslets.sum(axis=0) / vol
    return out


__all__ = ["drag_coefficients", "high_frequency_resistance"]
