"""Implicit (stiff) integrators: scipy.integrate's BDF, Radau and LSODA solvers as Steppers.

The Jacobian is by finite differences unless ``stepper(..., jac=callable)`` is given;
``jac(t, y)`` receives y in y0's shape and returns the (n, n) matrix d(flat f)/d(flat y).
``nfev`` counts every call of ``fun``, including those of the finite-difference Jacobian (which
scipy's own ``nfev`` leaves out). scipy cannot recover from a non-finite derivative, so one
raises IntegrationError at once.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import ClassVar

import numpy as np

from colloidkit.core.interfaces import Integrator
from colloidkit.integrators.base import (
    CONVERGENCE_KNOBS,
    RHS,
    BaseStepper,
    IntegratorParams,
    all_finite,
    stepper_options,
)

Jacobian = Callable[[float, np.ndarray], np.ndarray]


class ScipyStepper(BaseStepper):
    """A scipy.integrate.OdeSolver driven one step at a time."""

    #: name of the scipy.integrate OdeSolver class (imported when a stepper is made)
    solver_name: ClassVar[str]

    def __init__(
        self,
        fun: RHS,
        t0: float,
        y0: np.ndarray,
        t_bound: float,
        first_step: float | None = None,
        *,
        rtol: float = 1e-6,
        atol: float = 1e-9,
        max_step: float = math.inf,
        max_steps: int = 10_000_000,
        jac: Jacobian | None = None,
    ) -> None:
        super().__init__(
            fun, t0, y0, t_bound, rtol=rtol, atol=atol, max_step=max_step, max_steps=max_steps
        )
        span = abs(self.t_bound - self.t)
        if first_step is not None and span > 0:
            first_step = min(first_step, max_step, span)
        jac_flat = None if jac is None else self._flat_jacobian(jac)
        import scipy.integrate

        self._solver = getattr(scipy.integrate, self.solver_name)(
            self._checked_fun,
            self.t,
            self._y,
            self.t_bound,
            first_step=first_step,
            max_step=max_step,
            rtol=rtol,
            atol=atol,
            jac=jac_flat,
        )

    def _flat_jacobian(self, jac: Jacobian) -> Jacobian:
        def flat(t: float, y: np.ndarray) -> np.ndarray:
            return np.asarray(jac(t, y.reshape(self._shape)), dtype=float)

        return flat

    def _checked_fun(self, t: float, y: np.ndarray) -> np.ndarray:
        f = self._fun(t, y)
        if not all_finite(f):
            raise self._fail(f"non-finite derivative at trial time {float(t)!r}", self.h_last)
        return f

    @property
    def jacobian(self) -> np.ndarray | None:
        """The solver's current Jacobian estimate (dense), None for LSODA."""
        J = getattr(self._solver, "J", None)
        return None if J is None else np.asarray(J)

    def _step_impl(self) -> None:
        message = self._solver.step()
        if self._solver.status == "failed":
            raise self._fail(f"{self.solver_name} failed: {message}", self.h_last)
        self.t = float(self._solver.t)
        self._y = np.array(self._solver.y, dtype=float)


class BDFStepper(ScipyStepper):
    """Variable-order (1-5) BDF with NDF modification (scipy.integrate.BDF)."""

    method = "bdf"
    solver_name = "BDF"


class RadauStepper(ScipyStepper):
    """Implicit Runge-Kutta Radau IIA, order 5 (scipy.integrate.Radau)."""

    method = "radau"
    solver_name = "Radau"


class LSODAStepper(ScipyStepper):
    """ODEPACK LSODA: Adams/BDF with automatic stiffness switching (scipy.integrate.LSODA)."""

    method = "lsoda"
    solver_name = "LSODA"


class ScipyIntegrator(Integrator):
    """An implicit integrator wrapping a scipy OdeSolver class."""

    Params = IntegratorParams
    convergence_knobs = CONVERGENCE_KNOBS
    stepper_class: ClassVar[type[ScipyStepper]]

    def stepper(
        self,
        fun: RHS,
        t0: float,
        y0: np.ndarray,
        t_bound: float,
        first_step: float | None = None,
        jac: Jacobian | None = None,
        *,
        compiled=None,
    ) -> ScipyStepper:
        """A stepper from (t0, y0) towards t_bound; ``jac`` optional (finite differences).
        ``compiled`` is accepted for a uniform interface and ignored (scipy calls ``fun``)."""
        return self.stepper_class(
            fun, t0, y0, t_bound, first_step, jac=jac, **stepper_options(self.params)
        )


class BDF(ScipyIntegrator):
    """Backward differentiation formulas, orders 1-5; robust for very stiff lattices."""

    name = "bdf"
    stepper_class = BDFStepper


class Radau(ScipyIntegrator):
    """Radau IIA (order 5), L-stable; the stiff method ``auto`` switches to."""

    name = "radau"
    stepper_class = RadauStepper


class LSODA(ScipyIntegrator):
    """LSODA, switching between Adams and BDF on its own."""

    name = "lsoda"
    stepper_class = LSODAStepper
