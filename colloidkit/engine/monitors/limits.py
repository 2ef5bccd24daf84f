"""Limits a run stops at without being steady: a number of cycles and a wall time."""

from __future__ import annotations

from colloidkit.core.interfaces import Monitor, Stop
from colloidkit.engine.state import RunState


class CycleLimit(Monitor):
    """Stops at ``run.max_cycles`` completed averaging cycles."""

    name = "cycle_limit"

    def at_cycle(self, run: RunState) -> Stop | None:
        if len(run.boundaries) - 1 >= run.config.run.max_cycles:
            return Stop("max_cycles")
        return None


class WallClock(Monitor):
    """Stops after ``run.max_wall_time_s`` seconds of run time (numba compilation excluded, as
    in ``wall_time_s``)."""

    name = "wall_clock"

    def at_step(self, run: RunState) -> Stop | None:
        limit = run.config.run.max_wall_time_s
        if limit is not None and run.clock.elapsed() > limit:
            return Stop("max_wall_time")
        return None
