"""Orchestration of one run: assemble the scene, integrate to a steady periodic state, average.

The lattice basis is LLL-reduced (the same lattice, shorter vectors) whenever it has grown by
``LLL_GROWTH`` since the last reduction; the integrator is restarted with the last step size
when the reduction changes the basis.
A controlled-stress run below the yield stress ends as soon as the lattice has come to rest
(``flowing: false``).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from colloidkit import __version__
from colloidkit.analysis.floquet import Multipliers, leading_deformation
from colloidkit.analysis.orbit import OrbitWatch
from colloidkit.analysis.steady_state import (
    Boundary,
    SteadyState,
    beat_window,
    phase_corrected,
    regime,
    steady_state,
    tail_within,
    transient_tail,
)
from colloidkit.config import Config, ConfigError
from colloidkit.core.registry import Registry, registry
from colloidkit.engine.noise import StrainNoise
from colloidkit.engine.symmetry import SymmetryWatch, watched_entries
from colloidkit.geometry import lattice as lat
from colloidkit.geometry.lattice_kernels import cell_volume, shortest_vector_length
from colloidkit.integrators.base import all_finite
from colloidkit.integrators.errors import IntegrationError
from colloidkit.integrators.interpolate import hermite_interpolate
from colloidkit.model.scene import NQ, Scene, relaxation_images, shear_viscosity
from colloidkit.model.summary import SUMMARY_KEYS

#: Stored per accepted step in the time series.
SERIES_FIELDS = ("t", "strain", "X", "S", "shear_rate", "viscosity", "viscosity_hydrodynamic",
                 "viscosity_electrostatic", "N1", "N2", "V", "W", "Phi", "dVdt",
                 "energy_balance_residual", "T12", "tau_el")
#: A controlled-stress lattice is at rest when its shear rate falls below this fraction of
#: tau / eta_high_frequency.
REST_FRACTION = 1e-7
#: Relative size of the kick that moves a lattice off a saddle it came to rest on, and how
#: many such kicks one run may take.
SADDLE_KICK = 1e-4
MAX_SADDLE_KICKS = 20
#: Kicks off unstable orbits one run may take; each is a deformation (I + level dF) X, |dF| = 1,
#: level = run.symmetry_breaking, along the orbit's unstable (or most amplified) direction.
MAX_ORBIT_KICKS = 8
#: The orbit's own period is rarely a whole number of averaging cycles exactly (the layers'
#: breathing changes how much imposed strain one lattice period takes). A window whose phase on
#: the orbit slips by less than MAX_SLIP cycles is corrected to whole orbit periods; beyond it
#: the cycle averages beat, and BEATS whole beats are averaged with smooth weights instead.
MAX_SLIP = 0.1
BEATS = 4
#: Strain a perturbation may grow to within a block before the linear picture of the orbit,
#: and with it the orbit's claim to be an attractor, is in doubt.
AMPLIFIED_LIMIT = 1e-2
#: Relative step of the finite-difference Jacobian handed to implicit integrators.
JAC_STEP = 1.5e-8
#: The basis is LLL-reduced again once its summed squared lengths grow by this factor.
LLL_GROWTH = 1.02
#: A failure with spheres closer than this gap (units of a) is reported as driven to contact.
CONTACT_GAP = 0.05
#: Relative change of the cell volume that stops a run, and the one that flags it. Every flow
#: here conserves the volume (G is traceless), so a change is integration error: ~1e-5 to 1e-4
#: over hundreds of cycles at the default tolerances, 3e-3 at rtol 1e-4, and orders of
#: magnitude more only when the integration has gone wrong.
VOLUME_DRIFT_TOL = 1e-2
VOLUME_DRIFT_FLAG = 1e-3


class RunFailed(RuntimeError):
    """A run that could not finish; ``series`` holds what was computed before the failure."""

    def __init__(self, message: str, series: dict[str, np.ndarray]) -> None:
        super().__init__(message)
        self.series = series


@dataclass
class RunResult:
    """Summary (summary.json contents), time series and final lattice of one run."""

    summary: dict
    series: dict[str, np.ndarray]
    final_lattice: np.ndarray
    steady: SteadyState | None = None
    boundaries: list[Boundary] = field(default_factory=list)


def build_components(config: Config, reg: Registry | None = None):
    """Instantiate (potential, hydrodynamics, constraint, integrator) from a config."""
    reg = reg or registry()
    made = []
    for section in ("potential", "hydrodynamics", "constraint", "integrator"):
        spec = getattr(config, section)
        made.append(reg.get(section, spec.kind)(spec.params))
    return tuple(made)


def build_scene(config: Config, reg: Registry | None = None):
    """The Scene (right-hand side) and the integrator for a config."""
    reg = reg or registry()
    potential, hydro, constraint, integrator = build_components(config, reg)
    control = config.flow.shear_rate if config.flow.mode == "rate" else config.flow.shear_stress
    scene = Scene(potential, hydro, constraint, config.flow.mode, float(control))
    if scene.relaxation_basis is not None:
        scene.compiled = reg.compiled_rate(potential, hydro, scene.relaxation_basis,
                                           scene.mode == "stress", scene.control)
    return scene, integrator


class _Series:
    def __init__(self) -> None:
        self.rows: dict[str, list] = {k: [] for k in SERIES_FIELDS}

    def add(self, t: float, y: np.ndarray, inst) -> None:
        r = self.rows
        r["t"].append(t)
        r["strain"].append(y[9])
        r["X"].append(y[:9].reshape(3, 3).copy())
        s = inst.stress
        rate = inst.shear_rate
        r["S"].append(s)
        r["shear_rate"].append(rate)
        r["viscosity"].append(s[0, 1] / rate if rate != 0.0 else np.nan)
        r["viscosity_hydrodynamic"].append(
            inst.hydrodynamic_stress[0, 1] / rate if rate != 0.0 else np.nan)
        r["viscosity_electrostatic"].append(
            -inst.electrostatic_stress[0, 1] / rate if rate != 0.0 else np.nan)
        r["N1"].append(s[0, 0] - s[1, 1])
        r["N2"].append(s[1, 1] - s[2, 2])
        r["V"].append(inst.energy)
        r["W"].append(inst.work_rate)
        r["Phi"].append(inst.dissipation_rate)
        r["dVdt"].append(inst.energy_rate)
        r["energy_balance_residual"].append(
            inst.work_rate - inst.dissipation_rate - inst.energy_rate)
        r["T12"].append(inst.hydrodynamic_stress[0, 1])
        r["tau_el"].append(-inst.electrostatic_stress[0, 1])

    def arrays(self) -> dict[str, np.ndarray]:
        return {k: np.asarray(v, dtype=float) for k, v in self.rows.items()}


def _strain_crossing(t0, y0, f0, t1, y1, f1, target: float) -> float:
    def gap(t: float) -> float:
        return hermite_interpolate(t0, y0[9:10], f0[9:10], t1, y1[9:10], f1[9:10], t)[0] - target

    from scipy.optimize import brentq

    if gap(t0) >= 0.0:
        return t0
    if gap(t1) <= 0.0:
        return t1
    return brentq(gap, t0, t1, xtol=1e-14 * max(1.0, abs(t1)), rtol=1e-14)


def integrate(config: Config, lattice0: np.ndarray | None = None, reg: Registry | None = None,
              progress: Callable[[int, int], None] | None = None) -> RunResult:
    """Run one configuration to a steady state (or rest, or a limit) and summarise it.

    ``lattice0`` overrides the config's initial lattice (continuation from a previous run).
    ``progress(cycles_done, max_cycles)`` is called at each cycle boundary.
    """
    wall0 = time.perf_counter()
    scene, integrator = build_scene(config, reg)
    x0 = config.lattice.initial_basis() if lattice0 is None else np.array(lattice0, float)
    x0 = lat.lll_reduce(x0)[0]
    period, period_exact = averaging_cycle(config, x0) or (None, False)
    if period is None:
        raise ConfigError("run.period: this lattice has no layers normal to e2; set run.period")
    rc = config.run
    y = np.concatenate([x0.ravel(), np.zeros(NQ)])
    t = 0.0

    last: list = [None, None, None]  # (state bytes, dy, inst) of the latest evaluation

    def evaluate(yy: np.ndarray, remember: bool = True):
        """(dy/dt, Instant) at state yy. The latest remembered evaluation is reused: every
        stepper here ends an accepted step by evaluating its new state (the runner's next call).
        """
        key = np.asarray(yy, dtype=float).tobytes()
        if key == last[0]:
            return last[1].copy(), last[2]
        inst = scene.instant(yy[:9].reshape(3, 3))
        dy = inst.state_rate.copy()
        if remember:
            last[:] = key, dy.copy(), inst
        return dy, inst

    series = _Series()
    # without output.timeseries only the first and the last (or failing) state are kept
    every = config.output.every if config.output.timeseries else 0
    try:
        f, inst = evaluate(y)
    except (np.linalg.LinAlgError, FloatingPointError) as exc:
        raise RunFailed(f"cannot evaluate the initial lattice: {exc}", series.arrays()) from exc
    if not all_finite(f):
        raise RunFailed("non-finite rates at the initial lattice", series.arrays())
    series.add(t, y, inst)
    boundaries = [Boundary(0.0, y[9:].copy(), inst.energy, x0.copy())]
    images = (scene.relaxation_basis if scene.relaxation_basis is not None
              else relaxation_images(scene.constraint))
    watch = SymmetryWatch(watched_entries(images))
    orbit = OrbitWatch(scene, images)
    orbit.record(t, x0, inst.velocity_gradient)
    verdict = _OrbitVerdict(rc.symmetry_breaking)
    rate_scale = abs(inst.shear_rate)
    lc = config.lattice
    noise = (StrainNoise(lc.noise, lc.noise_interval, images, lc.seed) if lc.noise > 0.0
             else None)
    key = "shear_stress" if config.flow.mode == "rate" else "shear_rate"
    steady_keys = rc.steady_keys or [key, "N1", "N2"]
    rest_rate = None
    if config.flow.mode == "stress":
        rest_rate = REST_FRACTION * scene.control / shear_viscosity(scene.resistance(x0))

    def rhs(_t: float, yy: np.ndarray) -> np.ndarray:
        return evaluate(yy)[0]

    rhs.compiled = scene.compiled  # steppers sweep their stages in it when given

    def jac(_t: float, yy: np.ndarray) -> np.ndarray:
        """d(dy/dt)/dy by forward differences in the 9 lattice entries only: the quadratures
        Q never feed back, so their columns are zero (9 evaluations instead of 20)."""
        out = np.zeros((yy.size, yy.size))
        f0 = rhs(_t, yy)
        for k in range(9):
            h = JAC_STEP * max(abs(yy[k]), 1.0)
            yk = yy.copy()
            yk[k] += h
            out[:, k] = (evaluate(yk, remember=False)[0] - f0) / h
        return out

    stepper = integrator.stepper(rhs, t, y, math.inf, jac=jac)
    volume0, volume_drift = cell_volume(x0), 0.0
    reduce_above = LLL_GROWTH * float(y[:9] @ y[:9])
    saddles_left = MAX_SADDLE_KICKS
    first = 0  # boundaries before this index precede the last kick off an unstable orbit
    kick_time = None  # when to kick off the orbit judged unstable
    quiet_until = 0.0
    saddle_kicks: list[tuple[float, float]] = []
    steady = None
    flowing = True
    stop_reason = "steady"
    nsteps = 0
    next_strain = period
    try:
        while True:
            t_prev, y_prev, f_prev = t, y, f
            stepper.step()
            nsteps += 1
            t, y = stepper.t, np.array(stepper.y, dtype=float)
            f, inst = evaluate(y)
            if not all_finite(f):
                raise IntegrationError(
                    f"non-finite rates at t = {t:.6g} (potential '{config.potential.kind}', "
                    f"hydrodynamics '{config.hydrodynamics.kind}', constraint "
                    f"'{config.constraint.kind}')")
            volume_drift = max(volume_drift, _check_geometry(y[:9].reshape(3, 3), volume0,
                                                             config.hydrodynamics.kind))
            rate_scale = max(rate_scale, abs(inst.shear_rate))
            orbit.record(t, y[:9].reshape(3, 3), inst.velocity_gradient)
            if rate_scale > 0.0:
                watch.update(t, inst.velocity_gradient, rate_scale)
            if every and nsteps % every == 0:
                series.add(t, y, inst)
            new_cycle = False
            while y[9] >= next_strain:
                tb = _strain_crossing(t_prev, y_prev, f_prev, t, y, f, next_strain)
                yb = hermite_interpolate(t_prev, y_prev, f_prev, t, y, f, tb)
                xb = yb[:9].reshape(3, 3).copy()
                boundaries.append(Boundary(tb, yb[9:].copy(), scene.potential.energy(xb), xb))
                next_strain += period
                new_cycle = True
            if new_cycle:
                if progress is not None:
                    progress(len(boundaries) - 1, rc.max_cycles)
                keep_from = max(min(first, len(boundaries) - 1),
                                len(boundaries) - 2 - rc.max_period_cycles)
                orbit.trim(boundaries[keep_from].t)

                def closes(m: int) -> bool:
                    a, b = boundaries[-1 - m], boundaries[-1]
                    return orbit.closure(a.lattice, b.lattice)[0] <= rc.steady_tol

                steady = None if kick_time is not None else steady_state(
                    boundaries[first:], rc.cycles, rc.steady_tol, steady_keys,
                    max_multiplicity=rc.max_period_cycles, closes=closes)
                if steady is not None:
                    steady = verdict.judge(orbit, boundaries, first, steady, steady_keys,
                                           rc.steady_tol, watch.holding())
                if steady is not None:
                    break
                if verdict.noise_wanted:
                    noise = StrainNoise(rc.symmetry_breaking, lc.noise_interval, images, lc.seed,
                                        start=float(y[9]))
                    verdict.noise_started(t, float(y[9]))
                    first = len(boundaries) - 1
                    watch.reset()
                    orbit.forget()
                if verdict.unstable is not None and kick_time is None:
                    if len(verdict.escapes) >= MAX_ORBIT_KICKS:
                        stop_reason = "unstable_orbit"
                        break
                    kick_time = t + verdict.kick_delay
                if len(boundaries) - 1 >= rc.max_cycles:
                    stop_reason = "max_cycles"
                    break
            if kick_time is not None and t >= kick_time:
                # leave the orbit where the perturbation grows (see _OrbitVerdict)
                kick_time = None
                y = _deformed(y, rc.symmetry_breaking * verdict.unstable)
                first = len(boundaries) - 1 + min(verdict.quiet_cycles, rc.max_cycles // 4)
                verdict.kicked(t, float(y[9]))
                watch.reset()  # the departure that follows is the kick's, not round-off's
                orbit.forget()
                f, inst = evaluate(y)
                stepper = integrator.stepper(rhs, t, y, math.inf, jac=jac)
                continue
            intervals = 0 if noise is None else noise.due(float(y[9]))
            if intervals:
                y = y.copy()
                y[:9] = noise.kick(y[:9].reshape(3, 3), intervals).ravel()
                watch.reset()  # slips now grow out of the kicks, not out of round-off
                f, inst = evaluate(y)
                if not stepper.jump(y, f):
                    stepper = integrator.restart(stepper, rhs, y, math.inf, jac=jac)
            if rest_rate is not None and abs(inst.shear_rate) < rest_rate and t >= quiet_until:
                growth, way_out = orbit.rest(y[:9].reshape(3, 3))
                verdict.rest_growth_rate = growth
                if way_out is None or saddles_left == 0:
                    flowing = False
                    stop_reason = "at_rest" if way_out is None else "at_rest_on_saddle"
                    break
                # a saddle, not a rest state: leave it along its unstable mode and go on
                saddles_left -= 1
                saddle_kicks.append((t, growth))
                # the kick needs ~ln(1/SADDLE_KICK) e-foldings to grow: do not look before that
                quiet_until = t + 2.0 * math.log(1.0 / SADDLE_KICK) / growth
                y = _deformed(y, SADDLE_KICK * way_out)
                watch.reset()  # the departure that follows is the kick's, not round-off's
                f, inst = evaluate(y)
                stepper = integrator.stepper(rhs, t, y, math.inf, jac=jac)
                continue
            if rc.max_wall_time_s is not None and time.perf_counter() - wall0 > rc.max_wall_time_s:
                stop_reason = "max_wall_time"
                break
            if float(y[:9] @ y[:9]) <= reduce_above:
                continue
            reduced, u = lat.lll_reduce(y[:9].reshape(3, 3))
            reduce_above = LLL_GROWTH * float(reduced.ravel() @ reduced.ravel())
            if not np.array_equal(u, np.eye(3, dtype=u.dtype)):
                y = y.copy()
                y[:9] = reduced.ravel()
                f = f.copy()
                f[:9] = (f[:9].reshape(3, 3) @ u).ravel()
                stepper = integrator.restart(stepper, rhs, y, math.inf, jac=jac)
    except (IntegrationError, np.linalg.LinAlgError, FloatingPointError) as exc:
        series.add(t, y, inst)
        gap = lat.nearest_neighbour_distance(y[:9].reshape(3, 3)) - 2.0
        cause = (f"; particles driven towards contact (closest gap {gap:.3g} a)"
                 if gap < CONTACT_GAP else "")
        raise RunFailed(
            f"integration failed at t = {t:.6g} (strain {y[9]:.6g}): {exc}{cause}",
            series.arrays()) from exc
    if not every or nsteps % every != 0:
        series.add(t, y, inst)
    summary = _summary(config, steady, boundaries[min(first, len(boundaries) - 1):], flowing,
                       stop_reason, inst, t, y, period, watch.departure_times, volume_drift,
                       len(boundaries) - 1)
    summary.update(verdict.summary(stop_reason, flowing))
    summary["flags"].extend(verdict.flags())
    summary.update(wall_time_s=time.perf_counter() - wall0, rhs_evals=scene.evaluations,
                   steps=nsteps, saddle_escapes=[{"t": a, "growth_rate": b}
                                                 for a, b in saddle_kicks])
    summary["period_exact"] = period_exact
    summary["noise_kicks"] = 0 if noise is None else noise.kicks
    return RunResult(summary, series.arrays(), y[:9].reshape(3, 3).copy(), steady, boundaries)


def _deformed(y: np.ndarray, df: np.ndarray) -> np.ndarray:
    """The ODE state with its lattice deformed, X -> (I + df) X (the integrals unchanged)."""
    out = y.copy()
    out[:9] = ((np.eye(3) + df) @ y[:9].reshape(3, 3)).ravel()
    return out


class _OrbitVerdict:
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
    acted on. The multipliers of a segment's orbit (the run since its last kick, at period m)
    are computed once and reused while the window's transient is waited out.
    """

    def __init__(self, level: float) -> None:
        self.level = level
        self._cache: dict[tuple[int, int], Multipliers] = {}
        self.unstable: np.ndarray | None = None  # deformation to leave along, set by judge
        self.quiet_cycles = 0  # cycles the departure needs before the next look
        self.kick_delay = 0.0  # time after the block's end at which to kick
        self.escapes: list[dict] = []
        self.accepted: Multipliers | None = None
        self.rest_growth_rate: float | None = None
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
                             "multiplier": mult.largest, "amplification": mult.amplification,
                             "cycles": mult.cycles})

    def kicked(self, t: float, strain: float) -> None:
        (mult, why), self.unstable = self._pending, None
        self.escapes.append({"t": t, "strain": strain, "reason": why, "action": "kick",
                             "multiplier": mult.largest, "amplification": mult.amplification,
                             "cycles": mult.cycles})

    def flags(self) -> list[str]:
        """Warnings about the orbit the averages are on."""
        out = []
        if self.noise_from is not None:
            mult = next(e for e in self.escapes if e["action"] == "noise")
            out.append(
                f"the symmetric orbit amplifies perturbations by {mult['amplification']:.2g} "
                f"within a cycle; averaged from strain {self.noise_from:.4g} on under persistent "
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
            "rest_growth_rate": None if flowing else self.rest_growth_rate,
        }


def averaging_cycle(config: Config, reduced: np.ndarray) -> tuple[float, bool] | None:
    """(strain length of one averaging cycle, whether it is an exact lattice period) for an
    LLL-reduced basis: ``run.period`` if set, else ``lattice.averaging_period``; None without
    layers normal to e2."""
    if config.run.period:
        return config.run.period, True
    return lat.averaging_period(reduced)


def _check_geometry(x: np.ndarray, volume0: float, hydrodynamics: str) -> float:
    """|relative change of the cell volume|; IntegrationError if it exceeds VOLUME_DRIFT_TOL or
    two spheres overlap (the hard-sphere model no longer holds; a rate would be reported for a
    state that cannot exist)."""
    drift = cell_volume(x) / volume0 - 1.0
    if not abs(drift) <= VOLUME_DRIFT_TOL:
        raise IntegrationError(
            f"the cell volume changed by {drift:.3g} (every flow here conserves it): "
            "integration error; tighten integrator.rtol and atol")
    if shortest_vector_length(x) <= 2.0:  # the caller's message adds the gap
        raise IntegrationError(
            f"spheres overlap: the constraint drives them together and hydrodynamics "
            f"'{hydrodynamics}' do not keep them apart (lubrication would)")
    return abs(drift)


def _summary(config: Config, steady: SteadyState | None, boundaries: list[Boundary],
             flowing: bool, stop_reason: str, inst, t: float, y: np.ndarray,
             period: float, departures: list[float], volume_drift: float,
             cycles_run: int) -> dict:
    rc = config.run
    out: dict = {}
    window_start = None  # start time of the averaged cycles
    if steady is not None:
        window_start = steady.start.t
        out.update(steady.averages)
        out["uncertainty"] = dict(steady.uncertainty)
        out["cycles"] = steady.multiplicity * steady.blocks
        out["period_multiplicity"] = steady.multiplicity
    elif flowing and len(boundaries) >= 3:
        # not converged (flagged below): weighted average of the second half of the run
        from colloidkit.analysis.steady_state import unsteady_averages
        averages, spread, ncyc = unsteady_averages(boundaries)
        window_start = boundaries[len(boundaries) - 1 - ncyc].t
        out.update(averages)
        out["uncertainty"] = spread
        out["cycles"] = ncyc
    else:
        for k in SUMMARY_KEYS:
            out[k] = None
        out["uncertainty"] = {k: None for k in SUMMARY_KEYS}
        out["cycles"] = 0
    if not flowing:
        out["shear_rate"] = float(inst.shear_rate)
        out["shear_stress"] = float(config.flow.shear_stress)
        out["N1"] = float(inst.stress[0, 0] - inst.stress[1, 1])
        out["N2"] = float(inst.stress[1, 1] - inst.stress[2, 2])
    if config.flow.mode == "rate":
        out["shear_rate"] = float(config.flow.shear_rate)
    elif flowing and out.get("shear_stress") is not None:
        out["shear_stress"] = float(config.flow.shear_stress)
    flags = []
    ebe = out.get("energy_balance_error")
    if ebe is not None and ebe > rc.energy_balance_tol:
        flags.append(f"energy balance residual {ebe:.3g} exceeds run.energy_balance_tol "
                     f"{rc.energy_balance_tol:g}: eq. 17 holds exactly along the model's flow, "
                     "so this is integration error; tighten integrator.rtol and atol")
    if stop_reason in ("max_cycles", "max_wall_time"):
        flags.append(f"not steady: stopped at {stop_reason} after {cycles_run} cycles "
                     f"(averaged: the last {out['cycles']}; 'cycles' in the summary)")
    seeded = 0 if window_start is None else sum(1 for d in departures if d >= window_start)
    if seeded:
        flags.append(
            f"{seeded} departures from a symmetric path in the averaged cycles grew out of "
            "round-off: their timing depends on numerical noise, and the averages may, beyond "
            "the cycle spread; run.error_estimate: true (or another integrator) measures how "
            "much, and lattice.noise seeds them at a stated level instead (docs/accuracy.md, "
            "'Slips seeded by round-off')")
    if volume_drift > VOLUME_DRIFT_FLAG:
        flags.append(
            f"the cell volume changed by up to {volume_drift:.2g} during the run (every flow "
            "here conserves it): the averages belong to a phi off by as much; tighten "
            "integrator.rtol and atol")
    if not flowing:
        out["regime"] = "at_rest"
    elif steady is not None:
        out["regime"] = "periodic" if steady.multiplicity == 1 else "modulated"
    elif stop_reason == "unstable_orbit":
        out["regime"] = "unstable_orbit"
    else:
        out["regime"] = regime(boundaries, "shear_stress" if config.flow.mode == "rate"
                               else "shear_rate")
    out.update(
        steady=steady is not None or not flowing,
        flowing=flowing,
        stop_reason=stop_reason,
        roundoff_seeded_departures=seeded,
        volume_drift=volume_drift,
        flags=flags,
        strain_period=period,
        final_time=t,
        final_strain=float(y[9]),
        phi=lat.volume_fraction(y[:9].reshape(3, 3)),
        config_hash=config.hash(),
        colloidkit_version=__version__,
    )
    return {k: (float(v) if isinstance(v, np.floating) else v) for k, v in out.items()}


def run(config: Config, lattice0: np.ndarray | None = None, reg: Registry | None = None,
        progress: Callable[[int, int], None] | None = None) -> RunResult:
    """``integrate`` plus the error budget (``colloidkit.analysis.uncertainty``) in the summary.

    With ``run.error_estimate: true`` the scene is integrated a second time at tolerances
    reduced tenfold; the difference is the integration component of the uncertainty.
    With ``run.ensemble: N`` it is also run from N - 1 more kicks (``lattice.seed`` + 1, ...):
    the averages become the ensemble means and the standard error across the members is the
    ``ensemble`` component (a lattice that picks different orbits from different kicks shows
    it here, where one run's cycle spread cannot).
    """
    from colloidkit.analysis import uncertainty as unc

    result = integrate(config, lattice0, reg, progress)
    s = result.summary
    _check_initial_stability(config, s, reg)
    components: dict[str, dict] = {"cycle_spread": dict(s["uncertainty"])}
    if config.run.ensemble > 1 and lattice0 is None:
        members = [dict(s)] + [
            integrate(_with_seed(config, config.lattice.seed + k), None, reg).summary
            for k in range(1, config.run.ensemble)]
        s["ensemble_members"] = [{"seed": config.lattice.seed + k,
                                  **{key: m.get(key) for key in ("shear_stress", "viscosity",
                                                                 "steady", "cycles")}}
                                 for k, m in enumerate(members)]
        components["ensemble"] = unc.ensemble_budget(s, members)
        s["rhs_evals"] = sum(m["rhs_evals"] for m in members)
        s["wall_time_s"] = sum(m["wall_time_s"] for m in members)
    if s["flowing"] and s["steady"]:
        potential, hydro, _, _ = build_components(config, reg)
        components["truncation"] = unc.truncation_budget(s, potential, hydro,
                                                         result.final_lattice)
    if config.run.error_estimate and s["flowing"]:
        p = config.integrator.params
        tight = config.model_copy(update={"integrator": config.integrator.model_copy(update={
            "params": p.model_copy(update={"rtol": p.rtol / 10, "atol": p.atol / 10})})})
        reference = integrate(tight, lattice0, reg)
        components["integration"] = unc.integration_budget(s, reference.summary)
        s["rhs_evals"] += reference.summary["rhs_evals"]
        s["wall_time_s"] += reference.summary["wall_time_s"]
    s["uncertainty"] = unc.combine(components)
    s["uncertainty_components"] = components
    return result


def _check_initial_stability(config: Config, summary: dict, reg: Registry | None) -> None:
    """Record the lowest relaxed-Hessian eigenvalue of the unkicked initial lattice and flag a
    mechanically unstable one (CONVENTIONS.md: bcc at phi = 0.33 for kappa >~ 3.3): its flow
    describes a crystal that would not survive at rest."""
    from colloidkit.analysis.statics import relaxed_hessian

    potential = build_components(config, reg)[0]
    lowest = float(np.linalg.eigvalsh(
        relaxed_hessian(potential, config.lattice.initial_basis(perturbed=False)))[0])
    summary["relaxed_hessian_min_eigenvalue"] = lowest
    summary["initial_lattice_stable"] = lowest > 0.0
    if lowest <= 0.0:
        summary["flags"].append(
            f"initial lattice is mechanically unstable at rest (relaxed-Hessian eigenvalue "
            f"{lowest:.3g} < 0; colloidkit properties): the flow is that of a crystal that "
            "would deform spontaneously")


def _with_seed(config: Config, seed: int) -> Config:
    return config.model_copy(update={"lattice": config.lattice.model_copy(update={"seed": seed})})
