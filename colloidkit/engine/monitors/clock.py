"""The cycle clock: a boundary each time the imposed strain passes a multiple of the averaging
cycle, at the crossing found by Hermite interpolation within the step."""

from __future__ import annotations

import numpy as np

from colloidkit.analysis.steady_state import Boundary
from colloidkit.core.interfaces import Monitor
from colloidkit.engine.state import RunState
from colloidkit.integrators.interpolate import hermite_interpolate


def strain_crossing(t0: float, y0: np.ndarray, f0: np.ndarray, t1: float, y1: np.ndarray,
                    f1: np.ndarray, target: float) -> float:
    """Time within [t0, t1] at which the interpolated strain y[9] reaches ``target``."""
    def gap(t: float) -> float:
        return hermite_interpolate(t0, y0[9:10], f0[9:10], t1, y1[9:10], f1[9:10], t)[0] - target

    from scipy.optimize import brentq

    if gap(t0) >= 0.0:
        return t0
    if gap(t1) <= 0.0:
        return t1
    return brentq(gap, t0, t1, xtol=1e-14 * max(1.0, abs(t1)), rtol=1e-14)


class CycleClock(Monitor):
    """Appends a ``Boundary`` (time, quadratures, energy, lattice) to ``run.boundaries`` at every
    multiple of ``run.period`` in strain, sets ``run.new_cycle`` and reports progress."""

    name = "cycle_clock"

    def start(self, run: RunState) -> None:
        run.boundaries.append(Boundary(0.0, run.y[9:].copy(), run.inst.energy,
                                       run.lattice.copy()))
        self.next_strain = run.period

    def observe(self, run: RunState) -> None:
        run.new_cycle = False
        while run.y[9] >= self.next_strain:
            tb = strain_crossing(run.t_prev, run.y_prev, run.f_prev, run.t, run.y, run.f,
                                 self.next_strain)
            yb = hermite_interpolate(run.t_prev, run.y_prev, run.f_prev, run.t, run.y, run.f, tb)
            run.boundaries.append(Boundary(tb, yb[9:].copy(), run.scene.state_energy(yb),
                                           yb[:9].reshape(3, 3).copy()))
            self.next_strain += run.period
            run.new_cycle = True
        if run.new_cycle and run.progress is not None:
            run.progress(len(run.boundaries) - 1, run.config.run.max_cycles)
