"""Embedded explicit Runge-Kutta methods; a method is its Butcher tableau as class data.

``RungeKuttaStepper`` holds the generic machinery: the public ``step`` (via ``_step_impl``) does
bookkeeping and step-size control, the module function ``rk_step`` does the arithmetic of one
trial step. A subclass only supplies ``A, B, B_embedded, C, order, error_order``; derived data
(error weights ``E = B - B_embedded``, FSAL, the real stability boundary, the stage used for
stiffness detection) is computed once when the subclass is created.

Step-size control (Hairer, Norsett & Wanner I, sec. II.4): the error of the embedded solution is
measured in the RMS norm scaled by ``atol + rtol * max(|y|, |y_new|)``; a step is accepted when
that norm is <= 1 and the next step is ``h * clip(safety * err**-alpha * err_prev**beta,
min_factor, max_factor)`` with ``alpha = 1/(error_order+1) - 0.75 beta`` (``beta = pi_beta``; 0
is the classic controller, Hairer suggests 0.04 for PI control). After a rejection the step
never grows. A trial step that produces a non-finite derivative (at a stage or at y_new) is
rejected and retried with ``min_factor`` times the step.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numba
import numpy as np
from pydantic import Field

from colloidkit.core.compiled import CompiledRate
from colloidkit.core.interfaces import Integrator
from colloidkit.integrators.base import (
    CONVERGENCE_KNOBS,
    RHS,
    BaseStepper,
    IntegratorParams,
    all_finite,
    scaled_error_norm,
    stepper_options,
)

#: Consecutive rejections within one step before giving up.
MAX_REJECTIONS = 100
#: Smallest step relative to |t| (below it t + h == t to about two digits).
MIN_RELATIVE_STEP = 1e-14


@numba.njit(cache=True)
def add_combination(y: np.ndarray, h: float, coeffs: np.ndarray, K: np.ndarray, n: int
                    ) -> np.ndarray:
    """y + h sum_{j < n} coeffs[j] K[j] (a stage argument, the new state or, from zeros, the
    error estimate); zero coefficients are skipped."""
    out = y.copy()
    for j in range(n):
        c = h * coeffs[j]
        if c != 0.0:
            for i in range(y.size):
                out[i] += c * K[j, i]
    return out


@numba.njit(cache=True)
def runge_kutta_stages(rate, y: np.ndarray, h: float, A: np.ndarray, K: np.ndarray, n: int
                       ) -> None:
    """K[j] = rate(y + h sum_{i<j} A[j, i] K[i]), j = 1 .. n-1, given K[0], for a compiled
    autonomous state rate ``rate`` (a ``KernelSpec``; the arithmetic of ``rk_step``); stops
    after a non-finite stage (the caller checks K)."""
    for j in range(1, n):
        K[j] = rate(add_combination(y, h, A[j], K, j))
        if not all_finite(K[j]):
            return


def rk_step(
    fun: RHS,
    t: float,
    y: np.ndarray,
    f: np.ndarray,
    h: float,
    A: np.ndarray,
    B: np.ndarray,
    C: np.ndarray,
    E: np.ndarray,
    fsal: bool,
    K: np.ndarray,
    compiled: CompiledRate | None = None,
) -> tuple[np.ndarray, np.ndarray] | None:
    """One trial step of size h (signed): returns (y_new, error estimate) or None.

    Fills ``K`` (one row per stage, ``K[0] = f``). For an FSAL tableau the last stage is
    evaluated at y_new, so ``K[-1] = f(t + h, y_new)``. Returns None as soon as a stage is
    non-finite or its evaluation raises FloatingPointError (a state the model rejects, such
    as overlapping spheres: the step is retried shorter). With ``compiled`` (the same state
    rate as ``fun``, autonomous, in compiled code) the stages before y_new are evaluated by
    ``runge_kutta_stages``, with the same arithmetic.
    """
    n_explicit = len(C) - 1 if fsal else len(C)
    K[0] = f
    try:
        if compiled is not None:
            compiled.evaluations += n_explicit - 1
            runge_kutta_stages(compiled.rate, y, h, A, K, n_explicit)
            if not all_finite(K[1:n_explicit]):
                return None
        else:
            for s in range(1, n_explicit):
                K[s] = fun(t + C[s] * h, add_combination(y, h, A[s], K, s))
                if not all_finite(K[s]):
                    return None
        y_new = add_combination(y, h, B, K, n_explicit)
        if fsal:
            K[-1] = fun(t + h, y_new)
            if not all_finite(K[-1]):
                return None
    except FloatingPointError:  # e.g. a trial stage with overlapping spheres
        return None
    return y_new, add_combination(np.zeros_like(y), h, E, K, len(C))


def real_stability_boundary(A: np.ndarray, B: np.ndarray) -> float:
    """|x| of the first point x < 0 on the real axis where |R(x)| > 1, R the stability function.

    For an explicit method R(z) = 1 + sum_k z^k B.A^(k-1).1 (resolution 1e-4).
    """
    coeffs = [1.0]
    v = np.ones(len(B))
    for _ in range(len(B)):
        coeffs.append(float(B @ v))
        v = A @ v
    x = -np.arange(1, 200_001) * 1e-4
    outside = np.abs(np.polynomial.polynomial.polyval(x, coeffs)) > 1.0 + 1e-12
    return float(-x[np.argmax(outside)] - 1e-4)


class RungeKuttaStepper(BaseStepper):
    """Adaptive embedded explicit Runge-Kutta stepper; subclasses set the tableau.

    Besides the BaseStepper attributes: ``f`` (dy/dt at (t, y), for hermite_interpolate) and
    ``h_lambda``, Hairer's
    stiffness estimate h*|lambda| ~ h ||f(y_new) - f(Y_s)|| / ||y_new - Y_s|| of the last step,
    Y_s the last stage at c = 1 (nan when the tableau has none); a value near
    ``stability_boundary`` means the step size is limited by stability, not accuracy.
    """

    A: ClassVar[np.ndarray]
    B: ClassVar[np.ndarray]
    B_embedded: ClassVar[np.ndarray]
    C: ClassVar[np.ndarray]
    order: ClassVar[int]
    error_order: ClassVar[int]
    # derived in __init_subclass__
    E: ClassVar[np.ndarray]
    n_stages: ClassVar[int]
    fsal: ClassVar[bool]
    n_explicit: ClassVar[int]
    stability_boundary: ClassVar[float]
    stiffness_stage: ClassVar[int | None]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls.n_stages = len(cls.C)
        cls.E = cls.B - cls.B_embedded
        cls.fsal = bool(
            cls.C[-1] == 1.0 and cls.B[-1] == 0.0 and np.array_equal(cls.A[-1, :-1], cls.B[:-1])
        )
        cls.n_explicit = cls.n_stages - 1 if cls.fsal else cls.n_stages  # stages before y_new
        cls.stability_boundary = real_stability_boundary(cls.A, cls.B)
        unit = [s for s in range(1, cls.n_explicit) if cls.C[s] == 1.0]
        cls.stiffness_stage = unit[-1] if unit else None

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
        safety: float = 0.9,
        min_factor: float = 0.2,
        max_factor: float = 10.0,
        pi_beta: float = 0.0,
        compiled: CompiledRate | None = None,
    ) -> None:
        super().__init__(
            fun, t0, y0, t_bound, rtol=rtol, atol=atol, max_step=max_step, max_steps=max_steps,
            compiled=compiled,
        )
        self.safety, self.min_factor, self.max_factor = safety, min_factor, max_factor
        self._beta = pi_beta
        self._alpha = 1.0 / (self.error_order + 1) - 0.75 * pi_beta
        self._err_prev = 1e-4
        self._h_abs = self._start_explicit(first_step, self.error_order)
        self._K = np.empty((self.n_stages, self._y.size))
        self.h_lambda = math.nan

    @property
    def f(self) -> np.ndarray:
        """dy/dt at the current (t, y), a copy in the shape of y0."""
        return self._f.reshape(self._shape).copy()

    def _step_impl(self) -> None:
        t, y = self.t, self._y
        h_min = MIN_RELATIVE_STEP * abs(t)
        h_abs = min(self._h_abs, self.max_step)
        rejections, cause = 0, ""
        while True:
            if rejections >= MAX_REJECTIONS:
                raise self._fail(f"{MAX_REJECTIONS} rejected trial steps (last: {cause})", h_abs)
            if h_abs < h_min:
                raise self._fail(f"step size underflow (last rejection: {cause})", h_abs)
            t_new = t + self.direction * h_abs
            if self.direction * (t_new - self.t_bound) > 0:
                t_new = self.t_bound
            h = t_new - t
            if self.compiled is not None:
                self.nfev += self.n_explicit - 1  # the stages after K[0], evaluated there
            trial = rk_step(self._fun, t, y, self._f, h, self.A, self.B, self.C, self.E,
                            self.fsal, self._K, self.compiled)
            rejections += 1
            if trial is None:
                cause = "non-finite derivative"
                h_abs *= self.min_factor
                continue
            y_new, err = trial
            err_norm = scaled_error_norm(err, y, y_new, self.rtol, self.atol)
            if err_norm <= 1.0:
                try:
                    f_new = self._K[-1].copy() if self.fsal else self._fun(t_new, y_new)
                except FloatingPointError:
                    f_new = np.full_like(y_new, np.nan)
                if all_finite(f_new):
                    break
                cause = "non-finite derivative at the new state"
                h_abs *= self.min_factor
                continue
            cause = "error estimate above tolerance"
            h_abs *= max(self.min_factor, self.safety * err_norm ** (-1.0 / (self.error_order + 1)))
        if err_norm == 0.0:
            factor = self.max_factor
        else:
            factor = self.safety * err_norm ** (-self._alpha) * self._err_prev**self._beta
            factor = min(self.max_factor, max(self.min_factor, factor))
        if rejections > 1:  # no growth right after a rejection
            factor = min(factor, 1.0)
        self._err_prev = max(err_norm, 1e-4)
        self._h_abs = abs(h) * factor
        self.h_lambda = self._stiffness_estimate(f_new)
        self.t, self._y, self._f = t_new, y_new, f_new

    def _stiffness_estimate(self, f_new: np.ndarray) -> float:
        """h*rho = ||f_new - k_s|| / ||sum_j (b_j - a_sj) k_j|| (h cancels from y_new - Y_s)."""
        s = self.stiffness_stage
        if s is None:
            return math.nan
        dy = (self.B - self.A[s]) @ self._K
        den = float(np.linalg.norm(dy))
        return float(np.linalg.norm(f_new - self._K[s])) / den if den > 0 else 0.0


class CashKarpStepper(RungeKuttaStepper):
    """Cash & Karp (1990) 5(4) pair, as in Press et al. (1992) sec. 16.2; the paper's method."""

    method = "cash_karp"
    C = np.array([0, 1 / 5, 3 / 10, 3 / 5, 1, 7 / 8])
    A = np.array(
        [
            [0, 0, 0, 0, 0, 0],
            [1 / 5, 0, 0, 0, 0, 0],
            [3 / 40, 9 / 40, 0, 0, 0, 0],
            [3 / 10, -9 / 10, 6 / 5, 0, 0, 0],
            [-11 / 54, 5 / 2, -70 / 27, 35 / 27, 0, 0],
            [1631 / 55296, 175 / 512, 575 / 13824, 44275 / 110592, 253 / 4096, 0],
        ]
    )
    B = np.array([37 / 378, 0, 250 / 621, 125 / 594, 0, 512 / 1771])
    B_embedded = np.array([2825 / 27648, 0, 18575 / 48384, 13525 / 55296, 277 / 14336, 1 / 4])
    order = 5
    error_order = 4


class DormandPrinceStepper(RungeKuttaStepper):
    """Dormand & Prince (1980) 5(4) pair, 7 stages with FSAL (the last stage is f(y_new))."""

    method = "dopri5"
    C = np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1, 1])
    A = np.array(
        [
            [0, 0, 0, 0, 0, 0, 0],
            [1 / 5, 0, 0, 0, 0, 0, 0],
            [3 / 40, 9 / 40, 0, 0, 0, 0, 0],
            [44 / 45, -56 / 15, 32 / 9, 0, 0, 0, 0],
            [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0, 0, 0],
            [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0, 0],
            [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0],
        ]
    )
    B = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0])
    B_embedded = np.array(
        [5179 / 57600, 0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40]
    )
    order = 5
    error_order = 4


class ExplicitRungeKuttaParams(IntegratorParams):
    """Tolerances plus the step-size controller of the explicit Runge-Kutta integrators."""

    safety: float = Field(0.9, gt=0, lt=1, description="safety factor on the optimal step")
    min_factor: float = Field(0.2, gt=0, lt=1, description="smallest step-size ratio")
    max_factor: float = Field(10.0, gt=1, description="largest step-size ratio")
    pi_beta: float = Field(
        0.0, ge=0, lt=0.2, description="PI-control exponent on the previous error (0: off)"
    )


class ExplicitRungeKutta(Integrator):
    """An adaptive explicit Runge-Kutta integrator; ``stepper_class`` carries the tableau."""

    Params = ExplicitRungeKuttaParams
    convergence_knobs = CONVERGENCE_KNOBS
    stepper_class: ClassVar[type[RungeKuttaStepper]]

    def stepper(
        self, fun: RHS, t0: float, y0: np.ndarray, t_bound: float, first_step: float | None = None,
        jac=None, *, compiled: CompiledRate | None = None,
    ) -> RungeKuttaStepper:
        """A stepper from (t0, y0) towards t_bound with this integrator's parameters; with
        ``compiled`` (``fun`` in compiled code) the stages are swept there.

        ``jac`` is accepted for a uniform interface and ignored (explicit method)."""
        return self.stepper_class(fun, t0, y0, t_bound, first_step, compiled=compiled,
                                  **stepper_options(self.params))


class CashKarp(ExplicitRungeKutta):
    """Cash-Karp 5(4), the method of Gray & Bonnecaze (1998) after Press et al. (1992)."""

    name = "cash_karp"
    stepper_class = CashKarpStepper


class DormandPrince(ExplicitRungeKutta):
    """Dormand-Prince 5(4) (scipy's RK45, Hairer's DOPRI5)."""

    name = "dopri5"
    stepper_class = DormandPrinceStepper
