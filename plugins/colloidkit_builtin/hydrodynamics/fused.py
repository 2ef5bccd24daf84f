"""The compiled state rate of a potential and a hydrodynamics model that both declare compiled
kernels (``colloidkit.core.compiled``): the plugin's ``colloidkit_compiled_rate``.

One call evaluates what ``Scene.instant`` computes component by component: n<xF> from the
potential's kernel, R_TE from the hydrodynamics' kernel and the flow algebra
(``colloidkit.model.flow_kernels.linear_flow_response``), with the same functions on the same
arrays, so dy/dt is identical to the last bit. The integrators sweep their stages over it
(``integrators.rk.runge_kutta_stages``, ``integrators.rkc.chebyshev_sweep``). Its ``args`` are
(potential, hydrodynamics, relaxation_basis, stress_controlled, control): the two kernel specs,
the constraint's relaxation basis and the flow.
"""

from __future__ import annotations

import warnings

import numpy as np

from colloidkit.core.compiled import CompiledRate, KernelSpec, kernel
from colloidkit.model.flow_kernels import linear_flow_response


@kernel
def state_rate(y: np.ndarray, args: tuple) -> np.ndarray:
    """dy/dt for y = [X.ravel(), Q] (``colloidkit.model.scene``); the hydrodynamics kernel's
    errors (OverlapError on contact) pass through."""
    potential, hydrodynamics, basis, stress_controlled, control = args
    x = np.ascontiguousarray(y[:9]).reshape(3, 3)
    _, nxf = potential(x)
    r5 = hydrodynamics(x)
    return linear_flow_response(r5, nxf, basis, stress_controlled, control, x)[6]


#: A generic test lattice (no symmetry, nearest neighbours ~3 a: inside the lubrication range).
CHECK_LATTICE = np.array([[3.0, 0.4, 0.2], [0.1, 3.1, 0.3], [0.2, -0.1, 2.9]])


def compiled_rate(potential, hydrodynamics, potential_kernel: KernelSpec,
                  hydrodynamics_kernel: KernelSpec, relaxation_basis: np.ndarray,
                  stress_controlled: bool, control: float) -> CompiledRate | None:
    """The CompiledRate of the components' kernels, checked bit for bit against the
    components at ``CHECK_LATTICE``.

    numba's disk cache does not notice edits to the functions ``state_rate`` calls by name, so a
    stale cache would silently compute old code: on a mismatch it is recompiled and checked
    again, and if it still differs the components are used, with a warning.
    """
    args = (potential_kernel, hydrodynamics_kernel,
            np.ascontiguousarray(relaxation_basis, dtype=float), bool(stress_controlled),
            float(control))
    rate = KernelSpec(state_rate, args)
    y = np.concatenate([CHECK_LATTICE.ravel(), np.zeros(11)])
    _, nxf = potential.energy_and_stress(CHECK_LATTICE)
    r5 = np.ascontiguousarray(hydrodynamics.resistance(CHECK_LATTICE), dtype=float)
    expected = linear_flow_response(r5, np.ascontiguousarray(nxf, dtype=float), args[2],
                                    args[3], args[4], CHECK_LATTICE)[6]
    if not np.array_equal(rate(y), expected):
        state_rate.dispatcher.recompile()
        if not np.array_equal(rate(y), expected):
            warnings.warn("the compiled state rate differs from the components' (stale numba "
                          "cache?); using the components", RuntimeWarning, stacklevel=2)
            return None
    return CompiledRate(rate)
