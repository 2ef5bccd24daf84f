"""Static yield stress by flow/no-flow bisection, against CONVENTIONS.md's hydrodynamics-free
quasi-static values (an exact test of the dilute pipeline in controlled-stress mode) and, with
full Stokesian dynamics, against the paper's Table II; controlled-stress runs below and above it
with every hydrodynamics, checked from the stresses the runs computed (``stress_mode``)."""

import pytest
from claims import YIELD_STRESS
from stress_mode import HYDRODYNAMICS, assert_meets_imposed_stress

from colloidkit.config import parse_config
from colloidkit.engine.runner import integrate
from colloidkit.workflows.properties import yield_stress
from colloidkit_studies.reference import table_ii_row

# (lattice, phi, kappa, constraint, tau_sy) from CONVENTIONS.md, "Static yield stress ..."; the
# default suite takes phi = 0.33, kappa = 2 for each lattice and one row each of kappa != 2,
# phi != 0.33 and no_normal (measured |error| <= 0.058%, ~1-5 s a row); the rest are slow.
FAST = [("bcc", 0.33, 2.0, "base", 0.058537), ("fcc1", 0.33, 2.0, "base", 0.027592),
        ("fcc2", 0.33, 2.0, "base", 0.065904), ("bcc", 0.33, 1.0, "base", 0.027714),
        ("fcc1", 0.20, 2.0, "base", 0.008174), ("fcc2", 0.33, 2.0, "no_normal", 0.082186)]
SLOW = [("bcc", 0.20, 2.0, "base", 0.016673), ("bcc", 0.42, 2.0, "base", 0.101814),
        ("fcc1", 0.42, 2.0, "base", 0.047167), ("fcc1", 0.33, 1.0, "base", 0.011731),
        ("fcc1", 0.33, 7.6, "base", 0.017718), ("bcc", 0.33, 7.6, "base", 0.031187),
        ("fcc2", 0.05, 2.0, "base", 2.342e-4),
        ("fcc2", 0.20, 2.0, "base", 0.019241), ("fcc2", 0.40, 2.0, "base", 0.101852),
        ("fcc2", 0.42, 2.0, "base", 0.113406), ("fcc2", 0.33, 1.0, "base", 0.029262),
        ("fcc2", 0.33, 4.0, "base", 0.095418), ("fcc2", 0.33, 7.6, "base", 0.038678),
        ("fcc2", 0.33, 16.0, "base", 7.907e-4)]
#: Full SD against Table II's tau_sy (printed to 3 figures, i.e. up to 0.17% rounding, plus the
#: bisection's 0.1% half-width). Measured: bcc 0.062500 (-0.16%), fcc1 0.029470 (-0.10%).
PAPER_SD_REL = 3e-3
BCC_DILUTE_YIELD = 0.058537


def _config(base_config, registry, kind, phi, kappa, constraint):
    base_config["lattice"] = {"kind": kind, "phi": phi}
    base_config["potential"] = {"kind": "debye_huckel", "kappa": kappa}
    base_config["constraint"] = {"kind": constraint}
    return parse_config(base_config, registry)


def _check(base_config, registry, kind, phi, kappa, constraint, expected):
    cfg = _config(base_config, registry, kind, phi, kappa, constraint)
    result = yield_stress(cfg, rel_tol=2e-3, reg=registry)
    assert result.lower < result.upper <= result.lower * (1 + 2.1e-3)
    # README: "static yield stresses (20 rows, <= 0.06%)"
    assert abs(result.yield_stress - expected) <= YIELD_STRESS.bound * expected


@pytest.mark.parametrize("kind, phi, kappa, constraint, expected", FAST)
def test_dilute_yield_stress_matches_quasistatic_value(base_config, builtin_registry, kind, phi,
                                                       kappa, constraint, expected):
    _check(base_config, builtin_registry, kind, phi, kappa, constraint, expected)


@pytest.mark.slow
@pytest.mark.parametrize("kind, phi, kappa, constraint, expected", SLOW)
def test_dilute_yield_stress_all_rows(base_config, builtin_registry, kind, phi, kappa,
                                      constraint, expected):
    _check(base_config, builtin_registry, kind, phi, kappa, constraint, expected)


@pytest.mark.parametrize("kind", ["bcc", "fcc1"])
def test_full_sd_yield_stress_matches_table_ii(base_config, builtin_registry, kind):
    base_config["hydrodynamics"] = {"kind": "stokesian"}
    cfg = _config(base_config, builtin_registry, kind, 0.33, 2.0, "base")
    result = yield_stress(cfg, rel_tol=2e-3, reg=builtin_registry)
    paper = table_ii_row(kind, 0.33, 2.0)["tau_sy"]
    assert abs(result.yield_stress - paper) <= PAPER_SD_REL * paper
    # CONVENTIONS.md: full SD holds 3-19% more than the hydrodynamics-free rest state
    dilute = next(row[-1] for row in FAST if row[:2] == (kind, 0.33))
    assert 1.03 * dilute < result.yield_stress < 1.19 * dilute


def _stress_run(base_config, registry, hydrodynamics, tau, **run):
    base_config["flow"] = {"mode": "stress", "shear_stress": tau}
    base_config["lattice"] = {"kind": "bcc", "phi": 0.33, "perturbation": 1e-3}
    base_config["hydrodynamics"] = {"kind": hydrodynamics}
    if run:
        base_config["run"] = run
    return integrate(parse_config(base_config, registry), reg=registry)


@pytest.mark.parametrize("hydrodynamics", HYDRODYNAMICS)
def test_stress_below_yield_comes_to_rest_within_a_cycle(base_config, builtin_registry,
                                                         hydrodynamics):
    """Half the hydrodynamics-free yield stress (below every hydrodynamics' tau_sy): the lattice
    comes to rest before it has sheared through one period, held by its electrostatic stress
    alone (the hydrodynamic stress vanishes with the motion)."""
    tau = 0.5 * BCC_DILUTE_YIELD
    res = _stress_run(base_config, builtin_registry, hydrodynamics, tau)
    s = res.summary
    assert s["flowing"] is False and s["stop_reason"] == "at_rest"
    assert s["viscosity"] is None and abs(s["shear_rate"]) < 1e-6
    assert s["final_strain"] < s["strain_period"]
    assert_meets_imposed_stress(res, tau)
    assert res.series["tau_el"][-1] == pytest.approx(tau, rel=1e-5)


@pytest.mark.parametrize("hydrodynamics", HYDRODYNAMICS)
def test_stress_above_yield_flows_with_energy_balance_closed(base_config, builtin_registry,
                                                             hydrodynamics):
    """tau = 0.1, above tau_sy for every hydrodynamics (bcc: 0.0585 dilute, 0.0626 full SD).
    dilute runs to a steady state; far_field and stokesian a few cycles (their steady state is
    not the point: the stress balance must hold at every instant)."""
    run = {} if hydrodynamics == "dilute" else {"max_cycles": 3}
    res = _stress_run(base_config, builtin_registry, hydrodynamics, 0.1, **run)
    s = res.summary
    assert s["flowing"] and (s["steady"] or hydrodynamics != "dilute")
    assert_meets_imposed_stress(res, 0.1)
    assert s["energy_balance_error"] < 1e-4
    # the electrostatics add to the high-frequency viscosity of the lattice's hydrodynamics
    assert s["viscosity_electrostatic"] > 0.0
    assert s["viscosity"] > s["viscosity_hydrodynamic"] >= 1 + 2.5 * 0.33 - 1e-12
