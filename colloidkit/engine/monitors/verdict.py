"""Whether a steady window lies on a stable orbit, and what to do when it does not."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from colloidkit.analysis.floquet import Multipliers, leading_deformation
from colloidkit.analysis.orbit import OrbitWatch
from colloidkit.analysis.steady_state import (
    Boundary,
    SteadyState,
    beat_window,
    phase_corrected,
    tail_within,
    transient_tail,
)

#: The orbit's own period is rarely a whole number of averaging cycles exactly (the layers'
#: breathing changes how much imposed strain one lattice period takes). A window whose phase on
#: the orbit slips by less than MAX_SLIP cycles is corrected to whole orbit periods; beyond it
#: the cycle averages beat, and BEATS whole beats are averaged with smooth weights instead.
MAX_SLIP = 0.1
BEATS = 4
#: Strain a perturbation may grow to within a block before the linear picture of the orbit,
#: and with it the orbit's claim to be an attractor, is in doubt.
AMPLIFIED_LIMIT = 1e-2
#: Departures from a symmetric path, each grown out of round-off, after which the run is taken
#: to keep coming back to the path and leaving it when round-off decides: one departure is a
#: transient on the way to an attractor, a second is a return to the path.
RECURRING_DEPARTURES = 2


class OrbitVerdict:
    """Whether a steady window lies on a stable orbit (``judge``), the kicks off unstable ones,
    and the stability keys of summary.json.

    An orbit is accepted if its Floquet multipliers lie at or below the neutral band around 1
    and, on a symmetric path (an allowed entry of G held at round-off, ``SymmetryWatch``), its
    transient growth between any two phases of a block keeps a perturbation of the stated level
    (``run.symmetry_breaking``) below AMPLIFIED_LIMIT. An orbit with a multiplier above the band
    is left by a kick of that level along its unstable Floquet vector. A symmetric path that is
    linearly stable but amplifies the level beyond the limit (fcc2's centre line below its
    stress maximum: ~1e9 within 2% of a cycle) has a basin no real crystal stays in; the run
    then continues under persistent noise of that level (``colloidkit.engine.noise``) and
    averages what the noise makes of it. Off symmetric paths the same growth is that of slow
    passages near saddles, which fix when a slip happens but not whether: it is reported, not
    acted on. A run that keeps returning to a symmetric path and leaving it by round-off
    (RECURRING_DEPARTURES, ``departures_recur``) may never close a block for a verdict; it is
    switched to the same persistent noise. The multipliers of a segment's orbit (the run since
    its last kick, at period m) are computed once and reused while the window's transient is
    waited out.
    """

    def __init__(self, level: float) -> None:
        self.level = level
        self._cache: dict[tuple[int, int], Multipliers] = {}
        self.unstable: np.ndarray | None = None  # deformation to leave along, set by judge
        self.quiet_cycles = 0  # cycles the departure needs before the next look
        self.kick_delay = 0.0  # time after the block's end at which to kick
        self.escapes: list[dict] = []
        self.accepted: Multipliers | None = None
        self.noise_from: float | None = None  # strain at which persistent noise was switched on
        self.noise_wanted = False  # set by judge: switch persistent noise on now
        self.phase_drift: float | None = None  # orbit periods per cycle minus 1 (see judge)
        self._beating = -1  # the segment (kicks so far) in which single cycles were seen to beat

    def judge(self, orbit: OrbitWatch, boundaries: list[Boundary], first: int,
              steady: SteadyState, keys: list[str], tol: float, symmetric: bool
              ) -> SteadyState | None:
        """``steady`` with the transient tail added to its uncertainty if its orbit is stable and
        the tail within tol; None otherwise (``unstable`` then says whether to kick)."""
        self.unstable = None
        m = steady.multiplicity
        if m > 1 and self._beating == len(self.escapes):
            # single cycles were found to close at a drifting phase: m cycles come back at
            # another phase of the orbit and are no period (at high rates, where X hardly
            # changes along the orbit, such blocks look closed); the beat is averaged at m = 1
            return None
        a, b = boundaries[-1 - m], boundaries[-1]
        key = (len(self.escapes), m)
        if key not in self._cache:
            self._cache[key] = orbit.block(a.t, a.lattice, b.t, b.lattice, m)
        mult = self._cache[key]
        if not mult.stable:
            self._leave(orbit, mult, mult.vectors[:, 0], "floquet_multiplier", m * math.ceil(
                math.log(AMPLIFIED_LIMIT / self.level) / math.log(mult.largest)), 0.0)
            return None
        if (symmetric and mult.amplification * self.level > AMPLIFIED_LIMIT
                and self.noise_from is None):
            # the deterministic orbit survives only perturbations below ~1/amplification: what a
            # crystal with any persistent disorder does is the run under noise of the level
            self.noise_wanted = True
            self._pending = (mult, "transient_growth")
            return None
        tail = transient_tail(steady, mult.contraction(steady.blocks))
        if not tail_within(steady, tail, keys, tol):
            return None
        shift = orbit.closure(a.lattice, b.lattice)[1]  # time per block
        self.phase_drift = shift / (b.t - a.t)  # orbit periods per block, minus one
        unc = {k: steady.uncertainty[k] + tail[k] for k in steady.uncertainty}
        steady = dataclasses.replace(steady, uncertainty=unc)
        slip = steady.blocks * abs(self.phase_drift)  # phase lost over the window, in blocks
        if slip > MAX_SLIP / m:
            # the cycle averages beat against the orbit's own period: average whole beats
            if m == 1:
                self._beating = len(self.escapes)
            need = m * math.ceil(BEATS / abs(self.phase_drift))
            if len(boundaries) - 1 - first < need:
                return None
            steady = beat_window(steady, boundaries[-1 - need:])
        elif shift != 0.0:
            end = orbit.instant(steady.end.lattice)
            steady = phase_corrected(steady, steady.blocks * shift, end.quadrature_rates(),
                                     end.energy_rate)
        self.accepted = mult
        return steady

    def departures_recur(self, count: int) -> bool:
        """Ask for persistent noise (``noise_wanted``) after ``count`` departures from a
        symmetric path grown out of round-off, unless noise is on already; True if asked."""
        if count < RECURRING_DEPARTURES or self.noise_from is not None:
            return False
        self.noise_wanted = True
        self._pending = (None, "roundoff_departures")
        return True

    def _leave(self, orbit: OrbitWatch, mult: Multipliers, vector: np.ndarray, why: str,
               quiet: int, delay: float) -> None:
        """Kick along ``vector`` ``delay`` after the block's end (the same phase of the orbit
        as ``delay`` after its start), and look again ``quiet`` cycles later."""
        self.unstable = leading_deformation(orbit.basis, vector)
        self.quiet_cycles, self.kick_delay = quiet, delay
        self._pending = (mult, why)

    def noise_started(self, t: float, strain: float) -> None:
        (mult, why), self.noise_wanted, self.noise_from = self._pending, False, strain
        self.escapes.append({"t": t, "strain": strain, "reason": why, "action": "noise",
                             "multiplier": None if mult is None else mult.largest,
                             "amplification": None if mult is None else mult.amplification,
                             "cycles": None if mult is None else mult.cycles})

    def kicked(self, t: float, strain: float) -> None:
        (mult, why), self.unstable = self._pending, None
        self.escapes.append({"t": t, "strain": strain, "reason": why, "action": "kick",
                             "multiplier": mult.largest, "amplification": mult.amplification,
                             "cycles": mult.cycles})

    def flags(self) -> list[str]:
        """Warnings about the orbit the averages are on."""
        out = []
        if self.noise_from is not None:
            noise = next(e for e in self.escapes if e["action"] == "noise")
            why = (f"the symmetric orbit amplifies perturbations by {noise['amplification']:.2g}"
                   " within a cycle" if noise["amplification"] is not None else
                   f"the run left a symmetric path by round-off {RECURRING_DEPARTURES} times")
            out.append(
                f"{why}; averaged from strain {self.noise_from:.4g} on under persistent "
                f"noise of level {self.level:g} (run.symmetry_breaking), on which the averages "
                "depend: sweep run.symmetry_breaking for their band (docs/accuracy.md, 'Steady "
                "means stable')")
        return out

    def summary(self, stop_reason: str, flowing: bool) -> dict:
        m = self.accepted
        if not flowing:
            stable = stop_reason == "at_rest"
        elif stop_reason == "unstable_orbit":
            stable = False
        else:  # an orbit whose multipliers could not be computed is not called stable
            stable = None if m is None or m.error > 1.0 else True
        return {
            "floquet_multipliers": None if m is None else [float(x) for x in m.moduli],
            "floquet_error": None if m is None else m.error,
            "orbit_growth_per_cycle": None if m is None else m.growth_per_cycle(),
            "orbit_amplification": None if m is None else m.amplification,
            "orbit_stable": stable,
            "orbit_phase_drift": None if m is None else self.phase_drift,
            "orbit_escapes": self.escapes,
            "symmetry_breaking": self.level,
            "noise_from_strain": self.noise_from,
        }
