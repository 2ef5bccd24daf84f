"""Departures from a symmetric path that grew out of round-off (``colloidkit.engine.symmetry``).
"""

from __future__ import annotations

from colloidkit.core.interfaces import Monitor
from colloidkit.engine.state import RunState


class SymmetryMonitor(Monitor):
    """Feeds the allowed-motion entries of G, in units of the largest |shear rate| so far, to the
    run's ``SymmetryWatch``; counts and flags the departures within the averaged cycles."""

    name = "symmetry"

    def start(self, run: RunState) -> None:
        self.rate_scale = abs(run.inst.shear_rate)

    def observe(self, run: RunState) -> None:
        self.rate_scale = max(self.rate_scale, abs(run.inst.shear_rate))
        if self.rate_scale > 0.0:
            run.watch.update(run.t, run.inst.velocity_gradient, self.rate_scale)

    def _seeded(self, run: RunState) -> int:
        if run.window_start is None:
            return 0
        return sum(1 for d in run.watch.departure_times if d >= run.window_start)

    def summary(self, run: RunState) -> dict:
        return {"roundoff_seeded_departures": self._seeded(run)}

    def flags(self, run: RunState) -> list[str]:
        seeded = self._seeded(run)
        if not seeded:
            return []
        return [
            f"{seeded} departures from a symmetric path in the averaged cycles grew out of "
            "round-off: their timing depends on numerical noise, and the averages may, beyond "
            "the cycle spread; run.error_estimate: true (or another integrator) measures how "
            "much, and lattice.noise seeds them at a stated level instead (docs/accuracy.md, "
            "'Slips seeded by round-off')"]
