"""Orbit stability: Floquet multipliers over the free motions, and averages only on attractors."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from colloidkit.analysis import floquet
from colloidkit.config import load_config
from colloidkit.engine.monitors.verdict import OrbitVerdict
from colloidkit.engine.runner import build_scene, integrate
from colloidkit.model.scene import relaxation_images


def _rotating_frame_system(n_samples: int):
    """A(t) = R(t) A0 R(t)^T with R = exp(W t), W antisymmetric: the exact monodromy over the
    period T = 2 pi / w is exp((A0 - W) T) (substitute d = R u: u' = (A0 - W) u)."""
    w = 1.3
    big_w = np.array([[0.0, -w, 0.0], [w, 0.0, 0.0], [0.0, 0.0, 0.0]])
    a0 = np.array([[0.2, 0.5, 0.0], [-0.1, -0.4, 0.3], [0.0, 0.2, -0.7]])
    period = 2.0 * np.pi / w
    times = np.linspace(0.0, period, n_samples)
    mats = np.array([expm(big_w * t) @ a0 @ expm(big_w * t).T for t in times])
    return times, mats, expm((a0 - big_w) * period)


def test_monodromy_of_a_periodic_linear_system_converges_at_second_order_to_the_exact_one():
    errors = []
    for n in (200, 400, 800):
        times, mats, exact = _rotating_frame_system(n)
        m, *_ = floquet.monodromy(times, mats)
        errors.append(np.abs(m - exact).max() / np.abs(exact).max())
    assert errors[-1] < 1e-4
    # halving the step divides the error by ~4 (exponential midpoint rule, order 2)
    assert 3.5 < errors[0] / errors[1] < 4.5 and 3.5 < errors[1] / errors[2] < 4.5
    times, mats, exact = _rotating_frame_system(800)
    m, *_ = floquet.monodromy(times, mats)
    assert np.allclose(np.sort(np.abs(np.linalg.eigvals(m))),
                       np.sort(np.abs(np.linalg.eigvals(exact))), rtol=1e-4)


def test_the_flow_direction_is_projected_out_and_its_defect_is_the_error():
    # M with eigenvalue 1 along g and 0.5, 2.0 on the other two directions
    g = np.array([1.0, 2.0, 0.5])
    q, _ = np.linalg.qr(np.column_stack([g, [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]))
    m = q @ np.array([[1.0, 0.3, -0.2], [0.0, 0.5, 0.1], [0.0, 0.0, 2.0]]) @ q.T
    res = floquet.multipliers(m, g, g, cycles=2)
    assert np.allclose(res.moduli, [2.0, 0.5])
    assert res.error < 1e-14
    assert res.growth_per_cycle() == pytest.approx(np.log(2.0) / 2)
    assert not res.stable and res.decisive


def test_free_motion_space_is_the_lie_algebra_of_the_allowed_motions(builtin_registry):
    dims = {}
    for name in ("base", "no_normal", "rotating_layers"):
        cls = builtin_registry.get("constraint", name)
        basis = floquet.free_motion_basis(relaxation_images(cls(cls.Params())))
        gram = basis.reshape(len(basis), 9) @ basis.reshape(len(basis), 9).T
        assert np.allclose(gram, np.eye(len(basis)), atol=1e-12)
        assert np.allclose(np.trace(basis, axis1=1, axis2=2), 0.0, atol=1e-12)
        for a in basis:  # closed under commutators
            for b in basis:
                c = a @ b - b @ a
                assert np.allclose(np.einsum("k,kij->ij", floquet.coordinates(basis, c), basis),
                                   c, atol=1e-12)
        dims[name] = len(basis)
    # G32 + shear; two diagonal stretches added; G13 = G31 adds itself and a rotation about e2
    assert dims == {"no_normal": 2, "base": 4, "rotating_layers": 6}


@pytest.mark.parametrize("path, overrides, tol", [
    # the zig-zag attractor of fig11 dilute no_normal (exactly periodic: no breathing)
    ("configs/fig11_dilute_no_normal.yaml", ["flow.shear_rate=0.05"], 1e-3),
    # bcc dilute under the base constraint: four free motions that do not commute, on an orbit
    # that beats slowly against the cycle (its multipliers vary along the beat by ~2e-3)
    ("configs/fcc2_dilute.yaml", ["lattice.kind=bcc", "lattice.phi=0.25", "potential.kappa=3",
                                  "flow.shear_rate=0.3"], 5e-3),
])
def test_tangent_product_matches_finite_differences_of_the_nonlinear_cycle_map(path, overrides,
                                                                                tol):
    """The reported multipliers against central differences of the nonlinear map over the
    last cycle (DOP853 at rtol 1e-11)."""
    from scipy.integrate import solve_ivp

    cfg = load_config(path, overrides)
    result = integrate(cfg)
    assert result.summary["orbit_stable"] is True
    scene, _ = build_scene(cfg)
    basis = floquet.free_motion_basis(relaxation_images(scene.constraint))
    a, b = result.boundaries[-2], result.boundaries[-1]

    def flow(x0):
        sol = solve_ivp(lambda _t, y: (scene.instant(y.reshape(3, 3)).velocity_gradient
                                       @ y.reshape(3, 3)).ravel(),
                        (0.0, b.t - a.t), x0.ravel(), rtol=1e-11, atol=1e-12, method="DOP853")
        return sol.y[:, -1].reshape(3, 3)

    x1, eps = flow(a.lattice), 1e-5
    m = np.empty((len(basis), len(basis)))
    for k, d in enumerate(basis):
        dx = flow((np.eye(3) + eps * d) @ a.lattice) - flow((np.eye(3) - eps * d) @ a.lattice)
        m[:, k] = floquet.coordinates(basis, dx @ np.linalg.inv(x1) / (2 * eps))
    g0, g1 = (floquet.coordinates(basis, scene.instant(x).velocity_gradient)
              for x in (a.lattice, x1))
    reference = floquet.multipliers(m, g0, g1, 1).moduli
    reported = np.array(result.summary["floquet_multipliers"])
    err = result.summary["floquet_error"]
    assert np.all(np.abs(reported - reference) <= max(err, tol))


@pytest.mark.parametrize("rate, attractor", [(0.023, 0.0965), (0.05, 0.1358)])
def test_straight_path_of_fig11_dilute_no_normal_is_unstable_and_left(rate, attractor):
    """The centre-line path (eta_el = 0, tau = (1 + 5 phi / 2) rate exactly) has a lateral
    multiplier > 1 (nonlinear finite differences of the cycle map: 1.31 at 0.05); the run leaves
    it and averages the zig-zag attractor that 60-cycle runs find (0.0965, 0.1358): the dilute
    curve rises monotonically."""
    cfg = load_config("configs/fig11_dilute_no_normal.yaml", [f"flow.shear_rate={rate}"])
    s = integrate(cfg).summary
    straight = (1 + 2.5 * cfg.lattice.phi) * rate
    assert s["orbit_escapes"] and s["orbit_escapes"][0]["multiplier"] > 1.1
    assert s["orbit_escapes"][0]["reason"] == "floquet_multiplier"
    assert s["steady"] and s["orbit_stable"]
    assert max(s["floquet_multipliers"]) < 1.0
    assert s["shear_stress"] > 1.4 * straight  # the attractor carries electrostatic stress
    assert s["shear_stress"] == pytest.approx(attractor, rel=2e-3)


def test_stable_orbit_keeps_its_average_and_reports_its_multipliers():
    cfg = load_config("configs/fcc2_dilute.yaml", ["lattice.kind=bcc", "flow.shear_rate=0.01"])
    s = integrate(cfg).summary
    assert s["steady"] and s["orbit_stable"] and not s["orbit_escapes"]
    assert 0.0 < max(s["floquet_multipliers"]) < 1.0 - 3 * s["floquet_error"]
    assert s["orbit_growth_per_cycle"] < 0.0
    # the same scene averaged over many more cycles: the short answer is within its sigma
    long = integrate(load_config("configs/fcc2_dilute.yaml", [
        "lattice.kind=bcc", "flow.shear_rate=0.01", "run.cycles=30"])).summary
    assert abs(s["shear_stress"] - long["shear_stress"]) <= s["uncertainty"]["shear_stress"]


def test_slow_beat_is_averaged_over_whole_beats_not_three_cycles_at_its_crest():
    """bcc dilute, phi 0.25, kappa 3, rate 0.3: the orbit's own period is ~5% shorter than the
    lattice cycle, so cycle averages beat with a ~19-cycle period (amplitude 2.5e-3); three
    cycles near the crest agree with each other yet miss the orbit's mean."""
    over = ["lattice.kind=bcc", "lattice.phi=0.25", "potential.kappa=3", "flow.shear_rate=0.3"]
    s = integrate(load_config("configs/fcc2_dilute.yaml", over)).summary
    assert abs(s["orbit_phase_drift"]) > 0.01
    assert s["cycles"] >= 4 * 19
    long = integrate(load_config("configs/fcc2_dilute.yaml",
                                 [*over, "run.cycles=200", "run.max_cycles=260"])).summary
    # the 200-cycle window (10 beats) against the weighted whole-beat average
    assert abs(s["shear_stress"] - long["shear_stress"]) <= max(
        s["uncertainty"]["shear_stress"], 3e-4 * long["shear_stress"])


def test_controlled_stress_below_yield_comes_to_rest_on_a_stable_state():
    cfg = load_config("configs/bcc_dilute_stress.yaml", ["flow.shear_stress=0.03"])
    s = integrate(cfg).summary
    assert s["flowing"] is False and s["stop_reason"] == "at_rest"
    assert s["orbit_stable"] is True and s["rest_growth_rate"] <= 0.0


def test_a_second_departure_by_round_off_switches_persistent_noise_on_once():
    verdict = OrbitVerdict(1e-6)
    assert not verdict.departures_recur(1)  # one departure: a transient towards an attractor
    assert verdict.departures_recur(2) and verdict.noise_wanted
    verdict.noise_started(t=5.0, strain=3.0)
    assert not verdict.noise_wanted and verdict.noise_from == 3.0
    assert verdict.escapes == [{"t": 5.0, "strain": 3.0, "reason": "roundoff_departures",
                                "action": "noise", "multiplier": None, "amplification": None,
                                "cycles": None}]
    assert not verdict.departures_recur(5)  # noise is on: departures are its doing now
    assert "round-off 2 times" in verdict.flags()[0]


def test_a_path_left_again_and_again_by_round_off_is_averaged_under_stated_noise():
    """fcc2 dilute at rate 0.002 returns to the centre line and leaves it whenever round-off
    decides: no block closes, so no Floquet verdict could start the noise. The second departure
    does, and no departure in the averaged cycles is round-off's."""
    cfg = load_config("configs/fcc2_dilute.yaml", ["flow.shear_rate=0.002", "run.max_cycles=12"])
    s = integrate(cfg).summary
    assert s["orbit_escapes"][0]["reason"] == "roundoff_departures"
    assert s["noise_from_strain"] is not None and s["noise_kicks"] > 0
    assert s["roundoff_seeded_departures"] == 0
    assert any("round-off 2 times" in f for f in s["flags"])
