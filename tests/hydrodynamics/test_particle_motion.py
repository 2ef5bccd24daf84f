"""particle_motion of dilute, far_field and stokesian: N torque-free spheres in a periodic cell
with given forces and imposed strain -> velocities, angular velocities and stresslets."""

import numpy as np
import pytest

from colloidkit.geometry import lattice as lat
from colloidkit.geometry.tensors import from_vec5, to_vec5
from colloidkit_builtin.hydrodynamics.dilute import Dilute
from colloidkit_builtin.hydrodynamics.ewald import grand_mobility
from colloidkit_builtin.hydrodynamics.stokesian import (
    FarField,
    OverlapError,
    Stokesian,
    lubrication_tables,
    resistance_te,
)
from colloidkit_builtin.hydrodynamics.stokesian_kernels import lubrication_correction

TOL = 1e-12
MODELS = {
    "dilute": Dilute(),
    "far_field": FarField(FarField.Params(ewald_tol=TOL)),
    "stokesian": Stokesian(Stokesian.Params(ewald_tol=TOL)),
}
#: lubrication_cutoff of ``resistance_te`` for each model (None: far field only)
CUTOFF = {"far_field": None, "stokesian": 4.0}
RNG = np.random.default_rng(7)
STRAIN = RNG.standard_normal(5)


def conventional(kind: str, phi: float) -> tuple[np.ndarray, np.ndarray]:
    """Cubic cell and its 2 (bcc) or 4 (fcc) particles; the cube side of ``kind``_cubic."""
    side = {"bcc": 1.0, "fcc": 2.0}[kind] * lat.build(f"{kind}_cubic", phi)[0, 0]
    basis = {"bcc": [[0, 0, 0], [0.5, 0.5, 0.5]],
             "fcc": [[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]}[kind]
    return side * np.eye(3), side * np.array(basis, dtype=float)


def supercell(x: np.ndarray, m: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Cell with columns m x_k and the m^3 copies of the particle of the primitive cell x."""
    copies = np.array([(i, j, k) for i in range(m) for j in range(m) for k in range(m)])
    return m * x, copies @ x.T.astype(float)


def perturbed(kind: str, phi: float, size: float, seed: int):
    cell, pos = conventional(kind, phi)
    return cell, pos + size * np.random.default_rng(seed).standard_normal(pos.shape)


def bulk_stress(model, cell, pos, strain):
    """2 E + (1/V) sum_i S_i of the force-free particles."""
    vel, omega, stresslet = model.particle_motion(cell, pos, np.zeros_like(pos), strain)
    return 2.0 * strain + stresslet.sum(axis=0) / abs(np.linalg.det(cell)), vel, omega


SCENES = {
    "fcc1 N=1": (lat.build("fcc1", 0.4), np.zeros((1, 3))),
    "bcc N=2": conventional("bcc", 0.4),
    "fcc N=4": conventional("fcc", 0.4),
    "fcc N=4 disordered": perturbed("fcc", 0.4, 0.08, 1),
}


@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("name", ["far_field", "stokesian"])
def test_force_free_stresslets_sum_to_the_resistance_of_the_cell(name, scene):
    cell, pos = SCENES[scene]
    stress, _, _ = bulk_stress(MODELS[name], cell, pos, STRAIN)
    r5 = resistance_te(cell, pos, ewald_tol=TOL, lubrication_cutoff=CUTOFF[name])
    assert np.max(np.abs(stress - r5 @ STRAIN)) <= 1e-14 * np.max(np.abs(r5 @ STRAIN))


@pytest.mark.parametrize("scene", SCENES)
def test_dilute_spheres_carry_the_einstein_stresslet(scene):
    cell, pos = SCENES[scene]
    stress, vel, omega = bulk_stress(MODELS["dilute"], cell, pos, STRAIN)
    phi = len(pos) * 4.0 * np.pi / 3.0 / abs(np.linalg.det(cell))
    assert np.allclose(stress, 2.0 * (1.0 + 2.5 * phi) * STRAIN, rtol=1e-14, atol=0)
    assert not vel.any() and not omega.any()
    if len(pos) == 1:
        assert np.allclose(stress, MODELS["dilute"].resistance(cell) @ STRAIN, rtol=1e-14)
    force = RNG.standard_normal(pos.shape)
    vel = MODELS["dilute"].particle_motion(cell, pos, force, STRAIN)[0]
    assert np.allclose(vel * 6.0 * np.pi, force, rtol=1e-14)


AFFINE = {
    "fcc1 2x2x2": (lambda: supercell(lat.build("fcc1", 0.45)), lat.build("fcc1", 0.45)),
    "bcc conventional": (lambda: conventional("bcc", 0.45), lat.build("bcc_cubic", 0.45)),
    "fcc conventional": (lambda: conventional("fcc", 0.45), lat.build("fcc_cubic", 0.45)),
}


@pytest.mark.parametrize("scene", AFFINE)
@pytest.mark.parametrize("name", ["far_field", "stokesian"])
def test_a_perfect_crystal_moves_affinely_with_the_primitive_cells_stresslet(name, scene):
    build, primitive = AFFINE[scene]
    cell, pos = build()
    model = MODELS[name]
    vel, omega, stresslet = model.particle_motion(cell, pos, np.zeros_like(pos), STRAIN)
    single = model.particle_motion(primitive, np.zeros((1, 3)), np.zeros((1, 3)), STRAIN)[2][0]
    scale = np.max(np.abs(single))
    # velocity scale of such a stresslet: |S| / (8 pi r^2) at contact, ~ |S| / 100
    assert np.max(np.abs(vel)) <= 1e-14 * scale and np.max(np.abs(omega)) <= 1e-14 * scale
    assert np.max(np.abs(stresslet - single)) <= 1e-12 * scale


def _random_rotation(seed: int) -> np.ndarray:
    q, r = np.linalg.qr(np.random.default_rng(seed).standard_normal((3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


SCENE = perturbed("fcc", 0.4, 0.1, 3)  # N = 4, no symmetry, closest pair gap ~ 0.3
FORCE = RNG.standard_normal((4, 3))


@pytest.mark.parametrize("name", ["far_field", "stokesian"])
def test_motion_is_invariant_under_translation_relabelling_and_rotation(name):
    cell, pos = SCENE
    model = MODELS[name]
    base = model.particle_motion(cell, pos, FORCE, STRAIN)
    scale = [np.max(np.abs(out)) for out in base]
    shifted = model.particle_motion(cell, pos + np.array([0.7, -2.1, 5.3]), FORCE, STRAIN)
    perm = np.array([2, 0, 3, 1])
    relabelled = model.particle_motion(cell, pos[perm], FORCE[perm], STRAIN)
    q = _random_rotation(5)
    rotated = model.particle_motion(q @ cell, pos @ q.T, FORCE @ q.T,
                                    to_vec5(q @ from_vec5(STRAIN) @ q.T))
    for k in range(3):
        assert np.max(np.abs(shifted[k] - base[k])) <= 1e-13 * scale[k]
        assert np.max(np.abs(relabelled[k] - base[k][perm])) <= 1e-13 * scale[k]
    assert np.max(np.abs(rotated[0] - base[0] @ q.T)) <= 1e-13 * scale[0]
    assert np.max(np.abs(rotated[1] - base[1] @ q.T)) <= 1e-13 * scale[1]
    s_back = to_vec5(q.T @ from_vec5(rotated[2]) @ q)
    assert np.max(np.abs(s_back - base[2])) <= 1e-13 * scale[2]


@pytest.mark.parametrize("name", ["dilute", "far_field", "stokesian"])
def test_a_pair_pushed_apart_moves_apart_symmetrically(name):
    cell = 5.5 * np.array([[1.0, 0.2, 0.0], [0.0, 1.0, 0.1], [0.15, 0.0, 1.0]])  # triclinic
    half = np.array([1.2, 0.3, -0.4])  # gap 0.6 (next image 3.55), centred on the origin
    pos = np.array([-half, half])
    force = np.outer([-1.0, 1.0], half / np.linalg.norm(half))  # sum F = 0
    vel, omega, stresslet = MODELS[name].particle_motion(cell, pos, force, np.zeros(5))
    scale = np.max(np.abs(vel))
    assert np.max(np.abs(vel[0] + vel[1])) <= 1e-13 * scale
    assert np.max(np.abs(omega[0] - omega[1])) <= 1e-13 * scale  # pseudo-vectors
    assert np.max(np.abs(stresslet[0] - stresslet[1])) <= 1e-13 * np.max(np.abs(stresslet))
    assert (vel[1] - vel[0]) @ half > 0.0


def _maps(model, cell, pos):
    """The U'-F map (3N x 3N), U'-E (3N x 5) and S-F (5N x 3N) of the linear problem."""
    n = len(pos)
    u_f = np.empty((3 * n, 3 * n))
    s_f = np.empty((5 * n, 3 * n))
    for j, unit in enumerate(np.eye(3 * n)):
        vel, _, stresslet = model.particle_motion(cell, pos, unit.reshape(n, 3), np.zeros(5))
        u_f[:, j], s_f[:, j] = vel.ravel(), stresslet.ravel()
    u_e = np.stack([model.particle_motion(cell, pos, np.zeros((n, 3)), unit)[0].ravel()
                    for unit in np.eye(5)], axis=1)
    return u_f, u_e, s_f


@pytest.mark.parametrize("name", ["far_field", "stokesian"])
def test_mobility_is_symmetric_positive_definite_and_reciprocal(name):
    """Lorentz reciprocity: U'-F symmetric with positive power F.U'; dU'_i/dE = -(dS/dF_i)^T
    (the partial inverse of a symmetric grand resistance)."""
    u_f, u_e, s_f = _maps(MODELS[name], *SCENE)
    assert np.max(np.abs(u_f - u_f.T)) <= 1e-14 * np.max(np.abs(u_f))
    assert np.linalg.eigvalsh(u_f).min() > 0.01 / (6 * np.pi)
    reciprocal = s_f.reshape(4, 5, 12).sum(axis=0).T  # dU'/dE of the common E
    assert np.max(np.abs(u_e + reciprocal)) <= 1e-13 * np.max(np.abs(u_e))
    assert np.max(np.abs(u_e)) > 1e-3  # the disorder couples strain to translation


def test_stokesian_equals_a_dense_solve_of_the_grand_resistance_near_contact():
    cell, pos = perturbed("fcc", 0.45, 0.0, 0)
    pos[1] = pos[0] + (pos[1] - pos[0]) * 2.001 / np.linalg.norm(pos[1] - pos[0])  # gap 0.001
    n = len(pos)
    grand = np.linalg.inv(grand_mobility(cell, pos, TOL))
    grand += lubrication_correction(cell, pos, 4.0, *lubrication_tables())[0]
    idx = np.arange(11 * n).reshape(n, 11)
    u, e = idx[:, :6].ravel(), idx[:, 6:].ravel()
    f_u = np.hstack([FORCE, np.zeros((n, 3))]).ravel()
    v_e = np.tile(-STRAIN, n)
    v_u = np.linalg.solve(grand[np.ix_(u, u)], f_u - grand[np.ix_(u, e)] @ v_e)
    f_e = grand[np.ix_(e, u)] @ v_u + grand[np.ix_(e, e)] @ v_e
    vel, omega, stresslet = MODELS["stokesian"].particle_motion(cell, pos, FORCE, STRAIN)
    v_u = v_u.reshape(n, 6)
    assert np.max(np.abs(vel - v_u[:, :3])) <= 1e-13 * np.max(np.abs(vel))
    assert np.max(np.abs(omega - v_u[:, 3:])) <= 1e-13 * np.max(np.abs(omega))
    assert np.max(np.abs(stresslet + f_e.reshape(n, 5))) <= 1e-13 * np.max(np.abs(stresslet))


@pytest.mark.parametrize("phi, cutoff", [(0.05, 4.0), (0.4, 2.3)])
def test_stokesian_is_the_far_field_when_no_pair_is_within_the_cutoff(phi, cutoff):
    cell, pos = perturbed("fcc", phi, 0.03, 2)  # nearest pair ~4.9 at 0.05, ~2.45 at 0.4
    assert not lubrication_correction(cell, pos, cutoff, *lubrication_tables())[0].any()
    full = Stokesian(Stokesian.Params(ewald_tol=TOL, lubrication_cutoff=cutoff))
    far = MODELS["far_field"].particle_motion(cell, pos, FORCE, STRAIN)
    for a, b in zip(full.particle_motion(cell, pos, FORCE, STRAIN), far, strict=True):
        assert np.max(np.abs(a - b)) <= 1e-13 * np.max(np.abs(b))


def test_stokesian_motion_raises_on_contact():
    cell, pos = conventional("fcc", 0.3)
    for r in (2.0, 1.5):
        moved = pos.copy()
        moved[1] = pos[0] + [r, 0.0, 0.0]
        with pytest.raises(OverlapError):
            MODELS["stokesian"].particle_motion(cell, moved, FORCE, STRAIN)
