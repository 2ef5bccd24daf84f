"""Sedimentation drag K = F/(6 pi eta a U) of periodic arrays (analysis.sedimentation)."""

import numpy as np
import pytest

from colloidkit.analysis.sedimentation import drag_coefficients
from colloidkit.config import parse_config
from colloidkit.geometry import lattice as lat
from colloidkit.workflows.properties import static_properties
from colloidkit_builtin.hydrodynamics.dilute import Dilute
from colloidkit_builtin.hydrodynamics.stokesian import FarField, Stokesian

FAR = FarField(FarField.Params(ewald_tol=1e-12))
FULL = Stokesian(Stokesian.Params(ewald_tol=1e-12))
ONE = np.zeros((1, 3))
#: Hasimoto's (1959) constant for simple cubic arrays, 1.7601, to full precision: the Madelung
#: constant 2.8372974794806 of the simple cubic lattice in a neutralising background (its
#: Coulomb sum, of which the k = 0-omitted Oseen sum is 1/(6 pi) of the trace) times
#: (3/(4 pi))^(1/3), the lattice spacing in units of a / phi^(1/3).
HASIMOTO = 2.8372974794806 * (3.0 / (4.0 * np.pi)) ** (1.0 / 3.0)


def test_far_field_simple_cubic_array_follows_hasimoto_through_order_phi():
    """1/K = 1 - 1.7601 phi^(1/3) + phi: the Rotne-Prager lattice sum has exactly these terms
    (the 1/r^3 term adds phi once k = 0 is omitted); measured differences 4e-16, 1e-15, 3e-15 at
    phi = 1e-4, 1e-3, 1e-2, far below phi^2 (the exact series goes on with -1.5593 phi^2, which
    the far-field model does not have). With the printed 1.7601 they would be 1.9e-5 phi^(1/3)."""
    for phi in (1e-4, 1e-3, 1e-2):
        k = drag_coefficients(FAR, lat.build("sc", phi), ONE)
        hasimoto = 1.0 - HASIMOTO * phi ** (1 / 3) + phi
        assert np.max(np.abs(1.0 / k - hasimoto)) <= 1e-13
        assert np.max(np.abs(k - k[0])) <= 1e-14 * k[0]  # a cubic array is isotropic
    assert HASIMOTO == pytest.approx(1.7601, abs=5e-5)


def _supercell(x: np.ndarray, m: int = 2) -> tuple[np.ndarray, np.ndarray]:
    copies = np.array([(i, j, k) for i in range(m) for j in range(m) for k in range(m)])
    return m * x, copies @ x.T.astype(float)


def _bcc_conventional(phi: float) -> tuple[np.ndarray, np.ndarray]:
    side = lat.build("bcc_cubic", phi)[0, 0]
    return side * np.eye(3), side * np.array([[0.0, 0.0, 0.0], [0.5, 0.5, 0.5]])


@pytest.mark.parametrize("model", [FAR, FULL], ids=["far_field", "stokesian"])
@pytest.mark.parametrize("phi", [0.05, 0.4])
def test_drag_of_a_crystal_does_not_depend_on_the_cell_that_describes_it(model, phi):
    """bcc: the primitive cell (rotated, kind bcc) and the cubic 2-particle cell; sc: one
    particle and a 2x2x2 supercell of 8."""
    pairs = [((lat.build("bcc", phi), ONE), _bcc_conventional(phi)),
             ((lat.build("sc", phi), ONE), _supercell(lat.build("sc", phi)))]
    for primitive, cell in pairs:
        k1 = drag_coefficients(model, *primitive)
        kn = drag_coefficients(model, *cell)
        assert np.max(np.abs(kn - k1)) <= 1e-12 * k1[0]  # measured <= 1.4e-13
        assert np.max(np.abs(k1 - k1[0])) <= 1e-13 * k1[0]  # cubic: isotropic


def test_lubrication_adds_little_drag_to_a_rigidly_translating_array():
    """With equal velocities no pair squeezes: R2B - R2B_inf adds only the small X11A + X12A of
    co-moving pairs (0.3% at phi = 0.3 for sc); the far-field K itself is already ~8."""
    x = lat.build("sc", 0.3)
    far, full = drag_coefficients(FAR, x, ONE)[0], drag_coefficients(FULL, x, ONE)[0]
    assert far > 8.0 and 0.0 < full - far < 0.01 * far


def test_spheres_in_close_rows_shield_each_other_along_the_rows():
    """Orthorhombic array at phi = 0.2, spacings 1.3 s, s, s/1.3 along e1, e2, e3 (s = 2.76, so
    rows along e3 with gaps 0.12): least drag along the rows, most across the widest spacing
    (far field 7.31, 3.56, 3.07)."""
    x = np.diag([1.3, 1.0, 1.0 / 1.3]) @ lat.build("sc", 0.2)
    for model in (FAR, FULL):
        k = drag_coefficients(model, x, ONE)
        assert k[0] > 2.0 * k[1] and k[1] > 1.1 * k[2] > 1.1


def test_isolated_spheres_have_stokes_drag():
    assert np.array_equal(drag_coefficients(Dilute(), lat.build("fcc2", 0.4), ONE), np.ones(3))
    assert np.allclose(drag_coefficients(Dilute(), *_bcc_conventional(0.3)), 1.0, rtol=1e-15)


@pytest.mark.parametrize("kind", ["dilute", "far_field"])
def test_properties_report_the_drag_coefficient(base_config, builtin_registry, kind):
    base_config["lattice"] = {"kind": "sc", "phi": 0.01}
    base_config["hydrodynamics"] = {"kind": kind}
    props = static_properties(parse_config(base_config, builtin_registry), builtin_registry)
    expected = 1.0 if kind == "dilute" else 1.0 / (1.0 - HASIMOTO * 0.01 ** (1 / 3) + 0.01)
    assert props["drag_coefficients"] == pytest.approx([expected] * 3, rel=1e-8)
    assert props["drag_coefficient"] == pytest.approx(expected, rel=1e-8)


@pytest.mark.parametrize("lattice", [
    {"kind": "sc", "phi": 0.3, "cells": [2, 2, 2]},
    {"kind": "basis", "phi": 0.3, "vectors": np.eye(3).tolist(),
     "positions": [[0.0, 0.0, 0.0], [0.5, 0.5, 0.5]]},
], ids=["sc 2x2x2", "bcc cube of 2"])
def test_properties_drag_of_a_configured_supercell_is_the_primitive_cells(
        base_config, builtin_registry, lattice):
    base_config["lattice"] = lattice
    base_config["hydrodynamics"] = {"kind": "far_field"}
    base_config["constraint"] = {"kind": "free"}  # what several particles per cell run with
    props = static_properties(parse_config(base_config, builtin_registry), builtin_registry)
    primitive = lat.build("sc" if lattice["kind"] == "sc" else "bcc", 0.3)
    k1 = drag_coefficients(FarField(), primitive, ONE)
    assert props["drag_coefficients"] == pytest.approx(k1.tolist(), rel=1e-8)  # ewald_tol
