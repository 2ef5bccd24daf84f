"""Cycle averages and steady-state detection from the time integrals carried in the ODE state.

A *cycle* is one lattice period in strain. Boundaries are (t, Q, V) at strain k * gamma_p, where
Q holds the time integrals named in ``colloidkit.model.scene.QUADRATURES``. Averages over whole
cycles come from differences of Q, so they are as accurate as the integration.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from colloidkit.model.scene import QUADRATURES
from colloidkit.model.summary import SUMMARY_KEYS

_I = {name: i for i, name in enumerate(QUADRATURES)}


@dataclass(frozen=True)
class Boundary:
    """State at a cycle boundary: time, time integrals Q, stored energy V and the lattice X
    (any basis; None where not kept)."""

    t: float
    q: np.ndarray
    energy: float
    lattice: np.ndarray | None = None


def window_averages(a: Boundary, b: Boundary) -> dict[str, float]:
    """Time averages over [a.t, b.t] of the summary quantities (see SUMMARY_KEYS)."""
    return _averages(b.t - a.t, b.q - a.q, b.energy - a.energy)


def bump_weights(n: int) -> np.ndarray:
    """Weights exp(-1/(s(1-s))) at the cycle midpoints s = (k + 1/2)/n, normalised to mean 1."""
    s = (np.arange(n) + 0.5) / n
    w = np.exp(-1.0 / (s * (1.0 - s)))
    return w / w.mean()


def weighted_averages(boundaries: list[Boundary]) -> dict[str, float]:
    """Weighted Birkhoff averages over the cycles between the first and last boundary.

    Each cycle's integrals are weighted by ``bump_weights`` (a smooth window vanishing with all
    derivatives at both ends). For quasi-periodic motion the weighted average converges to the
    long-time mean faster than any power of the number of cycles once the window holds several
    modulation periods, where the plain window average converges as 1/n (Das, Saiki, Sander &
    Yorke, Nonlinearity 30, 2017); for chaotic motion it is no better than a plain average.
    """
    w = bump_weights(len(boundaries) - 1)
    t = np.array([b.t for b in boundaries])
    q = np.array([b.q for b in boundaries])
    v = np.array([b.energy for b in boundaries])
    return _averages(float(w @ np.diff(t)), w @ np.diff(q, axis=0), float(w @ np.diff(v)))


def _averages(dt: float, dq_total: np.ndarray, d_energy: float) -> dict[str, float]:
    dq = dq_total / dt
    rate = dq[_I["strain"]]
    tau = dq[_I["S12"]]
    dW = dq_total[_I["W"]]
    dPhi = dq_total[_I["Phi"]]
    residual = dW - dPhi - d_energy
    return {
        "shear_rate": rate,
        "shear_stress": tau,
        "viscosity": tau / rate,
        "viscosity_hydrodynamic": dq[_I["T12"]] / rate,
        "viscosity_electrostatic": dq[_I["tau_el"]] / rate,
        "N1": dq[_I["S11"]] - dq[_I["S22"]],
        "N2": dq[_I["S22"]] - dq[_I["S33"]],
        "work_rate": dW / dt,
        "dissipation_rate": dPhi / dt,
        "energy_balance_error": abs(residual) / max(abs(dW), 1e-300),
    }


@dataclass(frozen=True)
class SteadyState:
    """Averages over the last ``blocks`` blocks of ``multiplicity`` cycles each; ``block_means``
    holds the (blocks + 1) block averages, the one before the window first."""

    averages: dict[str, float]
    uncertainty: dict[str, float]
    multiplicity: int
    blocks: int
    start: Boundary
    end: Boundary
    block_means: tuple[dict[str, float], ...] = ()


#: Keys compared on a common scale: max(|N1|, |N2|, NORMAL_FLOOR |shear stress|) of the block
#: means. Either may cross zero; at high rates both are residual means of oscillations whose
#: amplitude is ~ the shear stress, known no better than a small fraction of it.
NORMAL_KEYS = ("N1", "N2")
NORMAL_FLOOR = 0.01


def steady_state(boundaries: list[Boundary], blocks: int, tol: float,
                 keys: str | Sequence[str], transient: int = 1,
                 max_multiplicity: int = 1,
                 closes: Callable[[int], bool] | None = None) -> SteadyState | None:
    """Steady periodic state if the last ``blocks`` blocks each agree with their predecessor.

    A block is ``m`` consecutive cycles, m = 1, 2, ... ``max_multiplicity``, smallest first:
    m = 2 catches period doubling (a zig and a zag that are mirror images), larger m the slow
    modulations of the lateral motion whose period spans many lattice periods; averaging over
    whole blocks removes them. ``keys`` (SUMMARY_KEYS names) are the quantities compared;
    agreement means |b_j - b_{j-1}| <= tol * scale, the scale being |mean| of that key, or
    for the normal stress differences max(|N1|, |N2|, NORMAL_FLOOR * |shear stress|), and, if
    given, ``closes(m)`` (the last m cycles return the lattice to itself: a periodic orbit, not
    blocks that agree near the turning point of a slow modulation). The
    one-sigma uncertainty of each average is the largest of the standard error of the block
    values, their mean's distance from the block before the window (a quantity still drifting,
    one not in ``keys``, shows its drift there rather than a small spread), and its distance
    from the smooth-weighted average of all (blocks + 1) m cycles: blocks of m cycles on a
    quasi-periodic orbit whose modulation period is not m cycles can agree closely with each
    other yet miss the long-time mean (fcc2 at rate 1e-4: m = 19 against bursts every ~20.3
    cycles); for a truly m-periodic orbit the two averages coincide.
    """
    keys = (keys,) if isinstance(keys, str) else tuple(keys)
    ncycles = len(boundaries) - 1
    for m in range(1, max_multiplicity + 1):
        if ncycles < transient + (blocks + 1) * m:
            continue
        idx = list(range(len(boundaries) - 1, len(boundaries) - 2 - (blocks + 1) * m, -m))[::-1]
        vals = [window_averages(boundaries[i], boundaries[j])
                for i, j in zip(idx[:-1], idx[1:], strict=True)]
        if not all(_agree(vals, key, tol) for key in keys):
            continue
        if closes is not None and not closes(m):
            continue
        start, end = boundaries[idx[1]], boundaries[idx[-1]]
        averages = window_averages(start, end)
        smooth = weighted_averages(boundaries[idx[0]:])
        unc = {}
        for k in SUMMARY_KEYS:
            x = np.array([v[k] for v in vals[1:]])
            spread = float(x.std(ddof=1) / np.sqrt(len(x))) if len(x) > 1 else 0.0
            unc[k] = max(spread, float(abs(x.mean() - vals[0][k])),
                         float(abs(smooth[k] - averages[k])))
        return SteadyState(averages, unc, m, blocks, start, end, tuple(vals))
    return None


def _agree(vals: Sequence[dict[str, float]], key: str, tol: float) -> bool:
    """Successive block values of ``key`` within tol of its scale (see ``steady_state``)."""
    series = np.array([v[key] for v in vals])
    return bool(np.max(np.abs(np.diff(series))) <= tol * _scale(vals, key))


def _scale(vals: Sequence[dict[str, float]], key: str) -> float:
    """The scale ``key`` is compared on (see ``steady_state``), from the window's blocks."""
    def mean(k: str) -> float:
        return abs(float(np.mean([v[k] for v in vals[1:]])))

    if key in NORMAL_KEYS:
        scale = max(*(mean(k) for k in NORMAL_KEYS), NORMAL_FLOOR * mean("shear_stress"))
    else:
        scale = mean(key)
    return max(scale, 1e-300)


def transient_tail(steady: SteadyState, contraction: float) -> dict[str, float]:
    """Distance of the window average from the limit still to come, key by key, when the
    remaining transient decays by ``contraction`` (0 <= mu < 1) per block.

    Block means then approach their limit geometrically, b_j = b + c mu^j, so each block is
    |b_j - b_{j-1}| mu / (1 - mu) from it; the window average is the mean of that over its
    blocks."""
    mu = float(contraction)
    means = steady.block_means
    steps = list(zip(means[:-1], means[1:], strict=True))
    return {k: mu / (1.0 - mu) * float(np.mean([abs(b[k] - a[k]) for a, b in steps]))
            for k in SUMMARY_KEYS}


def tail_within(steady: SteadyState, tail: dict[str, float], keys: str | Sequence[str],
                tol: float) -> bool:
    """Whether ``tail`` is within tol of the steady-state scale of every key in ``keys``."""
    keys = (keys,) if isinstance(keys, str) else tuple(keys)
    return all(tail[k] <= tol * _scale(steady.block_means, k) for k in keys)


def phase_corrected(steady: SteadyState, slip: float, rates: np.ndarray, energy_rate: float
                    ) -> SteadyState:
    """``steady`` averaged over whole orbit periods: the window's lattice came back ``slip``
    (time) after the orbit's own periods ended, so the integrals lose the last ``slip`` of it,
    dQ -> dQ - slip dQ/dt and dV -> dV - slip dV/dt at the window's end (``rates``: d/dt of
    ``QUADRATURES`` there), to first order in slip. The size of the correction is added to the
    uncertainty (it bounds what the first order leaves out many times over)."""
    a, b = steady.start, steady.end
    dt = b.t - a.t
    averages = _averages(dt - slip, b.q - a.q - slip * np.asarray(rates, float),
                         b.energy - a.energy - slip * energy_rate)
    unc = {k: steady.uncertainty[k] + abs(averages[k] - steady.averages[k])
           for k in SUMMARY_KEYS}
    return dataclasses.replace(steady, averages=averages, uncertainty=unc)


def beat_window(steady: SteadyState, boundaries: list[Boundary]) -> SteadyState:
    """``steady`` re-averaged over all ``boundaries`` with the smooth weights of
    ``weighted_averages``: for an orbit whose own period is not a whole number of averaging
    cycles the cycle averages beat (their phase on the orbit drifts), and whole-beat weighted
    averages converge to the orbit's mean where a few cycles sample one phase. The uncertainty
    adds the distance from the same average over the second half of the window."""
    averages = weighted_averages(boundaries)
    half = weighted_averages(boundaries[(len(boundaries) - 1) // 2:])
    unc = {k: steady.uncertainty[k] + abs(averages[k] - half[k]) for k in SUMMARY_KEYS}
    return dataclasses.replace(steady, averages=averages, uncertainty=unc,
                               blocks=(len(boundaries) - 1) // steady.multiplicity,
                               start=boundaries[0], end=boundaries[-1])


def unsteady_averages(boundaries: list[Boundary]) -> tuple[dict[str, float], dict[str, float],
                                                             int]:
    """Weighted averages over the second half of a run that never met the steady criterion.

    For quasi-periodic, chaotic, intermittent or slowly drifting motion: ``weighted_averages``
    over the second half of the cycles. The one-sigma uncertainty covers what the half showed:
    the larger of its difference from the same average over the last quarter (which converges
    more slowly, so the estimate errs high) and the standard error of the means of its four
    quarters (the spread of bursts that the weighting cannot average away).
    Returns (averages, uncertainty, cycles averaged).
    """
    ncycles = len(boundaries) - 1
    half = boundaries[ncycles // 2:]
    quarter = boundaries[ncycles - max((ncycles - ncycles // 2) // 2, 1):]
    averages = weighted_averages(half)
    check = weighted_averages(quarter)
    parts = _quarter_means(half)
    spread = {}
    for k in SUMMARY_KEYS:
        sigma = float(np.std([p[k] for p in parts], ddof=1) / 2.0) if len(parts) == 4 else 0.0
        spread[k] = max(float(abs(averages[k] - check[k])), sigma)
    return averages, spread, len(half) - 1


def _quarter_means(boundaries: list[Boundary]) -> list[dict[str, float]]:
    """Window averages over four equal runs of cycles (none if fewer than four cycles)."""
    n = len(boundaries) - 1
    if n < 4:
        return []
    cut = [round(i * n / 4) for i in range(5)]
    return [window_averages(boundaries[a], boundaries[b]) for a, b in zip(cut, cut[1:],
                                                                          strict=False)]


def regime(boundaries: list[Boundary], key: str) -> str:
    """What a run that never became steady did in its second half: ``drifting`` if the means
    of its quarters of ``key`` change monotonically by more than their scatter, else
    ``irregular`` (intermittent, chaotic or quasi-periodic with a period beyond the search)."""
    parts = [p[key] for p in _quarter_means(boundaries[(len(boundaries) - 1) // 2:])]
    if len(parts) < 4:
        return "irregular"
    steps = np.diff(parts)
    monotonic = bool(np.all(steps > 0) or np.all(steps < 0))
    return "drifting" if monotonic and abs(parts[-1] - parts[0]) > 2 * np.std(steps) else \
        "irregular"
