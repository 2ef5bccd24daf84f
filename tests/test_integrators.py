"""Integrators: tableau order conditions, convergence, error control, stiffness switching."""

from __future__ import annotations

import math

import numpy as np
import pluggy
import pytest
from pydantic import ValidationError
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from colloidkit.core import hookspecs
from colloidkit.core.compiled import CompiledRate, KernelSpec, kernel
from colloidkit.integrators import (
    Auto,
    CashKarp,
    CashKarpStepper,
    DormandPrinceStepper,
    IntegrationError,
    Radau,
    hermite_interpolate,
    plugin,
)
from colloidkit.integrators.rk import rk_step

RK_STEPPERS = [CashKarpStepper, DormandPrinceStepper]


def registered_integrators() -> dict[str, type]:
    pm = pluggy.PluginManager(hookspecs.PROJECT)
    pm.add_hookspecs(hookspecs)
    pm.register(plugin)
    return {cls.name: cls for group in pm.hook.colloidkit_register_integrators() for cls in group}


ALL = registered_integrators()


# ---------------------------------------------------------------- Butcher trees and tableaux
def rooted_trees(order: int) -> list[tuple]:
    """Rooted trees with ``order`` nodes, each a sorted tuple of its subtrees."""
    if order == 1:
        return [()]
    trees = set()
    for parts in _partitions(order - 1):
        choices = [rooted_trees(p) for p in parts]
        for combo in _products(choices):
            trees.add(tuple(sorted(combo)))
    return sorted(trees)


def _partitions(n: int, largest: int | None = None) -> list[tuple[int, ...]]:
    largest = n if largest is None else largest
    if n == 0:
        return [()]
    return [(k, *rest) for k in range(min(n, largest), 0, -1) for rest in _partitions(n - k, k)]


def _products(choices: list[list[tuple]]) -> list[tuple]:
    if not choices:
        return [()]
    return [(t, *rest) for t in choices[0] for rest in _products(choices[1:])]


def tree_order(tree: tuple) -> int:
    return 1 + sum(tree_order(child) for child in tree)


def tree_density(tree: tuple) -> int:
    return tree_order(tree) * math.prod(tree_density(child) for child in tree)


def stage_weights(tree: tuple, A: np.ndarray) -> np.ndarray:
    """Phi_i(tree): elementwise product over the children of A @ Phi(child)."""
    phi = np.ones(len(A))
    for child in tree:
        phi = phi * (A @ stage_weights(child, A))
    return phi


def order_defects(A: np.ndarray, b: np.ndarray, order: int) -> list[float]:
    """|b . Phi(t) - 1/gamma(t)| for every rooted tree t with at most ``order`` nodes."""
    return [
        abs(b @ stage_weights(t, A) - 1.0 / tree_density(t))
        for q in range(1, order + 1)
        for t in rooted_trees(q)
    ]


def test_tree_enumeration_counts_1_1_2_4_9_trees():
    assert [len(rooted_trees(q)) for q in range(1, 6)] == [1, 1, 2, 4, 9]


@pytest.mark.parametrize("cls", RK_STEPPERS)
def test_tableau_rows_of_A_sum_to_nodes_C(cls):
    assert np.allclose(cls.A.sum(axis=1), cls.C, atol=1e-15, rtol=0)
    assert np.allclose(np.triu(cls.A), 0.0)  # explicit


@pytest.mark.parametrize("cls", RK_STEPPERS)
def test_fifth_order_weights_satisfy_all_17_conditions_to_order_5(cls):
    defects = order_defects(cls.A, cls.B, cls.order)
    assert len(defects) == 17
    assert max(defects) < 1e-14


@pytest.mark.parametrize("cls", RK_STEPPERS)
def test_embedded_weights_are_fourth_order_but_not_fifth(cls):
    assert max(order_defects(cls.A, cls.B_embedded, cls.error_order)) < 1e-14
    assert max(order_defects(cls.A, cls.B_embedded, cls.error_order + 1)) > 1e-4


def test_fsal_detected_for_dormand_prince_only():
    assert DormandPrinceStepper.fsal and not CashKarpStepper.fsal
    assert DormandPrinceStepper.stability_boundary == pytest.approx(3.3066, abs=2e-3)


# ---------------------------------------------------------------- test problems
KEPLER_E = 0.5


def kepler(t: float, y: np.ndarray) -> np.ndarray:
    q, p = y[:2], y[2:]
    return np.concatenate([p, -q / np.linalg.norm(q) ** 3])


def kepler_y0() -> np.ndarray:
    e = KEPLER_E
    return np.array([1 - e, 0.0, 0.0, math.sqrt((1 + e) / (1 - e))])


KEPLER_PERIOD = 2 * math.pi  # semi-major axis 1: the orbit closes on itself


def fixed_step_error(cls, weights: np.ndarray, n: int, reference: np.ndarray) -> float:
    """Kepler error at t = 5 (an eccentric, non-closing arc) in n equal steps with ``weights``."""
    y, t, h = kepler_y0(), 0.0, 5.0 / n
    K = np.empty((cls.n_stages, 4))
    for _ in range(n):
        y, _err = rk_step(kepler, t, y, kepler(t, y), h, cls.A, weights, cls.C, cls.E, False, K)
        t += h
    return float(np.max(np.abs(y - reference)))


@pytest.mark.parametrize("cls", RK_STEPPERS)
def test_fixed_step_convergence_order_is_5_and_embedded_is_4_on_kepler(cls):
    reference = solve_ivp(
        kepler, (0.0, 5.0), kepler_y0(), method="DOP853", rtol=1e-13, atol=1e-16
    ).y[:, -1]
    for weights, expected, ns in [
        (cls.B, cls.order, (100, 400)),
        (cls.B_embedded, cls.error_order, (400, 1600)),
    ]:
        e_coarse, e_fine = (fixed_step_error(cls, weights, n, reference) for n in ns)
        assert math.log(e_coarse / e_fine) / math.log(4) == pytest.approx(expected, abs=0.25)


def run(stepper) -> None:
    while not stepper.finished:
        stepper.step()


@pytest.mark.parametrize("name", ["cash_karp", "dopri5", "auto"])
@pytest.mark.parametrize("rtol", [1e-6, 1e-8, 1e-10])
def test_global_error_of_linear_problems_within_3_rtol(name, rtol):
    """Harmonic oscillator over one period (atol = 1e-3 rtol) and y' = -y to t = 5 (relative)."""
    cls = ALL[name]
    s = cls(cls.Params(rtol=rtol, atol=rtol * 1e-3)).stepper(
        lambda t, y: np.array([y[1], -y[0]]), 0.0, np.array([1.0, 0.0]), 2 * math.pi
    )
    run(s)
    assert np.max(np.abs(s.y - [1.0, 0.0])) < 3 * rtol
    s = cls(cls.Params(rtol=rtol, atol=1e-14)).stepper(lambda t, y: -y, 0.0, np.ones(3), 5.0)
    run(s)
    assert np.max(np.abs(s.y / math.exp(-5.0) - 1.0)) < 3 * rtol


@pytest.mark.parametrize("name", ["cash_karp", "dopri5"])
def test_global_error_of_eccentric_kepler_orbit_is_proportional_to_rtol(name):
    """Per-step control does not bound the phase error growing along an e = 0.5 orbit: after one
    period the error is ~60-180 rtol (as scipy's RK45), but it scales with rtol."""
    cls = ALL[name]
    ratios = []
    for rtol in (1e-6, 1e-8, 1e-10):
        s = cls(cls.Params(rtol=rtol, atol=rtol * 1e-3)).stepper(
            kepler, 0.0, kepler_y0(), KEPLER_PERIOD
        )
        run(s)
        ratios.append(np.max(np.abs(s.y - kepler_y0())) / rtol)
    assert max(ratios) < 300 and max(ratios) / min(ratios) < 3


@pytest.mark.parametrize("cls", RK_STEPPERS)
def test_local_error_estimate_bounds_true_local_error(cls):
    """At 20 states around the orbit and h = 0.05, 0.02 the estimate is over twice the true
    error of the propagated (5th-order) solution and within 30% of the embedded solution's."""
    K = np.empty((cls.n_stages, 4))
    s = cls(kepler, 0.0, kepler_y0(), KEPLER_PERIOD, rtol=1e-12, atol=1e-14)
    states = []
    while not s.finished:
        s.step()
        states.append((s.t, s.y))
    for t, y in states[:: max(1, len(states) // 20)]:
        for h in [0.05, 0.02]:
            y_new, err = rk_step(
                kepler, t, y, kepler(t, y), h, cls.A, cls.B, cls.C, cls.E, cls.fsal, K
            )
            ref = cls(kepler, t, y, t + h, rtol=1e-13, atol=1e-15)
            run(ref)
            true_error = np.linalg.norm(y_new - ref.y)
            estimate = np.linalg.norm(err)
            assert true_error < 0.5 * estimate
            embedded_error = np.linalg.norm(y_new - err - ref.y)
            assert 0.7 < estimate / embedded_error < 1.3


@pytest.mark.parametrize("cls", RK_STEPPERS)
def test_adaptive_steps_keep_true_local_error_within_tolerance(cls):
    rtol, atol = 1e-7, 1e-10
    s = cls(kepler, 0.0, kepler_y0(), KEPLER_PERIOD, rtol=rtol, atol=atol)
    worst = 0.0
    while not s.finished:
        t, y = s.t, s.y
        s.step()
        ref = cls(kepler, t, y, s.t, rtol=1e-13, atol=1e-15)
        run(ref)
        scale = atol + rtol * np.maximum(np.abs(y), np.abs(s.y))
        worst = max(worst, float(np.sqrt(np.mean(((s.y - ref.y) / scale) ** 2))))
    assert worst < 1.0


# ---------------------------------------------------------------- common stepper contract
@pytest.mark.parametrize("name", sorted(ALL))
def test_last_step_lands_exactly_on_t_bound_and_never_beyond(name):
    cls = ALL[name]
    t_bound = 2.7182818284590455
    s = cls().stepper(lambda t, y: -y, 0.0, np.ones(2), t_bound)
    times = []
    while not s.finished:
        s.step()
        times.append(s.t)
    assert times[-1] == t_bound and max(times) == t_bound
    assert np.all(np.diff(times) > 0)
    with pytest.raises(IntegrationError, match="t_bound"):
        s.step()


@pytest.mark.parametrize("name", sorted(ALL))
def test_backward_integration_lands_on_t_bound(name):
    """Global error ~ steps x local tolerance: ~10 steps at order 5, ~200 at rkc's order 2."""
    s = ALL[name](ALL[name].Params(rtol=1e-8)).stepper(lambda t, y: -y, 1.0, np.ones(1), 0.0)
    run(s)
    assert s.t == 0.0 and s.y[0] == pytest.approx(math.e, rel=1e-5 if name == "rkc" else 1e-6)


def test_pi_controller_keeps_accuracy_on_kepler():
    params = CashKarp.Params(rtol=1e-8, atol=1e-11, pi_beta=0.04)
    s = CashKarp(params).stepper(kepler, 0.0, kepler_y0(), KEPLER_PERIOD)
    run(s)
    assert np.max(np.abs(s.y - kepler_y0())) < 300 * params.rtol


def test_auto_on_nonstiff_kepler_is_plain_cash_karp():
    runs = [cls().stepper(kepler, 0.0, kepler_y0(), KEPLER_PERIOD) for cls in (Auto, CashKarp)]
    for s in runs:
        run(s)
    auto, explicit = runs
    assert auto.method == "cash_karp" and auto.n_switches == 0
    assert auto.nfev == explicit.nfev and np.array_equal(auto.y, explicit.y)


@pytest.mark.parametrize("name", sorted(ALL))
def test_max_step_limits_every_step(name):
    cls = ALL[name]
    s = cls(cls.Params(max_step=0.05)).stepper(lambda t, y: -y, 0.0, np.ones(1), 1.0)
    run(s)
    assert s.n_steps >= 20


@pytest.mark.parametrize("name", sorted(ALL))
def test_matrix_lattice_linear_flow_matches_matrix_exponential(name):
    """dX/dt = G X with constant G (simple shear plus extension): X(t) = expm(G t) X0."""
    G = np.array([[0.1, 1.0, 0.0], [0.0, -0.05, 0.0], [0.0, 0.2, -0.05]])
    X0 = np.array([[1.0, 0.5, 0.0], [0.0, 1.0, 0.3], [0.2, 0.0, 1.0]])
    cls = ALL[name]
    s = cls(cls.Params(rtol=1e-9, atol=1e-12)).stepper(lambda t, X: G @ X, 0.0, X0, 3.0)
    run(s)
    assert s.y.shape == (3, 3)
    assert np.allclose(s.y, expm(3.0 * G) @ X0, rtol=1e-6, atol=1e-8)
    assert s.nfev > 0 and s.h_last > 0 and s.method in ALL


@pytest.mark.parametrize("name", sorted(ALL))
def test_y_is_a_copy_of_y0(name):
    y0 = np.ones(2)
    s = ALL[name]().stepper(lambda t, y: -y, 0.0, y0, 1.0)
    s.step()
    s.y[0] = 99.0
    assert y0[0] == 1.0 and s.y[0] != 99.0


def test_first_step_is_used_when_accurate_enough():
    s = CashKarp().stepper(lambda t, y: -y, 0.0, np.ones(1), 1.0, first_step=1e-3)
    s.step()
    assert s.h_last == pytest.approx(1e-3)
    restarted = CashKarp().stepper(lambda t, y: -y, s.t, s.y, 1.0, first_step=s.h_last)
    restarted.step()
    assert restarted.h_last == pytest.approx(1e-3)


@pytest.mark.parametrize("name", sorted(ALL))
def test_nonfinite_rhs_raises_integration_error_naming_t(name):
    def blows_up(t, y):
        return np.full_like(y, np.nan) if t > 0.5 else -y

    s = ALL[name]().stepper(blows_up, 0.0, np.ones(2), 2.0)
    with pytest.raises(IntegrationError, match=r"t=0\.[45]\d*.*non-finite|non-finite.*t=0\.[45]"):
        run(s)


@pytest.mark.parametrize("name", sorted(ALL))
def test_nonfinite_initial_derivative_raises_at_t0(name):
    s_factory = ALL[name]()
    with pytest.raises(IntegrationError, match=r"non-finite.*t=0\.0"):
        s = s_factory.stepper(lambda t, y: np.full_like(y, np.inf), 0.0, np.ones(2), 1.0)
        s.step()


def test_max_steps_raises():
    s = CashKarp(CashKarp.Params(max_steps=3)).stepper(lambda t, y: -y, 0.0, np.ones(1), 100.0)
    with pytest.raises(IntegrationError, match="max_steps=3"):
        run(s)


# ---------------------------------------------------------------- stiffness
def robertson(t: float, y: np.ndarray) -> np.ndarray:
    y1, y2, y3 = y
    return np.array(
        [-0.04 * y1 + 1e4 * y2 * y3, 0.04 * y1 - 1e4 * y2 * y3 - 3e7 * y2**2, 3e7 * y2**2]
    )


@pytest.mark.parametrize("factor, gain", [(1.0, 30), (1e-3, 20)])
def test_auto_solves_stiff_robertson_with_far_fewer_rhs_calls_than_cash_karp(factor, gain):
    """Robertson to t = 10: the switch pays ~40x at the same rtol in the implicit phase and
    still ~26x with the default implicit phase 1000x tighter (stiff_tolerance_factor)."""
    params = dict(rtol=1e-6, atol=1e-10)
    y0, t_end = np.array([1.0, 0.0, 0.0]), 10.0
    explicit = CashKarp(CashKarp.Params(**params)).stepper(robertson, 0.0, y0, t_end)
    auto = Auto(Auto.Params(**params, stiff_method="radau",
                            stiff_tolerance_factor=factor)).stepper(
        robertson, 0.0, y0, t_end)
    radau = Radau(Radau.Params(rtol=factor * 1e-6, atol=factor * 1e-10)).stepper(
        robertson, 0.0, y0, t_end)
    for s in (explicit, auto, radau):
        run(s)
    assert auto.method == "radau" and auto.n_switches == 1
    assert explicit.nfev > gain * auto.nfev
    for other in (explicit, radau):
        assert np.allclose(auto.y, other.y, rtol=1e-4, atol=1e-9)
    assert auto.y.sum() == pytest.approx(1.0, abs=1e-8)  # mass conservation


def test_restarted_auto_can_keep_the_stiff_phase():
    y0 = np.array([1.0, 0.0, 0.0])
    first = Auto(Auto.Params(stiff_method="radau")).stepper(robertson, 0.0, y0, 10.0)
    while first.method == "cash_karp":
        first.step()
    again = Auto(Auto.Params(stiff_method="radau")).stepper(
        robertson, first.t, first.y, 10.0, first_step=first.h_last, start_method=first.method
    )
    assert again.method == "radau" and again.n_switches == 0
    run(again)
    assert again.method == "radau"
    with pytest.raises(ValueError, match="start_method"):
        Auto(Auto.Params(stiff_method="radau")).stepper(robertson, 0.0, y0, 10.0,
                                                        start_method="bdf")


@pytest.mark.parametrize("stiff", ["rkc", "radau"])
def test_auto_switches_back_when_stiffness_ends(stiff):
    """Prothero-Robinson y' = -lam(t)(y - sin t) + cos t, lam from 1e4 down to 1; y = sin t."""

    def fun(t, y):
        lam = 1.0 + 1e4 / (1.0 + math.exp(4.0 * (t - 5.0)))
        return -lam * (y - math.sin(t)) + math.cos(t)

    s = Auto(Auto.Params(rtol=1e-7, atol=1e-10, stiff_method=stiff)).stepper(
        fun, 0.0, np.zeros(1), 15.0)
    methods = []
    while not s.finished:
        s.step()
        methods.append(s.method)
    assert methods[0] == "cash_karp" and stiff in methods and methods[-1] == "cash_karp"
    assert s.n_switches == 2
    assert s.y[0] == pytest.approx(math.sin(15.0), abs=1e-6)


def test_auto_stiff_phase_runs_at_the_tightened_tolerance():
    """Prothero-Robinson with lam = 1e4 throughout (y = sin t): the implicit phase's error falls
    with stiff_tolerance_factor while the explicit phase is unchanged."""

    def fun(t, y):
        return -1e4 * (y - math.sin(t)) + math.cos(t)

    errors = []
    for factor in (1.0, 1e-3):
        s = Auto(Auto.Params(rtol=1e-5, atol=1e-8, stiff_method="radau",
                             stiff_tolerance_factor=factor)).stepper(
            fun, 0.0, np.zeros(1), 3.0)
        worst = 0.0
        while not s.finished:
            s.step()
            if s.method == "radau":
                worst = max(worst, abs(s.y[0] - math.sin(s.t)))
        assert s.n_switches == 1
        errors.append(worst)
    assert errors[1] < 1e-2 * errors[0]


def test_auto_can_use_bdf_and_stay_implicit():
    s = Auto(Auto.Params(stiff_method="bdf", switch_back=False)).stepper(
        robertson, 0.0, np.array([1.0, 0.0, 0.0]), 10.0
    )
    run(s)
    assert s.method == "bdf" and s.n_switches == 1


def test_radau_with_user_jacobian_saves_rhs_calls():
    def jac(t, y):
        y1, y2, y3 = y
        return np.array(
            [
                [-0.04, 1e4 * y3, 1e4 * y2],
                [0.04, -1e4 * y3 - 6e7 * y2, -1e4 * y2],
                [0.0, 6e7 * y2, 0.0],
            ]
        )

    y0 = np.array([1.0, 0.0, 0.0])
    with_jac = Radau().stepper(robertson, 0.0, y0, 10.0, jac=jac)
    without = Radau().stepper(robertson, 0.0, y0, 10.0)
    run(with_jac)
    run(without)
    assert with_jac.nfev < without.nfev
    assert np.allclose(with_jac.y, without.y, rtol=1e-5, atol=1e-10)


# ---------------------------------------------------------------- params, registry, helpers
@pytest.mark.parametrize("name", sorted(ALL))
def test_params_validated_frozen_and_strict(name):
    cls = ALL[name]
    with pytest.raises(ValidationError, match="rtol"):
        cls.Params(rtol=-1.0)
    with pytest.raises(ValidationError, match="max_step"):
        cls.Params(max_step=0.0)
    with pytest.raises(ValidationError, match="tolerance"):
        cls.Params(tolerance=1e-3)
    p = cls.from_dict({"rtol": 1e-8}).params
    assert p.rtol == 1e-8 and p.atol == 1e-9 and p.max_step is None
    assert p.max_steps == 10_000_000
    with pytest.raises(ValidationError):
        p.rtol = 1.0


def test_all_integrators_registered_through_the_hook():
    assert sorted(ALL) == sorted(["cash_karp", "dopri5", "rkc", "bdf", "radau", "lsoda", "auto"])
    assert all(cls.kind == "integrator" for cls in ALL.values())


def test_hermite_interpolation_is_exact_for_cubics_and_vectorised():
    def y(t):
        return np.array([[t**3 - 2 * t, 1.0], [0.5 * t**2, -(t**3)]])

    def dy(t):
        return np.array([[3 * t**2 - 2, 0.0], [t, -3 * t**2]])

    t0, t1 = 0.3, 1.7
    ts = np.linspace(t0, t1, 7)
    out = hermite_interpolate(t0, y(t0), dy(t0), t1, y(t1), dy(t1), ts)
    assert out.shape == (7, 2, 2)
    assert np.allclose(out, np.array([y(t) for t in ts]), atol=1e-13)
    mid = hermite_interpolate(t0, y(t0), dy(t0), t1, y(t1), dy(t1), 1.0)
    assert mid.shape == (2, 2) and np.allclose(mid, y(1.0))


def test_hermite_interpolation_error_is_fourth_order():
    errors = []
    for h in (0.2, 0.1):
        out = hermite_interpolate(0.0, 1.0, 1.0, h, math.exp(h), math.exp(h), h / 3)
        errors.append(abs(out - math.exp(h / 3)))
    assert math.log2(errors[0] / errors[1]) == pytest.approx(4.0, abs=0.2)


def test_hermite_inside_a_cash_karp_step_locates_a_lattice_state_at_an_exact_time():
    """The simulation's use: X at a cycle boundary t* strictly inside an accepted step."""
    G = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # simple shear
    s = CashKarp().stepper(lambda t, X: G @ X + 0.1 * np.sin(t) * X, 0.0, np.eye(3), 5.0)
    t0, X0, F0 = s.t, s.y, s.f
    s.step()
    t_star = 0.5 * (t0 + s.t)
    X_star = hermite_interpolate(t0, X0, F0, s.t, s.y, s.f, t_star)
    ref = CashKarp(CashKarp.Params(rtol=1e-12, atol=1e-14)).stepper(
        lambda t, X: G @ X + 0.1 * np.sin(t) * X, 0.0, np.eye(3), t_star
    )
    run(ref)
    assert s.f.shape == (3, 3)
    assert np.allclose(X_star, ref.y, atol=1e-4 * s.h_last)


@pytest.mark.parametrize("stepper_class", ["cash_karp", "rkc"])
def test_a_trial_state_the_model_rejects_shortens_the_step(stepper_class):
    """An RHS that raises FloatingPointError (as overlapping spheres do) at a trial stage of an
    over-long step must lead to a shorter step, not a failed run."""
    from colloidkit.integrators.rk import CashKarpStepper
    from colloidkit.integrators.rkc import RKCStepper

    def decay(_t, y):
        if y[0] < -0.1:  # only an over-long trial step reaches it: the solution is exp(-t) > 0
            raise FloatingPointError("rejected state")
        return -y

    cls = {"cash_karp": CashKarpStepper, "rkc": RKCStepper}[stepper_class]
    stepper = cls(decay, 0.0, np.array([1.0]), 3.0, first_step=10.0, rtol=1e-8, atol=1e-12)
    while not stepper.finished:
        stepper.step()
    assert stepper.y[0] == pytest.approx(np.exp(-3.0), rel=1e-5)  # global error ~1e3 rtol


@kernel
def _decay_rate(y: np.ndarray, rates: np.ndarray) -> np.ndarray:
    """dy/dt = -rates y, entry by entry: an autonomous state rate in compiled code."""
    return -rates * y


@pytest.mark.parametrize("name", ["cash_karp", "dopri5", "rkc", "auto"])
def test_stages_swept_in_a_compiled_rate_are_the_python_steps(name):
    """Any compiled state rate handed to a stepper as ``compiled=`` is swept with the arithmetic
    of the Python stages: the same steps to the last bit (auto hands it to both its phases; the
    rates 1 and 3e3 make it switch to RKC)."""
    rates = np.array([1.0, 3e3])
    compiled = CompiledRate(KernelSpec(_decay_rate, rates))

    def fun(_t, y):
        return -rates * y

    integrator = ALL[name](ALL[name].Params(rtol=1e-7, atol=1e-10))
    fast = integrator.stepper(fun, 0.0, np.ones(2), 2.0, compiled=compiled)
    slow = integrator.stepper(fun, 0.0, np.ones(2), 2.0)
    methods = set()
    while not fast.finished:
        fast.step()
        slow.step()
        methods.add(fast.method)
        assert fast.t == slow.t and np.array_equal(fast.y, slow.y)
    assert fast.nfev == slow.nfev
    assert 0 < compiled.evaluations < fast.nfev
    if name == "auto":
        assert methods == {"cash_karp", "rkc"}
