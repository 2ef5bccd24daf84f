"""Cycle averages and steady-state detection from the time integrals carried in the ODE state.

A *cycle* is one lattice period in strain. Boundaries are (t, Q, V) at strain k * gamma_p, where
Q holds the time integrals named in ``colloidkit.simulation.QUADRATURES``. Averages over whole
cycles come from differences of Q, so they are as accurate as the integration.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from colloidkit.simulation import QUADRATURES

_I = {name: i for i, name in enumerate(QUADRATURES)}
SUMMARY_KEYS = ("shear_rate", "shear_stress", "viscosity", "viscosity_hydrodynamic",
                "viscosity_electrostatic", "N1", "N2", "work_rate", "dissipation_rate",
                "energy_balance_error")


@dataclass(frozen=True)
class Boundary:
    """State at a cycle boundary: time, time integrals Q, and stored energy V."""

    t: float
    q: np.ndarray
    energy: float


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
    """Averages over the last ``blocks`` blocks of ``multiplicity`` cycles each."""

    averages: dict[str, float]
    uncertainty: dict[str, float]
    multiplicity: int
    blocks: int
    start: Boundary
    end: Boundary


#: Keys compared on a common scale: max(|N1|, |N2|, NORMAL_FLOOR |shear stress|) of the block
#: means. Either may cross zero; at high rates both are residual means of oscillations whose
#: amplitude is ~ the shear stress, known no better than a small fraction of it.
NORMAL_KEYS = ("N1", "N2")
NORMAL_FLOOR = 0.01


def steady_state(boundaries: list[Boundary], blocks: int, tol: float,
                 keys: str | Sequence[str], transient: int = 1,
                 max_multiplicity: int = 1) -> SteadyState | None:
    """Steady periodic state if the last ``blocks`` blocks each agree with their predecessor.

    A block is ``m`` consecutive cycles, m = 1, 2, ... ``max_multiplicity``, smallest first:
    m = 2 catches period doubling (a zig and a zag that are mirror images), larger m the slow
    modulations of the lateral motion whose period spans many lattice periods; averaging over
    whole blocks removes them. ``keys`` (SUMMARY_KEYS names) are the quantities compared;
    agreement means |b_j - b_{j-1}| <= tol * scale, the scale being |mean| of that key, or
    for the normal stress differences max(|N1|, |N2|, NORMAL_FLOOR * |shear stress|). The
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
        start, end = boundaries[idx[1]], boundaries[idx[-1]]
        averages = window_averages(start, end)
        smooth = weighted_averages(boundaries[idx[0]:])
        unc = {}
        for k in SUMMARY_KEYS:
            x = np.array([v[k] for v in vals[1:]])
            spread = float(x.std(ddof=1) / np.sqrt(len(x))) if len(x) > 1 else 0.0
            unc[k] = max(spread, float(abs(x.mean() - vals[0][k])),
                         float(abs(smooth[k] - averages[k])))
        return SteadyState(averages, unc, m, blocks, start, end)
    return None


def _agree(vals: list[dict[str, float]], key: str, tol: float) -> bool:
    """Successive block values of ``key`` within tol of its scale (see ``steady_state``)."""
    series = np.array([v[key] for v in vals])

    def mean(k: str) -> float:
        return abs(float(np.mean([v[k] for v in vals[1:]])))

    if key in NORMAL_KEYS:
        scale = max(*(mean(k) for k in NORMAL_KEYS), NORMAL_FLOOR * mean("shear_stress"))
    else:
        scale = mean(key)
    scale = max(scale, 1e-300)
    return bool(np.max(np.abs(np.diff(series))) <= tol * scale)


def unsteady_averages(boundaries: list[Boundary]) -> tuple[dict[str, float], dict[str, float],
                                                             int]:
    """Weighted averages over the second half of a run that never met the steady criterion.

    For quasi-periodic, chaotic or slowly drifting motion: ``weighted_averages`` over the second
    half of the cycles; the one-sigma uncertainty is its difference from the same average over
    the last quarter (which converges more slowly, so the estimate errs high).
    Returns (averages, uncertainty, cycles averaged).
    """
    ncycles = len(boundaries) - 1
    half = boundaries[ncycles // 2:]
    quarter = boundaries[ncycles - max((ncycles - ncycles // 2) // 2, 1):]
    averages = weighted_averages(half)
    check = weighted_averages(quarter)
    spread = {k: float(abs(averages[k] - check[k])) for k in SUMMARY_KEYS}
    return averages, spread, len(half) - 1
