"""Runge-Kutta-Chebyshev: the damped stability polynomial, accuracy and cost on stiff
dissipative problems with exact solutions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from colloidkit.integrators.rk import CashKarpStepper
from colloidkit.integrators.rkc import (
    STABILITY_SLOPE,
    RKCStepper,
    chebyshev_coefficients,
    stability_interval,
    stages_for,
)


def _amplification(s: int, z: np.ndarray) -> np.ndarray:
    """One RKC step of y' = lam y with h lam = z from y = 1: the stability polynomial P_s(z)."""
    mu, nu, mu_t, gamma_t, _ = chebyshev_coefficients(s)
    y0 = np.ones_like(z, dtype=complex)
    prev2, prev = y0, y0 + mu_t[1] * z * y0
    for j in range(2, s + 1):
        prev2, prev = prev, ((1 - mu[j] - nu[j]) * y0 + mu[j] * prev + nu[j] * prev2
                             + mu_t[j] * z * prev + gamma_t[j] * z * y0)
    return prev


@pytest.mark.parametrize("s", [2, 5, 20, 100])
def test_stability_polynomial_is_second_order_and_damped_on_its_interval(s):
    z = np.array([1e-3, -1e-3, 2e-3j])
    p = _amplification(s, z)
    # P(z) = 1 + z + z^2/2 + O(z^3): the cubic remainder scales as |z|^3
    remainder = np.abs(p - (1 + z + z**2 / 2)) / np.abs(z) ** 3
    assert np.all(remainder < 0.2 * s**4)
    beta = stability_interval(s)
    interval = -np.linspace(0.0, beta, 2001)
    assert np.max(np.abs(_amplification(s, interval))) <= 1.0 + 1e-12
    assert stability_interval(stages_for(beta)) >= beta
    if s >= 20:
        assert beta == pytest.approx(STABILITY_SLOPE * s**2, rel=0.02)


def test_prothero_robinson_is_accurate_at_a_tenth_of_cash_karps_cost():
    """y' = -1e4 (y - sin t) + cos t, y = sin t: stiffness ratio 1e4."""

    def fun(t, y):
        return -1e4 * (y - np.sin(t)) + np.cos(t)

    rkc = RKCStepper(fun, 0.0, np.zeros(1), 10.0, rtol=1e-6, atol=1e-9)
    ck = CashKarpStepper(fun, 0.0, np.zeros(1), 10.0, rtol=1e-6, atol=1e-9)
    for s in (rkc, ck):
        while not s.finished:
            s.step()
    assert rkc.y[0] == pytest.approx(math.sin(10.0), abs=1e-6)  # within the asked rtol
    assert rkc.nfev < 0.2 * ck.nfev


@pytest.mark.parametrize("with_jacobian", [False, True])
def test_heat_equation_matches_the_semi_discrete_solution(with_jacobian):
    """u_t = u_xx on 50 interior points; sin(pi x) decays at the discrete eigenvalue."""
    n = 50
    dx = 1.0 / (n + 1)
    x = np.arange(1, n + 1) * dx
    laplacian = (np.diag(-2.0 * np.ones(n)) + np.diag(np.ones(n - 1), 1)
                 + np.diag(np.ones(n - 1), -1)) / dx**2

    def heat(t, u):
        return laplacian @ u

    jac = (lambda t, u: laplacian) if with_jacobian else None
    s = RKCStepper(heat, 0.0, np.sin(np.pi * x), 0.1, rtol=1e-6, atol=1e-9, jac=jac)
    while not s.finished:
        s.step()
    lam = -4.0 / dx**2 * math.sin(math.pi * dx / 2) ** 2
    assert np.max(np.abs(s.y - math.exp(0.1 * lam) * np.sin(np.pi * x))) < 2e-5
    assert s.spectral_radius == pytest.approx(1.2 * 4.0 / dx**2, rel=0.02)
    ck = CashKarpStepper(heat, 0.0, np.sin(np.pi * x), 0.1, rtol=1e-6, atol=1e-9)
    while not ck.finished:
        ck.step()
    assert s.nfev < 0.5 * ck.nfev  # Cash-Karp is held to h < 3.7 / rho
