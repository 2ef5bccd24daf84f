"""The right-hand side for several free particles per periodic cell (``lattice.cells``,
``lattice.positions``; constraint ``free``).

The cell X (columns) follows the imposed simple shear affinely, dX/dt = G X with
G = shear_rate e1 e2^T; the particles at Cartesian positions r_i (N, 3) move with the N-body
mobility problem of the hydrodynamics, dr_i/dt = G r_i + U'_i. One evaluation does:

1. V, F_i, n<xF> = potential.particle_forces(X, r)         (the N = 1 lattice sum's conventions)
2. U', Omega', S_i = hydrodynamics.particle_motion(X, r, F, E), E = sym(G), torque-free
3. T = 2 E + (1/vol) sum_i S_i; S = T - n<xF>                                      (eq. 8)
4. W = S:E, dV/dt = -n<xF>:E - (1/vol) sum_i F_i . U'_i, Phi = W - dV/dt
   = T:E + (1/vol) sum_i F_i . U'_i >= 0                                           (eq. 17)

With one particle the forces vanish and the cell deforms affinely: the N = 1 model with a
constraint that relaxes nothing. The ODE state is y = [X.ravel() (9), Q (NQ), r.ravel() (3N)]:
the layout of ``colloidkit.model.scene`` with the positions appended.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from colloidkit.core.interfaces import Hydrodynamics, Potential
from colloidkit.geometry.tensors import BASIS, VEC5
from colloidkit.model.scene import NQ, Instant

_SHEAR = np.zeros((3, 3))
_SHEAR[0, 1] = 1.0


def positions_of(y: np.ndarray) -> np.ndarray:
    """The particle positions (N, 3) of an ODE state y (a view)."""
    return y[9 + NQ:].reshape(-1, 3)


@dataclass
class ParticleScene:
    """Potential and hydrodynamics of N free particles under controlled shear rate ``control``.
    Stresses in units 3 eps psi^2/a^2, rates in 1/time, forces in 3 eps psi^2."""

    potential: Potential
    hydrodynamics: Hydrodynamics
    control: float  # the shear rate
    count: int  # N, particles per cell
    rhs_evals: int = 0
    mode: str = "rate"
    compiled: None = None  # no compiled state rate: the steppers call ``rhs``
    relaxation_basis: None = None

    @property
    def evaluations(self) -> int:
        return self.rhs_evals

    def feedback(self) -> np.ndarray:
        """Indices of y that the rate depends on: the cell and the positions."""
        return np.concatenate([np.arange(9), 9 + NQ + np.arange(3 * self.count)])

    def state_energy(self, y: np.ndarray) -> float:
        """V at state y."""
        return float(self.potential.particle_forces(y[:9].reshape(3, 3), positions_of(y))[0])

    def state_instant(self, y: np.ndarray) -> Instant:
        """All instantaneous quantities at state y; ``state_rate`` is dy/dt."""
        self.rhs_evals += 1
        x = np.ascontiguousarray(y[:9].reshape(3, 3))
        r = np.ascontiguousarray(positions_of(y))
        energy, forces, nxf = self.potential.particle_forces(x, r)
        nxf = np.asarray(nxf, dtype=float)
        rate = float(self.control)
        g = rate * _SHEAR
        e = 0.5 * (g + g.T)
        u, _omega, stresslets = self.hydrodynamics.particle_motion(x, r, forces, VEC5 @ e.ravel())
        volume = abs(np.linalg.det(x))
        hyd = 2.0 * e + np.einsum("k,kij->ij", np.sum(stresslets, axis=0), BASIS) / volume
        stress = hyd - nxf
        power = float(np.sum(forces * u)) / volume  # work of the forces on the relative motion
        energy_rate = -float(np.sum(nxf * e)) - power
        dissipation = float(np.sum(hyd * e)) + power
        dy = np.empty(9 + NQ + 3 * self.count)
        dy[:9] = (g @ x).ravel()
        dy[9:9 + NQ] = (rate, stress[0, 0], stress[1, 1], stress[2, 2], stress[0, 1],
                        stress[0, 2], stress[1, 2], hyd[0, 1], -nxf[0, 1],
                        dissipation + energy_rate, dissipation)
        dy[9 + NQ:] = (r @ g.T + u).ravel()
        return Instant(rate, g, stress, hyd, nxf, float(energy), dissipation + energy_rate,
                       dissipation, energy_rate, dy)

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """dy/dt at state y."""
        return self.state_instant(y).state_rate.copy()
