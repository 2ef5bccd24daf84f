"""Steady windows on stable orbits: the steady test at each cycle, the Floquet verdict on it
(``colloidkit.engine.monitors.verdict``), and the kicks off orbits judged unstable."""

from __future__ import annotations

from colloidkit.analysis.steady_state import steady_state
from colloidkit.core.interfaces import Monitor, Restart, Stop
from colloidkit.engine.monitors.noise import NoiseMonitor
from colloidkit.engine.monitors.verdict import OrbitVerdict
from colloidkit.engine.state import RunState

#: Kicks off unstable orbits one run may take; each is a deformation (I + level dF) X, |dF| = 1,
#: level = run.symmetry_breaking, along the orbit's unstable (or most amplified) direction.
MAX_ORBIT_KICKS = 8


class OrbitStability(Monitor):
    """Stops the run (``steady``) at the first window of ``run.cycles`` blocks that agree within
    ``run.steady_tol`` and lie on a stable orbit; kicks off unstable orbits (``unstable_orbit``
    after MAX_ORBIT_KICKS), or switches ``noise`` on where the verdict asks for it, or where the
    run keeps leaving a symmetric path by round-off (``OrbitVerdict.departures_recur``). Records the
    accepted steps in ``run.orbit``."""

    name = "orbit_stability"

    def __init__(self, noise: NoiseMonitor) -> None:
        self.noise = noise
        self.kick_time: float | None = None  # when to kick off the orbit judged unstable
        self.segment_start = 0.0  # time of the last kick: departures before it are the past's

    def start(self, run: RunState) -> None:
        rc = run.config.run
        key = "shear_stress" if run.config.flow.mode == "rate" else "shear_rate"
        self.keys = rc.steady_keys or [key, "N1", "N2"]
        self.verdict = OrbitVerdict(rc.symmetry_breaking)
        run.orbit.record(run.t, run.lattice, run.inst.velocity_gradient)

    def observe(self, run: RunState) -> None:
        run.orbit.record(run.t, run.lattice, run.inst.velocity_gradient)

    def at_cycle(self, run: RunState) -> Stop | None:
        rc, b, verdict = run.config.run, run.boundaries, self.verdict
        run.orbit.trim(b[max(min(run.first, len(b) - 1), len(b) - 2 - rc.max_period_cycles)].t)

        def closes(m: int) -> bool:
            return run.orbit.closure(b[-1 - m].lattice, b[-1].lattice)[0] <= rc.steady_tol

        # round-off, not stated noise, breaks the symmetry: a path left by it again and again
        # has averages that depend on it (the windows between departures are not accepted)
        recurring = self.noise.source is None and verdict.departures_recur(
            sum(1 for d in run.watch.departure_times if d >= self.segment_start))
        steady = None if self.kick_time is not None or recurring else steady_state(
            b[run.first:], rc.cycles, rc.steady_tol, self.keys,
            max_multiplicity=rc.max_period_cycles, closes=closes)
        if steady is not None:
            steady = verdict.judge(run.orbit, b, run.first, steady, self.keys, rc.steady_tol,
                                   run.watch.holding())
        if steady is not None:
            run.steady = steady
            return Stop("steady")
        if verdict.noise_wanted:
            self.noise.switch_on(run, rc.symmetry_breaking)
            verdict.noise_started(run.t, float(run.y[9]))
            run.first = len(b) - 1
            run.watch.reset()
            run.orbit.forget()
        if verdict.unstable is not None and self.kick_time is None:
            if len(verdict.escapes) >= MAX_ORBIT_KICKS:
                return Stop("unstable_orbit")
            self.kick_time = run.t + verdict.kick_delay
        return None

    def at_step(self, run: RunState) -> Restart | None:
        if self.kick_time is None or run.t < self.kick_time:
            return None
        # leave the orbit where the perturbation grows (see OrbitVerdict)
        self.kick_time = None
        rc = run.config.run
        y = run.deformed(rc.symmetry_breaking * self.verdict.unstable)
        run.first = len(run.boundaries) - 1 + min(self.verdict.quiet_cycles, rc.max_cycles // 4)
        self.verdict.kicked(run.t, float(y[9]))
        self.segment_start = run.t
        run.watch.reset()  # the departure that follows is the kick's, not round-off's
        run.orbit.forget()
        return Restart(y)

    def summary(self, run: RunState) -> dict:
        return self.verdict.summary(run.stop_reason, run.flowing)

    def flags(self, run: RunState) -> list[str]:
        return self.verdict.flags()
