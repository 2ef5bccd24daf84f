"""High-shear plateau viscosity of full Stokesian dynamics against Table II's eta_inf.

A controlled-rate run at shear rate 10 to steady state: the lattice moves almost affinely along
straight trajectories (electrostatic viscosity < 1% of the total), so this is the high-shear
limit. The mean distortion of the lattice relaxes on the electrostatic time eta/G0 ~ 6, i.e. over
~50 cycles at rate 10, and only then are N1 and N2 steady (run.steady_keys): fcc1 0.33 goes from
2.265 in the first cycle to 2.180 (layers 1% further apart), the value it also has at rate 1.
"""

import pytest
from claims import ETA_INF

from colloidkit.config import parse_config
from colloidkit.engine.runner import integrate
from colloidkit_studies.reference import table_ii_row

MATCHING = [("fcc2", 0.05), ("fcc2", 0.20), ("fcc2", 0.33), ("bcc", 0.33)]
# At phi >= 0.40 the straight fcc2 path passes a base particle at a gap of ~0.02 a; full SD gives
# 2.99 (0.40) against the paper's 2.75, far-field-only 2.41: the plateau is dominated by that
# near-contact passage (see docs/accuracy.md). Strict: a fix must be noticed.
MISSING = [("fcc2", 0.40, 10.0), ("fcc2", 0.42, 0.1)]


def _run(base_config, registry, kind, phi, rate):
    base_config["lattice"] = {"kind": kind, "phi": phi, "perturbation": 1e-3, "seed": 1}
    base_config["hydrodynamics"] = {"kind": "stokesian"}
    base_config["flow"] = {"mode": "rate", "shear_rate": rate}
    return integrate(parse_config(base_config, registry), reg=registry).summary


@pytest.mark.parametrize("kind, phi", MATCHING)
def test_high_shear_viscosity_matches_table_ii(base_config, builtin_registry, kind, phi):
    s = _run(base_config, builtin_registry, kind, phi, 10.0)
    assert s["steady"] and s["energy_balance_error"] < 1e-5
    assert abs(s["viscosity_electrostatic"]) < 0.01 * s["viscosity"]
    # README: "within 2% of Table II" (docs/reproduction.md: -0.5% .. +1.6% on the plateaus)
    assert s["viscosity"] == pytest.approx(table_ii_row(kind, phi, 2.0)["eta_inf"],
                                           rel=ETA_INF.bound)


@pytest.mark.parametrize("kind, phi, rate", MISSING)
@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="near-contact passage at phi >= 0.40; see module doc")
def test_high_shear_viscosity_dense_fcc2(base_config, builtin_registry, kind, phi, rate):
    s = _run(base_config, builtin_registry, kind, phi, rate)
    assert s["viscosity"] == pytest.approx(table_ii_row(kind, phi, 2.0)["eta_inf"],
                                           rel=ETA_INF.bound)


def test_relaxed_fcc1_plateau_is_newtonian_and_3_percent_below_table_ii(base_config,
                                                                        builtin_registry):
    """fcc1 0.33, relaxed: the same viscosity at rates 1 and 10 (a Newtonian plateau), 2.18
    against the paper's 2.25; the unrelaxed first cycles give the paper's value."""
    at_ten = _run(base_config, builtin_registry, "fcc1", 0.33, 10.0)
    at_one = _run(base_config, builtin_registry, "fcc1", 0.33, 1.0)
    assert at_ten["steady"] and at_one["steady"]
    assert at_ten["viscosity"] == pytest.approx(at_one["viscosity"], rel=0.01)
    paper = table_ii_row("fcc1", 0.33, 2.0)["eta_inf"]
    assert 0.95 * paper < at_ten["viscosity"] < 0.98 * paper
