"""Rest under a controlled stress: a lattice whose shear rate has fallen to nothing is at rest
if the tangent operator there has no growing mode, else on a saddle that it is kicked off."""

from __future__ import annotations

import math

from colloidkit.core.interfaces import Monitor, Restart, Stop
from colloidkit.engine.state import RunState
from colloidkit.model.scene import shear_viscosity

#: A controlled-stress lattice is at rest when its shear rate falls below this fraction of
#: tau / eta_high_frequency.
REST_FRACTION = 1e-7
#: Relative size of the kick that moves a lattice off a saddle it came to rest on, and how
#: many such kicks one run may take.
SADDLE_KICK = 1e-4
MAX_SADDLE_KICKS = 20


class RestCheck(Monitor):
    """Stops a controlled-stress run at rest (``flowing: false``); kicks it by SADDLE_KICK along
    the unstable mode of a saddle (``saddle_escapes``: time and growth rate, 1/time)."""

    name = "rest"

    def start(self, run: RunState) -> None:
        self.rest_rate = None
        if run.config.flow.mode == "stress":
            resistance = run.scene.resistance(run.lattice)
            self.rest_rate = REST_FRACTION * run.scene.control / shear_viscosity(resistance)
        self.saddles_left = MAX_SADDLE_KICKS
        self.quiet_until = 0.0
        self.kicks: list[tuple[float, float]] = []
        self.growth_rate: float | None = None

    def at_step(self, run: RunState) -> Stop | Restart | None:
        if not (self.rest_rate is not None and abs(run.inst.shear_rate) < self.rest_rate
                and run.t >= self.quiet_until):
            return None
        growth, way_out = run.orbit.rest(run.lattice)
        self.growth_rate = growth
        if way_out is None or self.saddles_left == 0:
            return Stop("at_rest" if way_out is None else "at_rest_on_saddle", flowing=False)
        # a saddle, not a rest state: leave it along its unstable mode and go on
        self.saddles_left -= 1
        self.kicks.append((run.t, growth))
        # the kick needs ~ln(1/SADDLE_KICK) e-foldings to grow: do not look before that
        self.quiet_until = run.t + 2.0 * math.log(1.0 / SADDLE_KICK) / growth
        y = run.deformed(SADDLE_KICK * way_out)
        run.watch.reset()  # the departure that follows is the kick's, not round-off's
        return Restart(y)

    def summary(self, run: RunState) -> dict:
        return {"rest_growth_rate": None if run.flowing else self.growth_rate,
                "saddle_escapes": [{"t": a, "growth_rate": b} for a, b in self.kicks]}
