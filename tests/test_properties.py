"""Static properties: relaxed Hessian detects the mechanically unstable bcc lattice."""

import pytest

from colloidkit.config import parse_config
from colloidkit.workflows.properties import static_properties


@pytest.mark.parametrize("kind, kappa, stable", [("bcc", 2.0, True), ("bcc", 3.0, True),
                                                 ("bcc", 4.0, False), ("bcc", 7.6, False),
                                                 ("fcc2", 7.6, True), ("fcc1", 16.0, True)])
def test_relaxed_hessian_flags_bcc_instability_above_kappa_3_3(base_config, builtin_registry,
                                                               kind, kappa, stable):
    base_config["lattice"] = {"kind": kind, "phi": 0.33}
    base_config["potential"] = {"kind": "debye_huckel", "kappa": kappa}
    props = static_properties(parse_config(base_config, builtin_registry), builtin_registry)
    assert props["mechanically_stable"] is stable
    assert (props["relaxed_hessian_min_eigenvalue"] > 0) is stable


def test_properties_report_the_cycle_the_run_averages_over(base_config, builtin_registry):
    """fcc2 repeats after a strain of 3/sqrt(2) (CONVENTIONS.md); a basis with layers normal to
    e2 but no lattice row along e1 gets the nominal cycle the run will use, marked inexact."""
    from colloidkit.engine.runner import integrate

    props = static_properties(parse_config(base_config, builtin_registry), builtin_registry)
    assert props["averaging_cycle"] == pytest.approx(3 / 2**0.5, rel=1e-12)
    assert props["averaging_cycle_exact"] is True
    base_config["lattice"] = {"kind": "basis", "perturbation": 1e-3,
                              "vectors": [[0.5, 0.0, 2.9], [3.0, 0.0, 0.2], [1.2, 2.6, 0.4]]}
    config = parse_config(base_config, builtin_registry)
    props = static_properties(config, builtin_registry)
    assert props["strain_period"] is None and props["averaging_cycle_exact"] is False
    base_config["run"] = {"max_cycles": 3}
    run = integrate(parse_config(base_config, builtin_registry), reg=builtin_registry)
    assert run.summary["strain_period"] == pytest.approx(props["averaging_cycle"], rel=1e-12)
    assert run.summary["period_exact"] is False
