"""The right-hand side: stress balance, flow modes, energy balance (eqs. 7-17)."""

import numpy as np
import pytest

from colloidkit.config import parse_config
from colloidkit.engine.runner import build_scene
from colloidkit.geometry import lattice as lat


def _scene(base_config, registry, **flow):
    base_config["flow"] = flow or {"mode": "rate", "shear_rate": 0.02}
    return build_scene(parse_config(base_config, registry), registry)[0]


def _distorted(kind="fcc2", seed=0):
    x = lat.build(kind, 0.33)
    rng = np.random.default_rng(seed)
    g = rng.normal(scale=0.05, size=(3, 3))
    g -= np.trace(g) / 3 * np.eye(3)
    return (np.eye(3) + g) @ x


@pytest.mark.parametrize("constraint", ["base", "no_normal", "rotating_layers"])
def test_instantaneous_energy_balance_W_equals_Phi_plus_dVdt(base_config, builtin_registry,
                                                            constraint):
    base_config["constraint"] = {"kind": constraint}
    scene = _scene(base_config, builtin_registry)
    x = _distorted()
    inst = scene.instant(x)
    assert inst.work_rate == pytest.approx(inst.dissipation_rate + inst.energy_rate, rel=1e-12)
    # dV/dt from the potential itself, by a central difference along dX/dt = G X
    h = 1e-4  # central difference; truncation O(h^2) well below the tolerance
    g = inst.velocity_gradient
    v_plus = scene.potential.energy(x + h * g @ x)
    v_minus = scene.potential.energy(x - h * g @ x)
    assert (v_plus - v_minus) / (2 * h) == pytest.approx(inst.energy_rate, rel=1e-6)


@pytest.mark.parametrize("constraint", ["base", "no_normal", "rotating_layers"])
def test_velocity_gradient_conserves_volume_and_layers(base_config, builtin_registry, constraint):
    base_config["constraint"] = {"kind": constraint}
    g = _scene(base_config, builtin_registry).instant(_distorted()).velocity_gradient
    assert abs(np.trace(g)) < 1e-14
    assert g[1, 0] == g[1, 2] == 0.0 and g[0, 1] == pytest.approx(0.02)


@pytest.mark.parametrize("hydrodynamics", ["dilute", "far_field", "stokesian"])
def test_controlled_stress_inverts_controlled_rate_exactly(base_config, builtin_registry,
                                                           hydrodynamics):
    """At a distorted lattice (E^xF != 0, so the constraint relaxes and R_TE : relaxation
    enters S12; it vanishes for dilute hydrodynamics alone) the stress-mode rate solve must
    return the rate whose stress was imposed."""
    base_config["hydrodynamics"] = {"kind": hydrodynamics}
    x = _distorted(seed=4)
    rate_scene = _scene(base_config, builtin_registry, mode="rate", shear_rate=0.013)
    tau = rate_scene.instant(x).stress[0, 1]
    stress_scene = _scene(base_config, builtin_registry, mode="stress", shear_stress=float(tau))
    inst = stress_scene.instant(x)
    assert inst.shear_rate == pytest.approx(0.013, rel=1e-12)
    assert inst.stress[0, 1] == pytest.approx(tau, rel=1e-12)


def test_dilute_hydrodynamic_viscosity_is_einstein(base_config, builtin_registry):
    inst = _scene(base_config, builtin_registry).instant(_distorted())
    phi = lat.volume_fraction(_distorted())
    assert inst.hydrodynamic_stress[0, 1] / inst.shear_rate == pytest.approx(1 + 2.5 * phi)


def test_no_normal_relaxes_only_lateral_sliding(base_config, builtin_registry):
    base_config["constraint"] = {"kind": "no_normal"}
    g = _scene(base_config, builtin_registry).instant(_distorted()).velocity_gradient
    off = g.copy()
    off[0, 1] = off[2, 1] = 0.0
    assert np.all(off == 0.0) and g[2, 1] != 0.0


def test_basis_choice_does_not_change_the_rates(base_config, builtin_registry):
    scene = _scene(base_config, builtin_registry)
    x = _distorted(seed=2)
    u = np.array([[1, 1, 0], [0, 1, 0], [2, -1, 1]])  # unimodular
    a, b = scene.instant(x), scene.instant(x @ u)
    assert np.allclose(a.stress, b.stress, rtol=1e-10, atol=1e-14)
    assert np.allclose(a.velocity_gradient, b.velocity_gradient, rtol=1e-10, atol=1e-14)


def test_error_budget_components_and_integration_estimate(base_config, builtin_registry):
    from colloidkit.engine.runner import run

    base_config["flow"] = {"mode": "rate", "shear_rate": 0.5}
    base_config["lattice"] = {"kind": "fcc1", "phi": 0.3, "perturbation": 1e-3}
    base_config["run"] = {"error_estimate": True}
    s = run(parse_config(base_config, builtin_registry), reg=builtin_registry).summary
    comps = s["uncertainty_components"]
    assert set(comps) == {"cycle_spread", "truncation", "integration"}
    tau = "shear_stress"
    assert comps["integration"][tau] < 1e-4 * abs(s[tau])  # rtol 1e-7 vs 1e-8
    total = np.sqrt(sum(c[tau] ** 2 for c in comps.values()))
    assert s["uncertainty"][tau] == pytest.approx(total)


def test_stress_free_sliding_leaves_no_lateral_external_stress(base_config, builtin_registry):
    """With dilute (isotropic) hydrodynamics, S_23 = 0 and the normal deviators vanish when the
    lateral sliding is stress-free; the literal eq. 13 leaves the walls a lateral stress."""
    x = _distorted(seed=5)
    for sliding, zero in (("stress_free", True), ("literal", False)):
        base_config["constraint"] = {"kind": "base", "sliding": sliding}
        s = _scene(base_config, builtin_registry).instant(x).stress
        scale = np.abs(s - np.trace(s) / 3 * np.eye(3)).max()
        assert bool(abs(s[1, 2]) < 1e-12 * scale) is zero
        assert abs(s[0, 0] - s[1, 1]) < 1e-12 * scale


def test_ensemble_over_kicks_reports_mean_and_spread(base_config, builtin_registry):
    from colloidkit.engine.runner import run

    base_config["flow"] = {"mode": "rate", "shear_rate": 0.3}
    base_config["lattice"] = {"kind": "fcc2", "phi": 0.3, "perturbation": 0.05, "seed": 4}
    base_config["run"] = {"ensemble": 3}
    s = run(parse_config(base_config, builtin_registry), reg=builtin_registry).summary
    members = s["ensemble_members"]
    assert [m["seed"] for m in members] == [4, 5, 6]
    taus = np.array([m["shear_stress"] for m in members])
    assert s["shear_stress"] == pytest.approx(taus.mean())
    spread = s["uncertainty_components"]["ensemble"]["shear_stress"]
    assert spread == pytest.approx(taus.std(ddof=1) / np.sqrt(3))
    assert s["uncertainty"]["shear_stress"] >= spread


def test_ensemble_without_a_kick_is_refused(base_config, builtin_registry):
    from colloidkit.config import ConfigError

    base_config["lattice"]["perturbation"] = 0.0
    base_config["run"] = {"ensemble": 2}
    with pytest.raises(ConfigError, match="run.ensemble"):
        parse_config(base_config, builtin_registry)


def test_ensemble_members_differ_by_their_noise_without_a_kick(base_config, builtin_registry):
    """lattice.seed also seeds lattice.noise, so noise alone makes the members distinct."""
    from colloidkit.engine.runner import run

    base_config["flow"] = {"mode": "rate", "shear_rate": 0.3}
    base_config["lattice"] = {"kind": "fcc2", "phi": 0.3, "perturbation": 0.0, "seed": 4,
                              "noise": 1e-3}
    base_config["run"] = {"ensemble": 2, "max_cycles": 6}
    s = run(parse_config(base_config, builtin_registry), reg=builtin_registry).summary
    taus = [m["shear_stress"] for m in s["ensemble_members"]]
    assert taus[0] != taus[1]
    assert s["uncertainty_components"]["ensemble"]["shear_stress"] > 0.0


@pytest.mark.parametrize("flow", [{"mode": "rate", "shear_rate": 0.02},
                                  {"mode": "stress", "shear_stress": 0.05}])
def test_state_rate_is_G_X_then_the_quadrature_rates_in_their_order(base_config,
                                                                    builtin_registry, flow):
    from colloidkit.model.scene import QUADRATURES

    scene = _scene(base_config, builtin_registry, **flow)
    x = _distorted()
    inst = scene.instant(x)
    assert np.allclose(inst.state_rate[:9], (inst.velocity_gradient @ x).ravel(), rtol=1e-14,
                       atol=1e-16)
    s, t = inst.stress, inst.hydrodynamic_stress
    expected = {"strain": inst.shear_rate, "S11": s[0, 0], "S22": s[1, 1], "S33": s[2, 2],
                "S12": s[0, 1], "S13": s[0, 2], "S23": s[1, 2], "T12": t[0, 1],
                "tau_el": -inst.electrostatic_stress[0, 1], "W": inst.work_rate,
                "Phi": inst.dissipation_rate}
    assert list(expected) == list(QUADRATURES)
    assert np.array_equal(inst.quadrature_rates(), np.array(list(expected.values())))
    y = np.concatenate([x.ravel(), np.zeros(len(QUADRATURES))])
    assert np.array_equal(scene.rhs(0.0, y), inst.state_rate)


def test_unrecorded_time_series_keeps_first_and_last_state_and_the_same_averages(
        base_config, builtin_registry):
    from colloidkit.engine.runner import integrate

    results = {}
    for record in (True, False):
        base_config["output"] = {"timeseries": record}
        results[record] = integrate(parse_config(base_config, builtin_registry),
                                    reg=builtin_registry)
    full, bare = results[True], results[False]
    assert len(bare.series["t"]) == 2 and len(full.series["t"]) > 100
    for k in ("t", "X", "S"):
        np.testing.assert_array_equal(bare.series[k][[0, -1]], full.series[k][[0, -1]])
    keys = ("shear_stress", "N1", "N2", "energy_balance_error", "rhs_evals", "cycles")
    assert {k: bare.summary[k] for k in keys} == {k: full.summary[k] for k in keys}
