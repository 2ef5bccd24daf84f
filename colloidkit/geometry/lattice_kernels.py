"""Compiled lattice geometry for the time loop: checks cheap enough to run after every step.

X is a 3x3 array whose columns are the basis vectors (units a, contact at centre distance 2).
``lattice.nearest_neighbour_distance`` computes the same distance in numpy (~200 us): config
validation and other one-off callers use it, so that parsing a config does not import numba
(~0.5 s of start-up for ``colloidkit validate``).
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def shortest_vector_length(x: np.ndarray) -> float:
    """Length of the shortest nonzero lattice vector X n, exact for any basis.

    A vector no longer than the shortest basis vector l has |n_i| <= l |row i of X^-1|
    (n_i = (X^-1 y)_i), so those n are enumerated (one of each pair n, -n): ~13-60 candidates
    for the nearly reduced bases of a run, more for a skewed one.
    """
    inv = np.linalg.inv(x)
    best = math.inf
    for j in range(3):
        best = min(best, x[0, j] ** 2 + x[1, j] ** 2 + x[2, j] ** 2)
    ell = math.sqrt(best)
    m = np.empty(3, dtype=np.int64)
    for i in range(3):
        m[i] = int(math.floor(ell * math.sqrt(inv[i, 0] ** 2 + inv[i, 1] ** 2 + inv[i, 2] ** 2)
                              * (1.0 + 1e-12)))
    for n0 in range(0, m[0] + 1):
        for n1 in range(-m[1] if n0 > 0 else 0, m[1] + 1):
            for n2 in range(-m[2] if (n0 > 0 or n1 > 0) else 1, m[2] + 1):
                r2 = 0.0
                for c in range(3):
                    v = n0 * x[c, 0] + n1 * x[c, 1] + n2 * x[c, 2]
                    r2 += v * v
                best = min(best, r2)
    return math.sqrt(best)


@numba.njit(cache=True)
def cell_volume(x: np.ndarray) -> float:
    """|det X|, the volume per sphere (units a^3)."""
    return abs(x[0, 0] * (x[1, 1] * x[2, 2] - x[1, 2] * x[2, 1])
               - x[0, 1] * (x[1, 0] * x[2, 2] - x[1, 2] * x[2, 0])
               + x[0, 2] * (x[1, 0] * x[2, 1] - x[1, 1] * x[2, 0]))


@numba.njit(cache=True)
def closest_distance(x: np.ndarray, positions: np.ndarray) -> float:
    """Smallest centre distance between particles at ``positions`` (N, 3) and their images in
    the periodic cell X (columns), exact for any basis: the shortest lattice vector for the
    images of one particle, and for a pair with in-cell offset f (fractional, in [-1/2, 1/2))
    the images n with |n_k + f_k| <= |X f| |row k of X^-1|, the only ones that can be closer
    than |X f|."""
    inv = np.linalg.inv(x)
    best = shortest_vector_length(x)
    rows = np.empty(3)
    for k in range(3):
        rows[k] = math.sqrt(inv[k, 0] ** 2 + inv[k, 1] ** 2 + inv[k, 2] ** 2)
    n = positions.shape[0]
    frac = np.empty(3)
    for i in range(n):
        for j in range(i + 1, n):
            for k in range(3):
                acc = 0.0
                for c in range(3):
                    acc += inv[k, c] * (positions[j, c] - positions[i, c])
                frac[k] = acc - math.floor(acc + 0.5)
            reach = 0.0
            for c in range(3):
                v = x[c, 0] * frac[0] + x[c, 1] * frac[1] + x[c, 2] * frac[2]
                reach += v * v
            reach = math.sqrt(reach) * (1.0 + 1e-12)
            lo0, hi0 = math.ceil(-frac[0] - reach * rows[0]), math.floor(-frac[0] + reach * rows[0])
            lo1, hi1 = math.ceil(-frac[1] - reach * rows[1]), math.floor(-frac[1] + reach * rows[1])
            lo2, hi2 = math.ceil(-frac[2] - reach * rows[2]), math.floor(-frac[2] + reach * rows[2])
            for n0 in range(int(lo0), int(hi0) + 1):
                for n1 in range(int(lo1), int(hi1) + 1):
                    for n2 in range(int(lo2), int(hi2) + 1):
                        r2 = 0.0
                        for c in range(3):
                            v = (x[c, 0] * (frac[0] + n0) + x[c, 1] * (frac[1] + n1)
                                 + x[c, 2] * (frac[2] + n2))
                            r2 += v * v
                        best = min(best, math.sqrt(r2))
    return best
