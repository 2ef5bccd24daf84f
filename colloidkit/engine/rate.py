"""The right-hand side the steppers integrate: the scene's state rate with its latest evaluation
remembered, and its Jacobian."""

from __future__ import annotations

import numpy as np

from colloidkit.model.scene import Instant, Scene

#: Relative step of the finite-difference Jacobian handed to implicit integrators.
JAC_STEP = 1.5e-8


class StateRate:
    """dy/dt for y = [X.ravel(), Q] (``colloidkit.model.scene``), called as ``rate(t, y)``.

    The latest remembered evaluation is reused: every stepper here ends an accepted step by
    evaluating its new state, which is the simulation's next call.
    """

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self._last: tuple[bytes | None, np.ndarray | None, Instant | None] = (None, None, None)

    def evaluate(self, y: np.ndarray, remember: bool = True) -> tuple[np.ndarray, Instant]:
        """(dy/dt, Instant) at state y."""
        key = np.asarray(y, dtype=float).tobytes()
        if key == self._last[0]:
            return self._last[1].copy(), self._last[2]
        inst = self.scene.state_instant(y)
        dy = inst.state_rate.copy()
        if remember:
            self._last = (key, dy.copy(), inst)
        return dy, inst

    def __call__(self, _t: float, y: np.ndarray) -> np.ndarray:
        return self.evaluate(y)[0]

    def jacobian(self, t: float, y: np.ndarray) -> np.ndarray:
        """d(dy/dt)/dy by forward differences in the entries the rate depends on (the scene's
        ``feedback``: the lattice, and any particle positions): the quadratures Q never feed
        back, so their columns are zero (9 evaluations instead of 20 for one particle)."""
        out = np.zeros((y.size, y.size))
        f0 = self(t, y)
        for k in self.scene.feedback():
            h = JAC_STEP * max(abs(y[k]), 1.0)
            yk = y.copy()
            yk[k] += h
            out[:, k] = (self.evaluate(yk, remember=False)[0] - f0) / h
        return out
