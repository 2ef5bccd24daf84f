"""The run's stability monitor: accepted steps of the recent cycles, and the Floquet multipliers
of a block of cycles computed from them (``colloidkit.analysis.floquet``).

The tangent operator is sampled at the block's two boundary states and at its accepted steps,
subsampled or subdivided (``OrbitWatch.block``): the integrator's steps resolve the orbit's
fast parts (slips, passages over particles), but on a smooth symmetric path they can be far
longer than the time in which a perturbation grows, so steps are cut into parts as needed. The
sampling doubles until two levels agree within ``MAX_ERROR`` and the largest multiplier lies
outside the neutral band around 1 (``Multipliers.decisive``). The stated error is the larger of
the flow direction's defect and the change of the multipliers from the level before.
"""

from __future__ import annotations

import dataclasses
from bisect import bisect_left, bisect_right

import numpy as np

from colloidkit.analysis import floquet
from colloidkit.analysis.floquet import Multipliers
from colloidkit.integrators.interpolate import hermite_interpolate

#: Fewest samples per cycle of the first level tried, the finest level (each step cut into
#: 2^MAX_LEVEL parts) and the finest division of a step.
MIN_SAMPLES = 8
MAX_LEVEL = 3
MAX_PARTS = 2 ** MAX_LEVEL
#: Stated error of the multipliers above which the sampling is refined.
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
        self._last_closure: tuple[tuple[bytes, bytes] | None, tuple[float, float]] = (
            None, (0.0, 0.0))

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
        """``floquet.closure`` of a block from lattice x0 to x1 (flow direction at x0); the
        last answer is kept, as the steady test and the verdict ask about the same block."""
        key = (x0.tobytes(), x1.tobytes())
        if self._last_closure[0] != key:
            self._last_closure = (key, floquet.closure(self.basis, x0, x1,
                                                       self._coords(self._gradient(x0))))
        return self._last_closure[1]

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
        """Multipliers of the map from boundary (t0, x0) to boundary (t1, x1), m = ``cycles``.

        Samples are the block's accepted steps at a level L: every 2^-L-th step for L < 0, and
        each step cut into 2^L parts (states by cubic Hermite interpolation) for L > 0. The
        first level has at least MIN_SAMPLES per cycle; levels double until two in a row agree
        within MAX_ERROR and the verdict is decisive (or MAX_LEVEL). A constraint whose only
        free motion is the flow itself (``free``: the lattice deforms affinely) has no
        perturbation to grow: no multipliers, error 0."""
        if len(self.basis) <= 1:
            return Multipliers(np.zeros(0), np.zeros((0, 0)), 0.0, cycles)
        lo, hi = bisect_right(self._t, t0), bisect_left(self._t, t1)
        pts_t = [t0, *self._t[lo:hi], t1]
        pts_x = [np.asarray(x0, float), *self._x[lo:hi], np.asarray(x1, float)]
        pts_g = [self._gradient(x0), *self._g[lo:hi], self._gradient(x1)]
        intervals = len(pts_t) - 1
        cache: dict[tuple[int, int, int], tuple[np.ndarray, np.ndarray]] = {}

        def sample(i: int, j: int, parts: int) -> tuple[np.ndarray, np.ndarray]:
            """(A, flow coordinates) at the j-th of ``parts`` points of interval i."""
            key = (i, j * (MAX_PARTS // parts), MAX_PARTS)
            if key not in cache:
                if j == 0:
                    x, g = pts_x[i], pts_g[i]
                else:
                    x = _between(pts_t[i], pts_x[i], pts_g[i], pts_t[i + 1], pts_x[i + 1],
                                 pts_g[i + 1], j / parts)
                    g = self._gradient(x)
                cache[key] = (self._tangent(x, g), self._coords(g))
            return cache[key]

        def sampled(level: int) -> Multipliers:
            if level <= 0:
                stride = 2 ** -level
                nodes = [(i, 0, 1) for i in range(0, intervals, stride)]
            else:
                parts = 2 ** level
                nodes = [(i, j, parts) for i in range(intervals) for j in range(parts)]
            times = [pts_t[i] + j / n * (pts_t[i + 1] - pts_t[i]) for i, j, n in nodes]
            got = [sample(*node) for node in nodes] + [sample(intervals, 0, 1)]  # + block end
            times.append(t1)
            m, amplification, most, where = floquet.monodromy(
                np.array(times), np.array([a for a, _ in got]), np.array([f for _, f in got]))
            return floquet.multipliers(m, got[0][1], got[-1][1], cycles, amplification, most,
                                       times[where] - t0)

        try:
            with np.errstate(over="raise", invalid="raise"):
                return self._refined(sampled, intervals, cycles)
        except (np.linalg.LinAlgError, FloatingPointError, ValueError):
            # growth beyond what floating point holds: no multiplier can be stated (error
            # 1e300), and the transient growth sends the run on under noise
            return Multipliers(np.zeros(0), np.zeros((len(self.basis) - 1, 0)), 1e300,
                               cycles, 1e300, np.eye(len(self.basis))[0], 0.0)

    @staticmethod
    def _refined(sampled, intervals: int, cycles: int) -> Multipliers:
        """``sampled(level)`` from the first level with MIN_SAMPLES per cycle, doubling until two
        levels agree within MAX_ERROR and the verdict is decisive."""
        first = -3
        while first < MAX_LEVEL and intervals * 2.0 ** first < MIN_SAMPLES * cycles:
            first += 1
        coarse = None
        for level in range(first, MAX_LEVEL + 1):
            result = sampled(level)
            if coarse is not None:  # the change from half the samples bounds the error too
                change = float(np.max(np.abs(result.moduli - coarse.moduli), initial=0.0))
                result = dataclasses.replace(result, error=max(result.error, change))
                if result.error <= MAX_ERROR and result.decisive:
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



def _between(t0: float, x0: np.ndarray, g0: np.ndarray, t1: float, x1: np.ndarray,
             g1: np.ndarray, s: float) -> np.ndarray:
    """The lattice at fraction s of the step from (t0, x0) to (t1, x1): cubic Hermite
    interpolation with dX/dt = G X, x1 first brought into x0's basis."""
    x1 = floquet.in_basis_of(x0, x1)
    return hermite_interpolate(t0, x0, g0 @ x0, t1, x1, g1 @ x1, t0 + s * (t1 - t0))
