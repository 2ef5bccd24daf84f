"""Symmetry-breaking noise: random strains in a constraint's allowed motions, kicked at fixed
strains during a run.

Without it, a lattice held on a symmetric path (fcc2's centre line at low rates) leaves the
path by the growth of an unstable mode out of round-off, and the time averages then depend on
numerical noise (docs/accuracy.md, "Slips seeded by round-off"). ``StrainNoise`` makes the
seed a stated physical level instead: whenever the strain passes a multiple of ``interval``,
the lattice X becomes (I + dF) X with

    dF = level * sqrt(n * interval) * sum_k xi_k B_k,   xi_k ~ N(0, 1) independent,

where n is the number of intervals passed since the last kick (so the variance grows in
proportion to the strain, like Brownian increments, however the steps fall) and B_k are the
constraint's images of the orthonormal basis of symmetric traceless tensors (its relaxation of
each E^xF basis tensor), so a kick moves the lattice only as the constraint lets it relax.
"""

from __future__ import annotations

import math

import numpy as np


def strain_kick(lattice: np.ndarray, images: np.ndarray, size: float,
                rng: np.random.Generator) -> np.ndarray:
    """(I + size * sum_k xi_k images[k]) @ lattice, xi_k standard normal; images (5, 3, 3)."""
    df = size * np.einsum("k,kij->ij", rng.standard_normal(len(images)), images)
    return (np.eye(3) + df) @ lattice


class StrainNoise:
    """Kicks due at strains ``interval``, 2 ``interval``, ... with rms level * sqrt(strain)."""

    def __init__(self, level: float, interval: float, images: np.ndarray, seed: int,
                 start: float = 0.0) -> None:
        """Noise from strain ``start`` on (the intervals before it are not kicked)."""
        self.level, self.interval = float(level), float(interval)
        self._images = np.asarray(images, dtype=float)
        self._rng = np.random.default_rng(np.random.SeedSequence([seed, 1]))
        self._passed = math.floor(start / self.interval)  # whole intervals accounted for
        self.kicks = 0

    def due(self, strain: float) -> int:
        """Intervals passed since the last kick at this strain (0: no kick due)."""
        n = math.floor(strain / self.interval) - self._passed
        if n <= 0:
            return 0
        self._passed += n
        return n

    def kick(self, lattice: np.ndarray, intervals: int) -> np.ndarray:
        """The kicked lattice after ``intervals`` intervals (see the module docstring)."""
        self.kicks += 1
        size = self.level * math.sqrt(intervals * self.interval)
        return strain_kick(lattice, self._images, size, self._rng)
