"""Departures from a symmetric path that grew out of round-off.

fcc2 at low shear rates slides along a mirror-symmetric centre line, on which the lateral
relaxation G32 vanishes by symmetry. It leaves the line when the line loses stability, by the
growth of an unstable mode out of whatever breaks the symmetry. In this deterministic model that
is round-off (|G32| ~ 1e-12 to 1e-15 of the rate while the lattice is held on the line), so the
moment of the slip, and with it every time average, depends on numerical noise: integrator
settings move the mean stress of fcc2 at rate 1e-4 by ~2% (docs/accuracy.md, "Slips seeded by
round-off").

``SymmetryWatch`` follows the allowed-motion entries of G (dimensionless: divided by a rate
scale) step by step. An entry is *held* once it stays at or below ``HOLD_FLOOR`` for
``HOLD_STEPS`` consecutive steps (a zero crossing passes in one step); a held entry that later
exceeds ``DEPARTURE_LEVEL`` marks one departure, at that step's time.
"""

from __future__ import annotations

import numba
import numpy as np

#: |G_ij| / rate scale at or below this counts as zero to round-off (held values measured
#: 1e-15 to 7e-12; a lattice off the symmetric path has ~1e-3 to 1).
HOLD_FLOOR = 1e-9
#: Consecutive steps at the floor that make a hold.
HOLD_STEPS = 3
#: |G_ij| / rate scale above this after a hold is a departure.
DEPARTURE_LEVEL = 1e-3


def watched_entries(relaxation_images: np.ndarray) -> np.ndarray:
    """Boolean 3x3 mask of the entries of G that the constraint lets relax (nonzero in any of
    its images of the E^xF basis tensors, shape (5, 3, 3))."""
    return np.any(np.abs(np.asarray(relaxation_images)) > 0.0, axis=0)


@numba.njit(cache=True)
def advance_holds(g: np.ndarray, index: np.ndarray, rate_scale: float, streak: np.ndarray,
                  held: np.ndarray) -> bool:
    """One step of the hold/departure rule for the entries ``index`` of the flat G ``g``;
    updates ``streak`` and ``held`` in place and returns True if any held entry departed."""
    departed = False
    for k in range(index.size):
        v = abs(g[index[k]]) / rate_scale
        streak[k] = streak[k] + 1 if v <= HOLD_FLOOR else 0
        if streak[k] >= HOLD_STEPS:
            held[k] = True
        if held[k] and v > DEPARTURE_LEVEL:
            held[k] = False
            departed = True
    return departed


class SymmetryWatch:
    """Counts departures from round-off-level holds of the watched entries of G."""

    def __init__(self, entries: np.ndarray) -> None:
        self._index = np.flatnonzero(np.asarray(entries, dtype=bool).ravel())
        self._streak = np.zeros(self._index.size, dtype=np.int64)
        self._held = np.zeros(self._index.size, dtype=np.bool_)
        self.departure_times: list[float] = []

    def holding(self) -> bool:
        """Whether a watched entry is held at round-off now: the lattice is on a symmetric path
        (a mirror-symmetric centre line), where only what breaks the symmetry moves it off."""
        return bool(self._held.any())

    def reset(self) -> None:
        """Forget all holds (after a deliberate kick: what follows is not round-off's doing)."""
        self._streak[:] = 0
        self._held[:] = False

    def update(self, t: float, velocity_gradient: np.ndarray, rate_scale: float) -> None:
        """Record the watched entries of G at time t, in units of ``rate_scale`` (> 0)."""
        g = np.ascontiguousarray(velocity_gradient, dtype=float).ravel()
        if advance_holds(g, self._index, float(rate_scale), self._streak, self._held):
            self.departure_times.append(float(t))
