"""Flow-curve analysis on curves with known answers."""

import math

import numpy as np
import pytest

from colloidkit.analysis.rheology import (
    plateau,
    refine_extremum,
    shear_thinning_bounds,
    stress_extrema,
)


def carreau(rate, eta0=4.4, eta_inf=2.25, lam=100.0):
    return eta_inf + (eta0 - eta_inf) / (1 + (lam * rate) ** 2)


def test_plateaus_of_a_two_plateau_curve():
    rates = np.geomspace(1e-5, 10, 25)
    eta = carreau(rates)
    low, high = plateau(rates, eta, "low"), plateau(rates, eta, "high")
    assert low.viscosity == pytest.approx(4.4, rel=0.01)
    assert high.viscosity == pytest.approx(2.25, rel=0.01)
    assert plateau(rates[8:14], eta[8:14], "low", tol=0.01) is None  # mid-thinning: none


def test_shear_thinning_bounds_bracket_the_transition():
    rates = np.geomspace(1e-5, 10, 200)
    start, end = shear_thinning_bounds(rates, carreau(rates), 4.4, 2.25, fraction=0.1)
    # Carreau with exponent 2: eta - eta_inf = 0.9 drop at (lam r)^2 = 1/9, 0.1 drop at 9
    assert start == pytest.approx(1 / 300, rel=0.02) and end == pytest.approx(3 / 100, rel=0.02)


def anomaly(rate):
    """sqrt-law branch up to a jump at rate 0.0033, then a Newtonian branch."""
    return 0.048 * math.sqrt(rate / 0.0033) if rate < 0.0033 else 0.017 * rate / 0.0055 + 0.0


def test_stress_extrema_found_on_grid_and_refined_on_a_jump():
    rates = np.geomspace(5e-4, 0.05, 9)
    taus = np.array([anomaly(r) for r in rates])
    ext = stress_extrema(rates, taus)
    assert ext is not None and rates[ext.i_max] < 0.0033 < rates[ext.i_min]
    i = ext.i_max
    rate, tau, evals = refine_extremum(anomaly, rates[i - 1], rates[i], rates[i + 1], "max",
                                       rel_tol=0.01, max_evals=20)
    assert rate == pytest.approx(0.0033, rel=0.02) and tau == pytest.approx(0.048, rel=0.02)
    assert evals <= 20
    assert stress_extrema(rates, rates * 2.0) is None  # monotonic: no extrema


def test_refine_smooth_maximum():
    def f(r):
        return -(math.log(r / 0.002)) ** 2 + 1.0

    rate, tau, _ = refine_extremum(f, 5e-4, 1e-3, 1e-2, "max", rel_tol=1e-3, max_evals=40)
    assert rate == pytest.approx(0.002, rel=2e-3) and tau == pytest.approx(1.0, abs=1e-5)


def test_anomaly_means_stress_falls_somewhere():
    from colloidkit.analysis.rheology import has_anomaly

    rates = np.array([1e-3, 3e-3, 1e-2])
    assert has_anomaly(rates, np.array([0.053, 0.007, 0.024]))  # falls from the first point
    assert not has_anomaly(rates, np.array([0.044, 0.062, 0.075]))


def _quasi_periodic_boundaries(ncycles: int):
    """Cycles of length 1 with tau(t) = 1 + 0.1 sin(t/2) + 0.05 sin(sqrt(2) t): mean 1."""
    from colloidkit.analysis.steady_state import Boundary
    from colloidkit.model.scene import NQ

    bounds = []
    for c in range(ncycles + 1):
        t = float(c)
        q = np.zeros(NQ)
        q[0] = t  # strain
        q[4] = (t - 0.2 * (np.cos(t / 2) - 1.0)
                - 0.05 / np.sqrt(2) * (np.cos(np.sqrt(2) * t) - 1.0))  # S12 integral
        q[9] = q[10] = t
        bounds.append(Boundary(t, q, 0.0))
    return bounds


def test_weighted_average_of_quasi_periodic_cycles_beats_the_plain_window():
    from colloidkit.analysis.steady_state import weighted_averages, window_averages

    errors = []
    for n in (80, 160, 240):
        bounds = _quasi_periodic_boundaries(n)
        weighted = weighted_averages(bounds)["shear_stress"] - 1.0
        plain = window_averages(bounds[0], bounds[-1])["shear_stress"] - 1.0
        assert abs(weighted) < 0.1 * abs(plain)
        errors.append(abs(weighted))
    # faster than any power: each longer window gains far more than the plain 1/n
    assert errors[1] < 0.1 * errors[0] and errors[2] < 0.1 * errors[1]


def test_unsteady_averages_use_the_second_half_with_a_conservative_spread():
    from colloidkit.analysis.steady_state import unsteady_averages

    avg, unc, ncyc = unsteady_averages(_quasi_periodic_boundaries(160))
    assert ncyc == 80
    err = abs(avg["shear_stress"] - 1.0)
    assert err < 1e-3 and err <= unc["shear_stress"] < 0.05
