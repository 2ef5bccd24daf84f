"""Lattice builders, volume-fraction scaling, LLL basis reduction and the layer frame.

X is a 3x3 array whose columns x1, x2, x3 are basis vectors (length unit a = sphere radius,
contact at distance 2). Lab frame e1 flow, e2 gradient, e3 vorticity. For the sheared
orientations x1, x2 lie in the sliding plane (normal to e2) and x3 points to a particle of the
layer above (CONVENTIONS.md, "Lattices"). phi = (4/3) pi / |det X|.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from colloidkit.geometry.tensors import rotation_about_e2

SPHERE_VOLUME = 4.0 * np.pi / 3.0
#: Lattice kinds built from a volume fraction alone.
NAMED_KINDS = ("bcc", "fcc1", "fcc2", "sc", "bcc_cubic", "fcc_cubic")
#: Lattice kinds built from a volume fraction and an in-plane shear angle (``build``).
ORIENTED_KINDS = ("fcc111", "bcc110")


class LatticeError(ValueError):
    """A lattice that cannot be built (overlap, degenerate basis, bad volume fraction)."""


def volume_fraction(lattice: np.ndarray) -> float:
    """phi = (4/3) pi / |det X| (one sphere of radius 1 per cell)."""
    return SPHERE_VOLUME / abs(float(np.linalg.det(lattice)))


def _columns(*vectors: tuple[float, float, float]) -> np.ndarray:
    return np.array(vectors, dtype=float).T


def build(kind: str, phi: float, shear_angle: float = 0.0) -> np.ndarray:
    """Primitive basis of a named lattice at volume fraction phi (columns x1, x2, x3).

    ``shear_angle`` (degrees) is for the oriented kinds only (``oriented``).
    """
    if not 0.0 < phi < 1.0:
        raise LatticeError(f"phi must lie in (0, 1), got {phi}")
    if kind in ORIENTED_KINDS:
        return oriented(kind, phi, shear_angle)
    if shear_angle != 0.0:
        raise LatticeError(f"shear_angle is only for kinds {', '.join(ORIENTED_KINDS)}, "
                           f"not {kind!r}")
    v = SPHERE_VOLUME / phi
    if kind in ("fcc1", "fcc2"):
        d = (np.sqrt(2.0) * v) ** (1.0 / 3.0)
        h = d * np.sqrt(2.0 / 3.0)
        if kind == "fcc1":
            x = _columns((d, 0, 0), (d / 2, 0, -np.sqrt(3) * d / 2),
                         (d / 2, h, -d / (2 * np.sqrt(3))))
        else:
            x = _columns((np.sqrt(3) * d / 2, 0, d / 2), (np.sqrt(3) * d / 2, 0, -d / 2),
                         (d / np.sqrt(3), h, 0))
    elif kind == "bcc":
        a_cube = (2.0 * v) ** (1.0 / 3.0)
        d = np.sqrt(3.0) * a_cube / 2.0
        h = a_cube / np.sqrt(2.0)
        x = _columns((d, 0, 0), (d / 3, 0, -2 * np.sqrt(2) * d / 3), (d / 3, h, np.sqrt(2) * d / 3))
    elif kind == "sc":
        s = v ** (1.0 / 3.0)
        x = _columns((s, 0, 0), (0, 0, -s), (0, s, 0))
    elif kind == "bcc_cubic":
        s = (2.0 * v) ** (1.0 / 3.0)
        x = _columns((s, 0, 0), (0, 0, -s), (s / 2, s / 2, s / 2))
    elif kind == "fcc_cubic":
        s = (4.0 * v) ** (1.0 / 3.0)
        x = _columns((s / 2, 0, s / 2), (s / 2, 0, -s / 2), (s / 2, s / 2, 0))
    else:
        raise LatticeError(f"unknown lattice kind {kind!r}; named kinds: "
                           f"{', '.join(NAMED_KINDS + ORIENTED_KINDS)}")
    return x


def oriented(kind: str, phi: float, shear_angle: float) -> np.ndarray:
    """Densest layers (fcc (111), bcc (110)) in the sliding plane, the flow direction e1 at
    ``shear_angle`` theta (degrees) to a nearest-neighbour row of the layer.

    The fcc1 (``fcc111``) or bcc (``bcc110``) basis, x3 included, turned by -theta about e2
    (``tensors.rotation_about_e2``): the row x1 = d (cos theta, 0, sin theta), layers stay normal
    to e2. Symmetry, with L(theta) the lattice as a point set and Mz the mirror e3 -> -e3 (which
    leaves simple shear unchanged):

    - fcc111: L(0) = fcc1, L(30) = fcc2 (stacking included); period 120, Mz L(theta) =
      L(60 - theta). The (111) net alone repeats every 60 but its ABC stacking does not:
      L(theta + 60) is L(theta) turned 180 about e2, i.e. L(theta) sheared along -e1 (L(90) is fcc2
      sheared backwards). Distinct scenes: theta in [-30, 30].
    - bcc110: L(0) = bcc (row along <111>); period 180 (centred rectangular (110) net, AB
      stacking), Mz L(theta) = L(70.53 - theta), 70.53 = arccos(1/3) being the angle between the
      two <111> rows: theta counts from a row, not from a mirror line of the net (<1-10> at 35.26,
      <001> at -54.74). Distinct scenes: theta in [-54.74, 35.26].
    """
    if not math.isfinite(shear_angle):
        raise LatticeError(f"shear_angle must be finite, got {shear_angle}")
    base = build("fcc1" if kind == "fcc111" else "bcc", phi)
    return rotation_about_e2(-math.radians(shear_angle)) @ base


def scale_to_phi(lattice: np.ndarray, phi: float) -> np.ndarray:
    """Rescale X isotropically so that its volume fraction is phi."""
    if not 0.0 < phi < 1.0:
        raise LatticeError(f"phi must lie in (0, 1), got {phi}")
    det = abs(float(np.linalg.det(lattice)))
    if det < 1e-12:
        raise LatticeError("basis vectors are linearly dependent (det X = 0)")
    return lattice * (SPHERE_VOLUME / (phi * det)) ** (1.0 / 3.0)


def lll_reduce(lattice: np.ndarray, delta: float = 0.75) -> tuple[np.ndarray, np.ndarray]:
    """LLL-reduce the columns of X (Lenstra, Lenstra & Lovasz 1982).

    Returns (X_reduced, U) with X_reduced = X @ U and U a unimodular integer matrix, so the
    reduced basis spans the same lattice, with the handedness of X. The input is returned
    unchanged (U = I) unless the reduction shortens the basis (sum of squared lengths).
    """
    b = np.array(lattice, dtype=float, copy=True)
    n = b.shape[1]
    u = np.eye(n, dtype=np.int64)

    def gram_schmidt(basis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        bstar = np.zeros_like(basis)
        mu = np.zeros((n, n))
        for i in range(n):
            bstar[:, i] = basis[:, i]
            for j in range(i):
                mu[i, j] = basis[:, i] @ bstar[:, j] / (bstar[:, j] @ bstar[:, j])
                bstar[:, i] -= mu[i, j] * bstar[:, j]
        return bstar, mu

    bstar, mu = gram_schmidt(b)
    k = 1
    while k < n:
        for j in range(k - 1, -1, -1):
            q = round(mu[k, j])
            if q != 0:
                b[:, k] -= q * b[:, j]
                u[:, k] -= q * u[:, j]
                bstar, mu = gram_schmidt(b)
        bk2 = bstar[:, k] @ bstar[:, k]
        bk1 = bstar[:, k - 1] @ bstar[:, k - 1]
        if bk2 >= (delta - mu[k, k - 1] ** 2) * bk1:
            k += 1
        else:
            b[:, [k - 1, k]] = b[:, [k, k - 1]]
            u[:, [k - 1, k]] = u[:, [k, k - 1]]
            bstar, mu = gram_schmidt(b)
            k = max(k - 1, 1)
    # keep the handedness of the input basis (det > 0 stays det > 0)
    if np.sign(np.linalg.det(b)) != np.sign(np.linalg.det(lattice)):
        b[:, 2] *= -1.0
        u[:, 2] *= -1
    if np.sum(b * b) >= np.sum(np.asarray(lattice) ** 2) * (1.0 - 1e-12):
        return np.array(lattice, dtype=float, copy=True), np.eye(n, dtype=np.int64)
    return b, u


def shortest_vectors(lattice: np.ndarray, span: int = 2) -> np.ndarray:
    """Lattice vectors n1 x1 + n2 x2 + n3 x3, |n_i| <= span, n != 0, sorted by length."""
    reduced, _ = lll_reduce(lattice)
    ints = np.array([n for n in itertools.product(range(-span, span + 1), repeat=3) if any(n)])
    vecs = ints @ reduced.T
    return vecs[np.argsort(np.einsum("ij,ij->i", vecs, vecs))]


def nearest_neighbour_distance(lattice: np.ndarray) -> float:
    """Centre-to-centre distance of the closest pair of spheres."""
    return float(np.linalg.norm(shortest_vectors(lattice)[0]))


def check_no_overlap(lattice: np.ndarray) -> None:
    """Raise LatticeError naming the largest valid phi when spheres (radius 1) overlap."""
    d = nearest_neighbour_distance(lattice)
    if d <= 2.0:
        phi = volume_fraction(lattice)
        raise LatticeError(
            f"spheres overlap: nearest-neighbour distance {d:.6g} < 2 at phi = {phi:.6g}; "
            f"the largest phi for this lattice is {phi * (d / 2.0) ** 3:.6g}"
        )


def perturb(lattice: np.ndarray, size: float, seed: int) -> np.ndarray:
    """Symmetry-breaking kick: move x3 by `size` along a seeded random direction in the e1-e3 plane.

    The kick keeps the layers (x3's e2 component) and the cell volume unchanged.
    """
    if size == 0.0:
        return lattice.copy()
    angle = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi)
    out = lattice.copy()
    out[:, 2] += size * np.array([np.cos(angle), 0.0, np.sin(angle)])
    return out


def layer_frame(lattice: np.ndarray, tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray] | None:
    """Split a lattice layered normal to e2 into the in-plane basis and the layer-above vector.

    Returns (in_plane, x3): in_plane is 3x2 (Gauss-reduced columns with zero e2 component) and x3
    the vector to a particle in the next layer up, its in-plane part reduced into the cell of the
    base layer around the reference particle (the closest such particle). None when the lattice
    has no layers normal to e2.
    """
    found = layer_frame_and_tie(lattice, tol)
    return None if found is None else found[:2]


def layer_frame_and_tie(lattice: np.ndarray, tol: float = 1e-9
                        ) -> tuple[np.ndarray, np.ndarray, float] | None:
    """``layer_frame`` plus the tie tolerance of its cell reduction (``reduce_into_cell``):
    1e-9 times the squared shortest lattice vector, units a^2."""
    vecs = shortest_vectors(lattice, span=3)
    scale = np.linalg.norm(vecs[0])
    flat = vecs[np.abs(vecs[:, 1]) < tol * scale]
    if len(flat) < 2:
        return None
    a = flat[0]
    b = next((w for w in flat[1:] if np.linalg.norm(np.cross(a, w)) > 1e-6 * scale**2), None)
    if b is None:
        return None
    up = vecs[vecs[:, 1] > tol * scale]
    x3 = up[np.argmin(up[:, 1])].copy()
    in_plane = np.column_stack([a, b])
    tie = 1e-9 * float(scale) ** 2
    return in_plane, reduce_into_cell(in_plane[None], x3[None], tie)[0], tie


def reduce_into_cell(in_plane: np.ndarray, x3: np.ndarray, tie: float) -> np.ndarray:
    """Each x3[k] (n,3) minus the in-plane lattice vector of in_plane[k] (n,3,2; columns
    spanning the layer) that leaves the shortest in-plane (e1, e3) part.

    The candidates are the 16 cell corners around x3's cell; ties within ``tie`` (units a^2;
    fcc2's x3 sits on an edge of the base cell) go to the larger e3 and then e1 component, so
    every basis of the lattice gives the same x3.
    """
    coeffs = np.linalg.solve(in_plane[:, [0, 2], :], x3[:, [0, 2], None])[..., 0]
    base = np.floor(coeffs)
    best = None
    for da, db in itertools.product((0, 1, -1, 2), repeat=2):
        cand = x3 - np.einsum("kij,kj->ki", in_plane, base + np.array([da, db]))
        if best is None:
            best = cand
            continue
        gain = (best[:, 0] ** 2 + best[:, 2] ** 2) - (cand[:, 0] ** 2 + cand[:, 2] ** 2)
        later = (cand[:, 2] > best[:, 2]) | ((cand[:, 2] == best[:, 2]) & (cand[:, 0] > best[:, 0]))
        take = (gain > tie) | ((np.abs(gain) <= tie) & later)
        best = np.where(take[:, None], cand, best)
    return best


def strain_period(lattice: np.ndarray) -> float | None:
    """Smallest simple-shear strain after which the affinely sheared lattice maps onto itself.

    gamma_p = L / h, with h the layer spacing and L the shortest in-plane lattice vector along e1
    (fcc1, bcc: sqrt(3/2); fcc2: 3/sqrt(2)). None when the lattice has no such period.
    """
    frame = layer_frame(lattice)
    if frame is None:
        return None
    in_plane, x3 = frame
    best = None
    for i, j in itertools.product(range(-6, 7), repeat=2):
        v = in_plane @ np.array([i, j])
        if v[0] > 1e-9 and abs(v[2]) < 1e-9 * abs(v[0]) and (best is None or v[0] < best):
            best = v[0]
    return None if best is None else float(best / x3[1])


def averaging_period(lattice: np.ndarray, max_length: float = 4.0) -> tuple[float, bool] | None:
    """Strain length of one averaging cycle and whether it is an exact lattice period.

    (strain_period, True) when that period's lattice vector along e1 is at most ``max_length``
    nearest-neighbour distances. Otherwise a nominal cycle, flagged False: the e1 component of the
    shortest in-plane lattice vector with a positive e1 component (the row closest to e1 among
    ties) over the layer spacing h; the sheared lattice then never repeats exactly and the
    averages converge with the number of cycles. None when the lattice has no layers normal to e2.
    """
    frame = layer_frame(lattice)
    if frame is None:
        return None
    in_plane, x3 = frame
    d = nearest_neighbour_distance(lattice)
    exact = strain_period(lattice)
    if exact is not None and exact * x3[1] <= max_length * d * (1.0 + 1e-12):
        return exact, True
    rows = [in_plane @ np.array(n) for n in itertools.product(range(-2, 3), repeat=2)]
    rows = [v for v in rows if v[0] > 1e-9 * d]
    shortest = min(np.linalg.norm(v) for v in rows)
    along = max(v[0] for v in rows if np.linalg.norm(v) <= shortest * (1.0 + 1e-9))
    return float(along / x3[1]), False
