"""The orientation map: one controlled-rate flow curve per shear angle theta, what each gives
(plateaus, anomaly, stress extrema) and the fcc2 extrema refined between grid points.

Units: stress 3 eps psi^2/a^2, rates 3 eps psi^2/(eta_s a^2), viscosity eta_s, theta in degrees.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from colloidkit.analysis.rheology import has_anomaly, plateau, refine_extremum
from colloidkit_studies import polycrystal as pc
from colloidkit_studies.beyond.scene import FCC2, Settings, cached_run, scene, sigma, usable


@dataclass
class Orientation:
    """One theta's flow curve from the map and what it gives."""

    theta: float
    rates: np.ndarray
    stresses: np.ndarray
    sigmas: np.ndarray
    steady: np.ndarray
    runs: list[dict] = field(default_factory=list)

    @property
    def grain(self) -> pc.Grain:
        return pc.Grain.from_samples(self.rates, self.stresses, f"theta={self.theta:g}")

    def numbers(self) -> dict[str, Any]:
        eta = self.stresses / self.rates
        lo, hi = plateau(self.rates, eta, "low", tol=0.05), plateau(self.rates, eta, "high",
                                                                    tol=0.03)
        out: dict[str, Any] = {
            "theta": self.theta, "points": int(self.rates.size),
            "unsteady_points": int((~self.steady).sum()),
            "period_exact": all(r.get("period_exact", True) for r in self.runs),
            "eta0": lo.viscosity if lo else None, "eta0_points": lo.points if lo else 0,
            "eta_inf": hi.viscosity if hi else None, "eta_inf_points": hi.points if hi else 0,
            "anomaly": has_anomaly(self.rates, self.stresses),
            "wall_time_s": float(sum(r.get("wall_time_s") or 0.0 for r in self.runs)),
        }
        jump = self.grain.jump() if self.rates.size >= 2 else None
        if jump is not None:
            i1 = int(np.argmin(abs(self.rates - jump.rate1)))
            i2 = int(np.argmin(abs(self.rates - jump.rate2)))
            out.update(tau1=jump.tau1, rate1=jump.rate1, tau1_sigma=float(self.sigmas[i1]),
                       tau2=jump.tau2, rate2=jump.rate2, tau2_sigma=float(self.sigmas[i2]),
                       jump=jump.ratio, extrema_resolved=jump.resolved,
                       rate1_bracket=_bracket(self.rates, i1),
                       rate2_bracket=_bracket(self.rates, i2))
        return out


def _bracket(rates: np.ndarray, i: int) -> list[float]:
    return [float(rates[max(i - 1, 0)]), float(rates[min(i + 1, len(rates) - 1)])]


def orientations(results: list[dict], angles: tuple[float, ...]) -> list[Orientation]:
    """Group the map's runs by theta; keep flowing runs with a viscosity (steady or not)."""
    found = []
    for theta in angles:
        runs = sorted((r["summary"] for r in results
                       if r["values"]["lattice.shear_angle"] == theta and usable(r["summary"])),
                      key=lambda s: s["shear_rate"])
        found.append(Orientation(
            theta, np.array([s["shear_rate"] for s in runs]),
            np.array([s["shear_stress"] for s in runs]),
            np.array([sigma(s, "shear_stress") for s in runs]),
            np.array([bool(s.get("steady")) for s in runs], bool), runs))
    return found


def with_samples(o: Orientation, samples: list[dict]) -> Orientation:
    """``o`` with extra runs (``rate``, ``stress``, ``stress_sigma``, ``steady``) merged in."""
    if not samples:
        return o
    rates = np.concatenate([o.rates, [x["rate"] for x in samples]])
    order = np.argsort(rates)
    return Orientation(o.theta, rates[order],
                       np.concatenate([o.stresses, [x["stress"] for x in samples]])[order],
                       np.concatenate([o.sigmas, [x["stress_sigma"] for x in samples]])[order],
                       np.concatenate([o.steady, [x["steady"] for x in samples]])[order],
                       o.runs)


def angular_ranges(thetas: list[float], flags: list[bool]) -> list[list[float]]:
    """Runs of consecutive grid angles where ``flags`` holds, as [first, last]."""
    ranges: list[list[float]] = []
    previous = False
    for theta, flag in zip(thetas, flags, strict=True):
        if flag and previous:
            ranges[-1][1] = theta
        elif flag:
            ranges.append([theta, theta])
        previous = flag
    return ranges


def refine_fcc2(out: Path, s: Settings, orient30: Orientation) -> dict[str, Any]:
    """tau1*, tau2* of the fcc2 controlled-rate curve: the grid's, refined by golden-section
    search in the rate between the neighbouring grid points (full mode)."""
    jump = orient30.grain.jump() if orient30.rates.size >= 2 else None
    if jump is None:
        return {"note": "no stress maximum and minimum on the fcc2 curve"}
    found: dict[str, Any] = {"tau1": jump.tau1, "rate1": jump.rate1, "tau2": jump.tau2,
                             "rate2": jump.rate2, "how": "grid points", "runs": 0}
    r = orient30.rates
    found["jump"] = jump.ratio
    if not (s.refine_extrema and jump.resolved):
        return found

    done: dict[float, dict] = {}

    def stress_at(rate: float) -> float:
        if rate in r:  # a grid point: the map has it
            return float(orient30.stresses[np.searchsorted(r, rate)])
        done[rate] = cached_run(out / "refine", scene(s, FCC2, shear_rate=rate))
        return done[rate]["shear_stress"] if usable(done[rate]) else math.nan

    for kind, key in (("max", "1"), ("min", "2")):
        i = int(np.argmin(abs(r - found[f"rate{key}"])))
        rate, value, _ = refine_extremum(stress_at, r[i - 1], r[i], r[i + 1], kind,
                                         rel_tol=0.05)
        found[f"tau{key}"], found[f"rate{key}"] = value, rate
        found[f"tau{key}_sigma"] = (sigma(done[rate], "shear_stress") if rate in done
                                    else float(orient30.sigmas[i]))
        found[f"rate{key}_bracket"] = [float(r[i - 1]), float(r[i + 1])]
    found.update(how="golden-section search in log(rate), 5% bracket", runs=len(done),
                 wall_time_s=sum(d.get("wall_time_s") or 0.0 for d in done.values()),
                 samples=[{"rate": rate, "stress": d["shear_stress"],
                           "stress_sigma": sigma(d, "shear_stress"),
                           "steady": bool(d.get("steady")), "config_hash": d.get("config_hash")}
                          for rate, d in sorted(done.items()) if usable(d)])
    found["jump"] = (found["tau1"] / found["rate1"]) / (found["tau2"] / found["rate2"])
    return found

