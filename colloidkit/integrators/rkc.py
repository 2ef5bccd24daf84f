"""Runge-Kutta-Chebyshev (RKC): an explicit, second-order, damped Chebyshev method whose
real stability interval grows as ~0.65 s^2 with the stage number s (Sommeijer, Shampine &
Verwer, J. Comput. Appl. Math. 88, 1998; Verwer, Sommeijer & Hundsdorfer, J. Comput. Phys.
201, 2004).

For problems whose stiff eigenvalues lie near the negative real axis (the lattice relaxing onto
its quasi-static path at low shear rates) it takes steps limited by accuracy, not stability, at
~sqrt(h rho) evaluations each. Being explicit it never solves a nonlinear system, so a state
with a symmetry keeps it to round-off (an implicit method's Newton iterates, built on a
finite-difference Jacobian, do not).

The spectral radius rho of the Jacobian sets s. It is refreshed every ``RHO_REFRESH`` steps
and after a rejection by a nonlinear power iteration on ``fun`` started from the previous
dominant direction (SSV's RKC does the same), which usually settles in two or three
evaluations; ``jac`` (a callable, e.g. the runner's finite-difference Jacobian), when given,
sets the first estimate and any that the power iteration fails to settle in
``POWER_ITERATIONS``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numba
import numpy as np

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
from colloidkit.integrators.rk import MIN_RELATIVE_STEP

#: Damping of the Chebyshev stability polynomial, w0 = 1 + DAMPING / s^2.
DAMPING = 2.0 / 13.0
#: Stability interval beta(s) ~ STABILITY_SLOPE * s^2 (damped polynomial, SSV 1998).
STABILITY_SLOPE = 0.653
#: Safety on the spectral radius estimate, and how often it is refreshed (accepted steps).
RHO_SAFETY = 1.2
RHO_REFRESH = 25
#: Power iterations per refresh before falling back on ``jac`` (if given; else at most 20).
POWER_ITERATIONS = 8
MAX_STAGES = 400
MAX_REJECTIONS = 50

Jacobian = Callable[[float, np.ndarray], np.ndarray]


def _chebyshev(s: int) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """w0 and T_j, T_j', T_j'' at w0 for j = 0..s (three-term recurrence)."""
    w0 = 1.0 + DAMPING / s**2
    t = np.zeros(s + 1)
    dt = np.zeros(s + 1)
    ddt = np.zeros(s + 1)
    t[0], t[1], dt[1] = 1.0, w0, 1.0
    for j in range(2, s + 1):
        t[j] = 2.0 * w0 * t[j - 1] - t[j - 2]
        dt[j] = 2.0 * t[j - 1] + 2.0 * w0 * dt[j - 1] - dt[j - 2]
        ddt[j] = 4.0 * dt[j - 1] + 2.0 * w0 * ddt[j - 1] - ddt[j - 2]
    return w0, t, dt, ddt


@functools.lru_cache(maxsize=MAX_STAGES)
def chebyshev_coefficients(s: int) -> tuple[np.ndarray, ...]:
    """(mu, nu, mu_tilde, gamma_tilde, c) of the damped s-stage RKC scheme, s >= 2 (cached,
    read-only).

    Stage j (2..s): Y_j = (1 - mu_j - nu_j) y + mu_j Y_{j-1} + nu_j Y_{j-2}
    + mu~_j h F(Y_{j-1}) + gamma~_j h F(y); Y_1 = y + mu~_1 h F(y). c_j: stage times / h.
    """
    w0, t, dt, ddt = _chebyshev(s)
    w1 = dt[s] / ddt[s]
    b = np.empty(s + 1)
    b[2:] = ddt[2:] / dt[2:] ** 2
    b[0] = b[1] = b[2]
    a = 1.0 - b * t
    mu = np.zeros(s + 1)
    nu = np.zeros(s + 1)
    mu_t = np.zeros(s + 1)
    gamma_t = np.zeros(s + 1)
    mu_t[1] = b[1] * w1
    for j in range(2, s + 1):
        mu[j] = 2.0 * b[j] * w0 / b[j - 1]
        nu[j] = -b[j] / b[j - 2]
        mu_t[j] = 2.0 * b[j] * w1 / b[j - 1]
        gamma_t[j] = -a[j - 1] * mu_t[j]
    c = np.zeros(s + 1)
    c[1] = mu_t[1]
    c[2:] = w1 * ddt[2:] / dt[2:]
    out = (mu, nu, mu_t, gamma_t, c)
    for x in out:
        x.setflags(write=False)
    return out


@numba.njit(cache=True)
def chebyshev_stage(y: np.ndarray, prev: np.ndarray, prev2: np.ndarray, fj: np.ndarray,
                    f0: np.ndarray, mu: float, nu: float, mu_h: float, gamma_h: float
                    ) -> np.ndarray:
    """One RKC stage: (1 - mu - nu) y + mu prev + nu prev2 + mu_h fj + gamma_h f0."""
    out = np.empty_like(y)
    c0 = 1.0 - mu - nu
    for i in range(y.size):
        out[i] = c0 * y[i] + mu * prev[i] + nu * prev2[i] + mu_h * fj[i] + gamma_h * f0[i]
    return out


@numba.njit(cache=True)
def chebyshev_sweep(rate, y: np.ndarray, f0: np.ndarray, h: float, mu: np.ndarray,
                    nu: np.ndarray, mu_t: np.ndarray, gamma_t: np.ndarray, s: int) -> np.ndarray:
    """Y_s, the last stage of the s-stage RKC recurrence from (y, f0 = rate(y)), for a compiled
    autonomous state rate ``rate`` (a ``KernelSpec``; the arithmetic of ``RKCStepper._trial``,
    s - 1 evaluations)."""
    prev2 = y
    prev = y + mu_t[1] * h * f0
    for j in range(2, s + 1):
        fj = rate(prev)
        prev2, prev = prev, chebyshev_stage(y, prev, prev2, fj, f0, mu[j], nu[j],
                                            mu_t[j] * h, gamma_t[j] * h)
    return prev


@numba.njit(cache=True)
def error_estimate(y: np.ndarray, y_new: np.ndarray, f0: np.ndarray, f_new: np.ndarray,
                   h: float) -> np.ndarray:
    """SSV's local error estimate (12 (y - y_new) + 6 h (f0 + f_new)) / 15."""
    out = np.empty_like(y)
    for i in range(y.size):
        out[i] = (12.0 * (y[i] - y_new[i]) + 6.0 * h * (f0[i] + f_new[i])) / 15.0
    return out


def stability_interval(s: int) -> float:
    """beta(s) = (1 + w0) / w1: the damped s-stage scheme is stable on [-beta(s), 0]
    (~STABILITY_SLOPE * s^2 for large s)."""
    w0, _, dt, ddt = _chebyshev(s)
    return (1.0 + w0) * ddt[s] / dt[s]


#: Largest h * rho any step may take (the MAX_STAGES-stage interval).
MAX_H_RHO = stability_interval(MAX_STAGES)


def stages_for(h_rho: float) -> int:
    """Stage number for h * rho: 2 + floor(sqrt(1 + 1.54 h rho)), one stage more than SSV's
    RKC code takes and two more than the stability interval needs, so that the stiff
    components are damped rather than merely bounded and stay out of the error estimate
    (Prothero-Robinson, stiffness 1e4, rtol 1e-6: 17766 evaluations against 36256 with SSV's
    choice). At least 3, at most MAX_STAGES."""
    return min(MAX_STAGES, 2 + int(math.sqrt(1.0 + 1.54 * max(h_rho, 0.0))))


class RKCStepper(BaseStepper):
    """Adaptive RKC with the SSV (1998) local error estimate
    (12 (y_n - y_{n+1}) + 6 h (F_n + F_{n+1})) / 15."""

    method = "rkc"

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
        compiled: CompiledRate | None = None,
    ) -> None:
        super().__init__(
            fun, t0, y0, t_bound, rtol=rtol, atol=atol, max_step=max_step, max_steps=max_steps,
            compiled=compiled,
        )
        self._jac = jac
        self._h_abs = self._start_explicit(first_step, 2)
        self._direction: np.ndarray | None = None
        self.spectral_radius = self._jacobian_rho() if jac is not None else self._estimate_rho()
        self._since_rho = 0
        self.stages = 0

    def _jacobian_rho(self) -> float:
        """RHO_SAFETY times the largest |eigenvalue| of ``jac``; its eigenvector starts the
        next power iteration."""
        J = np.asarray(self._jac(self.t, self._y.reshape(self._shape)), dtype=float)
        values, vectors = np.linalg.eig(J)
        k = int(np.argmax(np.abs(values)))
        self._direction = np.ascontiguousarray(np.real(vectors[:, k]) + np.imag(vectors[:, k]))
        return RHO_SAFETY * float(np.abs(values[k]))

    def _estimate_rho(self) -> float:
        """RHO_SAFETY times a power-iteration estimate of the largest |eigenvalue| of the
        Jacobian, from the last dominant direction (``jac`` if it does not settle)."""
        y, f = self._y, self._f
        v = self._direction
        if v is None or not np.any(v):
            v = f if np.any(f) else np.ones_like(y)
        eps = math.sqrt(np.finfo(float).eps) * max(float(np.linalg.norm(y)), 1.0)
        rho = 0.0
        for _ in range(POWER_ITERATIONS if self._jac is not None else 20):
            dv = v * (eps / max(float(np.linalg.norm(v)), 1e-300))
            w = self._fun(self.t, y + dv) - f
            new = float(np.linalg.norm(w)) / eps
            v = w if np.any(w) else v
            if rho and abs(new - rho) <= 0.01 * new:
                self._direction = v
                return RHO_SAFETY * new
            rho = new
        if self._jac is not None:
            return self._jacobian_rho()
        self._direction = v
        return RHO_SAFETY * rho

    def _trial(self, h: float) -> tuple[np.ndarray, int]:
        s = stages_for(abs(h) * self.spectral_radius)
        mu, nu, mu_t, gamma_t, c = chebyshev_coefficients(s)
        y, f0, t = self._y, self._f, self.t
        compiled = self.compiled
        if compiled is not None:  # the same recurrence, every stage in compiled code
            self.nfev += s - 1
            compiled.evaluations += s - 1
            return chebyshev_sweep(compiled.rate, y, f0, h, mu, nu, mu_t, gamma_t, s), s
        prev2, prev = y, y + mu_t[1] * h * f0
        for j in range(2, s + 1):
            fj = self._fun(t + c[j - 1] * h, prev)
            prev2, prev = prev, chebyshev_stage(y, prev, prev2, fj, f0, mu[j], nu[j],
                                                mu_t[j] * h, gamma_t[j] * h)
        return prev, s

    def _step_impl(self) -> None:
        if self._since_rho >= RHO_REFRESH:
            self.spectral_radius = self._estimate_rho()
            self._since_rho = 0
        h_abs = min(self._h_abs, self.max_step)
        h_min = MIN_RELATIVE_STEP * abs(self.t)
        cause = ""
        for _ in range(MAX_REJECTIONS):
            h_abs = min(h_abs, MAX_H_RHO / max(self.spectral_radius, 1e-300))
            if h_abs <= h_min:
                raise self._fail(f"step size underflow (last rejection: {cause})", h_abs)
            t_new = self.t + self.direction * h_abs
            if self.direction * (t_new - self.t_bound) > 0:
                t_new = self.t_bound
            h = t_new - self.t
            try:
                y_new, s = self._trial(h)
                f_new = self._fun(t_new, y_new)
            except FloatingPointError as exc:  # e.g. a trial stage with overlapping spheres
                cause = f"evaluation failed: {exc}"
                h_abs *= 0.1
                continue
            if not (all_finite(y_new) and all_finite(f_new)):
                cause = "non-finite derivative"
                h_abs *= 0.1
                continue
            err = scaled_error_norm(error_estimate(self._y, y_new, self._f, f_new, h),
                                    self._y, y_new, self.rtol, self.atol)
            factor = 10.0 if err == 0.0 else min(10.0, max(0.1, 0.8 * err ** (-1.0 / 3.0)))
            if err <= 1.0:
                self.t, self._y, self._f = t_new, y_new, f_new
                self._h_abs = abs(h) * factor
                self._since_rho += 1
                self.stages = s
                return
            cause = "error estimate above tolerance"
            h_abs = abs(h) * min(factor, 0.5)
            self.spectral_radius = self._estimate_rho()
            self._since_rho = 0
        raise self._fail(f"{MAX_REJECTIONS} rejected trial steps (last: {cause})", h_abs)


class RKC(Integrator):
    """Runge-Kutta-Chebyshev (explicit, order 2, extended real stability); for mildly to
    moderately stiff dissipative problems."""

    name = "rkc"
    Params = IntegratorParams
    convergence_knobs = CONVERGENCE_KNOBS

    def stepper(
        self, fun: RHS, t0: float, y0: np.ndarray, t_bound: float,
        first_step: float | None = None, jac: Jacobian | None = None, *,
        compiled: CompiledRate | None = None,
    ) -> RKCStepper:
        """A stepper from (t0, y0) towards t_bound; ``jac`` (optional) sets the spectral
        radius, otherwise a power iteration on ``fun`` does; with ``compiled`` (``fun`` in
        compiled code) the Chebyshev stages are swept there."""
        return RKCStepper(fun, t0, y0, t_bound, first_step, jac=jac, compiled=compiled,
                          **stepper_options(self.params))
