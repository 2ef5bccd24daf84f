"""Polycrystal bounds from single-crystal flow curves, the viscosity jump, fcc1/fcc2 mixtures.

Pure functions of arrays (no I/O). Stress in 3 eps psi^2/a^2, shear rates in the simulation's time
unit (3 eps psi^2 / (eta_s a^2)), viscosities tau / rate in units of eta_s.

Grains. A grain is one crystal orientation with its controlled-rate flow curve tau_i(rate),
sampled at increasing rates. Between samples the curve is the monotone piecewise-cubic (PCHIP)
interpolant in log-log coordinates: monotone wherever the samples are, with its local extrema at
the samples' extrema, exact for power laws (and so for Newtonian grains).

Orientation weights. fcc (111) layers repeat every 120 degrees and theta, 60 - theta are mirror
images (same rheology), so a random in-plane orientation is uniform on theta in [-30, 30] after
folding (``fold_angle``). A set of angles gets the lengths of their cells (half-way to each
neighbour, clipped to [-30, 30]) over 60: the trapezoid rule on an even grid with both ends.

Voigt (equal rate): every grain shears at the same rate, tau_V(rate) = sum_i w_i tau_i(rate).

Reuss (equal stress): every grain carries the same stress, rate_R(tau) = sum_i w_i rate_i(tau).
A grain's stress at a rate and its rate at a stress come from its one interpolant (the latter
by bisection). To invert a grain whose stress falls somewhere (the fcc2 anomaly) its curve is
split at tau1*, tau2*: the two samples, tau1* at the lower rate, across which the stress falls
by the largest factor (its maximum and the minimum after it). The *low* branch runs from the
lowest rate to tau1*, the *high* branch from tau2* to the highest rate; samples that would make a
branch fall (jitter near a flat top) are left out of it, and the falling part between the
branches is never used (it is unstable at imposed stress). Up-sweep: a grain is on its low branch
up to its tau1*, then on its high branch; down-sweep: on its high branch down to its tau2*, then
on its low branch. A monotone grain's two branches are its whole curve.
Outside a branch's sampled stresses (such points are flagged ``extrapolated``):

- below its lowest sampled stress the grain is taken as NOT FLOWING (rate 0). Its true rate there
  is positive but below the lowest computed rate, so the Reuss rate is a lower bound there;
- above its highest sampled stress it continues Newtonian with the viscosity of its highest-rate
  sample (every computed curve ends on its eta_inf plateau).

Viscosity jump (paper Sec. IV F): eta1*/eta2*, the viscosities at the stress maximum and at the
minimum (the largest fall, as above).

- a grain, or the Voigt curve: the extrema of the (interpolated) tau(rate);
- Reuss: every grain on its low branch is possible up to tau1* = the smallest tau1* of the
  anomalous grains, every grain on its high branch down to tau2* = the largest of their tau2*;
  eta1* = tau1* / rate_low(tau1*), eta2* = tau2* / rate_high(tau2*). With one anomalous family
  these are the composite's stress extrema exactly (at equal stress the composite's stress *is*
  that grain's stress).

Ordering of the bounds. Newtonian grains: Voigt is the arithmetic, Reuss the harmonic mean of the
viscosities, so eta_R <= eta_V; so it is for power-law grains with one common exponent. For
dissimilar nonlinear grains that pointwise ordering at a matched mean rate is NOT a theorem (the
variational bounds order the dissipation potentials, not the stress at each rate;
tests/test_polycrystal.py has a counterexample), and where a grain's stress falls the
equal-rate state uses the falling part, which equal stress cannot reach; ``reuss_vs_voigt``
checks the ordering on data and marks where every grain is single-valued.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq, minimize_scalar

#: fcc111 in-plane symmetry (degrees): period, mirror theta -> MIRROR - theta, distinct range.
FCC111_PERIOD = 120.0
FCC111_MIRROR = 60.0
DISTINCT_RANGE = (-30.0, 30.0)
#: Samples per interpolated curve when its extrema are searched; smallest fraction in a mixture.
SEARCH_SAMPLES = 2001
F_MIN = 1e-9
#: Bisection steps of rate(tau) in log(rate): 2^-60 of a branch's log range.
BISECTIONS = 60

Sweep = Literal["up", "down"]
Bound = Literal["voigt", "reuss"]


def fold_angle(theta: float) -> float:
    """The distinct fcc111 scene (theta in [-30, 30] degrees) that shears like ``theta``."""
    lo, hi = DISTINCT_RANGE
    a = (theta - lo) % FCC111_PERIOD + lo
    return FCC111_MIRROR - a if a > hi else a


def orientation_weights(angles: Sequence[float]) -> np.ndarray:
    """Weights (summing to 1) of fcc111 grains at ``angles`` (degrees) for a random orientation.

    Each folded angle gets its cell of [-30, 30] (half-way to its neighbours) over 60 degrees.
    Raises ValueError when two angles fold onto the same scene.
    """
    folded = np.array([fold_angle(float(a)) for a in angles])
    if folded.size == 0:
        raise ValueError("no angles")
    order = np.argsort(folded)
    s = folded[order]
    if np.any(np.diff(s) < 1e-9):
        raise ValueError(f"angles {list(angles)} fold onto the same distinct orientations "
                         f"{s.tolist()}")
    lo, hi = DISTINCT_RANGE
    edges = np.concatenate([[lo], 0.5 * (s[1:] + s[:-1]), [hi]])
    weights = np.empty(len(s))
    weights[order] = np.diff(edges) / (hi - lo)
    return weights


def _normalised(weights: Sequence[float]) -> np.ndarray:
    w = np.asarray(weights, float)
    if w.ndim != 1 or np.any(w < 0.0) or not w.sum() > 0.0:
        raise ValueError(f"weights must be non-negative with a positive sum, got {w}")
    return w / w.sum()


def voigt(stresses: np.ndarray, weights: Sequence[float]) -> np.ndarray:
    """Equal-rate curve on a common rate grid: tau_V[j] = sum_i w_i stresses[i, j] (NaN stays NaN).

    ``stresses`` has one row per grain, one column per rate; weights are normalised.
    """
    s = np.asarray(stresses, float)
    w = _normalised(weights)
    if s.ndim != 2 or s.shape[0] != w.size:
        raise ValueError(f"stresses must be (grains={w.size}, rates), got shape {s.shape}")
    return w @ s


@dataclass(frozen=True, eq=False)
class Branch:
    """A strictly rising piece of a flow curve. rate(tau) inverts the grain's own interpolant
    ``log_stress`` (log tau of log rate, monotone on the branch) by bisection, so the equal-rate
    and equal-stress bounds read one and the same curve per grain."""

    rates: np.ndarray
    stresses: np.ndarray
    log_stress: PchipInterpolator

    def rate_at(self, tau: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """(rate, extrapolated) at stresses ``tau``: below the branch rate 0 (not flowing),
        above it Newtonian with the viscosity of the highest-rate sample."""
        t = np.atleast_1d(np.asarray(tau, float))
        lo, hi = self.stresses[0], self.stresses[-1]
        rate = np.where(t < lo, 0.0, t * self.rates[-1] / hi)
        inside = (t >= lo) & (t <= hi)
        target = np.log(t[inside])
        a = np.full(target.shape, math.log(self.rates[0]))
        b = np.full(target.shape, math.log(self.rates[-1]))
        for _ in range(BISECTIONS if self.rates.size > 1 else 0):
            mid = 0.5 * (a + b)
            below = self.log_stress(mid) < target
            a, b = np.where(below, mid, a), np.where(below, b, mid)
        found = np.exp(0.5 * (a + b))
        # at a sample (the extremum above all, where the curve is flat) its own rate, exactly
        hit = np.searchsorted(self.stresses, t[inside]).clip(0, self.stresses.size - 1)
        exact = self.stresses[hit] == t[inside]
        found[exact] = self.rates[hit[exact]]
        rate[inside] = found
        return rate, ~inside


@dataclass(frozen=True)
class Jump:
    """Stress maximum (tau1 at rate1) and minimum (tau2 at rate2) and the viscosity jump."""

    tau1: float
    rate1: float
    tau2: float
    rate2: float
    resolved: bool = True  # both extrema lie inside the data (not at an end of the curve)

    @property
    def eta1(self) -> float:
        return self.tau1 / self.rate1

    @property
    def eta2(self) -> float:
        return self.tau2 / self.rate2

    @property
    def ratio(self) -> float:
        """eta1* / eta2*, the paper's viscosity jump between the branches."""
        return self.eta1 / self.eta2


def largest_fall(y: np.ndarray) -> tuple[int, int] | None:
    """(i, j), i < j, across which the positive ``y`` falls by the largest factor: a maximum
    (the first of equals) and the minimum after it (the last of equals); None if it never falls.
    """
    log_y = np.log(np.asarray(y, float))
    best, pair, top = 0.0, None, 0
    for j in range(1, log_y.size):
        if log_y[j - 1] > log_y[top]:
            top = j - 1  # the highest sample before j
        fall = log_y[top] - log_y[j]
        if fall > 0.0 and fall >= best:
            best, pair = fall, (top, j)
    return pair


@dataclass(frozen=True, eq=False)
class Grain:
    """One orientation's controlled-rate flow curve (rates strictly increasing, all positive)."""

    rates: np.ndarray
    stresses: np.ndarray
    label: str = ""

    @classmethod
    def from_samples(cls, rates: Sequence[float], stresses: Sequence[float],
                     label: str = "") -> Grain:
        """Sort by rate and drop non-finite or non-positive samples; at least two must remain."""
        r, t = np.asarray(rates, float), np.asarray(stresses, float)
        keep = np.isfinite(r) & np.isfinite(t) & (r > 0) & (t > 0)
        order = np.argsort(r[keep])
        r, t = r[keep][order], t[keep][order]
        if r.size < 2 or np.any(np.diff(r) <= 0):
            raise ValueError(f"grain {label!r}: need >= 2 distinct positive rates, got {r}")
        return cls(r, t, label)

    @cached_property
    def _forward(self) -> PchipInterpolator:
        return PchipInterpolator(np.log(self.rates), np.log(self.stresses), extrapolate=False)

    def stress(self, rate: np.ndarray | float) -> np.ndarray:
        """Interpolated tau(rate); NaN outside the sampled rates."""
        return np.exp(self._forward(np.log(np.atleast_1d(np.asarray(rate, float)))))

    @cached_property
    def branches(self) -> tuple[Branch, Branch]:
        """(low, high) branches (see the module docstring); the same curve twice if monotone."""
        ext = largest_fall(self.stresses)
        if ext is None:
            whole = Branch(self.rates, self.stresses, self._forward)
            return whole, whole
        i, j = ext
        t = self.stresses
        low = [k for k in range(i + 1) if k == 0 or t[k] > t[:k].max()]
        high = [k for k in range(j, t.size) if k == t.size - 1 or t[k] < t[k + 1:].min()]
        return (Branch(self.rates[low], t[low], self._forward),
                Branch(self.rates[high], t[high], self._forward))

    @property
    def anomalous(self) -> bool:
        """True when the stress falls somewhere as the rate rises."""
        return largest_fall(self.stresses) is not None

    def jump(self) -> Jump | None:
        """The grain's own stress extrema and eta1*/eta2*; None for a monotone curve."""
        ext = largest_fall(self.stresses)
        if ext is None:
            return None
        i, j = ext
        return Jump(float(self.stresses[i]), float(self.rates[i]), float(self.stresses[j]),
                    float(self.rates[j]), resolved=0 < i and j < len(self.rates) - 1)


def voigt_stress(grains: Sequence[Grain], weights: Sequence[float],
                 rates: np.ndarray | float) -> np.ndarray:
    """Equal-rate stress at any ``rates`` from the interpolated grain curves (NaN where a grain
    has no data)."""
    w = _normalised(weights)
    return np.sum([wi * g.stress(rates) for wi, g in zip(w, grains, strict=True)], axis=0)


def _refine(fun, a: float, b: float, sign: float) -> float:
    return float(minimize_scalar(lambda x: sign * fun(x), bounds=(a, b), method="bounded",
                                 options={"xatol": 1e-10}).x)


def voigt_jump(grains: Sequence[Grain], weights: Sequence[float]) -> Jump | None:
    """Stress extrema of the equal-rate curve (searched on the interpolated curves over the
    rates every grain covers) and its viscosity jump; None if that curve rises throughout."""
    w = _normalised(weights)
    used = [(wi, g) for wi, g in zip(w, grains, strict=True) if wi > 0.0]
    lo = max(math.log(g.rates[0]) for _, g in used)
    hi = min(math.log(g.rates[-1]) for _, g in used)
    if not hi > lo:
        raise ValueError("the grains share no range of rates")

    def log_tau(x: float | np.ndarray) -> np.ndarray:
        return np.log(sum(wi * g.stress(np.exp(x)) for wi, g in used))

    x = np.linspace(lo, hi, SEARCH_SAMPLES)
    ext = largest_fall(np.exp(log_tau(x)))
    if ext is None:
        return None
    i, j = ext
    n = len(x)
    xi = _refine(lambda v: log_tau(v)[0], x[i - 1], x[i + 1], -1.0) if 0 < i else x[i]
    xj = _refine(lambda v: log_tau(v)[0], x[j - 1], x[j + 1], 1.0) if j < n - 1 else x[j]
    ri, rj = math.exp(xi), math.exp(xj)
    return Jump(float(np.exp(log_tau(xi))[0]), ri, float(np.exp(log_tau(xj))[0]), rj,
                resolved=0 < i and j < n - 1)


@dataclass(frozen=True)
class ReussCurve:
    """Equal-stress curve of one sweep direction: mean rate at each stress."""

    sweep: Sweep
    stresses: np.ndarray
    rates: np.ndarray
    extrapolated: np.ndarray  # some grain outside its sampled stresses (module docstring)

    @property
    def viscosities(self) -> np.ndarray:
        with np.errstate(divide="ignore"):
            return self.stresses / self.rates


def _branch_for(grain: Grain, tau: np.ndarray, sweep: Sweep) -> tuple[np.ndarray, np.ndarray]:
    low, high = grain.branches
    r_low, x_low = low.rate_at(tau)
    r_high, x_high = high.rate_at(tau)
    on_low = tau <= low.stresses[-1] if sweep == "up" else tau < high.stresses[0]
    return np.where(on_low, r_low, r_high), np.where(on_low, x_low, x_high)


def reuss(grains: Sequence[Grain], weights: Sequence[float], stresses: np.ndarray,
          sweep: Sweep) -> ReussCurve:
    """Equal-stress mean rate sum_i w_i rate_i(tau) at ``stresses``, each grain on the branch of
    the sweep direction (``up``: low branch up to its tau1*; ``down``: high branch down to tau2*).
    """
    if sweep not in ("up", "down"):
        raise ValueError(f"sweep must be 'up' or 'down', got {sweep!r}")
    w = _normalised(weights)
    tau = np.atleast_1d(np.asarray(stresses, float))
    rate = np.zeros_like(tau)
    extrapolated = np.zeros(tau.shape, bool)
    for wi, g in zip(w, grains, strict=True):
        if wi == 0.0:
            continue
        r, x = _branch_for(g, tau, sweep)
        rate += wi * r
        extrapolated |= x
    return ReussCurve(sweep, tau, rate, extrapolated)


def reuss_jump(grains: Sequence[Grain], weights: Sequence[float]) -> Jump | None:
    """eta1*/eta2* at equal stress (module docstring); None when no grain of positive weight is
    anomalous. ``resolved`` is False when an extremum lies at the end of a grain's data or a
    grain is outside its sampled stresses there."""
    w = _normalised(weights)
    used = [(wi, g) for wi, g in zip(w, grains, strict=True) if wi > 0.0]
    jumps = [g.jump() for _, g in used if g.anomalous]
    if not jumps:
        return None
    tau1 = min(j.tau1 for j in jumps)
    tau2 = max(j.tau2 for j in jumps)
    rate1 = rate2 = 0.0
    outside = False
    for wi, g in used:
        r1, x1 = g.branches[0].rate_at(tau1)
        r2, x2 = g.branches[1].rate_at(tau2)
        rate1 += wi * float(r1[0])
        rate2 += wi * float(r2[0])
        outside |= bool(x1[0] or x2[0])
    return Jump(tau1, rate1, tau2, rate2,
                resolved=all(j.resolved for j in jumps) and not outside)


@dataclass(frozen=True)
class BoundComparison:
    """Reuss points (mean rate, stress) beside the Voigt stress at the same mean rate."""

    rates: np.ndarray
    stresses: np.ndarray
    reuss_viscosity: np.ndarray
    voigt_viscosity: np.ndarray  # NaN where the mean rate is outside the grains' common rates
    single_valued: np.ndarray  # no grain bistable at the stress nor falling at the mean rate

    @property
    def reuss_le_voigt(self) -> np.ndarray:
        """Per point: eta_R <= eta_V (1e-9 relative slack); False where not comparable."""
        ok = np.isfinite(self.voigt_viscosity) & np.isfinite(self.reuss_viscosity)
        return ok & (self.reuss_viscosity <= self.voigt_viscosity * (1 + 1e-9))


def reuss_vs_voigt(grains: Sequence[Grain], weights: Sequence[float],
                   curve: ReussCurve) -> BoundComparison:
    """Compare the bounds at matched mean rate on the Reuss curve's non-extrapolated points.

    ``single_valued`` marks the points where the premise of the Newtonian and power-law
    orderings (every grain's stress rising with its rate) holds for both states: no grain of
    positive weight has two branches at that stress (tau2* <= tau <= tau1*) or falls at the mean
    rate (rate1* < rate < rate2*). Elsewhere the equal-rate state puts grains on the falling
    part of their curves, which the equal-stress state cannot reach.
    """
    keep = ~curve.extrapolated & (curve.rates > 0)
    rates, tau = curve.rates[keep], curve.stresses[keep]
    eta_v = voigt_stress(grains, weights, rates) / rates if rates.size else np.array([])
    single = np.ones(rates.shape, bool)
    for wi, g in zip(_normalised(weights), grains, strict=True):
        j = g.jump() if wi > 0.0 else None
        if j is not None:
            single &= ~((tau >= j.tau2) & (tau <= j.tau1))
            single &= ~((rates > j.rate1) & (rates < j.rate2))
    return BoundComparison(rates, tau, curve.viscosities[keep], eta_v, single)


def mixture_jump(fcc1: Grain, fcc2: Grain, fraction: float, bound: Bound) -> Jump | None:
    """Jump of a two-component polycrystal: ``fraction`` of fcc2-like grains, the rest fcc1-like."""
    weights = (1.0 - fraction, fraction)
    if bound == "voigt":
        return voigt_jump((fcc1, fcc2), weights)
    if bound == "reuss":
        return reuss_jump((fcc1, fcc2), weights)
    raise ValueError(f"bound must be 'voigt' or 'reuss', got {bound!r}")


@dataclass(frozen=True)
class MixtureFraction:
    """Fraction of fcc2-like grains whose mixture jump equals ``target`` (None: not reachable)."""

    bound: Bound
    target: float
    fraction: float | None
    reason: str
    jump: Jump | None  # at the fraction found
    ratio_range: tuple[float, float]  # jump at f -> 0+ and at f = 1
    monotonic: bool  # jump(f) monotonic on a 41-point grid of f


def _ratio(fcc1: Grain, fcc2: Grain, f: float, bound: Bound) -> float:
    """Jump of the mixture; 1 (no jump) where the mixture has no stress maximum and minimum."""
    j = mixture_jump(fcc1, fcc2, f, bound)
    return 1.0 if j is None else j.ratio


def mixture_fraction(fcc1: Grain, fcc2: Grain, target: float, bound: Bound) -> MixtureFraction:
    """Solve jump(f) = target for f in [0, 1] with brentq (f -> 0+ taken at f = F_MIN).

    A mixture without stress extrema has jump 1. Under Reuss, any f > 0 pins the extrema at the
    fcc2 grain's tau1*, tau2* (equal stress), so jump(0+) is the fcc1 viscosity ratio at those
    two stresses, not 1.
    """
    grid = np.linspace(F_MIN, 1.0, 41)
    values = np.array([_ratio(fcc1, fcc2, f, bound) for f in grid])
    steps = np.diff(values)
    monotonic = bool(np.all(steps >= -1e-12) or np.all(steps <= 1e-12))
    span = (float(values[0]), float(values[-1]))
    if fcc2.jump() is None:
        return MixtureFraction(bound, target, None, "the fcc2-like curve has no stress maximum "
                               "and minimum", None, span, monotonic)
    signs = np.sign(values - target)
    crossing = np.nonzero(signs[:-1] * signs[1:] <= 0)[0]
    if crossing.size == 0:
        return MixtureFraction(bound, target, None, f"the jump ranges over {min(values):.4g} to "
                               f"{max(values):.4g} for f in [0, 1] and never reaches {target:g}",
                               None, span, monotonic)
    k = int(crossing[0])
    if values[k] == target:
        f = float(grid[k])
    else:
        f = float(brentq(lambda x: _ratio(fcc1, fcc2, x, bound) - target, grid[k], grid[k + 1],
                         xtol=1e-10))
    note = "unique" if monotonic else f"jump(f) not monotonic: first of {crossing.size} roots"
    return MixtureFraction(bound, target, f, note, mixture_jump(fcc1, fcc2, f, bound), span,
                           monotonic)
