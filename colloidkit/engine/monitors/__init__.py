"""The built-in monitors of a run, in the order they are asked (``builtin_monitors``).

Each is a ``colloidkit.core.interfaces.Monitor``. Order matters where two act on one step: the
steady test and the verdict come before the cycle limit (a run steady at its last cycle is
steady), a kick off an unstable orbit or a saddle ends the step, noise kicks are continued
through, and the basis is reduced last, at the state the step ends with.
"""

from __future__ import annotations

from colloidkit.core.interfaces import Monitor
from colloidkit.engine.monitors.clock import CycleClock
from colloidkit.engine.monitors.guard import GeometryGuard
from colloidkit.engine.monitors.limits import CycleLimit, WallClock
from colloidkit.engine.monitors.noise import NoiseMonitor
from colloidkit.engine.monitors.particle_orbit import ParticleOrbitCheck
from colloidkit.engine.monitors.reduction import BasisReduction
from colloidkit.engine.monitors.rest import RestCheck
from colloidkit.engine.monitors.stability import OrbitStability
from colloidkit.engine.monitors.symmetry import SymmetryMonitor


def builtin_monitors(particles: bool = False) -> list[Monitor]:
    """Fresh built-in monitors for one run, in the order they are asked; with ``particles``
    (several per cell) the steady test is ``ParticleOrbitCheck``, and the symmetry, noise and
    rest monitors of one-particle lattices are left out."""
    if particles:
        return [GeometryGuard(), CycleClock(), ParticleOrbitCheck(), CycleLimit(), WallClock(),
                BasisReduction()]
    noise = NoiseMonitor()
    return [SymmetryMonitor(), GeometryGuard(), CycleClock(), OrbitStability(noise),
            CycleLimit(), noise, RestCheck(), WallClock(), BasisReduction()]
