"""Symmetry-breaking noise during a run: ``lattice.noise`` from the start, or the level
``run.symmetry_breaking`` once the orbit-stability monitor switches it on
(``colloidkit.engine.noise``)."""

from __future__ import annotations

from colloidkit.core.interfaces import Monitor, Restart
from colloidkit.engine.noise import StrainNoise
from colloidkit.engine.state import RunState


class NoiseMonitor(Monitor):
    """Kicks the lattice whenever the strain passes a multiple of ``lattice.noise_interval``
    (a stepper that can continues through the kick, ``Stepper.jump``); counts the kicks."""

    name = "noise"

    def __init__(self) -> None:
        self.source: StrainNoise | None = None

    def start(self, run: RunState) -> None:
        lc = run.config.lattice
        if lc.noise > 0.0:
            self.source = StrainNoise(lc.noise, lc.noise_interval, run.images, lc.seed)

    def switch_on(self, run: RunState, level: float) -> None:
        """Noise of ``level`` from the current strain on, in place of any before."""
        lc = run.config.lattice
        self.source = StrainNoise(level, lc.noise_interval, run.images, lc.seed,
                                  start=float(run.y[9]))

    def at_step(self, run: RunState) -> Restart | None:
        intervals = 0 if self.source is None else self.source.due(float(run.y[9]))
        if not intervals:
            return None
        y = run.y.copy()
        y[:9] = self.source.kick(run.lattice, intervals).ravel()
        run.watch.reset()  # slips now grow out of the kicks, not out of round-off
        return Restart(y, resume="jump", final=False)

    def summary(self, run: RunState) -> dict:
        return {"noise_kicks": 0 if self.source is None else self.source.kicks}
