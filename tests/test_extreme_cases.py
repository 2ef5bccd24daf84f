"""Stiff and extreme scenes with the default integrator (``auto``, default tolerances): each must
reach a steady state with the energy balance (eq. 17) closed, or stop with its cause named.

The yield-stress reference (bcc, phi = 0.33, kappa = 2, dilute: 0.058537) is the quasi-static
value of CONVENTIONS.md, computed independently of the time integration.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from colloidkit.config import parse_config
from colloidkit.runner import build_components, run
from colloidkit.simulation import shear_viscosity

SCENE = {
    "lattice": {"kind": "fcc2", "phi": 0.33, "perturbation": 1e-3, "seed": 1},
    "potential": {"kind": "debye_huckel", "kappa": 2.0},
    "hydrodynamics": {"kind": "dilute"},
    "constraint": {"kind": "base"},
    "flow": {"mode": "rate", "shear_rate": 0.05},
    "integrator": {"kind": "auto"},
}
BCC_DILUTE_YIELD = 0.058537


def _run(builtin_registry, **sections):
    data = copy.deepcopy(SCENE)
    for name, values in sections.items():
        data[name] = values if name == "flow" else {**data.get(name, {}), **values}
    config = parse_config(data, builtin_registry)
    return config, run(config, reg=builtin_registry).summary


def _high_frequency_viscosity(config, builtin_registry) -> float:
    hydro = build_components(config, builtin_registry)[1]
    return shear_viscosity(hydro.resistance(config.lattice.initial_basis(perturbed=False)))


def _converged(s) -> None:
    assert s["steady"] and s["flowing"] and not s["flags"], s["flags"]
    assert s["energy_balance_error"] < 1e-4
    assert np.isfinite([s["shear_stress"], s["viscosity"], s["N1"], s["N2"]]).all()


def test_short_ranged_kappa_16_full_sd_converges(builtin_registry):
    """kappa = 16: forces fall by e^-16 per radius, a stiff, nearly hard-sphere scene."""
    config, s = _run(builtin_registry, potential={"kappa": 16.0},
                     hydrodynamics={"kind": "stokesian"},
                     flow={"mode": "rate", "shear_rate": 1e-3})
    _converged(s)
    eta_hf = _high_frequency_viscosity(config, builtin_registry)
    # the rate is ~0.3 G0/eta: well past the transition, close to the hydrodynamic plateau
    assert eta_hf < s["viscosity"] < 1.2 * eta_hf


def test_dilute_crystal_phi_0_05_tiny_modulus_converges(builtin_registry):
    config, s = _run(builtin_registry, lattice={"phi": 0.05},
                     hydrodynamics={"kind": "stokesian"},
                     flow={"mode": "rate", "shear_rate": 3e-4})
    _converged(s)
    assert s["viscosity"] > _high_frequency_viscosity(config, builtin_registry)


def test_shear_rate_10_full_sd_is_hydrodynamic(builtin_registry):
    """At rate 10 the electrostatic viscosity is negligible and the curve is Newtonian (the same
    viscosity at rate 1). Both lie below eta_hf of the undeformed lattice: over ~50 cycles the
    layers dilate and x3 leaves the centre line (eta 2.35 -> 2.24), which is why N1 and N2 must
    be steady too before the run stops."""
    config, s = _run(builtin_registry, hydrodynamics={"kind": "stokesian"},
                     flow={"mode": "rate", "shear_rate": 10.0})
    _converged(s)
    assert abs(s["viscosity_electrostatic"]) < 1e-2 * s["viscosity"]
    _, at_one = _run(builtin_registry, hydrodynamics={"kind": "stokesian"},
                     flow={"mode": "rate", "shear_rate": 1.0})
    _converged(at_one)
    assert s["viscosity"] == pytest.approx(at_one["viscosity"], rel=0.02)
    assert s["viscosity"] < _high_frequency_viscosity(config, builtin_registry)


def test_dense_crystal_phi_0_42_dilute_converges(builtin_registry):
    _, s = _run(builtin_registry, lattice={"phi": 0.42}, flow={"mode": "rate", "shear_rate": 0.1})
    _converged(s)


@pytest.mark.parametrize("factor, flowing", [(0.98, False), (1.02, True)])
def test_controlled_stress_just_below_and_above_yield(builtin_registry, factor, flowing):
    _, s = _run(builtin_registry, lattice={"kind": "bcc"},
                flow={"mode": "stress", "shear_stress": factor * BCC_DILUTE_YIELD})
    assert s["flowing"] is flowing
    if flowing:
        _converged(s)
        assert s["shear_stress"] == pytest.approx(factor * BCC_DILUTE_YIELD, rel=1e-12)
    else:
        assert s["stop_reason"] == "at_rest" and abs(s["shear_rate"]) < 1e-6


def test_unstable_bcc_kappa_7_6_runs_and_is_flagged(builtin_registry):
    """CONVENTIONS.md: bcc at phi = 0.33, kappa = 7.6 is unstable at rest; the base constraint
    holds G12 at the imposed rate, so the flow runs, but the summary must say so."""
    _, s = _run(builtin_registry, lattice={"kind": "bcc"}, potential={"kappa": 7.6})
    assert s["steady"] and s["energy_balance_error"] < 1e-4
    assert s["initial_lattice_stable"] is False and s["relaxed_hessian_min_eigenvalue"] < 0
    assert any("mechanically unstable" in f for f in s["flags"])


def test_stable_lattice_is_not_flagged(builtin_registry):
    _, s = _run(builtin_registry, flow={"mode": "rate", "shear_rate": 1.0})
    assert s["initial_lattice_stable"] is True and not s["flags"]


@pytest.mark.slow
def test_shear_rate_1e_5_converges_or_is_flagged(builtin_registry):
    """gamma-dot = 1e-5, a stiffness ratio G0/(eta gamma-dot) ~ 2e4: bounded to 60 cycles; the
    averages must be finite, steady or flagged as not, with the energy balance closed: below
    the run's own ``energy_balance_tol`` (unflagged) and falling with rtol, i.e. integration
    error. Measured residuals: 1.0e-4 at the default rtol 1e-6 (sessions 5 and 6: 0.996e-4 and
    1.04e-4 on round-off-different trajectories), 3.0e-4 at 3e-6, 3.1e-5 at 1e-7."""
    flow, bounded = {"mode": "rate", "shear_rate": 1e-5}, {"max_cycles": 60}
    config, s = _run(builtin_registry, flow=flow, run=bounded)
    assert np.isfinite([s["shear_stress"], s["viscosity"]]).all()
    assert s["steady"] or any("not steady" in f for f in s["flags"])
    assert s["energy_balance_error"] < config.run.energy_balance_tol
    assert not any("energy balance" in f for f in s["flags"])
    _, tight = _run(builtin_registry, flow=flow, run=bounded, integrator={"rtol": 1e-7})
    assert tight["energy_balance_error"] < 0.5 * s["energy_balance_error"]


def test_low_rate_fcc2_stiff_phase_does_not_bias_the_slips(builtin_registry):
    """fcc2 full SD at rate 1e-4 is stiff while the lattice is pinned; its slips are the growth
    of an unstable mode off the symmetric centre-line path, seeded by any asymmetric
    integration error. Radau at the run's own rtol 1e-6 (stiff_tolerance_factor 1) biases the
    mean stress of the first cycles ~13% low against Cash-Karp alone (whose stability-limited
    steps are far more accurate than asked); the default ``auto`` (RKC while stiff) and Radau
    at the tightened tolerance must remove most of that bias.

    Means over 6 cycles: a single cycle's mean moves by ~1.5% under round-off-level changes of
    the kernels (session 5: Cash-Karp 0.018218 -> 0.018488), 6-cycle means by ~0.1%. Measured
    (sessions 4 / 5 code): auto -2.2% / -1.1%, tightened Radau -1.9% / -2.4%, Radau at factor 1
    -13.2% / -13.0%."""
    from colloidkit.analysis import window_averages
    from colloidkit.runner import integrate

    def mean_stress(integrator, cycles=6):
        data = copy.deepcopy(SCENE)
        data.update(hydrodynamics={"kind": "stokesian"}, integrator=integrator,
                    flow={"mode": "rate", "shear_rate": 1e-4}, run={"max_cycles": cycles})
        result = integrate(parse_config(data, builtin_registry), reg=builtin_registry)
        return window_averages(result.boundaries[0], result.boundaries[cycles])["shear_stress"]

    explicit = mean_stress({"kind": "cash_karp"})
    radau = {"kind": "auto", "stiff_method": "radau"}
    biased = mean_stress({**radau, "stiff_tolerance_factor": 1.0}) - explicit
    assert biased < -0.05 * explicit
    for integrator in ({"kind": "auto"}, radau):
        assert abs(mean_stress(integrator) - explicit) < 0.3 * abs(biased), integrator


def test_slips_seeded_by_round_off_are_counted_and_flagged(builtin_registry):
    """fcc2 at rate 1e-4 is held on its symmetric centre line (|G32| ~ 1e-12 of the rate) until
    the line loses stability, twice per cycle; each slip grows out of round-off, so its timing
    and the averages depend on numerical noise (docs/accuracy.md): the summary must count the
    departures in the averaged cycles and flag them. At rate 0.05 the path never sits there."""
    _, slow = _run(builtin_registry, flow={"mode": "rate", "shear_rate": 1e-4},
                   run={"max_cycles": 4})
    assert slow["roundoff_seeded_departures"] >= 2 * slow["cycles"]
    assert any("grew out of round-off" in f for f in slow["flags"])
    _, fast = _run(builtin_registry)
    assert fast["roundoff_seeded_departures"] == 0
    assert not any("round-off" in f for f in fast["flags"])
