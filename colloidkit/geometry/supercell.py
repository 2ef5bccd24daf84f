"""Supercells and explicit particle positions in a periodic cell (numpy only: config validation
uses it without importing numba).

A cell X has the cell vectors as columns (units a, sphere radius 1, contact at distance 2);
positions are Cartesian rows r_i (N, 3), with fractional coordinates f_i = X^-1 r_i in [0, 1).
The volume fraction of N spheres is N (4 pi / 3) / |det X|.
"""

from __future__ import annotations

import itertools

import numpy as np

from colloidkit.geometry.lattice import LatticeError

#: Round-off allowance on fractional coordinates: f in [-FRACTION_SLACK, 1 - FRACTION_SLACK)
#: counts as inside [0, 1) (a coordinate within round-off of 1 is the point 0 of the next cell).
FRACTION_SLACK = 1e-12
#: Most particles a supercell may hold (lattice.cells times lattice.positions): the overlap
#: check visits every pair, and a run with several particles per cell solves for all of them.
MAX_PARTICLES = 1000


def replicate(cell: np.ndarray, positions: np.ndarray, cells: tuple[int, int, int] = (1, 1, 1)
              ) -> tuple[np.ndarray, np.ndarray]:
    """(supercell, positions): the supercell's columns are n_k x_k, and the N n1 n2 n3 positions
    are r_i + X m for m in [0, n1) x [0, n2) x [0, n3), copy by copy (m outer, i inner)."""
    x = np.asarray(cell, dtype=float)
    r = np.atleast_2d(np.asarray(positions, dtype=float))
    counts = tuple(int(c) for c in cells)
    if len(counts) != 3 or min(counts) < 1:
        raise LatticeError(f"cells must be three positive integers, got {cells}")
    shifts = np.array(list(itertools.product(*(range(c) for c in counts))), dtype=float) @ x.T
    out = (shifts[:, None, :] + r[None, :, :]).reshape(-1, 3)
    return x * np.array(counts, dtype=float), out


def fractional(cell: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Fractional coordinates X^-1 r_i (rows), not reduced."""
    return np.linalg.solve(np.asarray(cell, dtype=float),
                           np.atleast_2d(np.asarray(positions, dtype=float)).T).T


def wrapped_fractions(cell: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Fractional coordinates X^-1 r (N, 3) of the positions reduced into [0, 1) (a value
    rounded up to 1 by floor's round-off counts as 0)."""
    f = fractional(cell, positions)
    f -= np.floor(f)
    f[f >= 1.0] = 0.0
    return f


def wrap_into_cell(cell: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Cartesian positions (N, 3) moved by lattice vectors into the cell (``wrapped_fractions``)."""
    return wrapped_fractions(cell, positions) @ np.asarray(cell, dtype=float).T


def check_positions(cell: np.ndarray, positions: np.ndarray) -> None:
    """Raise LatticeError if a position lies outside the cell (a fractional coordinate outside
    [0, 1), up to FRACTION_SLACK) or two spheres (radius 1) overlap, centre distance <= 2, for
    any images, particles i != j or a particle and its own image (any basis, however skewed)."""
    x = np.asarray(cell, dtype=float)
    f = fractional(x, positions)
    outside = np.argwhere((f < -FRACTION_SLACK) | (f >= 1.0 - FRACTION_SLACK))
    if outside.size:
        i, k = outside[0]
        raise LatticeError(f"particle {i} lies outside the cell: fractional coordinate "
                           f"{k + 1} is {f[i, k]:.6g}, not in [0, 1)")
    rows = np.linalg.norm(np.linalg.inv(x), axis=1)
    # offsets reduced to [-1/2, 1/2]: an image within distance 2 has |g_k + n_k| <= 2 |row k|
    m = np.floor(2.0 * rows + 0.5).astype(int)
    grid = np.array(list(itertools.product(*(range(-k, k + 1) for k in m))), dtype=float)
    for i in range(f.shape[0]):
        g = f[i:] - f[i]
        g -= np.round(g)
        d = np.linalg.norm((g[:, None, :] + grid[None, :, :]) @ x.T, axis=2)
        d[0, np.all(grid == 0.0, axis=1)] = np.inf  # particle i itself
        j, n = np.unravel_index(np.argmin(d), d.shape)
        if d[j, n] <= 2.0:
            other = (f"its own image {np.round(g[j] + grid[n]).astype(int).tolist()}" if j == 0
                     else f"particle {i + j}")
            raise LatticeError(f"spheres overlap: particle {i} and {other} are {d[j, n]:.6g} "
                               "apart (centres), less than a diameter, 2")
