"""The right-hand side of the lattice dynamics and every instantaneous output (eqs. 7-17).

For lattice X (columns), one evaluation does, in order:

1. V, n<xF> = potential.energy_and_stress(X)                                  (eqs. 3, 6)
2. R_TE = hydrodynamics.resistance(X), 5x5 on symmetric-traceless tensors      (eq. 11)
3. E^xF = R_TE^-1 : n<xF>                                                      (eq. 12)
4. G = shear_rate e1 e2^T + constraint.relaxation(E^xF)                        (eq. 13)
   controlled stress: shear_rate is the one value with S12 = tau (S is affine in it)
5. E = sym(G); T = R_TE : E; S = T - n<xF>                                      (eqs. 8, 11)
   W = S:E, Phi = T:E, dV/dt = -n<xF>:E, so W = Phi + dV/dt                       (eq. 17)

The ODE state is y = [X.ravel() (9), Q (len(QUADRATURES))], where Q integrates the quantities in
``QUADRATURES`` over time so that cycle averages are as accurate as the integration itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from colloidkit.core.compiled import CompiledRate
from colloidkit.core.interfaces import Constraint, Hydrodynamics, Potential
from colloidkit.geometry.tensors import BASIS, VEC5
from colloidkit.model import flow_kernels as kernels

#: Time integrals carried in the ODE state, in this order.
QUADRATURES = ("strain", "S11", "S22", "S33", "S12", "S13", "S23", "T12", "tau_el", "W", "Phi")
NQ = len(QUADRATURES)
_SHEAR = np.zeros((3, 3))
_SHEAR[0, 1] = 1.0
_SHEAR_VEC5 = VEC5 @ (0.5 * (_SHEAR + _SHEAR.T)).ravel()
#: Row of the 5-vector basis giving the 12 component of a tensor: T12 = _S12 @ t.
_S12 = BASIS[:, 0, 1]


def shear_viscosity(resistance: np.ndarray) -> float:
    """T12 / shear rate for pure simple shear through the 5x5 R_TE (the high-frequency
    viscosity of a lattice held fixed; 1 + 5 phi / 2 for dilute hydrodynamics)."""
    return float(_S12 @ (resistance @ _SHEAR_VEC5))


#: Relative mismatch below which a constraint counts as linear (``linear_relaxation_basis``).
LINEARITY_TOL = 1e-12


def relaxation_images(constraint: Constraint) -> np.ndarray:
    """The constraint's images of the five basis tensors of E^xF (5x3x3), linear or not."""
    return np.array([np.asarray(constraint.relaxation(b.copy()), dtype=float) for b in BASIS])


def linear_relaxation_basis(constraint: Constraint) -> np.ndarray | None:
    """``relaxation_images`` of the constraint, or None if it is not linear on symmetric
    traceless tensors (checked on two fixed test tensors).

    The plugin contract (``colloidkit.conformance``) asks for a linear relaxation; a
    linear one is then evaluated inside the compiled flow kernel, a nonlinear one by calling it.
    """
    basis = relaxation_images(constraint)
    for weights in (np.array([0.3, -1.1, 0.7, 0.2, -0.5]), np.array([1e3, 2.0, -5e2, 1.0, 7.0])):
        direct = np.asarray(constraint.relaxation(np.einsum("k,kij->ij", weights, BASIS)),
                            dtype=float)
        mapped = np.einsum("k,kij->ij", weights, basis)
        if not np.allclose(direct, mapped, rtol=LINEARITY_TOL,
                           atol=LINEARITY_TOL * np.abs(direct).max(initial=1.0)):
            return None
    return np.ascontiguousarray(basis)


@dataclass(frozen=True)
class Instant:
    """Everything known at one instant. Stresses in units 3 eps psi^2/a^2, rates in 1/time."""

    shear_rate: float
    velocity_gradient: np.ndarray  # G, 3x3
    stress: np.ndarray  # bulk stress S (eq. 8), 3x3, full
    hydrodynamic_stress: np.ndarray  # T = R_TE : E, 3x3 traceless
    electrostatic_stress: np.ndarray  # n<xF>, 3x3
    energy: float  # V
    work_rate: float  # W = S:E
    dissipation_rate: float  # Phi = T:E
    energy_rate: float  # dV/dt = -n<xF>:E
    state_rate: np.ndarray  # dy/dt for y = [X.ravel(), Q]: (G X).ravel(), quadrature rates

    def quadrature_rates(self) -> np.ndarray:
        """d/dt of the integrals in ``QUADRATURES``, in that order."""
        return self.state_rate[9:]


@dataclass
class Scene:
    """Assembled components plus the flow: a pure function of X to its rates."""

    potential: Potential
    hydrodynamics: Hydrodynamics
    constraint: Constraint
    mode: str  # "rate" or "stress"
    control: float  # shear rate or shear stress
    rhs_evals: int = 0
    #: the same state rate in compiled code, if a plugin offers one (``colloidkit.core.compiled``)
    compiled: CompiledRate | None = None

    def __post_init__(self) -> None:
        self._fixed_resistance = None
        self.relaxation_basis = linear_relaxation_basis(self.constraint)

    @property
    def evaluations(self) -> int:
        """Right-hand-side evaluations so far, here and in ``compiled``."""
        return self.rhs_evals + (0 if self.compiled is None else self.compiled.evaluations)

    def resistance(self, lattice: np.ndarray) -> np.ndarray:
        if self.hydrodynamics.constant:
            if self._fixed_resistance is None:
                self._fixed_resistance = self.hydrodynamics.resistance(lattice)
            return self._fixed_resistance
        return self.hydrodynamics.resistance(lattice)

    def instant(self, lattice: np.ndarray, mode: str | None = None,
                control: float | None = None) -> Instant:
        """All instantaneous quantities for lattice X (optionally another flow than the scene's)."""
        mode = mode or self.mode
        control = self.control if control is None else control
        self.rhs_evals += 1
        energy, nxf = self.potential.energy_and_stress(lattice)
        nxf = np.ascontiguousarray(nxf, dtype=float)
        r5 = np.ascontiguousarray(self.resistance(lattice), dtype=float)
        x = np.ascontiguousarray(lattice, dtype=float)
        if self.relaxation_basis is not None:
            rate, g, stress, hyd, dissipation, energy_rate, dy = kernels.linear_flow_response(
                r5, nxf, self.relaxation_basis, mode == "stress", float(control), x)
        else:
            exf = kernels.electrostatic_rate_of_strain(r5, nxf)
            relax = np.ascontiguousarray(self.constraint.relaxation(exf), dtype=float)
            rate, g, stress, hyd, dissipation, energy_rate, dy = kernels.flow_response(
                r5, nxf, relax, mode == "stress", float(control), x)
        return Instant(rate, g, stress, hyd, nxf, energy, dissipation + energy_rate,
                       dissipation, energy_rate, dy)

    def feedback(self) -> np.ndarray:
        """Indices of y that the rate depends on: the lattice (the quadratures never feed
        back)."""
        return np.arange(9)

    def state_energy(self, y: np.ndarray) -> float:
        """V at state y."""
        return float(self.potential.energy(y[:9].reshape(3, 3)))

    def state_instant(self, y: np.ndarray) -> Instant:
        """``instant`` of the lattice of state y."""
        return self.instant(y[:9].reshape(3, 3))

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """dy/dt for y = [X.ravel(), Q]: dX/dt = G X (eq. 7) and dQ/dt = the quadrature rates."""
        return self.instant(y[:9].reshape(3, 3)).state_rate.copy()
