"""Polycrystal bounds, jumps and mixtures on curves with analytic answers."""

import math

import numpy as np
import pytest

from colloidkit_studies.polycrystal import (
    Grain,
    fold_angle,
    mixture_fraction,
    mixture_jump,
    orientation_weights,
    reuss,
    reuss_jump,
    reuss_vs_voigt,
    voigt,
    voigt_jump,
    voigt_stress,
)

RATES = np.geomspace(0.1, 10.0, 41)
#: the N-shaped curve tau = r^3 - 6 r^2 + 9.5 r: maximum and minimum at r = 2 -+ sqrt(5/6)
R1, R2 = 2.0 - math.sqrt(5.0 / 6.0), 2.0 + math.sqrt(5.0 / 6.0)


def n_curve(r):
    return r**3 - 6.0 * r**2 + 9.5 * r


def n_grain(extra=(R1, R2), rates=RATES):
    r = np.union1d(rates, extra)
    return Grain.from_samples(r, n_curve(r), "N")


def newtonian(eta, rates=RATES):
    return Grain.from_samples(rates, eta * rates, f"eta={eta}")


@pytest.mark.parametrize("theta, folded", [(0, 0), (30, 30), (-30, -30), (90, -30), (60, 0),
                                           (45, 15), (-40, -20), (150, 30), (10, 10),
                                           (-10, -10), (50, 10)])
def test_fcc111_angles_fold_onto_the_distinct_range(theta, folded):
    # period 120, mirror theta -> 60 - theta; +10 and -10 are different scenes
    assert fold_angle(theta) == pytest.approx(folded)


def test_orientation_weights_are_the_trapezoid_rule_on_an_even_grid():
    angles = np.arange(-30, 31, 5)
    w = orientation_weights(angles)
    assert w.sum() == pytest.approx(1.0)
    assert w[0] == w[-1] == pytest.approx(1 / 24) and w[1:-1] == pytest.approx(np.full(11, 1 / 12))
    assert orientation_weights([90, 0, 30]) == pytest.approx([0.25, 0.5, 0.25])
    with pytest.raises(ValueError, match="fold onto the same"):
        orientation_weights([0, 60])


def test_identical_grains_make_the_grain_under_both_bounds():
    g = n_grain()
    grains, w = [g, g, g], [0.2, 0.5, 0.3]
    assert voigt(np.vstack([g.stresses] * 3), w) == pytest.approx(g.stresses, rel=1e-12)
    tau = np.linspace(1.6, 3.0, 15)  # inside both branches' stresses
    for sweep in ("up", "down"):
        single, poly = reuss([g], [1.0], tau, sweep), reuss(grains, w, tau, sweep)
        assert poly.rates == pytest.approx(single.rates, rel=1e-12)
    jump = g.jump()
    assert voigt_jump(grains, w).ratio == pytest.approx(jump.ratio, rel=1e-8)
    assert reuss_jump(grains, w).ratio == pytest.approx(jump.ratio, rel=1e-12)


def test_two_newtonian_grains_give_arithmetic_and_harmonic_mean_viscosities():
    grains, w = [newtonian(2.0), newtonian(6.0)], [0.5, 0.5]
    stresses = np.vstack([g.stresses for g in grains])
    assert voigt(stresses, w) / RATES == pytest.approx(np.full(RATES.size, 4.0))
    tau = np.geomspace(1.0, 20.0, 9)
    for sweep in ("up", "down"):
        curve = reuss(grains, w, tau, sweep)
        assert curve.viscosities == pytest.approx(np.full(9, 3.0))  # 1 / (0.25 + 1/12)
        assert not curve.extrapolated.any()
        assert reuss_vs_voigt(grains, w, curve).reuss_le_voigt.all()
    assert voigt_jump(grains, w) is None and reuss_jump(grains, w) is None


def test_power_law_grains_of_one_exponent_keep_reuss_below_voigt():
    grains = [Grain.from_samples(RATES, c * RATES**0.4) for c in (0.8, 1.0, 1.5)]
    w = [0.3, 0.3, 0.4]
    curve = reuss(grains, w, np.geomspace(0.7, 1.9, 12), "up")  # every grain inside its data
    cmp = reuss_vs_voigt(grains, w, curve)
    assert cmp.rates.size == 12 and cmp.reuss_le_voigt.all()


def test_reuss_below_voigt_is_not_a_theorem_for_dissimilar_nonlinear_grains():
    r = np.array([1e-4, 1e-2, 1.0, 1.1])
    stiffening = Grain.from_samples(r, np.array([1e-4, 1e-2, 1.0, 100.0]))
    yielding = Grain.from_samples(r, 3.0 * r**0.1)
    curve = reuss([stiffening, yielding], [0.5, 0.5], np.array([2.0]), "up")
    cmp = reuss_vs_voigt([stiffening, yielding], [0.5, 0.5], curve)
    assert cmp.rates.size == 1 and not cmp.reuss_le_voigt[0]  # eta_R ~ 3.9 > eta_V ~ 3.2


def test_jump_of_an_n_shaped_curve_is_the_viscosity_ratio_at_its_extrema():
    exact = (n_curve(R1) / R1) / (n_curve(R2) / R2)
    g = n_grain()
    j = g.jump()
    assert (j.rate1, j.rate2) == pytest.approx((R1, R2), rel=1e-12) and j.resolved
    assert j.ratio == pytest.approx(exact, rel=1e-12)
    assert voigt_jump([g], [1.0]).ratio == pytest.approx(exact, rel=1e-8)
    coarse = n_grain(extra=())  # extrema between samples (12% apart): the nearest samples
    assert coarse.jump().ratio == pytest.approx(exact, rel=0.1)


def test_extrema_are_the_largest_fall_so_jitter_on_a_flat_top_is_skipped():
    rates = np.array([1.0, 2.0, 2.2, 2.4, 2.6, 4.0, 5.0, 6.0, 10.0])
    taus = np.array([1.0, 2.00, 1.99, 2.05, 2.02, 0.5, 0.52, 0.51, 2.0])
    g = Grain.from_samples(rates, taus)
    j = g.jump()  # not the first local maximum (2.00 at rate 2) nor the last minimum (0.51)
    assert (j.rate1, j.tau1, j.rate2, j.tau2) == (2.4, 2.05, 4.0, 0.5)
    low, high = g.branches
    assert low.rates.tolist() == [1.0, 2.0, 2.4] and high.rates.tolist() == [4.0, 6.0, 10.0]


def test_reuss_sweeps_take_the_low_branch_up_and_the_high_branch_down():
    g = n_grain()
    tau1, tau2 = n_curve(R1), n_curve(R2)
    tau = np.array([0.5 * tau2, 0.5 * (tau1 + tau2), 1.5 * tau1])
    up, down = reuss([g], [1.0], tau, "up"), reuss([g], [1.0], tau, "down")
    assert up.rates[1] < R1 < R2 < down.rates[1]  # bistable: the two branches
    assert up.rates[0] == down.rates[0] < R1 and up.rates[2] == down.rates[2] > R2


def test_bound_comparison_marks_where_a_grain_is_bistable_or_falling():
    grains, w = [newtonian(1.0), n_grain()], [0.5, 0.5]
    tau1, tau2 = n_curve(R1), n_curve(R2)
    tau = np.array([0.5 * tau2, 0.5 * (tau1 + tau2), 1.5 * tau1, 4.0])
    cmp = reuss_vs_voigt(grains, w, reuss(grains, w, tau, "down"))
    inside = (cmp.stresses >= tau2) & (cmp.stresses <= tau1)
    falling = (cmp.rates > R1) & (cmp.rates < R2)
    assert cmp.single_valued.tolist() == (~inside & ~falling).tolist()
    assert cmp.single_valued.any() and not cmp.single_valued.all()


def test_stresses_outside_a_grain_are_not_flowing_below_and_newtonian_above():
    g = newtonian(2.0)
    curve = reuss([g], [1.0], np.array([0.1, 1.0, 20.0, 40.0]), "up")
    assert curve.rates == pytest.approx([0.0, 0.5, 10.0, 20.0])
    assert curve.extrapolated.tolist() == [True, False, False, True]


def test_voigt_jump_of_a_mixture_with_a_newtonian_grain_matches_the_cubic():
    f, eta = 0.7, 1.0
    fine = np.geomspace(0.1, 10, 401)
    j = mixture_jump(newtonian(eta, fine), n_grain(rates=fine), f, "voigt")
    # f tau_N' + (1 - f) eta = 0: 3 f r^2 - 12 f r + 9.5 f + (1 - f) eta = 0
    root = math.sqrt(4.0 - (9.5 * f + (1 - f) * eta) / (3 * f))
    r1, r2 = 2.0 - root, 2.0 + root

    def tau(r):
        return f * n_curve(r) + (1 - f) * eta * r

    assert (j.rate1, j.rate2) == pytest.approx((r1, r2), rel=2e-3)
    assert j.ratio == pytest.approx((tau(r1) / r1) / (tau(r2) / r2), rel=2e-3)
    grains = [newtonian(eta), n_grain()]
    assert voigt_stress(grains, [1 - f, f], RATES) == pytest.approx(tau(RATES), rel=1e-3)


def test_reuss_mixture_fraction_solves_the_two_grain_formula():
    eta, target = 2.0, 1.3
    tau1, tau2 = n_curve(R1), n_curve(R2)
    # J(f) = (tau1/tau2) (f R2 + (1-f) tau2/eta) / (f R1 + (1-f) tau1/eta); J(0+) = 1
    exact = ((target - 1) * tau1 / eta
             / (tau1 / tau2 * R2 - target * R1 + (target - 1) * tau1 / eta))
    res = mixture_fraction(newtonian(eta), n_grain(), target, "reuss")
    assert res.fraction == pytest.approx(exact, rel=1e-8)
    assert res.jump.ratio == pytest.approx(target, rel=1e-8) and res.monotonic
    assert res.ratio_range[0] == pytest.approx(1.0)


@pytest.mark.parametrize("bound", ["voigt", "reuss"])
def test_mixture_fraction_rises_with_the_target_jump(bound):
    fcc1, fcc2 = newtonian(2.0), n_grain()
    top = fcc2.jump().ratio
    targets = 1.0 + (top - 1.0) * np.array([0.2, 0.4, 0.6, 0.8])
    fractions = [mixture_fraction(fcc1, fcc2, t, bound).fraction for t in targets]
    assert all(0.0 < f < 1.0 for f in fractions)
    assert np.all(np.diff(fractions) > 0)


def test_unreachable_targets_and_monotone_fcc2_give_none_with_a_reason():
    fcc1, fcc2 = newtonian(2.0), n_grain()
    res = mixture_fraction(fcc1, fcc2, 2.0 * fcc2.jump().ratio, "voigt")
    assert res.fraction is None and "never reaches" in res.reason
    res = mixture_fraction(fcc1, newtonian(3.0), 1.5, "reuss")
    assert res.fraction is None and "no stress maximum" in res.reason
