"""Departures from a symmetric path that grew out of round-off.

fcc2 at low shear rates slides along a mirror-symmetric centre line, on which the lateral
relaxation G32 vanishes by symmetry. It leaves the line when the line loses stability, by the
growth of an unstable mode out of whatever breaks the symmetry. In this deterministic model that
is round-off (|G32| ~ 1e-17 of the rate while the lattice is held on the line), so the moment of
the slip, and with it every time average, depends on numerical noise: integrator settings move
the mean stress of fcc2 at rate 1e-4 by ~2% (docs/accuracy.md, "Slips seeded by round-off").

``SymmetryWatch`` follows the allowed-motion entries of G (dimensionless: divided by a rate
scale) step by step. An entry is *held* once it stays at or below ``HOLD_FLOOR`` for
``HOLD_STEPS`` consecutive steps (a zero crossing passes in one step); a held entry that later
exceeds ``DEPARTURE_LEVEL`` marks one departure, at that step's time.
"""

from __future__ import annotations

import numpy as np

#: |G_ij| / rate scale at or below this counts as zero to round-off (held values are ~1e-12
#: and below; a lattice off the symmetric path has ~1e-3 to 1).
HOLD_FLOOR = 1e-9
#: Consecutive steps at the floor that make a hold.
HOLD_STEPS = 3
#: |G_ij| / rate scale above this after a hold is a departure.
DEPARTURE_LEVEL = 1e-3


def watched_entries(relaxation_images: np.ndarray) -> np.ndarray:
    """Boolean 3x3 mask of the entries of G that the constraint lets relax (nonzero in any of
    its images of the E^xF basis tensors, shape (5, 3, 3))."""
    return np.any(np.abs(np.asarray(relaxation_images)) > 0.0, axis=0)


class SymmetryWatch:
    """Counts departures from round-off-level holds of the watched entries of G."""

    def __init__(self, entries: np.ndarray) -> None:
        self._entries = np.asarray(entries, dtype=bool)
        n = int(self._entries.sum())
        self._streak = np.zeros(n, dtype=int)
        self._held = np.zeros(n, dtype=bool)
        self.departure_times: list[float] = []

    def reset(self) -> None:
        """Forget all holds (after a deliberate kick: what follows is not round-off's doing)."""
        self._streak[:] = 0
        self._held[:] = False

    def update(self, t: float, velocity_gradient: np.ndarray, rate_scale: float) -> None:
        """Record the watched entries of G at time t, in units of ``rate_scale`` (> 0)."""
        g = np.abs(np.asarray(velocity_gradient)[self._entries]) / rate_scale
        low = g <= HOLD_FLOOR
        self._streak = np.where(low, self._streak + 1, 0)
        self._held |= self._streak >= HOLD_STEPS
        left = self._held & (g > DEPARTURE_LEVEL)
        if left.any():
            self.departure_times.append(float(t))
            self._held &= ~left
