"""What every colloidkit stepper shares: tolerances, bookkeeping, the RHS wrapper, norms.

A stepper works internally on a flat float copy of y; the user's ``fun`` always sees y in the
shape it was given (e.g. the 3x3 lattice X) and may return dy/dt in that shape.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from collections.abc import Callable

import numba
import numpy as np
from pydantic import Field

from colloidkit.core.compiled import CompiledRate
from colloidkit.core.interfaces import Params, Stepper
from colloidkit.integrators.errors import IntegrationError

RHS = Callable[[float, np.ndarray], np.ndarray]


class IntegratorParams(Params):
    """Tolerances and limits shared by every integrator (time in the simulation's units)."""

    rtol: float = Field(1e-6, gt=0, description="relative tolerance per step")
    atol: float = Field(1e-9, gt=0, description="absolute tolerance per step (units of y)")
    max_step: float | None = Field(None, gt=0, description="largest step size (time units); "
                                   "None: no limit")
    max_steps: int = Field(10_000_000, gt=0, description="accepted steps before giving up")


#: What a work-precision study varies (``colloidkit.workflows.convergence``): the tolerances'
#: study values, their tight reference and the long-window reference's (whose discretisation
#: error stays far below its averaging error), and the methods compared at one tolerance.
CONVERGENCE_KNOBS: dict[str, dict] = {
    "rtol": {"values": (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9), "reference": 1e-10,
             "long_reference": 1e-8},
    "atol": {"values": (), "reference": 1e-13, "long_reference": 1e-11},
    "kind": {"values": ("cash_karp", "dopri5", "radau", "lsoda"), "with": {"rtol": 1e-7}},
}


def stepper_options(params: IntegratorParams) -> dict:
    """Params as stepper keyword arguments (``max_step: None`` becomes no limit)."""
    options = params.model_dump()
    if options.get("max_step") is None:
        options["max_step"] = math.inf
    return options


def rms_norm(x: np.ndarray) -> float:
    """Root-mean-square norm, the norm of the scaled error (Hairer, Norsett & Wanner II.4)."""
    return float(np.sqrt(np.mean(np.square(x))))


@numba.njit(cache=True)
def scaled_error_norm(err: np.ndarray, y: np.ndarray, y_new: np.ndarray, rtol: float,
                      atol: float) -> float:
    """rms_norm(err / (atol + rtol max(|y|, |y_new|))): the step-acceptance norm, compiled
    (the numpy expression costs ~20 us per step on a 20-entry state)."""
    total = 0.0
    for i in range(err.size):
        e = err[i] / (atol + rtol * max(abs(y[i]), abs(y_new[i])))
        total += e * e
    return math.sqrt(total / err.size)


@numba.njit(cache=True)
def all_finite(x: np.ndarray) -> bool:
    """True when no entry of x is inf or nan (compiled np.all(np.isfinite(x)))."""
    for v in x.ravel():
        if not math.isfinite(v):
            return False
    return True


class BaseStepper(Stepper):
    """Bookkeeping of one integration from (t0, y0) towards t_bound.

    Attributes: ``t``, ``y`` (a copy, in y0's shape), ``nfev`` (calls of ``fun``), ``n_steps``
    (accepted steps), ``h_last`` (size of the last accepted step, None before the first),
    ``method`` (registry name of the method taking the steps), ``compiled`` (the state rate
    in compiled code, ``colloidkit.core.compiled.CompiledRate``, or None: steppers that sweep
    their stages there do so, the others call ``fun``).
    """

    method: str

    def __init__(
        self,
        fun: RHS,
        t0: float,
        y0: np.ndarray,
        t_bound: float,
        *,
        rtol: float,
        atol: float,
        max_step: float,
        max_steps: int,
        compiled: CompiledRate | None = None,
    ) -> None:
        y0 = np.array(y0, dtype=float)  # always a copy
        self._user_fun = fun
        self.compiled = compiled
        self._shape = y0.shape
        self._y = y0.reshape(-1)
        self.t = float(t0)
        self.t_bound = float(t_bound)
        self.direction = 1.0 if self.t_bound >= self.t else -1.0
        self.rtol, self.atol = rtol, atol
        self.max_step, self.max_steps = max_step, max_steps
        self.nfev = 0
        self.n_steps = 0
        self.h_last: float | None = None

    @property
    def y(self) -> np.ndarray:
        """Current state, a fresh copy in the shape of y0."""
        return self._y.reshape(self._shape).copy()

    @property
    def finished(self) -> bool:
        """True once t has reached t_bound."""
        return self.t == self.t_bound

    def _fun(self, t: float, y: np.ndarray) -> np.ndarray:
        """The user's RHS on the flat state, counted in ``nfev``."""
        self.nfev += 1
        return np.asarray(self._user_fun(t, y.reshape(self._shape)), dtype=float).reshape(-1)

    def _fail(self, cause: str, h: float | None) -> IntegrationError:
        h_text = "n/a" if h is None else f"{h:.6g}"
        return IntegrationError(f"{self.method}: {cause} at t={self.t!r}, h={h_text}")

    def _start_explicit(self, first_step: float | None, error_order: int) -> float:
        """Evaluate f at the initial state into ``self._f`` (IntegrationError if non-finite) and
        return the first step size: ``first_step`` (> 0) or Hairer's choice for a method whose
        error estimate has order ``error_order``, clipped to max_step and the span."""
        self._f = self._fun(self.t, self._y)
        if not all_finite(self._f):
            raise self._fail("non-finite derivative at the initial state", first_step)
        if first_step is not None and not first_step > 0:
            raise ValueError(f"first_step must be > 0, got {first_step!r}")
        if first_step is None:
            first_step = select_initial_step(self._fun, self.t, self._y, self._f, self.direction,
                                             error_order, self.rtol, self.atol)
        span = abs(self.t_bound - self.t)
        return min(first_step, self.max_step, span) if span > 0 else first_step

    def step(self) -> None:
        """Take one accepted step; raise IntegrationError on failure."""
        if self.finished:
            raise self._fail("already at t_bound, no step left", self.h_last)
        if self.n_steps >= self.max_steps:
            raise self._fail(f"max_steps={self.max_steps} reached", self.h_last)
        t_old = self.t
        self._step_impl()
        self.h_last = abs(self.t - t_old)
        self.n_steps += 1

    def jump(self, y: np.ndarray, f: np.ndarray) -> bool:
        """Continue at the current t from state y with derivative f, as after an instantaneous
        kick, keeping the step size and what the method knows of the problem. False if this
        stepper keeps more history than (y, f) and cannot (the caller then restarts it)."""
        if not hasattr(self, "_f"):
            return False
        self._y = np.array(y, dtype=float).reshape(-1)
        self._f = np.array(f, dtype=float).reshape(-1)
        return True

    @abstractmethod
    def _step_impl(self) -> None:
        """Advance ``t`` and ``_y`` by one accepted step."""


def select_initial_step(
    fun: Callable[[float, np.ndarray], np.ndarray],
    t0: float,
    y0: np.ndarray,
    f0: np.ndarray,
    direction: float,
    error_order: int,
    rtol: float,
    atol: float,
) -> float:
    """Hairer's starting step size (Hairer, Norsett & Wanner I, sec. II.4), one extra RHS call."""
    scale = atol + np.abs(y0) * rtol
    d0, d1 = rms_norm(y0 / scale), rms_norm(f0 / scale)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    f1 = fun(t0 + direction * h0, y0 + direction * h0 * f0)
    d2 = rms_norm((f1 - f0) / scale) / h0
    if max(d1, d2) <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (error_order + 1))
    return min(100.0 * h0, h1)
