"""Ewald-summed periodic far-field grand mobility: physics and consistency checks.

Convention: a = mu = 1; v = (U, Omega, -E), f = (F, T, -S); 11 components per particle.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from claims import EWALD_SPLITTING, EWALD_SPLITTING_TRICLINIC

from colloidkit.geometry import lattice as lat
from colloidkit.geometry.tensors import BASIS
from colloidkit_builtin.hydrodynamics import ewald as ew

M0 = ew.SINGLE_DIAG
ORIGIN = np.zeros((1, 3))


def fcc1_cell(phi: float) -> np.ndarray:
    """fcc (111) primitive cell of CONVENTIONS.md (columns x1, x2, x3)."""
    return lat.build("fcc1", phi)


def bcc_cell(phi: float) -> np.ndarray:
    """bcc (110) primitive cell of CONVENTIONS.md."""
    v = 4.0 * math.pi / (3.0 * phi)
    a = (2.0 * v) ** (1.0 / 3.0)
    d = math.sqrt(3.0) * a / 2.0
    h = a / math.sqrt(2.0)
    s2 = math.sqrt(2.0)
    return np.array([[d, 0.0, 0.0], [d / 3, 0.0, -2 * s2 * d / 3], [d / 3, h, s2 * d / 3]]).T


def triclinic_case() -> tuple[np.ndarray, np.ndarray]:
    cell = np.array([[8.0, 1.5, 0.7], [0.0, 7.0, 2.0], [0.0, 0.0, 9.0]])
    pos = np.array([[0.0, 0.0, 0.0], [2.1, 0.2, 0.1], [-3.0, 2.0, 1.0]])
    return cell, pos


def rel(a: np.ndarray, b: np.ndarray, npart: int = 1) -> float:
    """Max entry difference relative to the isolated-sphere scale sqrt(M0_i M0_j)."""
    d = np.tile(M0, npart)
    return float(np.abs((a - b) / np.sqrt(np.outer(d, d))).max())


def rep(q: np.ndarray) -> np.ndarray:
    """11x11 representation of an orthogonal q: vector, pseudo-vector, 5x5 tensor map."""
    q5 = np.einsum("aij,ik,jl,bkl->ab", BASIS, q, q, BASIS)
    out = np.zeros((11, 11))
    out[:3, :3] = q
    out[3:6, 3:6] = np.linalg.det(q) * q
    out[6:, 6:] = q5
    return out


def viscosity(cell: np.ndarray, m: np.ndarray) -> tuple[float, float]:
    """(eta_12, orientation-averaged eta) for force/torque-free particles, from R = M^-1."""
    npart = m.shape[0] // 11
    r = np.linalg.inv(m)
    free = np.r_[[np.arange(11 * a, 11 * a + 6) for a in range(npart)]].ravel()
    strain = np.setdiff1d(np.arange(11 * npart), free)
    # Schur complement of the (U, Omega) block: stresslet resistance of free particles
    rss = r[np.ix_(strain, strain)] - r[np.ix_(strain, free)] @ np.linalg.solve(
        r[np.ix_(free, free)], r[np.ix_(free, strain)]
    )
    per = sum(rss[5 * a : 5 * a + 5, 5 * b : 5 * b + 5] for a in range(npart) for b in range(npart))
    n_over_2 = 0.5 / abs(np.linalg.det(cell))
    return 1.0 + n_over_2 * per[0, 0], 1.0 + n_over_2 * np.trace(per) / 5.0


# ---------------------------------------------------------------------------------------------


def test_isolated_sphere_and_stresslet_normalisation():
    m = ew.single_sphere_mobility()
    assert np.allclose(
        np.diag(m), [1 / (6 * math.pi)] * 3 + [1 / (8 * math.pi)] * 3 + [3 / (20 * math.pi)] * 5
    )
    # torque-free sphere in strain E: S = (20/3) pi E, so n S = 5 phi E with n = 3 phi/(4 pi)
    s_per_e = 1.0 / m[6, 6]
    assert s_per_e == pytest.approx(20 * math.pi / 3)
    assert 3 / (4 * math.pi) * s_per_e == pytest.approx(5.0)


def test_splitting_independence_single_particle():
    cell = fcc1_cell(0.33)
    ms = [ew.grand_mobility(cell, ORIGIN, tol=1e-13, xi=xi) for xi in (0.45, 0.6, 0.8, 1.1, 1.5)]
    spread = max(rel(m, ms[0]) for m in ms)
    assert spread <= EWALD_SPLITTING.bound  # README: 3e-13 (measured 3.1e-13)


def test_splitting_independence_triclinic_three_particles():
    cell, pos = triclinic_case()
    ms = [ew.grand_mobility(cell, pos, tol=1e-13, xi=xi) for xi in (0.15, 0.22, 0.3, 0.45)]
    # docs/ewald.md: 1.7e-15 (measured 1.70e-15)
    assert max(rel(m, ms[0], 3) for m in ms) <= EWALD_SPLITTING_TRICLINIC.bound


@pytest.mark.parametrize("tol", [1e-6, 1e-8, 1e-10])
def test_requested_tolerance_is_met(tol):
    for cell, pos in [(fcc1_cell(0.33), ORIGIN), (bcc_cell(0.05), ORIGIN), triclinic_case()]:
        ref = ew.grand_mobility(cell, pos, tol=1e-14)
        assert rel(ew.grand_mobility(cell, pos, tol=tol), ref, len(pos)) < tol


def test_numpy_reference_matches_numba():
    for cell, pos in [(fcc1_cell(0.33), ORIGIN), triclinic_case()]:
        a = ew.grand_mobility(cell, pos)
        b = ew.grand_mobility_numpy(cell, pos)
        assert rel(a, b, len(pos)) < 1e-13


@pytest.mark.parametrize(
    "cell, pos",
    [
        (fcc1_cell(0.33), ORIGIN),
        (fcc1_cell(0.74), ORIGIN),
        (bcc_cell(0.5), ORIGIN),
        triclinic_case(),
    ],
)
def test_symmetric_positive_definite(cell, pos):
    m = ew.grand_mobility(cell, pos)
    assert np.abs(m - m.T).max() == 0.0
    assert np.linalg.eigvalsh(m).min() > 0.0


def _fcc_cells(phi):
    a = (16 * math.pi / (3 * phi)) ** (1 / 3)
    prim = 0.5 * a * np.array([[0, 1, 1], [1, 0, 1], [1, 1, 0]], dtype=float).T
    basis = a * np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    return prim, np.eye(3) * a, basis


def _bcc_cells(phi):
    a = (8 * math.pi / (3 * phi)) ** (1 / 3)
    prim = 0.5 * a * np.array([[-1, 1, 1], [1, -1, 1], [1, 1, -1]], dtype=float).T
    basis = a * np.array([[0, 0, 0], [0.5, 0.5, 0.5]])
    return prim, np.eye(3) * a, basis


@pytest.mark.parametrize("cells", [_fcc_cells(0.33), _bcc_cells(0.33), _fcc_cells(0.05)])
def test_primitive_and_conventional_cells_agree(cells):
    prim, conv, basis = cells
    npart = len(basis)
    mp = ew.grand_mobility(prim, ORIGIN, tol=1e-12)
    mc = ew.grand_mobility(conv, basis, tol=1e-12)
    blocks = [
        [mc[11 * a : 11 * a + 11, 11 * b : 11 * b + 11] for b in range(npart)] for a in range(npart)
    ]
    for a in range(npart):
        # every particle is equivalent: identical self blocks ...
        assert rel(blocks[a][a], blocks[0][0]) < 1e-13
        # ... and a uniform generalised force sees the primitive-cell mobility
        assert rel(sum(blocks[a]), mp) < 1e-12
    # force- and torque-free stresslet resistance (viscosity) per particle
    assert viscosity(conv, mc) == pytest.approx(viscosity(prim, mp), rel=1e-11)


def test_rotation_covariance():
    rng = np.random.default_rng(3)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1.0
    cell, pos = triclinic_case()
    m = ew.grand_mobility(cell, pos, tol=1e-12)
    d = np.kron(np.eye(3), rep(q))
    mq = ew.grand_mobility(q @ cell, pos @ q.T, tol=1e-12)
    assert rel(mq, d @ m @ d.T, 3) < 1e-11


def test_reflection_treats_rotations_as_pseudovectors():
    cell, pos = triclinic_case()
    q = np.diag([1.0, -1.0, 1.0])
    m = ew.grand_mobility(cell, pos, tol=1e-12)
    d = np.kron(np.eye(3), rep(q))
    assert rel(ew.grand_mobility(q @ cell, pos @ q.T, tol=1e-12), d @ m @ d.T, 3) < 1e-11


def test_unimodular_basis_change_and_image_shift_are_invisible():
    cell, pos = triclinic_case()
    m = ew.grand_mobility(cell, pos, tol=1e-12)
    u = np.array([[1, 2, 0], [0, 1, -1], [1, 2, 1]])
    assert round(abs(np.linalg.det(u))) == 1
    assert rel(ew.grand_mobility(cell @ u, pos, tol=1e-12), m, 3) < 1e-11
    shifted = pos + np.array([[1, -2, 3], [0, 0, 0], [-1, 1, 0]]) @ cell.T
    assert rel(ew.grand_mobility(cell, shifted, tol=1e-12), m, 3) < 1e-11
    # the sheared fcc1 cell and its LLL-like reduced form
    c = fcc1_cell(0.33) @ np.array([[1, 3, 0], [0, 1, 0], [0, -2, 1]])
    assert rel(ew.grand_mobility(c, ORIGIN), ew.grand_mobility(fcc1_cell(0.33), ORIGIN)) < 1e-8


def test_translation_and_permutation_invariance():
    cell, pos = triclinic_case()
    m = ew.grand_mobility(cell, pos)
    assert rel(ew.grand_mobility(cell, pos + np.array([0.3, -1.7, 2.2])), m, 3) < 1e-12
    perm = [2, 0, 1]
    idx = np.concatenate([np.arange(11 * p, 11 * p + 11) for p in perm])
    assert rel(ew.grand_mobility(cell, pos[perm]), m[np.ix_(idx, idx)], 3) < 1e-12


def test_dilute_limit_is_isolated_sphere():
    prev = None
    for phi in (1e-2, 1e-3, 1e-4, 1e-5):
        m = ew.grand_mobility(fcc1_cell(phi), ORIGIN)
        dev = rel(m, np.diag(M0))
        assert dev < 2.0 * phi ** (1 / 3)  # leading correction is O(phi^(1/3)) (U-F)
        if prev is not None:
            assert dev < prev
        prev = dev


def test_hasimoto_simple_cubic_translational_mobility():
    # Hasimoto (1959): K = 6 pi M_UF = 1 - 1.7601 phi^(1/3) + ...; for Rotne-Prager point
    # forces the 1/r^3 term adds exactly +phi (k = 0 excluded), and nothing else.
    for phi in (1e-4, 1e-2, 0.2):
        side = (4 * math.pi / (3 * phi)) ** (1 / 3)
        m = ew.grand_mobility(np.eye(3) * side, ORIGIN, tol=1e-12)
        k = 6 * math.pi * m[0, 0]
        assert np.allclose(6 * math.pi * m[:3, :3], k * np.eye(3), rtol=0, atol=1e-12)
        assert (k - 1 - phi) / phi ** (1 / 3) == pytest.approx(-1.7601, abs=1e-4)


def test_rotational_self_mobility_of_cubic_lattice_is_mean_field():
    # point rotlets + cubic symmetry + k = 0 excluded: 8 pi M_OT = 1 - phi exactly
    for phi in (0.01, 0.2, 0.5):
        side = (4 * math.pi / (3 * phi)) ** (1 / 3)
        m = ew.grand_mobility(np.eye(3) * side, ORIGIN, tol=1e-12)
        assert np.allclose(8 * math.pi * m[3:6, 3:6], (1 - phi) * np.eye(3), atol=1e-11)


def test_effective_viscosity_dilute_lattice():
    for make in (fcc1_cell, bcc_cell):
        coeffs = []
        for phi in (1e-4, 1e-3, 1e-2):
            cell = make(phi)
            eta12, eta_bar = viscosity(cell, ew.grand_mobility(cell, ORIGIN, tol=1e-10))
            assert eta12 == pytest.approx(1 + 2.5 * phi, rel=5 * phi)
            c12 = (eta12 - 1 - 2.5 * phi) / phi**2
            cbar = (eta_bar - 1 - 2.5 * phi) / phi**2
            assert c12 > 0.0
            coeffs.append(cbar)
        # orientation average -> mean-field 5/2 phi^2 (Saito); correction O(phi^(2/3))
        assert coeffs[0] == pytest.approx(2.5, abs=0.01)
        assert abs(coeffs[0] - 2.5) < abs(coeffs[-1] - 2.5)


def test_pair_mobility_model():
    rv = np.array([1.3, -2.1, 0.7])
    m = ew.pair_mobility(rv)
    assert np.abs(m - m.T).max() == 0.0
    assert np.linalg.eigvalsh(m).min() > 0.0
    r = np.linalg.norm(rv)
    d = rv / r
    rpy = np.eye(3) * (1 / r + 2 / (3 * r**3)) + np.outer(d, d) * (1 / r - 2 / r**3)
    rpy /= 8 * math.pi
    assert np.allclose(m[:3, 11:14], rpy, rtol=0, atol=1e-15)
    # rotlet: U_1 from T_2 is T_2 x (x_1 - x_2)/(8 pi r^3)
    t = np.array([0.2, -0.5, 0.9])
    assert np.allclose(m[:3, 14:17] @ t, np.cross(t, -rv) / (8 * math.pi * r**3), atol=1e-15)
    # rotation from a rotlet: (3 dd - I) T/(16 pi r^3)
    assert np.allclose(m[3:6, 14:17], (3 * np.outer(d, d) - np.eye(3)) / (16 * math.pi * r**3))
    # far away: decouples into two isolated spheres
    far = ew.pair_mobility(np.array([0.0, 300.0, 400.0]))
    assert rel(far[:11, :11], np.diag(M0)) == 0.0
    assert np.abs(far[:11, 11:]).max() < 1 / (4 * math.pi * 500.0)
    assert np.linalg.eigvalsh(ew.pair_mobility(np.array([0.0, 0.0, 2.0]))).min() > 0.0


def test_stresslet_far_field_of_pair():
    # U_1 from force dipole D_2 = -S_2 is 3 x (x.D.x)/(8 pi r^5) + O(r^-4), x = x_1 - x_2
    rv = np.array([0.0, 0.0, 40.0])
    m = ew.pair_mobility(rv)
    dvec = np.array([0.3, -0.2, 0.5, 0.1, -0.4])
    dmat = np.einsum("a,aij->ij", dvec, BASIS)
    x = -rv
    r = np.linalg.norm(x)
    lead = 3 * x * (x @ dmat @ x) / (8 * math.pi * r**5)
    assert np.allclose(m[:3, 17:22] @ dvec, lead, rtol=0, atol=5.0 / r**4)


def test_lattice_pair_block_tends_to_isolated_pair():
    rv = np.array([0.4, 2.3, -1.1])
    pos = np.array([[0.0, 0.0, 0.0], rv])
    iso = ew.pair_mobility(rv)
    errs = []
    for side in (40.0, 80.0, 160.0):
        m = ew.grand_mobility(np.eye(3) * side, pos, tol=1e-10)
        errs.append(rel(m[:11, 11:], iso[:11, 11:]))
    assert errs[2] < errs[1] < errs[0] < 0.1
    assert errs[2] < 0.3 * errs[0]  # finite-size error ~ 1/L


@pytest.mark.slow
def test_splitting_independence_many_particles_tight():
    rng = np.random.default_rng(7)
    cell = np.array([[10.0, 2.0, -1.0], [0.5, 9.0, 1.5], [0.0, -1.0, 11.0]])
    pos = []
    while len(pos) < 8:
        p = cell @ rng.uniform(size=3)
        if all(np.linalg.norm(p - q) > 2.2 for q in pos):
            pos.append(p)
    pos = np.array(pos)
    ms = [ew.grand_mobility(cell, pos, tol=1e-14, xi=xi) for xi in (0.12, 0.2, 0.3, 0.5)]
    assert max(rel(m, ms[0], 8) for m in ms) < 1e-10
    assert rel(ew.grand_mobility_numpy(cell, pos), ew.grand_mobility(cell, pos), 8) < 1e-12
