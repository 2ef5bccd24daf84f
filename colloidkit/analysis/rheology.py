"""Reading a flow curve: plateau viscosities, shear-thinning bounds, stress extrema.

Pure functions of (shear rate, shear stress or viscosity) arrays sorted by rate; the one that
refines an extremum takes a callable that runs a simulation at a given rate.

Rules (stated, not tuned):
- plateau: the viscosity at the low (or high) end of the curve, averaged over the run of
  consecutive points whose viscosity stays within ``tol`` (relative) of the end point; at least
  ``min_points`` points, else no plateau.
- shear-thinning bounds (bcc, fcc1): the rates where the viscosity has fallen by ``fraction`` and
  by 1 - ``fraction`` of the way from eta0 to eta_inf, by log-log interpolation.
- stress extrema (fcc2): an interior local maximum of the stress followed by a local minimum.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Plateau:
    viscosity: float
    points: int
    rates: tuple[float, float]


def plateau(rates: np.ndarray, viscosities: np.ndarray, side: str, tol: float = 0.05,
            min_points: int = 2) -> Plateau | None:
    """Low-rate (``side='low'``) or high-rate (``'high'``) plateau viscosity, or None."""
    r, eta = np.asarray(rates, float), np.asarray(viscosities, float)
    order = np.argsort(r) if side == "low" else np.argsort(r)[::-1]
    r, eta = r[order], eta[order]
    n = 1
    while n < len(eta) and abs(eta[n] - eta[0]) <= tol * abs(eta[0]):
        n += 1
    if n < min_points:
        return None
    lo, hi = sorted((float(r[0]), float(r[n - 1])))
    return Plateau(float(np.mean(eta[:n])), n, (lo, hi))


def _crossing(rates: np.ndarray, values: np.ndarray, level: float) -> float | None:
    """First rate where ``values`` crosses ``level``, log-log interpolated."""
    lr, lv = np.log(rates), np.log(values)
    target = math.log(level)
    for i in range(len(lr) - 1):
        a, b = lv[i] - target, lv[i + 1] - target
        if a == 0.0:
            return float(rates[i])
        if a * b < 0.0:
            return float(math.exp(lr[i] + (lr[i + 1] - lr[i]) * a / (a - b)))
    return None


def shear_thinning_bounds(rates: np.ndarray, viscosities: np.ndarray, eta0: float,
                          eta_inf: float, fraction: float = 0.1
                          ) -> tuple[float | None, float | None]:
    """(start, end) rates of shear thinning: eta = eta0 - f (eta0 - eta_inf), eta_inf + f(...)."""
    order = np.argsort(rates)
    r, eta = np.asarray(rates, float)[order], np.asarray(viscosities, float)[order]
    drop = eta0 - eta_inf
    return (_crossing(r, eta, eta0 - fraction * drop),
            _crossing(r, eta, eta_inf + fraction * drop))


@dataclass(frozen=True)
class Extrema:
    """Indices (into the rate-sorted arrays) of the stress maximum and the following minimum."""

    i_max: int
    i_min: int


def stress_extrema(rates: np.ndarray, stresses: np.ndarray) -> Extrema | None:
    """The first interior stress maximum and the minimum after it; None for a monotonic curve."""
    order = np.argsort(rates)
    tau = np.asarray(stresses, float)[order]
    for i in range(1, len(tau) - 1):
        if tau[i] >= tau[i - 1] and tau[i] > tau[i + 1]:
            j = i + 1
            while j + 1 < len(tau) and tau[j + 1] < tau[j]:
                j += 1
            if j + 1 < len(tau) or j > i:
                return Extrema(int(order[i]), int(order[j]))
    return None


def has_anomaly(rates: np.ndarray, stresses: np.ndarray) -> bool:
    """True when the stress decreases anywhere as the rate increases (the paper's anomaly)."""
    order = np.argsort(rates)
    return bool(np.any(np.diff(np.asarray(stresses, float)[order]) < 0.0))


def refine_extremum(stress_at: Callable[[float], float], lo: float, mid: float, hi: float,
                    kind: str, rel_tol: float = 0.02, max_evals: int = 12
                    ) -> tuple[float, float, int]:
    """Golden-section search in log(rate) for the stress max (``kind='max'``) or min.

    ``lo < mid < hi`` must bracket it (mid the best grid point). The curve may jump between
    branches (the fcc2 anomaly); the search then converges on the jump, which is where the
    extremum of the branch is. Returns (rate, stress, evaluations).
    """
    sign = -1.0 if kind == "max" else 1.0
    cache: dict[float, float] = {}

    def f(log_rate: float) -> float:
        if log_rate not in cache:
            cache[log_rate] = sign * stress_at(math.exp(log_rate))
        return cache[log_rate]

    g = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = math.log(lo), math.log(hi)
    c, d = b - g * (b - a), a + g * (b - a)
    while b - a > math.log1p(rel_tol) and len(cache) < max_evals:
        if f(c) < f(d):
            b, d = d, c
            c = b - g * (b - a)
        else:
            a, c = c, d
            d = a + g * (b - a)
    best = min(cache, key=cache.get)
    if math.log(mid) not in cache and sign * stress_at(mid) < cache[best]:
        return mid, stress_at(mid), len(cache) + 1
    return math.exp(best), sign * cache[best], len(cache)
