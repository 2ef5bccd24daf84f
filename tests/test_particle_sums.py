"""Pair sums of several particles per cell (colloidkit.geometry.particle_sums): the N = 1 lattice
sums, supercells of the same crystal, and F = -grad(vol V), n<xF> = -dV/dE by finite
differences, with the symmetries of a periodic scene."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from colloidkit.geometry.lattice import build
from colloidkit.geometry.lattice_sums import cutoff_radius
from colloidkit.geometry.particle_sums import particle_sum
from colloidkit.geometry.supercell import check_positions, replicate
from colloidkit_builtin.electrostatics.debye_huckel import DebyeHuckel
from colloidkit_builtin.electrostatics.derjaguin import Derjaguin

POTENTIALS = [DebyeHuckel, Derjaguin]
#: finite differences divide the jump of a truncated sum at r_cut (~tolerance V) by h
FD_TOLERANCE = 1e-15
SHEAR = np.eye(3) + 0.3 * np.outer([1.0, 0, 0], [0, 1.0, 0])


def potential(cls, tolerance: float = 1e-14):
    return cls.from_dict({"kappa": 2.0, "tolerance": tolerance})


def random_scene(seed: int, n: int = 4, phi: float = 0.25) -> tuple[np.ndarray, np.ndarray]:
    """A triclinic cell holding n spheres at random, non-overlapping, positions (N phi/n each)."""
    rng = np.random.default_rng(seed)
    cell = (np.eye(3) + 0.25 * rng.normal(size=(3, 3)))
    cell *= (n * 4 * np.pi / 3 / phi / np.linalg.det(cell)) ** (1 / 3)
    while True:
        r = rng.uniform(size=(n, 3)) @ cell.T
        try:
            check_positions(cell, r)
        except ValueError:
            continue
        return cell, r


def fd(fn, h: float) -> float:
    """Fourth-order central difference of fn at 0."""
    return (8 * (fn(h) - fn(-h)) - (fn(2 * h) - fn(-2 * h))) / (12 * h)


@pytest.mark.parametrize("cls", POTENTIALS)
def test_one_particle_at_the_origin_is_the_lattice_sum(cls):
    pot = potential(cls, 1e-10)
    x = SHEAR @ build("fcc2", 0.33)
    v0, s0 = pot.energy_and_stress(x)
    v, forces, s = pot.particle_forces(x, np.zeros((1, 3)))
    assert v == pytest.approx(v0, rel=1e-12, abs=0)
    np.testing.assert_allclose(s, s0, rtol=0, atol=1e-12 * np.abs(s0).max())
    assert np.all(forces == 0.0)
    # the same cutoff: tolerance / N with N = 1
    assert pot.cutoff(x, with_modulus=False) == cutoff_radius(x, False, *pot.sum_arguments())


def conventional(kind: str, phi: float) -> tuple[np.ndarray, np.ndarray]:
    """Cubic cell (edge s along e1, e2, e3) and its 2 (bcc) or 4 (fcc) particles at phi."""
    n = 2 if kind == "bcc_cubic" else 4
    s = (n * 4 * np.pi / 3 / phi) ** (1 / 3)
    frac = [[0, 0, 0], [0.5, 0.5, 0.5]] if n == 2 else \
        [[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]
    return s * np.eye(3), s * np.array(frac, dtype=float)


@pytest.mark.parametrize("cls", POTENTIALS)
@pytest.mark.parametrize(("cell", "positions", "primitive"), [
    pytest.param(*replicate(build("fcc2", 0.33), np.zeros((1, 3)), (2, 2, 2)),
                 build("fcc2", 0.33), id="fcc2-2x2x2"),
    pytest.param(*replicate(build("bcc", 0.33), np.zeros((1, 3)), (2, 1, 3)),
                 build("bcc", 0.33), id="bcc-2x1x3"),
    pytest.param(*conventional("bcc_cubic", 0.3), build("bcc_cubic", 0.3), id="bcc-cubic"),
    pytest.param(*conventional("fcc_cubic", 0.3), build("fcc_cubic", 0.3), id="fcc-cubic"),
])
def test_supercells_and_cubic_cells_give_the_primitive_sums_and_no_forces(
        cls, cell, positions, primitive):
    """Sheared (so that the cubic crystals' stress is not isotropic), cell and particles
    together; both sums converged to ~1e-14, compared to 1e-12."""
    pot = potential(cls)
    v0, s0 = pot.energy_and_stress(SHEAR @ primitive)
    v, forces, s = pot.particle_forces(SHEAR @ cell, positions @ SHEAR.T)
    assert v == pytest.approx(v0, rel=1e-12, abs=0)
    np.testing.assert_allclose(s, s0, rtol=0, atol=1e-12 * np.abs(s0).max())
    # force scale: one neighbour's force, vol n<xF> / (N r_nn); round-off leaves ~1e-15 of it
    scale = np.trace(s0) * abs(np.linalg.det(cell)) / len(positions)
    assert np.abs(forces).max() < 1e-12 * scale


@pytest.mark.parametrize("cls", POTENTIALS)
def test_forces_are_minus_the_gradient_of_the_cell_energy_and_sum_to_zero(cls):
    pot = potential(cls, FD_TOLERANCE)
    cell, r = random_scene(1)
    vol = np.linalg.det(cell)
    _, forces, _ = pot.particle_forces(cell, r)
    assert np.abs(forces.sum(axis=0)).max() < 1e-13 * np.abs(forces).max()
    for i in range(len(r)):
        for k in range(3):
            def energy(h, i=i, k=k):
                moved = r.copy()
                moved[i, k] += h
                return vol * pot.particle_forces(cell, moved)[0]
            assert -fd(energy, 1e-4) == pytest.approx(forces[i, k], abs=1e-9 * np.abs(forces).max())


@pytest.mark.parametrize("cls", POTENTIALS)
def test_stress_is_minus_the_energy_derivative_under_affine_strain_of_cell_and_particles(cls):
    """Traceless E: -dV/deps = n<xF> : E; any symmetric E: -dV/deps = n<xF> : E + V tr E."""
    pot = potential(cls, FD_TOLERANCE)
    cell, r = random_scene(2)
    v, _, s = pot.particle_forces(cell, r)
    rng = np.random.default_rng(3)
    for traceless in (True, False):
        a = rng.normal(size=(3, 3))
        e = a + a.T
        if traceless:
            e -= np.trace(e) / 3 * np.eye(3)

        def energy(h, e=e):
            m = np.eye(3) + h * e
            return pot.particle_forces(m @ cell, r @ m.T)[0]
        expected = np.sum(s * e) + (0.0 if traceless else v * np.trace(e))
        assert -fd(energy, 1e-5) == pytest.approx(expected, rel=1e-9)


def test_rigid_translation_and_relabelling_change_nothing():
    pot = potential(DebyeHuckel)
    cell, r = random_scene(4, n=5)
    v, forces, s = pot.particle_forces(cell, r)
    shift = np.array([3.7, -11.2, 0.4])
    v2, f2, s2 = pot.particle_forces(cell, r + shift)  # most leave the cell: reduced inside
    assert v2 == pytest.approx(v, rel=1e-13)
    np.testing.assert_allclose(f2, forces, atol=1e-12 * np.abs(forces).max())
    np.testing.assert_allclose(s2, s, atol=1e-13 * np.abs(s).max())
    perm = np.array([3, 0, 4, 1, 2])
    v3, f3, s3 = pot.particle_forces(cell, r[perm])
    assert v3 == pytest.approx(v, rel=1e-13)
    np.testing.assert_allclose(f3, forces[perm], atol=1e-12 * np.abs(forces).max())
    np.testing.assert_allclose(s3, s, atol=1e-13 * np.abs(s).max())


def test_rotating_the_scene_rotates_forces_and_stress():
    pot = potential(Derjaguin)
    cell, r = random_scene(5)
    q = Rotation.from_rotvec([0.4, -1.1, 0.7]).as_matrix()
    v, forces, s = pot.particle_forces(cell, r)
    v2, f2, s2 = pot.particle_forces(q @ cell, r @ q.T)
    assert v2 == pytest.approx(v, rel=1e-13)
    np.testing.assert_allclose(f2, forces @ q.T, atol=1e-12 * np.abs(forces).max())
    np.testing.assert_allclose(s2, q @ s @ q.T, atol=1e-13 * np.abs(s).max())


def test_brute_force_sum_over_an_integer_box_agrees_at_a_fixed_cutoff():
    """particle_sum against the definition written out in numpy: every (i, j, n) in a box."""
    pot = potential(DebyeHuckel)
    cell, r = random_scene(6, n=3)
    r_cut = 9.0
    pair = pot.sum_arguments()[0]
    v, forces, s = particle_sum(pair, cell, r, r_cut)
    n = np.stack(np.meshgrid(*[np.arange(-6, 7)] * 3, indexing="ij"), -1).reshape(-1, 3)
    c = 4 * np.pi / 3
    vol = np.linalg.det(cell)
    v_ref, f_ref, s_ref = 0.0, np.zeros_like(r), np.zeros((3, 3))
    for i in range(len(r)):
        for j in range(len(r)):
            d = r[j] + n @ cell.T - r[i]
            dist = np.linalg.norm(d, axis=1)
            keep = (dist > 0) & (dist < r_cut)
            d, dist = d[keep], dist[keep]
            u = np.exp(-2.0 * (dist - 2.0)) / dist
            du = -u * (2.0 + 1.0 / dist)
            v_ref += c / vol * u.sum()
            f_ref[i] += 2 * c * np.sum((du / dist)[:, None] * d, axis=0)
            s_ref += c / vol * np.einsum("k,ka,kb->ab", -du / dist, d, d)
    assert v == pytest.approx(v_ref, rel=1e-13)
    np.testing.assert_allclose(forces, f_ref, atol=1e-13 * np.abs(f_ref).max())
    np.testing.assert_allclose(s, s_ref, atol=1e-13 * np.abs(s_ref).max())


def test_coincident_particles_are_refused():
    pot = potential(DebyeHuckel)
    cell = 4.0 * np.eye(3)
    with pytest.raises(FloatingPointError, match="coincide"):
        pot.particle_forces(cell, np.array([[0.5, 0.5, 0.5], [4.5, 0.5, 0.5]]))
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        pot.particle_forces(cell, np.zeros((0, 3)))


@pytest.mark.parametrize("tolerance", [1e-4, 1e-8])
def test_truncation_error_stays_below_the_tolerance_with_several_particles(tolerance):
    """The N-particle cutoff (the cell's N = 1 radius at tolerance / N) bounds the relative error
    of V and |n<xF>|_F, measured against a 1e-15 sum, for a supercell and a random scene."""
    loose, tight = potential(DebyeHuckel, tolerance), potential(DebyeHuckel, 1e-15)
    scenes = [replicate(build("fcc2", 0.33), np.zeros((1, 3)), (2, 2, 2)), random_scene(8)]
    for cell, r in scenes:
        v, _, s = loose.particle_forces(cell, r)
        v_ref, _, s_ref = tight.particle_forces(cell, r)
        assert 0.0 < (v_ref - v) / v_ref < tolerance
        assert 0.0 < np.linalg.norm(s_ref - s) / np.linalg.norm(s_ref) < tolerance
