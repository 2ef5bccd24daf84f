"""Compiled right-hand sides: dy/dt and the stage sweeps of one integrator step in one call.

A plugin may offer, through the hook ``colloidkit_compiled_rate``, a ``CompiledRate`` for its
combination of potential and hydrodynamics: numba functions that evaluate the autonomous ODE
state rate (``colloidkit.model.scene``) inside compiled code and loop over the stages of a
Runge-Kutta-Chebyshev or explicit Runge-Kutta step there, instead of returning to Python for
every evaluation. It must give bit for bit what the component-by-component path gives (the
tests compare both); steppers use it when the right-hand side they are handed carries one as
``fun.compiled``, and every other right-hand side works as before.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass
class CompiledRate:
    """Compiled stage sweeps of an autonomous state rate f(y), and their evaluation count.

    ``sweep(y, f0, h, mu, nu, mu_t, gamma_t, s, args)`` returns the last stage Y_s of the
    s-stage RKC recurrence (``integrators.rkc.chebyshev_coefficients``; s - 1 evaluations);
    ``stages(y, h, A, K, n, args)`` fills K[j] = f(y + h sum_{i<j} A[j, i] K[i]) for
    j = 1 .. n-1 given K[0] (n - 1 evaluations). ``args`` are the X-independent data.
    """

    sweep: Callable
    stages: Callable
    args: tuple
    evaluations: int = 0

    def chebyshev_sweep(self, y: np.ndarray, f0: np.ndarray, h: float, mu: np.ndarray,
                        nu: np.ndarray, mu_t: np.ndarray, gamma_t: np.ndarray, s: int
                        ) -> np.ndarray:
        """Y_s of one RKC step of size h from (y, f0 = f(y))."""
        self.evaluations += s - 1
        return self.sweep(y, f0, h, mu, nu, mu_t, gamma_t, s, self.args)

    def runge_kutta_stages(self, y: np.ndarray, h: float, A: np.ndarray, K: np.ndarray,
                           n: int) -> None:
        """Stages 1 .. n-1 of an explicit Runge-Kutta step into K (K[0] = f(y) given)."""
        self.evaluations += n - 1
        self.stages(y, h, A, K, n, self.args)
