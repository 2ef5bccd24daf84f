"""Tests of the example DLVO plugin: pair physics, lattice-sum derivatives, reduction to
Debye-Hueckel (bit for bit: the same driver and the same arithmetic), selection through the real
entry point, and a short run with energy balance."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import yaml
from colloidkit import conformance as testing
from colloidkit.config import ConfigError, parse_config
from colloidkit.core.compiled import kernel_spec
from colloidkit.core.registry import registry
from colloidkit.geometry.lattice import build

from colloidkit_dlvo.kernels import dlvo_pair, hamaker_bracket, switch
from colloidkit_dlvo.potential import DLVO

#: Tight screened cutoff for finite differences (a crossing point jumps V by ~tolerance x V).
FD_TOLERANCE = 1e-15
LATTICES = testing.standard_lattices(phi=0.3)
RUN_CONFIG = {
    "lattice": {"kind": "fcc1", "phi": 0.3, "perturbation": 1e-3, "seed": 1},
    "potential": {"kind": "dlvo", "kappa": 2.0, "hamaker": 0.3},
    "hydrodynamics": {"kind": "dilute"},
    "constraint": {"kind": "base"},
    "flow": {"mode": "rate", "shear_rate": 0.5},
    "integrator": {"kind": "auto"},
}


def dlvo(hamaker: float = 0.3, **extra: float) -> DLVO:
    return DLVO(DLVO.Params(kappa=2.0, hamaker=hamaker, tolerance=FD_TOLERANCE, **extra))


def closed_form_bracket(r: float) -> float:
    """b(r) = 2/(r^2-4) + 2/r^2 + ln((r^2-4)/r^2), straight from the Hamaker formula."""
    return 2.0 / (r * r - 4.0) + 2.0 / (r * r) + math.log((r * r - 4.0) / (r * r))


@pytest.mark.parametrize("r", [2.05, 2.5, 3.0, 3.999, 4.001, 6.0, 15.0])
def test_pair_force_is_minus_the_derivative_of_the_pair_energy(r):
    h = 1e-4 * r
    screened = np.array([2.0, 0.0, 16.0])  # kappa, hamaker, r_switch
    full = np.array([2.0, 0.3, 5.0])  # the switch acts between 5 and 10
    for fn in (hamaker_bracket, lambda t: switch(t, 5.0), lambda t: dlvo_pair(t, screened),
               lambda t: dlvo_pair(t, full)):
        u, du, d2u = fn(r)
        fd1 = testing.derivative(lambda t, fn=fn: fn(r + t)[0], h)
        fd2 = testing.derivative(lambda t, fn=fn: fn(r + t)[0], h, order=2)
        assert du == pytest.approx(fd1, rel=1e-7, abs=1e-14)
        assert d2u == pytest.approx(fd2, rel=1e-5, abs=1e-12)


@pytest.mark.parametrize("r", [2.01, 3.0, 4.0, 4.0 + 1e-12, 8.0])
def test_bracket_is_the_hamaker_sphere_sphere_formula_on_both_sides_of_the_series_switch(r):
    assert hamaker_bracket(r)[0] == pytest.approx(closed_form_bracket(r), rel=1e-9)


def test_van_der_waals_is_attractive_and_decays_as_r_to_the_minus_6():
    r = 200.0
    assert hamaker_bracket(r)[0] * r**6 == pytest.approx(32.0 / 3.0, rel=1e-3)  # u -> -16A/9r^6
    assert all(hamaker_bracket(t)[0] > 0.0 for t in (2.1, 3.0, 10.0))  # u_vdW = -(A/6) b < 0


@pytest.mark.parametrize("name", list(LATTICES))
def test_stress_is_minus_energy_derivative_and_modulus_is_second_derivative(name):
    pot = dlvo()
    testing.check_stress_is_energy_derivative(pot, LATTICES[name], name)
    testing.check_modulus(pot, LATTICES[name], name)


def test_full_conformance_suite():
    testing.check_potential(dlvo(hamaker=1.0))


@pytest.mark.parametrize("kappa", [1.0, 2.0, 7.6])
@pytest.mark.parametrize("name", list(LATTICES))
def test_hamaker_zero_is_exactly_the_builtin_debye_huckel(name, kappa):
    ours = DLVO(DLVO.Params(kappa=kappa, hamaker=0.0, tolerance=1e-14))
    builtin = registry().get("potential", "debye_huckel").from_dict({"kappa": kappa,
                                                                     "tolerance": 1e-14})
    x = LATTICES[name]
    for with_modulus in (False, True):
        v, s, g0 = ours.lattice_sums(x, with_modulus)
        v_dh, s_dh, g0_dh = builtin.lattice_sums(x, with_modulus)
        assert v == v_dh and g0 == g0_dh
        np.testing.assert_array_equal(s, s_dh)
    assert ours.cutoff(x) == builtin.cutoff(x)


def test_the_continuum_term_keeps_the_compiled_lattice_sum_out_of_fused_rates():
    """DLVO adds to the lattice sums (``lattice_sums`` overridden), so the driver's compiled
    kernel, which has only the pair sums, is not offered; Debye-Hueckel's is."""
    builtin = registry().get("potential", "debye_huckel").from_dict({"kappa": 2.0})
    assert kernel_spec(dlvo()) is None
    assert kernel_spec(builtin) is not None


def test_attraction_lowers_energy_stress_and_modulus():
    x = build("fcc1", 0.3)
    rep, att = dlvo(0.0), dlvo(0.3)
    assert att.energy(x) < rep.energy(x)
    assert np.trace(att.stress(x)) < np.trace(rep.stress(x))
    assert att.modulus(x) < rep.modulus(x)


@pytest.mark.parametrize("name", ["fcc1", "bcc-generic"])
def test_van_der_waals_sum_converges_in_the_switch_radius(name):
    """The switched direct sum plus its continuum tail barely moves when r_switch doubles."""
    x = LATTICES[name]
    v16, s16, g16 = dlvo(1.0, r_switch=16.0).lattice_sums(x)
    v32, s32, g32 = dlvo(1.0, r_switch=32.0).lattice_sums(x)
    assert v16 == pytest.approx(v32, rel=1e-9)
    assert np.abs(s16 - s32).max() <= 1e-8 * np.abs(s32).max()
    assert g16 == pytest.approx(g32, rel=1e-6, abs=1e-8 * np.linalg.norm(s32))


def test_entry_point_registers_dlvo_and_config_selects_it_by_kind():
    entry = registry().models["potential"]["dlvo"]
    assert entry.cls is DLVO
    assert entry.provider == "colloidkit-dlvo:dlvo"
    config = parse_config(RUN_CONFIG)
    assert config.potential.kind == "dlvo"
    assert isinstance(config.potential.params, DLVO.Params)
    assert config.potential.params.hamaker == 0.3


@pytest.mark.parametrize("field, value", [("kappa", 0.0), ("hamaker", -0.1),
                                          ("tolerance", 0.5), ("r_switch", 2.0)])
def test_invalid_parameters_are_config_errors_naming_the_field(field, value):
    data = json.loads(json.dumps(RUN_CONFIG))
    data["potential"][field] = value
    with pytest.raises(ConfigError, match=f"potential.{field}"):
        parse_config(data)


def test_unknown_key_is_rejected_with_a_suggestion():
    data = json.loads(json.dumps(RUN_CONFIG))
    data["potential"]["hamaker_constant"] = 0.1
    with pytest.raises(ConfigError, match="did you mean 'hamaker'"):
        parse_config(data)


def test_params_are_frozen():
    params = DLVO.Params(kappa=2.0, hamaker=0.1)
    with pytest.raises(ValueError, match="frozen"):
        params.hamaker = 0.2


def test_short_run_reaches_steady_state_with_the_energy_balance_closed(tmp_path):
    cfg = tmp_path / "dlvo.yaml"
    cfg.write_text(yaml.safe_dump(RUN_CONFIG))
    out = tmp_path / "run"
    res = subprocess.run([sys.executable, "-c", "from colloidkit.cli import main; main()", "run",
                          str(cfg), "--out", str(out), "--quiet"],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steady"] and summary["flowing"] and not summary["flags"]
    assert summary["energy_balance_error"] < 1e-5
    # <W> = <Phi> + <dV/dt>; <dV/dt> vanishes only as the run approaches exact periodicity,
    # which run.steady_tol (1e-3) bounds
    assert summary["work_rate"] == pytest.approx(summary["dissipation_rate"], rel=2e-3)
    assert summary["viscosity"] == pytest.approx(
        summary["viscosity_hydrodynamic"] + summary["viscosity_electrostatic"], rel=1e-12)
    assert yaml.safe_load((out / "config.resolved.yaml").read_text())["potential"]["kind"] == "dlvo"
