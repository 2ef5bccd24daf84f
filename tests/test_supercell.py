"""Supercells and explicit positions (colloidkit.geometry.supercell, lattice.cells and
lattice.positions of the config): counts, volume fraction, overlap under any image, the config's
errors and the seeded particle perturbation."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from colloidkit.config import parse_config
from colloidkit.config.sections import ConfigError, LatticeConfig
from colloidkit.geometry.lattice import LatticeError, build, volume_fraction
from colloidkit.geometry.supercell import MAX_PARTICLES, check_positions, fractional, replicate


def phi_of(cell: np.ndarray, positions: np.ndarray) -> float:
    return len(positions) * volume_fraction(cell)


def test_replicate_counts_copies_and_keeps_the_volume_fraction():
    x = build("bcc", 0.3)
    base = np.array([[0.0, 0.0, 0.0], [0.1, 0.2, 0.3]]) @ x.T  # any basis of particles
    big, r = replicate(x, base, (2, 3, 1))
    assert big.shape == (3, 3) and r.shape == (2 * 6, 3)
    np.testing.assert_allclose(big, x * [2, 3, 1])
    assert phi_of(big, r) == pytest.approx(phi_of(x, base), rel=1e-14)
    # every copy is a particle plus a lattice vector of the primitive cell
    ints = fractional(x, r[2:] - np.tile(base, (5, 1)))
    np.testing.assert_allclose(ints, np.round(ints), atol=1e-12)
    # copies lie inside the supercell and are distinct
    f = fractional(big, r)
    assert f.min() > -1e-12 and f.max() < 1.0
    assert len(np.unique(np.round(f, 9), axis=0)) == 12


def test_replicated_crystal_passes_the_overlap_check_and_a_denser_one_fails():
    x = build("fcc2", 0.7)
    check_positions(*replicate(x, np.zeros((1, 3)), (2, 2, 2)))
    with pytest.raises(LatticeError, match="overlap"):
        check_positions(*replicate(build("fcc2", 0.75), np.zeros((1, 3)), (2, 2, 2)))


def test_overlap_only_with_an_image_of_a_sheared_cell_is_found():
    """Cell columns (5,0,0), (4.5,5,0), (0,0,5): the particles at fractional (0.05,0.02,0) and
    (0.54,0.35,0) have the nearest-image fractional offset (0.49, 0.33, 0), 4.27 apart, but the
    image -x1 of the second is 1.96 from the first (rounding fractional offsets alone misses
    it in a sheared cell)."""
    cell = np.array([[5.0, 4.5, 0.0], [0.0, 5.0, 0.0], [0.0, 0.0, 5.0]])
    frac = np.array([[0.05, 0.02, 0.0], [0.54, 0.35, 0.0]])
    r = frac @ cell.T
    assert np.linalg.norm(r[1] - r[0]) == pytest.approx(4.2669, abs=1e-4)
    with pytest.raises(LatticeError, match=r"particle 0 and particle 1 are 1\.96"):
        check_positions(cell, r)
    # a little farther apart along e2 they do not overlap: 2.06 through the same image
    check_positions(cell, r + [[0, 0, 0], [0, 0.05, 0]])
    # one particle only: its own images are 5 apart
    check_positions(cell, np.zeros((1, 3)))


def test_own_image_and_outside_the_cell_are_reported():
    thin = np.diag([1.9, 6.0, 6.0])
    with pytest.raises(LatticeError, match="own image"):
        check_positions(thin, np.zeros((1, 3)))
    cell = 6.0 * np.eye(3)
    for f in ([1.0, 0.2, 0.2], [0.2, -0.01, 0.2]):
        with pytest.raises(LatticeError, match="outside the cell"):
            check_positions(cell, np.array([f]) @ cell.T)
    check_positions(cell, np.array([[0.0, 0.5, 0.999]]) @ cell.T)


def lattice(**kw) -> dict:
    return {"kind": "sc", "phi": 0.3, **kw}


def test_config_positions_set_phi_for_all_particles_and_cells_replicate():
    cfg = LatticeConfig(**lattice(positions=[[0, 0, 0], [0.5, 0.5, 0.5]], cells=[2, 1, 3]))
    assert cfg.particle_count == 12
    x, r = cfg.initial_particles()
    assert r.shape == (12, 3)
    assert phi_of(x, r) == pytest.approx(0.3, rel=1e-13)
    # the bcc conventional cell of sc + centre at 0.3 is bcc at 0.3, with its nearest distance
    d = np.sqrt(3) / 2 * x[0, 0] / 2
    assert d == pytest.approx(np.sqrt(3) / 2 * (2 * 4 * np.pi / 3 / 0.3) ** (1 / 3))
    # without positions and cells the config and its dump are those of one particle
    one = LatticeConfig(kind="fcc2", phi=0.33, perturbation=1e-3, seed=1)
    x1, r1 = one.initial_particles()
    np.testing.assert_array_equal(x1, one.initial_basis())
    np.testing.assert_array_equal(r1, np.zeros((1, 3)))
    assert "cells" not in one.model_dump() and one.particle_count == 1


@pytest.mark.parametrize(("change", "field", "words"), [
    ({"positions": [[0, 0, 0], [0.1, 0.1, 0.1]]}, "lattice.positions", "overlap"),
    ({"positions": [[0, 0, 0], [0.5, 1.2, 0.5]]}, "lattice.positions", "outside the cell"),
    ({"positions": [[0, 0, 0], [0.5, 0.5]]}, "lattice.positions", "3-vectors"),
    ({"positions": []}, "lattice.positions", "3-vectors"),
    ({"positions": [[0, 0, 0], [0.5, float("nan"), 0.5]]}, "lattice.positions", "finite"),
    ({"cells": [2, 0, 1]}, "lattice.cells", "positive integers"),
    ({"cells": [2, 2]}, "lattice.cells", "positive integers"),
    ({"cells": [11, 10, 10]}, "lattice.cells", f"more than {MAX_PARTICLES}"),
    ({"cells": [2, 2, 2], "perturbation": 1.5}, "lattice", "perturbation 1.5: spheres overlap"),
])
def test_config_errors_name_the_field(base_config, builtin_registry, change, field, words):
    base_config["lattice"] = lattice(**change)
    with pytest.raises(ConfigError) as err:
        parse_config(base_config, builtin_registry)
    message = str(err.value)
    assert re.match(rf"{re.escape(field)}[:\[]", message) and words in message, message


def test_particle_perturbation_is_seeded_with_the_given_rms_and_no_mean():
    cfg = LatticeConfig(kind="fcc2", phi=0.33, cells=[2, 2, 2], perturbation=0.05, seed=7)
    x0, r0 = cfg.initial_particles(perturbed=False)
    x, r = cfg.initial_particles()
    np.testing.assert_array_equal(x, x0)  # the cell is not kicked with several particles
    f = fractional(x, r - r0)
    kick = (f - np.round(f)) @ x.T  # displacement modulo the supercell
    assert math.sqrt(np.mean(np.sum(kick**2, axis=1))) == pytest.approx(0.05, rel=1e-12)
    np.testing.assert_allclose(kick.mean(axis=0), 0.0, atol=1e-15)
    fr = fractional(x, r)
    assert fr.min() >= 0.0 and fr.max() < 1.0
    np.testing.assert_array_equal(r, cfg.initial_particles()[1])  # reproducible
    other = LatticeConfig(kind="fcc2", phi=0.33, cells=[2, 2, 2], perturbation=0.05, seed=8)
    assert np.abs(other.initial_particles()[1] - r).max() > 1e-3
