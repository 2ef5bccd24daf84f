"""The run's stability monitor: accepted steps of the recent cycles, and the Floquet multipliers
of a block of cycles computed from them (``colloidkit.floquet``).

The tangent operator is sampled at the block's two boundary states and at every ``stride``-th
accepted step in between: the integrator's steps already resolve the orbit's fast parts (slips,
passages over particles). Sampling starts at the first of ``STRIDES`` and halves the stride
(reusing every sample taken) until the stated error is within ``MAX_ERROR`` and the largest
multiplier lies outside the neutral band around 1 (``Multipliers.decisive``), so a clearly
stable or unstable orbit costs few samples and a marginal one gets the accuracy it needs. The
stated error is the larger of the flow direction's defect and the change of the multipliers
from the sampling with half the samples.
"""

from __future__ import annotations

import dataclasses
from bisect import bisect_left, bisect_right

import numpy as np

from colloidkit import floquet
from colloidkit.floquet import Multipliers

#: Strides tried in turn (every k-th accepted step sampled).
STRIDES = (8, 4, 2, 1)
#: Stated error of the multipliers above which the stride is halved.
MAX_ERROR = 0.1
#: Rest-state growth rates below this fraction of the largest |eigenvalue| are neutral.
NEUTRAL_FRACTION = 1e-6


class OrbitWatch:
    """Accepted steps (t, X, G) since ``trim``; multipliers of a block of them."""

    def __init__(self, scene, images: np.ndarray) -> None:
        self._scene = scene
        self.basis = floquet.free_motion_basis(images)
        self._t: list[float] = []
        self._x: list[np.ndarray] = []
        self._g: list[np.ndarray] = []

    def record(self, t: float, lattice: np.ndarray, gradient: np.ndarray) -> None:
        self._t.append(float(t))
        self._x.append(np.array(lattice, float))
        self._g.append(np.array(gradient, float))

    def trim(self, t_min: float) -> None:
        """Forget the steps before ``t_min``."""
        i = bisect_left(self._t, t_min)
        del self._t[:i], self._x[:i], self._g[:i]

    def forget(self) -> None:
        self.trim(float("inf"))

    def _coords(self, gradient: np.ndarray) -> np.ndarray:
        return floquet.coordinates(self.basis, gradient)

    def closure(self, x0: np.ndarray, x1: np.ndarray) -> tuple[float, float]:
        """``floquet.closure`` of a block from lattice x0 to x1 (flow direction at x0)."""
        return floquet.closure(self.basis, x0, x1, self._coords(self._gradient(x0)))

    def instant(self, lattice: np.ndarray):
        """The scene's ``Instant`` at lattice X."""
        return self._scene.instant(lattice)

    def _gradient(self, lattice: np.ndarray) -> np.ndarray:
        return self._scene.instant(lattice).velocity_gradient

    def _tangent(self, lattice: np.ndarray, g0: np.ndarray, central: bool = False
                 ) -> np.ndarray:
        return floquet.tangent_matrix(self._gradient, lattice, g0, self.basis, central=central)

    def block(self, t0: float, x0: np.ndarray, t1: float, x1: np.ndarray, cycles: int
              ) -> Multipliers:
        """Multipliers of the map from boundary (t0, x0) to boundary (t1, x1), m = ``cycles``."""
        lo, hi = bisect_right(self._t, t0), bisect_left(self._t, t1)
        g0, g1 = self._gradient(x0), self._gradient(x1)
        ends = (self._tangent(x0, g0), self._tangent(x1, g1))
        inner: dict[int, np.ndarray] = {}

        def sampled(stride: int) -> Multipliers:
            idx = list(range(lo, hi, stride))
            for i in idx:
                if i not in inner:
                    inner[i] = self._tangent(self._x[i], self._g[i])
            times = np.array([t0, *(self._t[i] for i in idx), t1])
            mats = np.array([ends[0], *(inner[i] for i in idx), ends[1]])
            flows = np.array([self._coords(g) for g in (g0, *(self._g[i] for i in idx), g1)])
            m, amplification, most, where = floquet.monodromy(times, mats, flows)
            return floquet.multipliers(m, flows[0], flows[-1], cycles, amplification, most,
                                       times[where] - t0)

        coarse = None
        for stride in STRIDES:
            result = sampled(stride)
            if coarse is not None:  # the change from half the samples bounds the error too
                change = float(np.max(np.abs(result.moduli - coarse.moduli), initial=0.0))
                result = dataclasses.replace(result, error=max(result.error, change))
            if coarse is not None and result.error <= MAX_ERROR and result.decisive:
                break
            coarse = result
        return result

    def rest(self, lattice: np.ndarray) -> tuple[float, np.ndarray | None]:
        """(largest growth rate, unit deformation along its mode or None if stable) of a rest
        state: the eigenvalues of the tangent operator (central differences)."""
        g0 = self._gradient(lattice)
        a = self._tangent(lattice, g0, central=True)
        growth, vector = floquet.rest_growth(a)
        scale = np.max(np.abs(np.linalg.eigvals(a)))
        if growth <= NEUTRAL_FRACTION * scale:
            return growth, None
        return growth, floquet.leading_deformation(self.basis, vector)
