"""The public entry points of one run: ``run`` (with the error budget) and ``integrate``
(``colloidkit.engine.simulation.Simulation``), and the assembly they use."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from colloidkit.config import Config
from colloidkit.core.registry import Registry
from colloidkit.engine.assembly import averaging_cycle, build_components, build_scene
from colloidkit.engine.budget import add_error_budget
from colloidkit.engine.monitors.guard import VOLUME_DRIFT_FLAG, VOLUME_DRIFT_TOL
from colloidkit.engine.monitors.reduction import LLL_GROWTH
from colloidkit.engine.monitors.rest import MAX_SADDLE_KICKS, REST_FRACTION, SADDLE_KICK
from colloidkit.engine.monitors.stability import MAX_ORBIT_KICKS
from colloidkit.engine.monitors.verdict import AMPLIFIED_LIMIT, BEATS, MAX_SLIP
from colloidkit.engine.rate import JAC_STEP
from colloidkit.engine.series import SERIES_FIELDS
from colloidkit.engine.simulation import CONTACT_GAP, RunFailed, RunResult, Simulation

__all__ = [
    "AMPLIFIED_LIMIT", "BEATS", "CONTACT_GAP", "JAC_STEP", "LLL_GROWTH", "MAX_ORBIT_KICKS",
    "MAX_SADDLE_KICKS", "MAX_SLIP", "REST_FRACTION", "SADDLE_KICK", "SERIES_FIELDS",
    "VOLUME_DRIFT_FLAG", "VOLUME_DRIFT_TOL", "RunFailed", "RunResult", "averaging_cycle",
    "build_components", "build_scene", "integrate", "run",
]


def integrate(config: Config, lattice0: np.ndarray | None = None, reg: Registry | None = None,
              progress: Callable[[int, int], None] | None = None) -> RunResult:
    """Run one configuration to a steady state (or rest, or a limit) and summarise it.

    ``lattice0`` overrides the config's initial lattice (continuation from a previous run).
    ``progress(cycles_done, max_cycles)`` is called at each cycle boundary.
    """
    return Simulation(config, reg, lattice0).run(progress)


def run(config: Config, lattice0: np.ndarray | None = None, reg: Registry | None = None,
        progress: Callable[[int, int], None] | None = None) -> RunResult:
    """``integrate`` plus the error budget in the summary (``budget.add_error_budget``: the
    ``run.error_estimate`` and ``run.ensemble`` integrations, the truncation error)."""
    result = Simulation(config, reg, lattice0).run(progress)
    add_error_budget(config, result, lattice0, reg)
    return result
