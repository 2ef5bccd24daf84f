"""What monitors see of a running simulation (``colloidkit.core.interfaces.Monitor``)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from colloidkit.analysis.orbit import OrbitWatch
from colloidkit.analysis.steady_state import Boundary, SteadyState
from colloidkit.config import Config
from colloidkit.engine.compilation import RunClock
from colloidkit.engine.symmetry import SymmetryWatch
from colloidkit.model.particle_scene import positions_of
from colloidkit.model.scene import NQ, Instant, Scene


@dataclass
class RunState:
    """The run after its latest accepted step (and the step before it, ``*_prev``).

    Time t in units eta_s a^2 / 3 eps psi^2; the ODE state y = [X.ravel() (row-major, columns of
    X the basis vectors), Q (the quadratures; strain y[9]), with several particles per cell
    their positions (``colloidkit.model.particle_scene``)], f = dy/dt at y, ``inst`` the scene's
    Instant at y. ``images`` (5x3x3) are the constraint's relaxations of the E^xF basis tensors.
    """

    config: Config
    scene: Scene
    images: np.ndarray
    period: float  # strain of one averaging cycle
    clock: RunClock
    orbit: OrbitWatch
    watch: SymmetryWatch
    t: float
    y: np.ndarray
    f: np.ndarray
    inst: Instant
    progress: Callable[[int, int], None] | None = None
    t_prev: float = 0.0
    y_prev: np.ndarray | None = None
    f_prev: np.ndarray | None = None
    steps: int = 0
    #: one per completed averaging cycle, from the initial state on
    boundaries: list[Boundary] = field(default_factory=list)
    #: boundaries before this index precede the last deliberate change of the dynamics (a kick
    #: off an unstable orbit, noise switched on): averages start at it
    first: int = 0
    new_cycle: bool = False  # whether the latest step completed a cycle
    steady: SteadyState | None = None
    stop_reason: str = "steady"
    flowing: bool = True
    #: start time of the averaged cycles, known once the run has been summarised
    window_start: float | None = None

    @property
    def lattice(self) -> np.ndarray:
        """The lattice X (3x3, columns the basis vectors; a view of y)."""
        return self.y[:9].reshape(3, 3)

    @property
    def positions(self) -> np.ndarray | None:
        """Particle positions (N, 3) of a run with several particles per cell, else None."""
        return positions_of(self.y) if self.y.size > 9 + NQ else None

    def deformed(self, df: np.ndarray) -> np.ndarray:
        """The ODE state with its lattice deformed, X -> (I + df) X (the integrals unchanged)."""
        out = self.y.copy()
        out[:9] = ((np.eye(3) + df) @ self.y[:9].reshape(3, 3)).ravel()
        return out
