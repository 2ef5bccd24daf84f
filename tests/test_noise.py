"""lattice.noise: random strains in the allowed motions at fixed strains, Brownian-scaled, and
steppers that continue from a kicked state."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from colloidkit.config import parse_config
from colloidkit.engine.noise import StrainNoise, strain_kick
from colloidkit.engine.runner import integrate
from colloidkit.model.scene import linear_relaxation_basis

SCENE = {
    "lattice": {"kind": "fcc2", "phi": 0.33, "perturbation": 1e-3, "seed": 1},
    "potential": {"kind": "debye_huckel", "kappa": 2.0},
    "hydrodynamics": {"kind": "dilute"},
    "constraint": {"kind": "base"},
    "flow": {"mode": "rate", "shear_rate": 1e-4},
    "integrator": {"kind": "auto"},
    "run": {"max_cycles": 4},
}


def _images(builtin_registry, name: str) -> np.ndarray:
    return linear_relaxation_basis(builtin_registry.get("constraint", name)())


@pytest.mark.parametrize("name", ["base", "no_normal", "rotating_layers"])
def test_a_kick_moves_the_lattice_only_as_the_constraint_lets_it_relax(builtin_registry, name):
    images = _images(builtin_registry, name)
    allowed = np.any(images != 0.0, axis=0)
    x = np.array([[2.1, 0.0, -1.0], [0.0, 0.0, 2.2], [1.3, -2.5, 0.4]])
    rng = np.random.default_rng(3)
    for _ in range(20):
        df = strain_kick(x, images, 1e-3, rng) @ np.linalg.inv(x) - np.eye(3)
        assert np.max(np.abs(df[~allowed])) < 1e-15 and np.min(np.abs(df[allowed])) > 1e-9
        assert abs(np.trace(df)) < 1e-15  # traceless: volume kept to first order


def test_kicks_fall_due_at_multiples_of_the_interval_however_the_steps_fall():
    noise = StrainNoise(1.0, 0.005, np.zeros((5, 3, 3)), seed=0)
    assert [noise.due(s) for s in (0.001, 0.006, 0.0061, 0.0249, 0.0301, 0.0302)] == [
        0, 1, 0, 3, 2, 0]


def test_kick_size_grows_like_the_square_root_of_the_strain_elapsed(builtin_registry):
    """The same draws after 4 intervals make a kick twice the size of one after 1 interval,
    so the variance injected per unit strain does not depend on the step sizes."""
    images = _images(builtin_registry, "base")
    x = np.eye(3)
    one = StrainNoise(1e-6, 0.005, images, seed=7).kick(x, 1) - x
    four = StrainNoise(1e-6, 0.005, images, seed=7).kick(x, 4) - x
    np.testing.assert_allclose(four, 2.0 * one, rtol=1e-12)
    draws = np.random.default_rng(np.random.SeedSequence([7, 1])).standard_normal(5)
    expected = 1e-6 * math.sqrt(0.005) * np.einsum("k,kij->ij", draws, images)
    # (I + dF) - I cancels: |dF| ~ 1e-7 keeps ~2e-9 of it exact, hence rtol 1e-8
    np.testing.assert_allclose(one, expected, rtol=1e-8, atol=1e-24)


@pytest.mark.parametrize("name", ["cash_karp", "rkc", "auto"])
def test_a_stepper_continues_exactly_from_a_jumped_state(builtin_registry, name):
    """y' = -y is linear and the error control relative (atol negligible): a run that jumps to
    twice its state at t ~ 1 must end at exactly twice the state of a run that does not, step
    for step. A stale derivative or state after the jump would break that at O(h)."""
    cls = builtin_registry.get("integrator", name)

    def stepper():
        return cls(cls.Params(rtol=1e-8, atol=1e-300)).stepper(
            lambda t, y: -y, 0.0, np.array([1.0, 3.0]), 2.0)

    plain, jumped = stepper(), stepper()
    while jumped.t < 1.0:
        plain.step()
        jumped.step()
    y = jumped.y
    assert jumped.jump(2.0 * y, -2.0 * y)
    for s in (plain, jumped):
        while not s.finished:
            s.step()
    np.testing.assert_allclose(jumped.y, 2.0 * plain.y, rtol=1e-13)
    np.testing.assert_allclose(plain.y, np.array([1.0, 3.0]) * math.exp(-2.0), rtol=1e-5)


def test_a_stepper_that_cannot_jump_says_so(builtin_registry):
    cls = builtin_registry.get("integrator", "radau")
    s = cls(cls.Params()).stepper(lambda t, y: -y, 0.0, np.ones(2), 1.0)
    assert s.jump(np.ones(2), -np.ones(2)) is False


def _run(builtin_registry, **lattice):
    data = copy.deepcopy(SCENE)
    data["lattice"].update(lattice)
    return integrate(parse_config(data, builtin_registry), reg=builtin_registry).summary


def test_noise_replaces_round_off_as_the_seed_of_the_slips(builtin_registry):
    """fcc2 at rate 1e-4: without lattice.noise the slips first grow out of round-off, and the
    second such departure switches noise of run.symmetry_breaking on; with lattice.noise the
    lateral relaxation never sits at round-off, the kicks fall every interval of strain from the
    start, and a seeded run repeats exactly."""
    quiet = _run(builtin_registry)
    noisy = _run(builtin_registry, noise=1e-6)
    again = _run(builtin_registry, noise=1e-6)
    assert [e["reason"] for e in quiet["orbit_escapes"]] == ["roundoff_departures"]
    assert quiet["noise_from_strain"] > 0.0 and quiet["noise_kicks"] > 0
    assert noisy["roundoff_seeded_departures"] == 0 and not noisy["orbit_escapes"]
    assert noisy["noise_from_strain"] is None
    assert not any("round-off" in f for f in noisy["flags"])
    intervals = noisy["final_strain"] / 0.005
    assert 0.8 * intervals < noisy["noise_kicks"] <= intervals
    assert again["shear_stress"] == noisy["shear_stress"]
    assert noisy["energy_balance_error"] < 1e-3


def test_noise_with_an_implicit_stiff_phase_restarts_the_stepper(builtin_registry):
    data = copy.deepcopy(SCENE)
    data["lattice"]["noise"] = 1e-6
    data["integrator"] = {"kind": "auto", "stiff_method": "radau"}
    data["run"] = {"max_cycles": 2}
    s = integrate(parse_config(data, builtin_registry), reg=builtin_registry).summary
    assert s["noise_kicks"] > 0 and s["flowing"]
