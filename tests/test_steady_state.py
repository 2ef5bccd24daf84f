"""Steady-state detection on synthetic cycle integrals: which quantities must be steady, and an
uncertainty that shows a quantity still drifting."""

from __future__ import annotations

import numpy as np
import pytest

from colloidkit.analysis.steady_state import Boundary, steady_state
from colloidkit.config import ConfigError, parse_config
from colloidkit.model.scene import QUADRATURES

INDEX = {name: i for i, name in enumerate(QUADRATURES)}


def _boundaries(tau, n1, n2=None):
    """Unit-length cycles at rate 1 with the given per-cycle means of S12, N1 (= S11 - S22) and
    N2 (= S22 - S33; zero by default)."""
    n2 = np.zeros(len(tau)) if n2 is None else np.asarray(n2)
    q = np.zeros(len(QUADRATURES))
    out = [Boundary(0.0, q.copy(), 0.0)]
    for k, (t, a, b) in enumerate(zip(tau, n1, n2, strict=True)):
        step = np.zeros_like(q)
        step[INDEX["strain"]] = 1.0
        step[INDEX["S12"]] = t
        step[INDEX["S11"]] = a + b  # S11 - S22 = a with S22 = b, S33 = 0
        step[INDEX["S22"]] = b
        step[INDEX["W"]] = step[INDEX["Phi"]] = t
        q = q + step
        out.append(Boundary(float(k + 1), q.copy(), 0.0))
    return out


def test_drifting_normal_stress_is_not_steady_when_asked_and_shows_its_drift_otherwise():
    n = 12
    tau = np.full(n, 2.0)
    n1 = 0.05 - 0.004 * np.arange(n)  # drifts 0.004 per cycle: 2e-3 of tau, 8% of N1
    s = steady_state(_boundaries(tau, n1), 3, 1e-3, "shear_stress")
    assert s is not None and s.averages["shear_stress"] == pytest.approx(2.0)
    # the window holds the last 3 cycles; the cycle before it is 0.008 above their mean
    assert s.averages["N1"] == pytest.approx(n1[-3:].mean())
    assert s.uncertainty["N1"] == pytest.approx(0.008)
    assert steady_state(_boundaries(tau, n1), 3, 1e-3, ["shear_stress", "N1", "N2"]) is None


def test_normal_stress_differences_share_one_scale():
    """N2 fluctuating around zero is steady when its changes are small against |N1|."""
    n = 8
    tau = np.full(n, 0.01)
    n1 = np.full(n, 0.02)
    n2 = 1e-6 * (-1.0) ** np.arange(n)  # relative to its own mean: never steady
    s = steady_state(_boundaries(tau, n1, n2), 3, 1e-3, ["shear_stress", "N1", "N2"])
    assert s is not None and s.multiplicity == 1
    # a zig-zag N2 of 1e-4 is 0.5% of |N1|: not steady cycle by cycle, steady in pairs
    m = 10
    zigzag = _boundaries(np.full(m, 0.01), np.full(m, 0.02), 1e-4 * (-1.0) ** np.arange(m))
    assert steady_state(zigzag, 3, 1e-3, ["N1", "N2"]) is None
    paired = steady_state(zigzag, 3, 1e-3, ["N1", "N2"], max_multiplicity=2)
    assert paired is not None and paired.multiplicity == 2
    assert paired.averages["N2"] == pytest.approx(0.0, abs=1e-15)


def test_steady_keys_are_validated(base_config, builtin_registry):
    base_config["run"] = {"steady_keys": ["shear_stress", "N3"]}
    with pytest.raises(ConfigError, match="N3"):
        parse_config(base_config, builtin_registry)
    base_config["run"] = {"steady_keys": ["shear_stress", "N1", "N2"]}
    assert parse_config(base_config, builtin_registry).run.steady_keys == [
        "shear_stress", "N1", "N2"]


def test_blocks_out_of_step_with_a_modulation_show_it_in_their_uncertainty():
    """A quasi-periodic record (modulation period 20.3 cycles): blocks of m = 20 cycles agree to
    1e-3, yet their mean misses the long-time mean by ~1e-3; the smooth-weighted average over
    the same cycles sees the gap, the block spread does not."""
    k = np.arange(600)
    tau = 1.0 + 0.05 * np.exp(np.cos(2.0 * np.pi * k / 20.3))
    record = _boundaries(tau, np.full(k.size, 0.5))
    n, s = next((n, s) for n in range(5, k.size) if (s := steady_state(
        record[:n + 1], 3, 1e-3, "shear_stress", max_multiplicity=32)) is not None)
    assert s.multiplicity == 20
    error = abs(s.averages["shear_stress"] - tau.mean())
    blocks = tau[n - 60:n].reshape(3, 20).mean(axis=1)  # the window's three blocks
    assert s.averages["shear_stress"] == pytest.approx(blocks.mean(), rel=1e-12)
    assert error > 10 * blocks.std()  # the block spread alone would claim far too much
    assert 0.5 * error < s.uncertainty["shear_stress"] < 2.0 * error


def test_block_spread_alone_gives_the_standard_error_of_the_block_means():
    """Window blocks m + d, m, m - d, m after a block at m: their mean and the smooth-weighted
    mean of all five blocks are both m, so the one-sigma uncertainty is the block spread alone,
    std(ddof=1) / sqrt(4) = d sqrt(2/3) / 2 (a second division by sqrt(n) would halve it)."""
    m, d = 2.0, 1.5e-3
    tau = np.array([m, m, m + d, m, m - d, m])  # a transient cycle, then the five blocks
    s = steady_state(_boundaries(tau, np.full(tau.size, 0.5)), 4, 1e-3, "shear_stress")
    assert s is not None and s.multiplicity == 1 and s.blocks == 4
    assert s.averages["shear_stress"] == pytest.approx(m, rel=1e-14)
    assert s.uncertainty["shear_stress"] == pytest.approx(d * np.sqrt(2.0 / 3.0) / 2.0,
                                                          rel=1e-9)


def test_transient_tail_is_the_geometric_remainder_of_the_block_changes():
    """Block means approaching b geometrically, b_j = b + c mu^j: each block's change times
    mu / (1 - mu) is its distance from b, so the tail is the mean of those distances."""
    from colloidkit.analysis.steady_state import transient_tail

    mu, c, b = 0.5, 1e-3, 1.0
    tau = b + c * mu ** np.arange(8)
    s = steady_state(_boundaries(tau, np.full(tau.size, 0.5)), 3, 1e-3, "shear_stress")
    tail = transient_tail(s, mu)["shear_stress"]
    window = tau[-3:]
    assert tail == pytest.approx(np.mean(window - b), rel=1e-9)
    assert transient_tail(s, 0.0)["shear_stress"] == 0.0


def test_normal_stress_differences_are_read_with_their_signs():
    """N1 = S11 - S22 and N2 = S22 - S33 from the time integrals, signs kept (Table I: N2 > 0 for
    bcc, < 0 for fcc1 and fcc2)."""
    n = 6
    s = steady_state(_boundaries(np.full(n, 0.02), np.full(n, 0.013), np.full(n, -0.004)), 3,
                     1e-3, "shear_stress")
    assert s.averages["N1"] == pytest.approx(0.013, rel=1e-12)
    assert s.averages["N2"] == pytest.approx(-0.004, rel=1e-12)
