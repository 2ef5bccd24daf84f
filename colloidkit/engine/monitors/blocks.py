"""The steady test of runs with several particles per cell: block averages that agree, without
the orbit verdict of one-particle runs (``colloidkit.engine.monitors.stability``), whose
Floquet multipliers are over the lattice's free motions, not over particle displacements."""

from __future__ import annotations

from colloidkit.analysis.steady_state import steady_state
from colloidkit.core.interfaces import Monitor, Stop
from colloidkit.engine.state import RunState


class BlockSteady(Monitor):
    """Stops the run (``steady``) at the first window of ``run.cycles`` blocks that agree within
    ``run.steady_tol``; reports the orbit keys of summary.json as unchecked."""

    name = "block_steady"

    def at_cycle(self, run: RunState) -> Stop | None:
        rc = run.config.run
        steady = steady_state(run.boundaries[run.first:], rc.cycles, rc.steady_tol,
                              rc.steady_keys or ["shear_stress", "N1", "N2"],
                              max_multiplicity=rc.max_period_cycles)
        if steady is None:
            return None
        run.steady = steady
        return Stop("steady")

    def summary(self, run: RunState) -> dict:
        return {"floquet_multipliers": None, "floquet_error": None,
                "orbit_growth_per_cycle": None, "orbit_amplification": None,
                "orbit_stable": None, "orbit_phase_drift": None, "orbit_escapes": [],
                "symmetry_breaking": run.config.run.symmetry_breaking,
                "noise_from_strain": None}

    def flags(self, run: RunState) -> list[str]:
        if run.steady is None:
            return []
        return [f"steady block averages of {run.positions.shape[0]} particles per cell: the "
                "orbit's stability under particle displacements is not checked "
                "(orbit_stable: null)"]
