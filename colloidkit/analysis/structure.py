"""Structure of a run with N particles per periodic cell: the simulated scattering pattern S(k),
the layers normal to e2 and their motion relative to the affine shear, and bond order
(Steinhardt q4, q6 and the in-layer hexatic |psi6|).

Inputs are what ``timeseries.h5`` holds: ``positions`` (T, N, 3) Cartesian [a], wrapped into the
cell at each basis reduction; ``X`` (T, 3, 3), columns the cell vectors, the cell following the
imposed simple shear G = gamma_dot e1 e2^T and re-based by lattice reduction; ``strain`` (T,).
Lab frame: e1 flow, e2 gradient, e3 vorticity. Wave vectors in 1/a.

Scattering (``scattering_pattern``). S(k) = |sum_j exp(i k.r_j)|^2 / N is defined for a
periodic cell only at its reciprocal vectors k = 2 pi X^-T m (m integer), and the lab-frame
plane k2 = 0 of a sheared cell holds a 2-D set of them only at special strains (e2 is then not a
lattice direction). The reciprocal lattice projects onto the (k1, k3) plane as the 2-D dual of
the in-plane lattice, which simple shear leaves fixed: each spot q of that dual carries a rod of
reciprocal vectors 2 pi / H apart along k2, and the pattern of a beam along e2 (flat Ewald
sphere) takes, at each frame, the rod member closest to k2 = 0; as the crystal is sheared the
members sweep through that slab, and the time average is the rod-averaged intensity. In the
flow-gradient plane the vectors with k3 = 0 stay in it under shear and are followed there.

Layers (``identify_layers``). The cell's lattice always contains the in-plane vectors (e2
component 0; simple shear leaves them unchanged), so it is periodic along e2 with the period H,
the real gcd of the cell vectors' e2 components. A layer is a cluster of x2 mod H (gaps wider than
``gap`` [a] separate layers), whatever basis the reduction chose.

Bond order (``bond_order``) uses freud (``pip install colloidkit[structure]``). freud's box is
upper triangular (columns [Lx,0,0], [xy Ly, Ly, 0], [xz Lz, yz Lz, Lz]); the cell X = Q R (QR,
diag R > 0, Q a rotation since det X > 0) goes to Box.from_matrix(R) and the positions to Q^T r.
freud finds neighbours by the minimum image, which is silently wrong when the cell is thinner
than twice the neighbour distance (a 4-particle fcc cell gives q6 = 0.74, not 0.5745), so the
cell is first replicated until its plane spacings exceed four neighbour-shell radii.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

#: Plane names of ``scattering_pattern``: the normal n of the plane and the two in-plane axes.
PLANES = {"flow-vorticity": (1, (0, 2)), "flow-gradient": (2, (0, 1))}
#: Default layer gap [a]: x2 values (mod H) closer than this are one layer (fcc2 at phi = 0.33
#: has layers 2.14 a apart; a displacement of 1 a out of a layer is already a collision).
LAYER_GAP = 0.5


def structure_factor(positions: np.ndarray, k: np.ndarray) -> np.ndarray:
    """S(k) = |sum_j exp(i k.r_j)|^2 / N for each row of ``k`` (n_k, 3); positions (N, 3)."""
    r = np.asarray(positions, dtype=float)
    phase = r @ np.asarray(k, dtype=float).T  # (N, n_k)
    amp = np.cos(phase).sum(axis=0) ** 2 + np.sin(phase).sum(axis=0) ** 2
    return amp / r.shape[0]


def reciprocal_vectors(cell: np.ndarray, kmax: float) -> tuple[np.ndarray, np.ndarray]:
    """(k, m): every reciprocal vector k = 2 pi X^-T m of the cell with 0 < |k| <= kmax."""
    x = np.asarray(cell, dtype=float)
    b = 2.0 * math.pi * np.linalg.inv(x).T
    bound = np.ceil(kmax * np.linalg.norm(x, axis=0) / (2.0 * math.pi)).astype(int)
    grid = np.array(list(itertools.product(*(range(-n, n + 1) for n in bound))), dtype=float)
    k = grid @ b.T
    keep = (np.linalg.norm(k, axis=1) <= kmax) & np.any(grid != 0, axis=1)
    return k[keep], grid[keep].astype(int)


def default_kmax(cell: np.ndarray, count: int) -> float:
    """2 pi x 2.6 / d, d = (sqrt 2 V / N)^(1/3) the fcc nearest-neighbour distance at this number
    density: the first three or four orders of the Bragg spots."""
    d = (math.sqrt(2.0) * abs(np.linalg.det(cell)) / count) ** (1.0 / 3.0)
    return 2.0 * math.pi * 2.6 / d


@dataclass
class ScatteringPattern:
    """Time-averaged S on the plane's convected reciprocal vectors (module docstring).

    ``k0`` (n_k, 3) the vectors at the first frame, ``q`` (n_k, 2) their in-plane coordinates
    (``axes``), ``S`` the mean over ``frames`` frames (strains ``strain_window``), ``S_std`` the
    frame-to-frame standard deviation, ``count`` N.
    """

    plane: str
    axes: tuple[int, int]
    k0: np.ndarray
    q: np.ndarray
    S: np.ndarray
    S_std: np.ndarray
    frames: int
    strain_window: tuple[float, float]
    count: int


def _shear_inverse_transpose(dgamma: float) -> np.ndarray:
    f = np.eye(3)
    f[0, 1] = dgamma
    return np.linalg.inv(f).T


def _frames(frames, count: int) -> np.ndarray:
    if frames is None:
        return np.arange(count)
    f = np.asarray(frames)
    return np.flatnonzero(f) if f.dtype == bool else f.astype(int)


def _rod_points(cell: np.ndarray, kmax: float) -> np.ndarray:
    """(n_q, 3): the 2-D dual of the cell's in-plane lattice, (q1, 0, q3), 0 < |q| <= kmax."""
    basis = in_plane_basis(cell)[[0, 2]]
    dual = 2.0 * math.pi * np.linalg.inv(basis).T
    n = int(np.ceil(kmax * np.linalg.norm(basis, axis=0).max() / (2.0 * math.pi)))
    grid = np.array(list(itertools.product(range(-n, n + 1), repeat=2)), dtype=float)
    q2 = grid @ dual.T
    q2 = q2[(np.linalg.norm(q2, axis=1) <= kmax) & np.any(grid != 0, axis=1)]
    return np.column_stack([q2[:, 0], np.zeros(len(q2)), q2[:, 1]])


def _lab_rod_vectors(q: np.ndarray, cell: np.ndarray, up0: np.ndarray, dgamma: float
                     ) -> np.ndarray:
    """Each rod's member closest to k2 = 0 in the cell: k = q + k2 e2 with k . c in 2 pi Z for
    c = F up0 (a lattice vector with e2 component H), |k2| <= pi / H."""
    c = up0 + np.array([dgamma * up0[1], 0.0, 0.0])
    phase = q @ c
    k = q.copy()
    k[:, 1] = (2.0 * math.pi * np.round(phase / (2.0 * math.pi)) - phase) / c[1]
    return k


def scattering_pattern(positions: np.ndarray, cells: np.ndarray, strain: np.ndarray,
                       frames: np.ndarray | None = None, plane: str = "flow-vorticity",
                       kmax: float | None = None, tol: float = 1e-9) -> ScatteringPattern:
    """S(k) averaged over ``frames`` (a boolean mask or indices; default all) in ``plane``.

    "flow-vorticity" (a beam along the gradient, the default): the spots are the 2-D dual q of
    the in-plane lattice (time-independent); at each frame S is taken at the reciprocal vector
    of the cell on q's rod (k1 = q1, k3 = q3) closest to k2 = 0 (|k2| <= pi/H, a slab one rod
    spacing thick, the lab-frame view of a beam along e2 with a flat Ewald sphere; a sheared
    crystal's rod members sweep through it). "flow-gradient" (k3 = 0, a beam along the
    vorticity): the frame-0 vectors with k3 = 0, convected k(t) = F^-T k0 (still k3 = 0, so lab
    vectors; they move along k2 by -(gamma - gamma_0) k1 and are drawn at their frame-0 place).
    Every k is checked to be a reciprocal vector of its frame's cell (ValueError otherwise).
    """
    if plane not in PLANES:
        raise ValueError(f"plane must be one of {', '.join(PLANES)}, got {plane!r}")
    normal, axes = PLANES[plane]
    r, x, g = np.asarray(positions, float), np.asarray(cells, float), np.asarray(strain, float)
    idx = _frames(frames, len(g))
    if idx.size == 0:
        raise ValueError("no frames to average over")
    kmax = default_kmax(x[0], r.shape[1]) if kmax is None else float(kmax)
    if plane == "flow-vorticity":
        k0, up0 = _rod_points(x[0], kmax), stacking_vector(x[0])
    else:
        k0, _ = reciprocal_vectors(x[0], kmax)
        k0 = k0[np.abs(k0[:, normal]) <= tol * np.linalg.norm(k0, axis=1)]
    values = np.empty((idx.size, len(k0)))
    for row, t in enumerate(idx):
        k = (_lab_rod_vectors(k0, x[t], up0, g[t] - g[0]) if plane == "flow-vorticity"
             else k0 @ _shear_inverse_transpose(g[t] - g[0]).T)
        m = k @ x[t] / (2.0 * math.pi)
        if np.max(np.abs(m - np.round(m)), initial=0.0) > 1e-6:
            raise ValueError(f"frame {t}: k is not a reciprocal vector of the cell (the cell did "
                             "not follow simple shear)")
        values[row] = structure_factor(r[t], k)
    return ScatteringPattern(plane, axes, k0, k0[:, list(axes)], values.mean(axis=0),
                             values.std(axis=0), int(idx.size), (float(g[idx[0]]),
                             float(g[idx[-1]])), int(r.shape[1]))


# ---------------------------------------------------------------------------------------- layers
def _real_gcd(values: np.ndarray, tol: float) -> float:
    out = 0.0
    for v in np.abs(values):
        a, b = max(out, v), min(out, v)
        while b > tol:
            a, b = b, math.fmod(a, b)
            if a - b <= tol:  # remainder within round-off of the divisor: exact multiple
                b = 0.0
        out = a
    return out


def layer_period(cell: np.ndarray) -> float:
    """H [a]: the e2 period of the cell's lattice (gcd of the cell vectors' e2 components)."""
    x = np.asarray(cell, dtype=float)
    return _real_gcd(x[1], 1e-8 * float(np.abs(x).max()))


def _short_vectors(cell: np.ndarray, span: int) -> np.ndarray:
    """Lattice vectors X m, 0 < max |m_i| <= span, shortest first."""
    grid = np.array(list(itertools.product(range(-span, span + 1), repeat=3)), dtype=float)
    v = (grid @ np.asarray(cell, float).T)[np.any(grid != 0, axis=1)]
    return v[np.argsort(np.linalg.norm(v, axis=1), kind="stable")]


def in_plane_basis(cell: np.ndarray, span: int = 4) -> np.ndarray:
    """3x2: the two shortest independent lattice vectors with e2 component 0 (they span the
    in-plane lattice); ValueError if none are found with coefficients up to ``span``."""
    x = np.asarray(cell, dtype=float)
    h = layer_period(x)
    v = _short_vectors(x, span)
    flat = v[np.abs(v[:, 1]) < 1e-8 * h]
    area = abs(np.linalg.det(x)) / h
    for a, b in itertools.combinations(flat[:60], 2):
        if abs(np.linalg.norm(np.cross(a, b)) - area) < 1e-6 * area:
            return np.column_stack([a, b])
    raise ValueError("no in-plane (e2 = 0) basis of the cell found")


def stacking_vector(cell: np.ndarray, span: int = 4) -> np.ndarray:
    """The shortest lattice vector with e2 component H (``layer_period``)."""
    x = np.asarray(cell, dtype=float)
    h = layer_period(x)
    v = _short_vectors(x, span)
    up = v[np.abs(v[:, 1] - h) < 1e-8 * h]
    if not len(up):
        raise ValueError("no lattice vector with e2 component H found")
    return up[0]


@dataclass
class Layers:
    """Layers normal to e2 of one frame: ``label`` (N,) 0..L-1 from the lowest, ``height`` (L,)
    each layer's mean x2 mod ``period`` H [a] (in [-gap, H - gap)), ``count`` (L,) particles
    per layer."""

    label: np.ndarray
    height: np.ndarray
    count: np.ndarray
    period: float


def identify_layers(cell: np.ndarray, positions: np.ndarray, gap: float = LAYER_GAP) -> Layers:
    """Cluster x2 mod H (``layer_period``) of the particles: a gap over ``gap`` [a] between sorted
    neighbours (cyclically) starts a new layer. One layer when there is no such gap."""
    h = layer_period(cell)
    y = np.mod(np.asarray(positions, float)[:, 1], h)
    order = np.argsort(y, kind="stable")
    ys = y[order]
    gaps = np.diff(np.append(ys, ys[0] + h))  # gaps[i]: from ys[i] to the next one up
    cuts = set(np.flatnonzero(gaps > gap).tolist())
    label = np.zeros(len(y), int)
    start = (max(cuts) + 1) % len(ys) if cuts else 0  # the first member after a cut
    current = 0
    for j in range(len(ys)):
        p = (start + j) % len(ys)
        label[order[p]] = current
        current += p in cuts
    n = int(label.max()) + 1
    height = np.empty(n)
    for i in range(n):  # circular mean of x2 mod H
        angle = 2.0 * math.pi * y[label == i] / h
        mean = math.atan2(np.sin(angle).mean(), np.cos(angle).mean()) * h / (2.0 * math.pi)
        height[i] = (mean + gap) % h - gap  # in [-gap, H - gap): a layer at 0 stays at 0
    rank = np.argsort(height, kind="stable")
    relabel = np.empty(n, int)
    relabel[rank] = np.arange(n)
    label = relabel[label]
    return Layers(label, height[rank], np.bincount(label, minlength=n), h)


def unwrap(positions: np.ndarray, cells: np.ndarray, strain: np.ndarray) -> np.ndarray:
    """The continuous trajectory (T, N, 3): each frame's wrapping jump (a lattice vector of its
    cell, found after removing the affine step (gamma_k+1 - gamma_k) x2 e1) is undone."""
    r = np.asarray(positions, float)
    x, g = np.asarray(cells, float), np.asarray(strain, float)
    out = r.copy()
    shift = np.zeros(r.shape[1:])
    for t in range(1, len(r)):
        step = r[t] - r[t - 1]
        step[:, 0] -= (g[t] - g[t - 1]) * r[t - 1, :, 1]
        n = np.round(np.linalg.solve(x[t], step.T)).T
        shift -= n @ x[t].T
        out[t] += shift
    return out


@dataclass
class LayerMotion:
    """Mean displacement of each layer relative to the affine motion of the initial positions.

    ``displacement`` (T, L, 3) [a]: per layer the mean over its particles of r_j(t) - r_j(0) -
    (gamma(t) - gamma(0)) x2_j(0) e1, the trajectory unwrapped; layers labelled at frame 0.
    """

    strain: np.ndarray
    layers: Layers
    displacement: np.ndarray


def layer_motion(positions: np.ndarray, cells: np.ndarray, strain: np.ndarray,
                 gap: float = LAYER_GAP) -> LayerMotion:
    """Layers of frame 0 (``identify_layers``) and their mean non-affine displacement."""
    g = np.asarray(strain, float)
    r = unwrap(positions, cells, g)
    layers = identify_layers(np.asarray(cells)[0], r[0], gap)
    u = r - r[0][None]
    u[:, :, 0] -= (g - g[0])[:, None] * r[0][None, :, 1]
    n = len(layers.count)
    disp = np.stack([u[:, layers.label == i].mean(axis=1) for i in range(n)], axis=1)
    return LayerMotion(g, layers, disp)


# ----------------------------------------------------------------------------------- bond order
def freud_frame(cell: np.ndarray, positions: np.ndarray):
    """(freud Box, positions in its frame): X = Q R, Box.from_matrix(R), r -> Q^T r (module
    docstring). ValueError for a left-handed cell."""
    import freud

    x = np.asarray(cell, dtype=float)
    if np.linalg.det(x) <= 0:
        raise ValueError("the cell must be right-handed (det X > 0)")
    q, rr = np.linalg.qr(x)
    d = np.sign(np.diag(rr))
    q, rr = q * d, d[:, None] * rr
    box = freud.box.Box.from_matrix(rr)
    return box, box.wrap(np.asarray(positions, float) @ q)


def replicated(cell: np.ndarray, positions: np.ndarray, reach: float, axes: int = 3
               ) -> tuple[np.ndarray, np.ndarray]:
    """The cell repeated n_i times along each of its first ``axes`` vectors so that those plane
    spacings are at least ``reach``; the original particles come first."""
    x = np.asarray(cell, dtype=float)
    vol = abs(np.linalg.det(x))
    spacing = np.array([vol / np.linalg.norm(np.cross(x[:, (i + 1) % 3], x[:, (i + 2) % 3]))
                        for i in range(3)])
    n = np.maximum(1, np.ceil(reach / spacing).astype(int))
    n[axes:] = 1
    shifts = np.array(list(itertools.product(*(range(c) for c in n))), dtype=float) @ x.T
    return x * n, (shifts[:, None, :] + np.asarray(positions, float)[None]).reshape(-1, 3)


def _shell_reach(measure: float, count: int, neighbours: int, dim: int = 3) -> float:
    """Six times the radius of a ball (dim 3) or disc (dim 2) holding neighbours + 1 particles at
    the density count / measure (volume or area): freud's minimum image is then exact for that
    many neighbours however anisotropic the shell (spacings above 2 r_k suffice)."""
    if dim == 3:
        return 6.0 * (3.0 * (neighbours + 1) * measure / (4.0 * math.pi * count)) ** (1 / 3)
    return 6.0 * math.sqrt((neighbours + 1) * measure / (math.pi * count))


def steinhardt(cell: np.ndarray, positions: np.ndarray, l: int = 6,  # noqa: E741
               neighbours: int = 12) -> np.ndarray:
    """Steinhardt q_l (N,) of each particle over its ``neighbours`` nearest (freud)."""
    import freud

    n = len(positions)
    reach = _shell_reach(abs(np.linalg.det(cell)), n, neighbours)
    big, r = replicated(cell, positions, reach)
    box, pts = freud_frame(big, r)
    ql = freud.order.Steinhardt(l=l)
    ql.compute((box, pts), {"num_neighbors": neighbours, "exclude_ii": True})
    return np.asarray(ql.particle_order[:n], dtype=float)


def hexatic(cell: np.ndarray, positions: np.ndarray, layers: Layers, k: int = 6
            ) -> np.ndarray:
    """Mean |psi_k| of each layer (L,) over its particles, ``k`` in-layer nearest neighbours,
    bond angles in the (e1, e3) plane, the layer periodic with the cell's in-plane lattice."""
    import freud

    basis = in_plane_basis(cell)[[0, 2]]  # 2x2, (e1, e3) rows
    up = stacking_vector(cell)
    if np.linalg.det(basis) < 0:
        basis = basis[:, ::-1]
    out = np.empty(len(layers.count))
    for i in range(len(layers.count)):
        p = np.asarray(positions, float)[layers.label == i]
        # images of one layer: x2 brought next to the layer's height by the stacking vector
        p = (p - np.round((p[:, 1:2] - layers.height[i]) / layers.period) * up)[:, [0, 2]]
        cell3 = np.eye(3)
        cell3[:2, :2] = basis
        reach = _shell_reach(abs(np.linalg.det(basis)), len(p), k, dim=2)
        big, r = replicated(cell3, np.column_stack([p, np.zeros(len(p))]), reach, axes=2)
        qm, rr = np.linalg.qr(big[:2, :2])
        d = np.sign(np.diag(rr))
        qm, rr = qm * d, d[:, None] * rr
        box = freud.box.Box(Lx=rr[0, 0], Ly=rr[1, 1], xy=rr[0, 1] / rr[1, 1], is2D=True)
        pts = np.column_stack([r[:, :2] @ qm, np.zeros(len(r))])
        op = freud.order.Hexatic(k=k)
        op.compute((box, box.wrap(pts)), {"num_neighbors": k, "exclude_ii": True})
        out[i] = float(np.mean(np.abs(op.particle_order[:len(p)])))
    return out


@dataclass
class BondOrder:
    """Per frame (``frames`` indices): mean q4, q6 (``neighbours`` nearest, 3-D) over all
    particles and mean |psi6| over the layers of ``layers`` (6 in-layer nearest)."""

    frames: np.ndarray
    q4: np.ndarray
    q6: np.ndarray
    psi6: np.ndarray
    neighbours: int


def bond_order(positions: np.ndarray, cells: np.ndarray, frames: np.ndarray, layers: Layers,
               neighbours: int = 12) -> BondOrder:
    """q4, q6 and |psi6| of the given frames (freud); the layer labels are kept from
    ``layers`` (a particle that leaves its layer still counts in it)."""
    idx = np.asarray(frames, int)
    out = np.empty((3, len(idx)))
    for row, t in enumerate(idx):
        out[0, row] = steinhardt(cells[t], positions[t], 4, neighbours).mean()
        out[1, row] = steinhardt(cells[t], positions[t], 6, neighbours).mean()
        out[2, row] = hexatic(cells[t], positions[t], layers).mean()
    return BondOrder(idx, out[0], out[1], out[2], neighbours)
