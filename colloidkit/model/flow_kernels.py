"""numba kernels of one right-hand-side evaluation (the algebra of eqs. 8, 11-13 and 17).

Pure functions on arrays; ``colloidkit.model.scene.Scene.instant`` calls them around the
plugins (potential, hydrodynamics, constraint). Tensors are 3x3, 5-vectors and 5x5 maps use
the orthonormal basis of ``colloidkit.geometry.tensors``.
"""

from __future__ import annotations

import numba
import numpy as np

from colloidkit.geometry.tensors import VEC5

_VEC5 = np.ascontiguousarray(VEC5)
#: 5-vector of sym(e1 e2^T), the unit simple shear.
_SHEAR5 = np.ascontiguousarray(VEC5[:, 1] * 0.5 + VEC5[:, 3] * 0.5)


@numba.njit(cache=True)
def _to_vec5(a: np.ndarray) -> np.ndarray:
    out = np.zeros(5)
    for k in range(5):
        acc = 0.0
        for m in range(9):
            acc += _VEC5[k, m] * a[m // 3, m % 3]
        out[k] = acc
    return out


@numba.njit(cache=True)
def _from_vec5(v: np.ndarray) -> np.ndarray:
    out = np.zeros((3, 3))
    for m in range(9):
        acc = 0.0
        for k in range(5):
            acc += _VEC5[k, m] * v[k]
        out[m // 3, m % 3] = acc
    return out


@numba.njit(cache=True)
def electrostatic_rate_of_strain(resistance: np.ndarray, nxf: np.ndarray) -> np.ndarray:
    """E^xF = R_TE^-1 : n<xF> (eq. 12), 3x3 symmetric traceless."""
    return _from_vec5(np.linalg.solve(resistance, _to_vec5(nxf)))


@numba.njit(cache=True)
def linear_relaxation(resistance: np.ndarray, nxf: np.ndarray, relaxation_basis: np.ndarray
                      ) -> np.ndarray:
    """relaxation(E^xF) for a linear constraint: sum_k e_k relaxation_basis[k], with
    e = R_TE^-1 n<xF> the 5-vector of E^xF (eq. 12) and relaxation_basis[k] (5x3x3) the
    constraint's image of basis tensor k."""
    e = np.linalg.solve(resistance, _to_vec5(nxf))
    out = np.zeros((3, 3))
    for k in range(5):
        for i in range(3):
            for j in range(3):
                out[i, j] += e[k] * relaxation_basis[k, i, j]
    return out


@numba.njit(cache=True)
def linear_flow_response(resistance: np.ndarray, nxf: np.ndarray, relaxation_basis: np.ndarray,
                         stress_controlled: bool, control: float, lattice: np.ndarray):
    """``flow_response`` for a linear constraint given by ``relaxation_basis`` (see
    ``linear_relaxation``): eqs. 12-13 and 7-17 in one compiled call."""
    relaxation = linear_relaxation(resistance, nxf, relaxation_basis)
    return flow_response(resistance, nxf, relaxation, stress_controlled, control, lattice)


@numba.njit(cache=True)
def flow_response(resistance: np.ndarray, nxf: np.ndarray, relaxation: np.ndarray,
                  stress_controlled: bool, control: float, lattice: np.ndarray):
    """Shear rate, G, S, T, Phi, dV/dt and dy/dt for G = rate e1 e2^T + relaxation
    (eqs. 7, 8, 11, 17).

    ``control`` is the shear rate, or with ``stress_controlled`` the shear stress S12 (S is
    affine in the rate, so the rate meeting it is found exactly).
    Returns (rate, G, S, T, Phi = T:E, dV/dt = -n<xF>:E, dy/dt), dy/dt of the ODE state
    y = [X.ravel(), Q] (``colloidkit.model.scene``): (G X).ravel(), then the rates of
    QUADRATURES in their order.
    """
    relax5 = _to_vec5(relaxation)
    t_relax = resistance @ relax5
    t_shear = resistance @ _SHEAR5
    s12 = 1.0 / np.sqrt(2.0)  # T12 = s12 * t[0] on this basis
    if stress_controlled:
        rate = (control - (s12 * t_relax[0] - nxf[0, 1])) / (s12 * t_shear[0])
    else:
        rate = control
    g = relaxation.copy()
    g[0, 1] += rate
    t5 = rate * t_shear + t_relax
    e5 = rate * _SHEAR5 + relax5
    hyd = _from_vec5(t5)
    stress = hyd - nxf
    dissipation = 0.0
    for k in range(5):
        dissipation += t5[k] * e5[k]
    energy_rate = 0.0
    for i in range(3):
        for j in range(3):
            energy_rate -= nxf[i, j] * 0.5 * (g[i, j] + g[j, i])
    dy = np.empty(20)
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for m in range(3):
                acc += g[i, m] * lattice[m, j]
            dy[3 * i + j] = acc
    # QUADRATURES: strain, S11, S22, S33, S12, S13, S23, T12, tau_el, W, Phi
    dy[9] = rate
    dy[10], dy[11], dy[12] = stress[0, 0], stress[1, 1], stress[2, 2]
    dy[13], dy[14], dy[15] = stress[0, 1], stress[0, 2], stress[1, 2]
    dy[16] = hyd[0, 1]
    dy[17] = -nxf[0, 1]
    dy[18] = dissipation + energy_rate
    dy[19] = dissipation
    return rate, g, stress, hyd, dissipation, energy_rate, dy
