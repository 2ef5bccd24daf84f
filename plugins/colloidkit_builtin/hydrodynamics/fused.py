"""Compiled state rate of a lattice-sum potential with Ewald hydrodynamics (far field or full
Stokesian dynamics), and the stage sweeps built on it (``colloidkit.core.compiled``).

One call evaluates what ``Scene.instant`` computes component by component: the lattice sums
(``electrostatics.kernels.converged_sum``), R_TE (``stokesian_kernels``) and the flow algebra
(``colloidkit.model.flow_kernels.linear_flow_response``), with the same functions on the same
arrays, so dy/dt is identical to the last bit. ``args`` = (potential, ewald, lubricated,
lubrication, relaxation_basis, stress_controlled, control): the potential's (code, kappa,
log tolerance, tail coefficients), the X-independent Ewald arguments, whether the lubrication
correction is added, its X-independent arguments (cutoff and tables), the constraint's
relaxation basis and the flow.
"""

from __future__ import annotations

import warnings

import numba
import numpy as np

from colloidkit.core.compiled import CompiledRate
from colloidkit.integrators.base import all_finite
from colloidkit.integrators.rk import add_combination
from colloidkit.integrators.rkc import chebyshev_stage
from colloidkit.model.flow_kernels import linear_flow_response
from colloidkit_builtin.electrostatics.kernels import converged_sum
from colloidkit_builtin.hydrodynamics.stokesian import ORIGIN, OverlapError, lubrication_tables
from colloidkit_builtin.hydrodynamics.stokesian_kernels import (
    far_field_resistance_te,
    stokesian_resistance_te,
)


@numba.njit(cache=True)
def state_rate(y: np.ndarray, args: tuple) -> np.ndarray:
    """dy/dt for y = [X.ravel(), Q] (``colloidkit.model.scene``); OverlapError on contact."""
    potential, ewald, lubricated, lubrication, basis, stress_controlled, control = args
    code, kappa, log_tol, coef = potential
    x = np.ascontiguousarray(y[:9]).reshape(3, 3)
    _, nxf, _, _ = converged_sum(code, kappa, log_tol, coef, x, False)
    if lubricated:
        r5, r_min = stokesian_resistance_te(x, ORIGIN, *ewald, *lubrication)
        if r_min <= 2.0:
            raise OverlapError("spheres overlap in a trial stage: centre distance <= 2")
    else:
        r5 = far_field_resistance_te(x, ORIGIN, *ewald)
    return linear_flow_response(r5, nxf, basis, stress_controlled, control, x)[6]


@numba.njit(cache=True)
def chebyshev_sweep(y, f0, h, mu, nu, mu_t, gamma_t, s, args):
    """Last stage of the s-stage RKC recurrence (same arithmetic as ``RKCStepper._trial``)."""
    prev2 = y
    prev = y + mu_t[1] * h * f0
    for j in range(2, s + 1):
        fj = state_rate(prev, args)
        prev2, prev = prev, chebyshev_stage(y, prev, prev2, fj, f0, mu[j], nu[j],
                                            mu_t[j] * h, gamma_t[j] * h)
    return prev


@numba.njit(cache=True)
def runge_kutta_stages(y, h, A, K, n, args):
    """K[j] = f(y + h sum_{i<j} A[j, i] K[i]), j = 1 .. n-1 (same arithmetic as ``rk_step``);
    stops after a non-finite stage (the caller checks K)."""
    for j in range(1, n):
        K[j] = state_rate(add_combination(y, h, A[j], K, j), args)
        if not all_finite(K[j]):
            return


#: A generic test lattice (no symmetry, nearest neighbours ~3 a: inside the lubrication range).
CHECK_LATTICE = np.array([[3.0, 0.4, 0.2], [0.1, 3.1, 0.3], [0.2, -0.1, 2.9]])


def compiled_rate(potential, hydrodynamics, relaxation_basis: np.ndarray,
                  stress_controlled: bool, control: float) -> CompiledRate | None:
    """The CompiledRate of a ``LatticeSumPotential`` with ``FarField`` or ``Stokesian``, checked
    bit for bit against the components at ``CHECK_LATTICE``.

    numba's disk cache does not notice edits to the kernels called from here, so a stale cache
    would silently compute the old kernels: on a mismatch the functions are recompiled and
    checked again, and if they still differ the components are used, with a warning.
    """
    ewald, lubrication = hydrodynamics.kernel_arguments()
    lubricated = lubrication is not None
    if not lubricated:  # unused, but one argument type keeps one compiled signature
        lubrication = (4.0, *lubrication_tables())
    args = (potential.kernel_arguments(), ewald, lubricated, lubrication,
            np.ascontiguousarray(relaxation_basis, dtype=float), bool(stress_controlled),
            float(control))
    y = np.concatenate([CHECK_LATTICE.ravel(), np.zeros(11)])
    _, nxf = potential.energy_and_stress(CHECK_LATTICE)
    r5 = np.ascontiguousarray(hydrodynamics.resistance(CHECK_LATTICE), dtype=float)
    expected = linear_flow_response(r5, np.ascontiguousarray(nxf, dtype=float), args[4],
                                    args[5], args[6], CHECK_LATTICE)[6]
    if not np.array_equal(state_rate(y, args), expected):
        for function in (state_rate, chebyshev_sweep, runge_kutta_stages):
            function.recompile()
        if not np.array_equal(state_rate(y, args), expected):
            warnings.warn("the compiled state rate differs from the components' (stale numba "
                          "cache?); using the components", RuntimeWarning, stacklevel=2)
            return None
    return CompiledRate(chebyshev_sweep, runge_kutta_stages, args)
