"""``auto``: Cash-Karp while the problem is non-stiff, a stiff method while it is stiff.

The rule (after Hairer & Wanner, Solving ODEs II, sec. IV.2, and DOPRI5's stiffness test):

* Explicit phase (``method == "cash_karp"``). After every accepted step the stepper's estimate
  h*rho = h ||f(y_new) - f(Y_5)|| / ||y_new - Y_5|| (Y_5 the Cash-Karp stage at c = 1, so rho
  estimates the dominant eigenvalue modulus of the Jacobian) is compared with the method's real
  stability boundary S = 3.73. A step with h*rho > 0.9 S was limited by stability, not accuracy,
  and counts as a stiff verdict; 6 consecutive non-stiff steps clear the count; 15 stiff verdicts
  switch to the stiff method (``stiff_method``) from the current (t, y).
* Stiff phase (if ``switch_back``). After every accepted step the spectral radius rho of the
  Jacobian (the implicit solver's own, or RKC's estimate) is compared with S: once 15
  consecutive steps have h*rho < 0.5 S, the explicit method could take the same steps stably
  with margin, and auto switches back to Cash-Karp, starting from the last step size.
* The default stiff method is ``rkc`` (explicit Runge-Kutta-Chebyshev, ``integrators.rkc``): the
  stiffness of a lattice relaxing onto its quasi-static path is dissipative (real eigenvalues),
  and an explicit method keeps the symmetry of a symmetric state to round-off. fcc2 at low
  rates leaves its symmetric centre-line path by the growth of an unstable mode, so any
  asymmetric error seeds its slips: Radau (whose Newton iterates rest on a finite-difference
  Jacobian) at the run's rtol 1e-6 biased the time-averaged stress by -12% at rate 1e-4 and
  -15% at 1e-5 (docs/accuracy.md). RKC agrees with Cash-Karp alone over the first cycles
  (within their ~1% spread) at 2.5-7x fewer evaluations, but not over hundreds: those slips
  grow out of round-off (``colloidkit.engine.symmetry``), and at rate 1e-4 the long-time mean stress
  with RKC at rtol 1e-6 is 1.7% below that of Cash-Karp alone, which RKC reaches only at
  rtol <= 1e-8 or max_step <= 10 (docs/accuracy.md, "Slips seeded by round-off").
* ``radau`` and ``bdf`` run at ``stiff_tolerance_factor`` times rtol and atol (default 1e-3):
  their long steps make errors at the tolerance itself, whereas Cash-Karp's stability-limited
  steps are far more accurate than asked. At 1e-3 Radau's bias falls to ~2%.

``n_switches`` counts switches in both directions; ``nfev`` counts every RHS call of every
method used (finite-difference Jacobians included). A caller that restarts integration (e.g.
after a lattice-basis reduction) keeps the phase with ``stepper(..., start_method=old.method)``.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field

from colloidkit.core.compiled import CompiledRate
from colloidkit.core.interfaces import Integrator
from colloidkit.integrators.base import (
    CONVERGENCE_KNOBS,
    RHS,
    BaseStepper,
    IntegratorParams,
    stepper_options,
)
from colloidkit.integrators.rk import CashKarpStepper
from colloidkit.integrators.rkc import RKCStepper
from colloidkit.integrators.stiff import BDFStepper, RadauStepper, ScipyStepper

#: h*rho above this fraction of the stability boundary is a stiff verdict.
STIFF_FRACTION = 0.9
#: Stiff verdicts that trigger the switch to the implicit method.
STIFF_VERDICTS = 15
#: Consecutive non-stiff explicit steps that clear the stiff verdicts.
NONSTIFF_RESET = 6
#: h*rho(J) below this fraction of the explicit stability boundary counts as non-stiff.
NONSTIFF_FRACTION = 0.5
#: Consecutive non-stiff implicit steps that trigger the switch back.
NONSTIFF_VERDICTS = 15

Stepper = CashKarpStepper | ScipyStepper | RKCStepper
_STIFF_STEPPERS: dict[str, type[ScipyStepper] | type[RKCStepper]] = {
    "radau": RadauStepper, "bdf": BDFStepper, "rkc": RKCStepper}


class AutoParams(IntegratorParams):
    """Tolerances plus the choice of stiff method and whether to switch back."""

    stiff_method: Literal["radau", "bdf", "rkc"] = Field(
        "rkc", description="method used while the problem is stiff: implicit radau or bdf, "
                             "or rkc (explicit Runge-Kutta-Chebyshev, for dissipative stiffness)"
    )
    switch_back: bool = Field(True, description="return to Cash-Karp when no longer stiff")
    stiff_tolerance_factor: float = Field(
        1e-3, gt=0, le=1,
        description="rtol and atol of the implicit phase, as a multiple of rtol and atol "
                    "(its long steps make errors at the tolerance; Cash-Karp's stiff steps do not)"
    )


class AutoStepper(BaseStepper):
    """Cash-Karp with stiffness detection and switching (rule in the module docstring).

    ``method`` is the registry name of the method currently taking steps.
    """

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
        stiff_method: Literal["radau", "bdf", "rkc"] = "rkc",
        switch_back: bool = True,
        stiff_tolerance_factor: float = 1e-3,
        start_method: str = "cash_karp",
        jac=None,
        compiled: CompiledRate | None = None,
    ) -> None:
        super().__init__(
            fun, t0, y0, t_bound, rtol=rtol, atol=atol, max_step=max_step, max_steps=max_steps,
            compiled=compiled,
        )
        self._stiff_class = _STIFF_STEPPERS[stiff_method]
        self._jac = jac
        self.switch_back = switch_back
        self.stiff_tolerance_factor = stiff_tolerance_factor
        self.n_switches = 0
        self._nfev_retired = 0
        self._verdicts = 0
        self._streak = 0
        if start_method not in ("cash_karp", stiff_method):
            raise ValueError(f"start_method must be 'cash_karp' or {stiff_method!r}")
        start = CashKarpStepper if start_method == "cash_karp" else self._stiff_class
        self._active: Stepper = self._start(start, first_step)

    def _start(
        self, cls: type[Stepper], first_step: float | None
    ) -> Stepper:
        scipy = issubclass(cls, ScipyStepper)
        extra = {} if cls is CashKarpStepper else {"jac": self._jac}
        if not scipy:
            extra["compiled"] = self.compiled
        factor = self.stiff_tolerance_factor if scipy else 1.0
        stepper = cls(
            self._user_fun,
            self.t,
            self.y,
            self.t_bound,
            first_step,
            rtol=factor * self.rtol,
            atol=factor * self.atol,
            max_step=self.max_step,
            max_steps=self.max_steps,
            **extra,
        )
        self.method = stepper.method
        self.nfev = self._nfev_retired + stepper.nfev
        return stepper

    def _switch(self, cls: type[Stepper]) -> None:
        self._nfev_retired += self._active.nfev
        self.n_switches += 1
        self._verdicts = self._streak = 0
        first_step = self._active.h_last if cls is CashKarpStepper else None
        self._active = self._start(cls, first_step)

    def jump(self, y: np.ndarray, f: np.ndarray) -> bool:
        """Jump the active method (see ``BaseStepper.jump``)."""
        if not self._active.jump(y, f):
            return False
        self._y = self._active.y.reshape(-1)
        return True

    def _step_impl(self) -> None:
        active = self._active
        active.step()
        self.t, self._y = active.t, active.y.reshape(-1)
        self.nfev = self._nfev_retired + active.nfev
        if self.finished:
            return
        if isinstance(active, CashKarpStepper):
            if active.h_lambda > STIFF_FRACTION * CashKarpStepper.stability_boundary:
                self._verdicts += 1
                self._streak = 0
            else:
                self._streak += 1
                if self._streak >= NONSTIFF_RESET:
                    self._verdicts = 0
            if self._verdicts >= STIFF_VERDICTS:
                self._switch(self._stiff_class)
        elif self.switch_back:
            rho = (active.spectral_radius if isinstance(active, RKCStepper)
                   else float(np.max(np.abs(np.linalg.eigvals(active.jacobian)))))
            limit = NONSTIFF_FRACTION * CashKarpStepper.stability_boundary
            self._streak = self._streak + 1 if active.h_last * rho < limit else 0
            if self._streak >= NONSTIFF_VERDICTS:
                self._switch(CashKarpStepper)


class Auto(Integrator):
    """Default integrator: Cash-Karp, switching to RKC (or Radau, BDF) while it is stiff."""

    name = "auto"
    Params = AutoParams
    default = True
    convergence_knobs = CONVERGENCE_KNOBS

    def stepper(
        self,
        fun: RHS,
        t0: float,
        y0: np.ndarray,
        t_bound: float,
        first_step: float | None = None,
        jac=None,
        *,
        start_method: str = "cash_karp",
        compiled: CompiledRate | None = None,
    ) -> AutoStepper:
        """A switching stepper from (t0, y0) towards t_bound; ``start_method`` is the phase to
        start in ("cash_karp" or the stiff method), e.g. a restarted stepper's ``method``;
        ``jac`` is handed to the stiff phase, ``compiled`` (``fun`` in compiled code) to the
        explicit ones (Cash-Karp, RKC)."""
        options = stepper_options(self.params)
        return AutoStepper(fun, t0, y0, t_bound, first_step, start_method=start_method, jac=jac,
                           compiled=compiled, **options)

    def restart(self, previous, fun, y, t_bound, jac=None, *,
                compiled: CompiledRate | None = None):
        """Continue ``previous`` from ``y`` in the phase (explicit or stiff) it had reached."""
        return self.stepper(fun, previous.t, y, t_bound, first_step=previous.h_last, jac=jac,
                            start_method=previous.method, compiled=compiled)
