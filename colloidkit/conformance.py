"""Conformance suite for plugin authors: physics facts every component must satisfy.

Each ``check_*`` function takes a built component (``Cls(params)``) and raises AssertionError with a
message naming the component, the lattice and the numbers when a fact fails. Call them from your
own tests, e.g. ``check_potential(MyPotential(MyPotential.Params(kappa=2.0, tolerance=1e-15)))``.
Units are colloidkit's: length a, stress 3 eps psi^2 / a^2 (``docs/conventions_reference.md``).

Potential (eqs. 3, 6, 18)
    * stress = -dV/dE: n<xF>:E = -dV/d eps along X -> (I + eps E) X for symmetric traceless E
      (the isotropic part of n<xF> is a pair-virial convention, not a derivative of V at fixed
      phi, so it is not checked) and for simple shear e1 e2^T;
    * G0 = d^2 V / d gamma^2 along X -> (I + gamma e1 e2^T) X;
    * V, n<xF>, G0 do not depend on the basis (X and X U, U unimodular);
    * frame indifference: V(Q X) = V(X), n<xF>(Q X) = Q n<xF> Q^T; fcc2 is fcc1 rotated by -30
      degrees about e2, so V(fcc2) = V(fcc1) and n<xF> rotates.
Hydrodynamics (eq. 11)
    * R_TE is 5x5, symmetric, positive definite, and R_TE - 2 I (the solvent) is positive
      semidefinite; basis independent; rotation covariant (fcc1 -> fcc2 and a generic rotation);
      ``constant = True`` models do not change under volume-preserving deformations.
Constraint (eq. 13)
    * relaxation(E^xF) is traceless (volume conserving), has G12 = 0, keeps layers (row 2 zero but
      G22), is linear, does not increase V under isotropic resistance (E:relaxation(E) >= 0), and
      sets exactly the components it claims (``claims``: {(i, j): (k, l)} meaning G_ij = E_kl,
      or (k, l, c) meaning G_ij = c E_kl).

Finite differences are fourth order; a lattice sum truncated at a tolerance jumps by about
tolerance x V when a point crosses the cutoff, so build potentials with a tight tolerance.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping

import numpy as np

from colloidkit.core.interfaces import Constraint, Hydrodynamics, Potential
from colloidkit.geometry.lattice import build, lll_reduce
from colloidkit.geometry.tensors import BASIS, rotate_mat5, rotation_about_e2

#: fcc2 = FCC1_TO_FCC2 @ fcc1 exactly (same basis vectors): a -30 degree rotation about e2.
FCC1_TO_FCC2 = rotation_about_e2(-np.pi / 6.0)
_SHEAR = np.outer([1.0, 0.0, 0.0], [0.0, 1.0, 0.0])


def standard_lattices(phi: float = 0.3) -> dict[str, np.ndarray]:
    """Named test lattices at volume fraction phi: the three sheared crystals at rest, and two
    generic ones (sheared by 0.3 and slightly deformed, no symmetry left), LLL-reduced."""
    rng = np.random.default_rng(12345)
    out = {kind: build(kind, phi) for kind in ("fcc1", "fcc2", "bcc")}
    for kind in ("fcc2", "bcc"):
        d = rng.normal(scale=0.03, size=(3, 3))
        d -= np.trace(d) / 3.0 * np.eye(3)
        generic = (np.eye(3) + d) @ (np.eye(3) + 0.3 * _SHEAR) @ build(kind, phi)
        out[f"{kind}-generic"] = lll_reduce(generic)[0]
    return out


def random_traceless(rng: np.random.Generator) -> np.ndarray:
    """A random symmetric traceless 3x3 tensor of unit Frobenius norm."""
    e = np.einsum("k,kij->ij", rng.normal(size=5), BASIS)
    return e / np.linalg.norm(e)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A random proper rotation (det +1)."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def unimodular(rng: np.random.Generator, steps: int = 4) -> np.ndarray:
    """A random integer matrix with det +1 (a change of lattice basis), entries of order 1."""
    u = np.eye(3, dtype=np.int64)
    for _ in range(steps):
        i, j = rng.choice(3, size=2, replace=False)
        step = np.eye(3, dtype=np.int64)
        step[i, j] = rng.choice([-1, 1])
        u = u @ step
    return u


def derivative(fn: Callable[[float], float], h: float, order: int = 1) -> float:
    """Fourth-order central finite difference of fn at 0 (first or second derivative)."""
    if order == 1:
        return (8.0 * (fn(h) - fn(-h)) - (fn(2 * h) - fn(-2 * h))) / (12.0 * h)
    return (16.0 * (fn(h) + fn(-h)) - (fn(2 * h) + fn(-2 * h)) - 30.0 * fn(0.0)) / (12.0 * h * h)


def _label(component: object, name: str) -> str:
    return f"{type(component).__name__} ({getattr(component, 'name', '?')!r}) on {name}"


def _close(value: float, expected: float, scale: float, rtol: float, what: str) -> None:
    err = abs(value - expected)
    if not err <= rtol * scale:
        raise AssertionError(f"{what}: got {value:.12g}, expected {expected:.12g} "
                             f"(|diff| {err:.3g} > rtol {rtol:g} x scale {scale:.3g})")


# --------------------------------------------------------------------------- potentials


def check_stress_is_energy_derivative(potential: Potential, lattice: np.ndarray, name: str = "X",
                                      *, rtol: float = 1e-6, h: float = 1e-3,
                                      seed: int = 0) -> None:
    """n<xF>:E = -dV/d eps along X -> (I + eps E) X, for 3 random symmetric traceless E and for
    simple shear E = e1 e2^T (which includes a rotation); scale |n<xF>|_F."""
    rng = np.random.default_rng(seed)
    stress = potential.stress(lattice)
    label = _label(potential, name)
    if not np.allclose(stress, stress.T, rtol=0.0, atol=1e-13 * np.abs(stress).max()):
        raise AssertionError(f"{label}: n<xF> is not symmetric:\n{stress}")
    v, s2 = potential.energy_and_stress(lattice)
    _close(v, potential.energy(lattice), abs(v) + 1e-300, 1e-12, f"{label}: energy_and_stress V")
    _close(float(np.abs(s2 - stress).max()), 0.0, float(np.abs(stress).max()), 1e-12,
           f"{label}: energy_and_stress n<xF>")
    scale = float(np.linalg.norm(stress))
    for k, e in enumerate([*(random_traceless(rng) for _ in range(3)), _SHEAR]):
        dv = derivative(lambda t, e=e: potential.energy((np.eye(3) + t * e) @ lattice), h)
        what = "simple shear e1e2" if k == 3 else f"traceless direction {k}"
        _close(float(np.sum(stress * e)), -dv, scale * np.linalg.norm(e), rtol,
               f"{label}: n<xF>:E vs -dV/d eps ({what})")


def check_modulus(potential: Potential, lattice: np.ndarray, name: str = "X", *,
                  rtol: float = 1e-5, h: float = 2e-3) -> None:
    """G0 = d^2 V / d gamma^2 at gamma = 0 under X -> (I + gamma e1 e2^T) X (eq. 18).

    Scale max(|G0|, |n<xF>|_F): G0 may pass through zero while the stress sets its size."""
    g0 = potential.modulus(lattice)
    d2v = derivative(lambda g: potential.energy((np.eye(3) + g * _SHEAR) @ lattice), h, order=2)
    scale = max(abs(g0), float(np.linalg.norm(potential.stress(lattice))))
    _close(g0, d2v, scale, rtol, f"{_label(potential, name)}: G0 vs d2V/dgamma2")


def check_potential_basis_independence(potential: Potential, lattice: np.ndarray,
                                       name: str = "X", *, rtol: float = 1e-10,
                                       seed: int = 0) -> None:
    """V, n<xF> and G0 are the same for X and X U (U unimodular: the same lattice)."""
    u = unimodular(np.random.default_rng(seed))
    label = _label(potential, name)
    a, b = lattice, lattice @ u
    v_a, s_a = potential.energy_and_stress(a)
    v_b, s_b = potential.energy_and_stress(b)
    _close(v_b, v_a, abs(v_a), rtol, f"{label}: V(X U) vs V(X), U = {u.tolist()}")
    _close(float(np.abs(s_b - s_a).max()), 0.0, float(np.abs(s_a).max()), rtol,
           f"{label}: max |n<xF>(X U) - n<xF>(X)|, U = {u.tolist()}")
    g_a, g_b = potential.modulus(a), potential.modulus(b)
    _close(g_b, g_a, max(abs(g_a), float(np.linalg.norm(s_a))), rtol,
           f"{label}: G0(X U) vs G0(X), U = {u.tolist()}")


def check_potential_rotation(potential: Potential, lattice: np.ndarray, name: str = "X", *,
                             rtol: float = 1e-10, seed: int = 0) -> None:
    """Frame indifference: V(Q X) = V(X) and n<xF>(Q X) = Q n<xF>(X) Q^T, Q a random rotation."""
    q = random_rotation(np.random.default_rng(seed))
    label = _label(potential, name)
    v, s = potential.energy_and_stress(lattice)
    v_q, s_q = potential.energy_and_stress(q @ lattice)
    _close(v_q, v, abs(v), rtol, f"{label}: V(Q X) vs V(X)")
    _close(float(np.abs(s_q - q @ s @ q.T).max()), 0.0, float(np.abs(s).max()), rtol,
           f"{label}: max |n<xF>(Q X) - Q n<xF> Q^T|")


def check_fcc_rotation_potential(potential: Potential, phi: float = 0.3, *,
                                 rtol: float = 1e-10) -> None:
    """fcc1 and fcc2 are one crystal rotated by -30 degrees about e2: equal V, rotated n<xF>."""
    x1 = build("fcc1", phi)
    v1, s1 = potential.energy_and_stress(x1)
    v2, s2 = potential.energy_and_stress(build("fcc2", phi))
    label = _label(potential, f"fcc1/fcc2 at phi = {phi}")
    _close(v2, v1, abs(v1), rtol, f"{label}: V(fcc2) vs V(fcc1)")
    expected = FCC1_TO_FCC2 @ s1 @ FCC1_TO_FCC2.T
    _close(float(np.abs(s2 - expected).max()), 0.0, float(np.abs(s1).max()), rtol,
           f"{label}: max |n<xF>(fcc2) - Q n<xF>(fcc1) Q^T|")


def check_potential(potential: Potential, lattices: Mapping[str, np.ndarray] | None = None, *,
                    rtol_stress: float = 1e-6, rtol_modulus: float = 1e-5) -> None:
    """Every Potential check on every lattice (default ``standard_lattices()``)."""
    if not isinstance(potential, Potential):
        raise AssertionError(f"{potential!r} is not a colloidkit.core.interfaces.Potential")
    lattices = standard_lattices() if lattices is None else lattices
    for seed, (name, x) in enumerate(lattices.items()):
        check_stress_is_energy_derivative(potential, x, name, rtol=rtol_stress, seed=seed)
        check_modulus(potential, x, name, rtol=rtol_modulus)
        check_potential_basis_independence(potential, x, name, seed=seed)
        check_potential_rotation(potential, x, name, seed=seed)
    check_fcc_rotation_potential(potential)


# --------------------------------------------------------------------------- hydrodynamics


def check_resistance_matrix(hydro: Hydrodynamics, lattice: np.ndarray, name: str = "X", *,
                            rtol: float = 1e-10) -> np.ndarray:
    """R_TE is a finite 5x5, symmetric, positive definite, and at least the solvent: R - 2 I
    positive semidefinite (particles only add dissipation). Returns R_TE."""
    r = np.asarray(hydro.resistance(lattice))
    label = _label(hydro, name)
    if r.shape != (5, 5) or not np.all(np.isfinite(r)):
        raise AssertionError(f"{label}: R_TE must be a finite 5x5 array, got shape {r.shape}")
    scale = float(np.abs(r).max())
    _close(float(np.abs(r - r.T).max()), 0.0, scale, rtol, f"{label}: R_TE asymmetry")
    low = float(np.linalg.eigvalsh(0.5 * (r + r.T)).min())
    if not low >= 2.0 - rtol * scale:
        raise AssertionError(f"{label}: smallest eigenvalue of R_TE is {low:.12g}; it must be "
                             f">= 2 (the solvent alone; positive definite)")
    return r


def check_hydrodynamics_basis_independence(hydro: Hydrodynamics, lattice: np.ndarray,
                                           name: str = "X", *, rtol: float = 1e-9,
                                           seed: int = 0) -> None:
    """R_TE(X U) = R_TE(X) for a unimodular U (the same lattice in another basis)."""
    u = unimodular(np.random.default_rng(seed))
    r, r_u = hydro.resistance(lattice), hydro.resistance(lattice @ u)
    _close(float(np.abs(r_u - r).max()), 0.0, float(np.abs(r).max()), rtol,
           f"{_label(hydro, name)}: max |R_TE(X U) - R_TE(X)|, U = {u.tolist()}")


def check_hydrodynamics_rotation(hydro: Hydrodynamics, lattice: np.ndarray, name: str = "X", *,
                                 rtol: float = 1e-9, seed: int = 0) -> None:
    """R_TE(Q X) = Q-rotated R_TE(X) (``tensors.rotate_mat5``) for a random rotation Q."""
    q = random_rotation(np.random.default_rng(seed))
    r = hydro.resistance(lattice)
    _close(float(np.abs(hydro.resistance(q @ lattice) - rotate_mat5(r, q)).max()), 0.0,
           float(np.abs(r).max()), rtol, f"{_label(hydro, name)}: max |R_TE(Q X) - Q.R_TE(X)|")


def check_fcc_rotation_hydrodynamics(hydro: Hydrodynamics, phi: float = 0.3, *,
                                     rtol: float = 1e-9) -> None:
    """R_TE(fcc2) = R_TE(fcc1) rotated by -30 degrees about e2 (``FCC1_TO_FCC2``)."""
    r1 = hydro.resistance(build("fcc1", phi))
    r2 = hydro.resistance(build("fcc2", phi))
    _close(float(np.abs(r2 - rotate_mat5(r1, FCC1_TO_FCC2)).max()), 0.0, float(np.abs(r1).max()),
           rtol, f"{_label(hydro, f'fcc1/fcc2 at phi = {phi}')}: max |R(fcc2) - Q.R(fcc1)|")


def check_constant_flag(hydro: Hydrodynamics, lattice: np.ndarray, name: str = "X", *,
                        rtol: float = 1e-12, seed: int = 0) -> None:
    """A model with ``constant = True`` must give the same R_TE after a volume-preserving
    deformation (the simulation evaluates it once; every allowed motion keeps the volume)."""
    if not type(hydro).constant:
        return
    d = random_traceless(np.random.default_rng(seed))
    deformed = (np.eye(3) + 0.2 * d + 0.3 * _SHEAR) @ lattice
    deformed *= (abs(np.linalg.det(lattice)) / abs(np.linalg.det(deformed))) ** (1.0 / 3.0)
    r = hydro.resistance(lattice)
    _close(float(np.abs(hydro.resistance(deformed) - r).max()), 0.0, float(np.abs(r).max()),
           rtol, f"{_label(hydro, name)}: constant = True but R_TE changed at fixed volume")


def check_hydrodynamics(hydro: Hydrodynamics, lattices: Mapping[str, np.ndarray] | None = None,
                        *, rtol: float = 1e-9) -> None:
    """Every Hydrodynamics check on every lattice (default ``standard_lattices()``)."""
    if not isinstance(hydro, Hydrodynamics):
        raise AssertionError(f"{hydro!r} is not a colloidkit.core.interfaces.Hydrodynamics")
    lattices = standard_lattices() if lattices is None else lattices
    for seed, (name, x) in enumerate(lattices.items()):
        check_resistance_matrix(hydro, x, name)
        check_hydrodynamics_basis_independence(hydro, x, name, rtol=rtol, seed=seed)
        check_hydrodynamics_rotation(hydro, x, name, rtol=rtol, seed=seed)
        check_constant_flag(hydro, x, name, seed=seed)
    check_fcc_rotation_hydrodynamics(hydro, rtol=rtol)


# --------------------------------------------------------------------------- constraints


def check_constraint(constraint: Constraint,
                     claims: Mapping[tuple[int, int], tuple[int, ...]] | None = None, *,
                     samples: int = 20, seed: int = 0, atol: float = 1e-14) -> None:
    """Volume, shear rate and layers are kept; the relaxation is a linear descent direction.

    ``claims`` (0-based indices) lists every component the constraint sets: (i, j): (k, l) for
    G_ij = E^xF_kl, (i, j): (k, l, c) for G_ij = c E^xF_kl; all others must be zero. Without it
    only the structural facts are checked.
    """
    if not isinstance(constraint, Constraint):
        raise AssertionError(f"{constraint!r} is not a colloidkit.core.interfaces.Constraint")
    rng = np.random.default_rng(seed)
    label = f"{type(constraint).__name__} ({getattr(constraint, 'name', '?')!r})"
    tensors = [random_traceless(rng) for _ in range(samples)]
    for e in tensors:
        original = e.copy()
        g = np.asarray(constraint.relaxation(e), dtype=float)
        facts: Iterable[tuple[bool, str]] = (
            (g.shape == (3, 3), f"relaxation must be 3x3, got {g.shape}"),
            (np.array_equal(e, original), "relaxation modified its input E^xF"),
            (abs(np.trace(g)) <= atol, f"trace {np.trace(g):.3g} != 0 (volume not conserved)"),
            (g[0, 1] == 0.0, f"G12 = {g[0, 1]:.3g}: the shear rate is the flow's, not the "
                             "constraint's"),
            (g[1, 0] == 0.0 and g[1, 2] == 0.0,
             f"G21 = {g[1, 0]:.3g}, G23 = {g[1, 2]:.3g}: layers normal to e2 must stay layers"),
            (float(np.sum(e * g)) >= -atol,
             f"E:relaxation(E) = {np.sum(e * g):.3g} < 0: V would grow under isotropic R_TE"),
        )
        for ok, message in facts:
            if not ok:
                raise AssertionError(f"{label}: {message}\nE^xF =\n{original}\nG =\n{g}")
        if claims is not None:
            expected = np.zeros((3, 3))
            for (i, j), (k, m, *factor) in claims.items():
                expected[i, j] = (factor[0] if factor else 1.0) * e[k, m]
            if not np.allclose(g, expected, rtol=0.0, atol=atol):
                raise AssertionError(f"{label}: relaxation does not set exactly the claimed "
                                     f"components {dict(claims)}\nE^xF =\n{e}\nG =\n{g}\n"
                                     f"expected =\n{expected}")
    a, b = tensors[0], tensors[1]
    combo = np.asarray(constraint.relaxation(2.0 * a - 0.5 * b))
    linear = 2.0 * np.asarray(constraint.relaxation(a)) - 0.5 * np.asarray(constraint.relaxation(b))
    if not np.allclose(combo, linear, rtol=0.0, atol=10 * atol):
        raise AssertionError(f"{label}: relaxation is not linear in E^xF")
