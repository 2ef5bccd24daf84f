"""Lattice builders, phi scaling, LLL reduction, layer frame and strain period."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from colloidkit.geometry import lattice as lat

EXPECTED_PERIOD = {"fcc1": np.sqrt(1.5), "fcc2": 3 / np.sqrt(2), "bcc": np.sqrt(1.5), "sc": 1.0,
                   "bcc_cubic": 2.0, "fcc_cubic": 2.0}


@pytest.mark.parametrize("kind", lat.NAMED_KINDS)
@pytest.mark.parametrize("phi", [0.05, 0.33, 0.42])
def test_named_lattice_has_requested_volume_fraction(kind, phi):
    x = lat.build(kind, phi)
    assert lat.volume_fraction(x) == pytest.approx(phi, rel=1e-13)
    assert np.linalg.det(x) > 0


def test_close_packed_lattices_have_conventions_geometry():
    phi = 0.33
    v = 4 * np.pi / 3 / phi
    d = (np.sqrt(2) * v) ** (1 / 3)
    for kind in ("fcc1", "fcc2"):
        x = lat.build(kind, phi)
        assert lat.nearest_neighbour_distance(x) == pytest.approx(d, rel=1e-12)
        assert x[1, 0] == x[1, 1] == 0.0  # x1, x2 in the sliding plane
        assert x[1, 2] == pytest.approx(d * np.sqrt(2 / 3))
    a_cube = (2 * v) ** (1 / 3)
    assert lat.nearest_neighbour_distance(lat.build("bcc", phi)) == pytest.approx(
        np.sqrt(3) * a_cube / 2)


def test_fcc1_and_fcc2_are_one_crystal_rotated_30_degrees_about_e2():
    from colloidkit.geometry.tensors import rotation_about_e2

    x1, x2 = lat.build("fcc1", 0.3), lat.build("fcc2", 0.3)
    q = rotation_about_e2(np.deg2rad(30))
    rotated = q @ x1
    # same lattice: integer coordinates of rotated basis in fcc2 basis
    coords = np.linalg.solve(x2, rotated)
    assert np.allclose(coords, np.round(coords), atol=1e-10) or np.allclose(
        np.linalg.solve(x2, rotation_about_e2(np.deg2rad(-30)) @ x1),
        np.round(np.linalg.solve(x2, rotation_about_e2(np.deg2rad(-30)) @ x1)), atol=1e-10)


@pytest.mark.parametrize("kind", lat.NAMED_KINDS)
def test_strain_period_matches_geometry(kind):
    x = lat.build(kind, 0.3)
    gp = lat.strain_period(x)
    assert gp == pytest.approx(EXPECTED_PERIOD[kind], rel=1e-12)
    shear = np.eye(3)
    shear[0, 1] = gp
    coords = np.linalg.solve(x, shear @ x)  # sheared basis in original lattice coordinates
    assert np.allclose(coords, np.round(coords), atol=1e-9)
    assert abs(round(np.linalg.det(np.round(coords)))) == 1


def test_overlap_is_rejected_with_largest_valid_phi():
    with pytest.raises(lat.LatticeError, match=r"largest phi for this lattice is 0\.7404"):
        lat.check_no_overlap(lat.build("fcc2", 0.75))
    lat.check_no_overlap(lat.build("fcc2", 0.74))


matrices = st.lists(st.floats(-3, 3, allow_nan=False), min_size=9, max_size=9).map(
    lambda v: np.array(v).reshape(3, 3))


@settings(max_examples=200, deadline=None)
@given(matrices)
def test_lll_spans_same_lattice_and_is_not_longer(m):
    if abs(np.linalg.det(m)) < 1e-2:
        return
    reduced, u = lat.lll_reduce(m)
    assert np.allclose(m @ u, reduced, atol=1e-9)
    assert round(abs(np.linalg.det(u))) == 1  # unimodular integer transform
    assert np.issubdtype(u.dtype, np.integer)
    assert np.sign(np.linalg.det(reduced)) == np.sign(np.linalg.det(m))
    assert np.sum(reduced**2) <= np.sum(m**2) * (1 + 1e-12)  # no longer
    # shortest reduced vector is within the LLL bound of the true shortest vector
    shortest = np.linalg.norm(lat.shortest_vectors(m, span=3)[0])
    assert np.min(np.linalg.norm(reduced, axis=0)) <= 2.0 * shortest + 1e-9


@settings(max_examples=50, deadline=None)
@given(st.floats(-20, 20), st.sampled_from(["fcc1", "fcc2", "bcc"]))
def test_sheared_lattice_reduces_back_to_short_vectors(gamma, kind):
    x = lat.build(kind, 0.33)
    shear = np.eye(3)
    shear[0, 1] = gamma
    reduced, _ = lat.lll_reduce(shear @ x)
    d = lat.nearest_neighbour_distance(x)
    assert np.max(np.linalg.norm(reduced, axis=0)) < 3 * d


def test_perturbation_keeps_layers_and_volume_and_is_seeded():
    x = lat.build("fcc2", 0.33)
    a, b = lat.perturb(x, 1e-3, seed=3), lat.perturb(x, 1e-3, seed=3)
    assert np.array_equal(a, b)
    assert np.linalg.norm(a - x) == pytest.approx(1e-3)
    assert np.linalg.det(a) == pytest.approx(np.linalg.det(x), rel=1e-14)
    assert a[1, 2] == x[1, 2]


def test_layer_frame_puts_x3_in_the_base_cell():
    x = lat.build("fcc2", 0.33)
    in_plane, x3 = lat.layer_frame(x)
    assert np.allclose(in_plane[1], 0)
    shifted = x.copy()
    shifted[:, 2] += 5 * x[:, 0] - 3 * x[:, 1]
    assert np.allclose(lat.layer_frame(shifted)[1], x3)


@pytest.mark.parametrize(("kind", "constraint"), [("fcc2", "base"), ("bcc", "no_normal")])
def test_x3_series_matches_layer_frame_row_by_row(kind, constraint):
    """The vectorised x3_in_cell of a run's stored lattices (sheared, normal motions, basis
    reductions) gives layer_frame's x3 row by row; at a near-tie (x3 on a cell edge) either of
    the two equally short representatives may come out."""
    from colloidkit.config import parse_config
    from colloidkit.engine.runner import integrate
    from colloidkit.io.files import x3_in_cell

    config = parse_config({
        "lattice": {"kind": kind, "phi": 0.33, "perturbation": 1e-3, "seed": 1},
        "potential": {"kind": "debye_huckel", "kappa": 2.0},
        "hydrodynamics": {"kind": "dilute"}, "constraint": {"kind": constraint},
        "flow": {"mode": "rate", "shear_rate": 0.05}, "run": {"max_cycles": 4},
        "output": {"timeseries": True}})
    xs = integrate(config).series["X"]
    fast = x3_in_cell(xs)
    slow = np.array([lat.layer_frame(x)[1] for x in xs])
    differ = np.abs(fast - slow).max(axis=1) > 1e-12
    assert differ.mean() < 0.01
    np.testing.assert_allclose(_in_plane_sq(fast[differ]), _in_plane_sq(slow[differ]), rtol=1e-8)
    np.testing.assert_allclose(fast[:, 1], slow[:, 1], rtol=1e-12)


def _in_plane_sq(v: np.ndarray) -> np.ndarray:
    return v[:, 0] ** 2 + v[:, 2] ** 2
