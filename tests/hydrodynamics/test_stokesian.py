"""Stokesian-dynamics assembly: far-field + lubrication, force/torque-free reduction to R_TE."""

import numpy as np
import pytest
from claims import PRIMITIVE_CONVENTIONAL

from colloidkit.geometry import lattice as lat
from colloidkit.geometry.tensors import rotate_mat5, rotation_about_e2
from colloidkit.model.scene import shear_viscosity
from colloidkit_builtin.hydrodynamics.ewald import pair_mobility
from colloidkit_builtin.hydrodynamics.stokesian import (
    FarField,
    OverlapError,
    Stokesian,
    far_field_pair_table,
    lubrication_tables,
    pair_scalars_from_matrix,
    resistance_te,
)
from colloidkit_builtin.hydrodynamics.stokesian_kernels import (
    far_field_scalars_into,
    lubrication_correction,
)
from colloidkit_builtin.hydrodynamics.twosphere.assemble import pair_resistance_matrix
from colloidkit_builtin.hydrodynamics.twosphere.table import resistance_scalars


def eta_hf(r5):
    return shear_viscosity(r5)


@pytest.mark.parametrize("s", [2.01, 2.5, 4.0, 9.0])
def test_far_field_pair_resistance_has_the_kim_karrila_form(s):
    scalars, residual = pair_scalars_from_matrix(np.linalg.inv(pair_mobility([s, 0, 0])))
    assert residual < 1e-13
    out = np.empty(22)
    far_field_scalars_into(s, out, *far_field_pair_table())
    assert np.allclose(out, scalars, rtol=1e-8, atol=1e-10)


def test_lubrication_correction_vanishes_at_large_separation():
    far = np.empty(22)
    gaps = []
    for s in (6.0, 12.0):
        far_field_scalars_into(s, far, *far_field_pair_table())
        gaps.append(np.max(np.abs(resistance_scalars(np.array([s]))[0] - far)))
    assert gaps[0] < 3e-4
    assert np.log(gaps[0] / gaps[1]) / np.log(2.0) > 5.0  # decays faster than s^-5


def _conventional(kind, phi):
    """Cubic conventional cell (side A) and its 2 (bcc) or 4 (fcc) particles."""
    n = {"bcc": 2, "fcc": 4}[kind]
    a = (n * 4 * np.pi / 3 / phi) ** (1 / 3)
    basis = {"bcc": [[0, 0, 0], [0.5, 0.5, 0.5]],
             "fcc": [[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]}[kind]
    return a * np.eye(3), a * np.array(basis, dtype=float)


@pytest.mark.parametrize("kind, primitive", [("bcc", "bcc_cubic"), ("fcc", "fcc_cubic")])
def test_primitive_and_conventional_cells_give_the_same_resistance(kind, primitive):
    phi = 0.4
    cell, pos = _conventional(kind, phi)
    conv = resistance_te(cell, pos, ewald_tol=1e-12)
    prim = resistance_te(lat.build(primitive, phi), ewald_tol=1e-12)
    # README: <= 1.4e-13 (measured 1.41e-13 fcc, 7.4e-14 bcc)
    assert np.max(np.abs(conv - prim)) <= PRIMITIVE_CONVENTIONAL.bound * np.max(np.abs(prim))


def test_fcc1_and_fcc2_resistances_are_rotations_of_each_other():
    model = Stokesian(Stokesian.Params(ewald_tol=1e-12))
    r1, r2 = model.resistance(lat.build("fcc1", 0.33)), model.resistance(lat.build("fcc2", 0.33))
    errs = [np.max(np.abs(rotate_mat5(r1, rotation_about_e2(np.deg2rad(a))) - r2))
            for a in (30.0, -30.0)]
    # held to the primitive/conventional claim of README (measured 1.3e-15)
    assert min(errs) <= PRIMITIVE_CONVENTIONAL.bound * np.max(np.abs(r1))


@pytest.mark.parametrize("model", [Stokesian, FarField])
def test_resistance_is_symmetric_positive_definite(model):
    for kind in ("bcc", "fcc1", "fcc2"):
        r = model().resistance(lat.build(kind, 0.42))
        assert np.allclose(r, r.T, atol=1e-12)
        assert np.linalg.eigvalsh(r).min() > 2.0  # at least the solvent's 2 I


def test_dilute_limit_is_einstein_with_positive_second_order_term():
    coeffs = []
    for phi in (1e-4, 4e-4):
        eta = eta_hf(Stokesian().resistance(lat.build("fcc1", phi)))
        coeffs.append((eta - 1 - 2.5 * phi) / phi**2)
    assert all(c > 0 for c in coeffs)
    assert coeffs[0] == pytest.approx(coeffs[1], rel=0.2)  # O(phi^2) scaling


def test_lubrication_raises_the_viscosity_and_converges_with_cutoff():
    x = lat.build("fcc2", 0.33)
    far = eta_hf(FarField().resistance(x))
    values = [eta_hf(Stokesian(Stokesian.Params(lubrication_cutoff=c)).resistance(x))
              for c in (4.0, 6.0, 10.0)]
    assert values[0] > far
    assert abs(values[1] - values[0]) < 0.01 * values[0]  # the default cutoff is within 1%
    assert abs(values[2] - values[1]) < 0.2 * abs(values[1] - values[0])


def _lubrication_every_image(cell, pos, s_cut):
    """Brute-force sum of R2B - R2B_inf over every ordered pair and image (the oracle)."""
    tables = lubrication_tables()
    ff = tables[-3:]
    n = len(pos)
    out = np.zeros((11 * n, 11 * n))
    far = np.empty(22)
    rng = range(-6, 7)
    for a in range(n):
        for b in range(n):
            for img in np.array(np.meshgrid(rng, rng, rng)).reshape(3, -1).T:
                rvec = pos[b] - pos[a] + cell @ img
                r = np.linalg.norm(rvec)
                if (a == b and not img.any()) or r >= s_cut:
                    continue
                far_field_scalars_into(r, far, *ff)
                dr = pair_resistance_matrix(rvec, resistance_scalars(np.array([r]))[0] - far)
                out[11 * a:11 * a + 11, 11 * a:11 * a + 11] += dr[:11, :11]
                out[11 * a:11 * a + 11, 11 * b:11 * b + 11] += dr[:11, 11:]
    return out


@pytest.mark.parametrize("n", [1, 2])
def test_lubrication_correction_equals_the_sum_over_every_image(n):
    """The kernel visits half of each particle's own images (inversion parity) and fills one
    block for them; a skewed cell with one or two particles against the plain sum."""
    rng = np.random.default_rng(11)
    cell = lat.build("fcc2", 0.3 / n) @ (np.eye(3) + 0.15 * rng.standard_normal((3, 3)))
    pos = np.zeros((1, 3)) if n == 1 else np.array([[0.0, 0.0, 0.0], cell @ [0.4, 0.5, 0.45]])
    got, r_min = lubrication_correction(cell, pos, 5.0, *lubrication_tables())
    want = _lubrication_every_image(cell, pos, 5.0)
    assert r_min > 2.0
    assert np.abs(want).max() > 1.0  # pairs inside the cutoff contribute
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-11 * np.abs(want).max())


def test_overlapping_spheres_are_refused():
    x = lat.build("fcc2", 0.33) * 0.7
    with pytest.raises(OverlapError, match="overlap"):
        Stokesian().resistance(x)
