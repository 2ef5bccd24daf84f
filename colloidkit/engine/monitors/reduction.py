"""Lattice basis reduction: the same lattice, shorter basis vectors (any basis gives the same
lattice sums), so that the basis does not grow without bound under shear."""

from __future__ import annotations

import numpy as np

from colloidkit.core.interfaces import Monitor, Restart
from colloidkit.engine.state import RunState
from colloidkit.geometry import lattice as lat
from colloidkit.geometry.supercell import wrap_into_cell
from colloidkit.model.scene import NQ

#: The basis is LLL-reduced again once its summed squared lengths grow by this factor.
LLL_GROWTH = 1.02


class BasisReduction(Monitor):
    """LLL-reduces the basis once its summed squared lengths have grown by LLL_GROWTH since the
    last reduction; when that changes the basis, integration restarts with the last step size
    (X -> X U, dX/dt -> dX/dt U for the unimodular U; particles are wrapped into the new
    cell)."""

    name = "basis_reduction"

    def start(self, run: RunState) -> None:
        self.reduce_above = LLL_GROWTH * float(run.y[:9] @ run.y[:9])

    def at_step(self, run: RunState) -> Restart | None:
        if float(run.y[:9] @ run.y[:9]) <= self.reduce_above:
            return None
        reduced, u = lat.lll_reduce(run.lattice)
        self.reduce_above = LLL_GROWTH * float(reduced.ravel() @ reduced.ravel())
        if np.array_equal(u, np.eye(3, dtype=u.dtype)):
            return None
        y = run.y.copy()
        y[:9] = reduced.ravel()
        if run.positions is not None:
            # particles move into the new cell by lattice vectors; their imposed-flow velocity
            # changes by that of the image cell (Lees-Edwards), so the rate is evaluated anew
            y[9 + NQ:] = wrap_into_cell(reduced, run.positions).ravel()
            return Restart(y, resume="restart")
        f = run.f.copy()
        f[:9] = (f[:9].reshape(3, 3) @ u).ravel()
        return Restart(y, rate=f, resume="restart")
