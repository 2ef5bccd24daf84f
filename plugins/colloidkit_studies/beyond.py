"""``colloidkit beyond``: the paper's model beyond its three orientations (issue 7).

Scene (full mode): fcc (111) layers (``lattice.kind: fcc111``) at phi = 0.33, kappa = 2, full
Stokesian dynamics (lubrication cutoff 4, Ewald tolerance 1e-8), base constraint.

1. Orientation map: controlled-rate flow curves for shear angles theta on [-30, 30] (the distinct
   scenes: 0 = fcc1, 30 = fcc2, -30 = fcc2 sheared backwards) x shear rates; per theta the
   plateaus eta0, eta_inf, whether the stress falls anywhere, and its extrema (tau1*, rate1*,
   tau2*, rate2*). General angles average over nominal cycles (``period_exact: false``).
2. Polycrystal: equal-rate (Voigt) and equal-stress (Reuss) curves of a random in-plane
   orientation from the map (``colloidkit_studies.polycrystal``), their viscosity jumps, and
   the fraction of fcc2 grains in an fcc1/fcc2 mixture whose jump equals the experimental one.
3. Hysteresis: controlled-stress sweeps of fcc2 (theta = 30) up and down in stress, each run
   starting from the previous run's final lattice, from below tau2* to above the static yield
   stress (computed, ``colloidkit.workflows.properties``); where the shear rate jumps, refined by
   bisection, beside tau1*, tau2* of the controlled-rate curve (refined by golden section).

``--quick`` (CI) uses far-field hydrodynamics, 3 angles, 4 rates and few cycles: its numbers
check the pipeline, not the physics. Every sweep is resumable (config-hash keyed). Units: stress
3 eps psi^2/a^2, rates 3 eps psi^2/(eta_s a^2), viscosity eta_s. The paper's numbers
(``plugins/colloidkit_studies/reference/paper_tables.yaml``) appear only beside the
computed ones in the report.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
import os
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from colloidkit import __version__
from colloidkit.analysis.rheology import has_anomaly, plateau, refine_extremum
from colloidkit.config import apply_settings, parse_config
from colloidkit.io.files import write_json, write_run, write_text
from colloidkit_studies import polycrystal as pc
from colloidkit_studies.reference import paper_tables, table_ii_row

STOKESIAN = {"kind": "stokesian", "lubrication_cutoff": 4.0, "ewald_tol": 1e-8}
#: About three rates a decade from 3e-4 to 1, denser (ratio 1.25) over 1e-3 - 5e-3, where this
#: model's fcc2 anomaly lies (below the paper's 3.3e-3 - 5.5e-3, docs/beyond.md).
FULL_RATES = (3e-4, 6e-4, 1e-3, 1.25e-3, 1.6e-3, 2e-3, 2.5e-3, 3.2e-3, 4e-3, 5e-3, 7e-3, 1e-2,
              2e-2, 5e-2, 0.1, 0.2, 0.5, 1.0)
FCC1, FCC2 = 0.0, 30.0
#: Shear-rate factor above which consecutive controlled-stress runs count as a jump.
JUMP_FACTOR = 3.0
#: The controlled-stress sweeps reach this multiple of the static yield stress.
STRESS_TOP = 4.0
#: |rate| floor of a lattice at rest (its rate is below the runner's rest threshold).
REST_RATE = 1e-12


@dataclass(frozen=True)
class Settings:
    """What one mode computes (angles in degrees)."""

    angles: tuple[float, ...]
    rates: tuple[float, ...]
    hydrodynamics: dict[str, Any]
    run: dict[str, Any]
    integrator: dict[str, Any]
    stress_points: int
    refine_extrema: bool
    bisect_steps: int
    yield_rel_tol: float
    mc_samples: int


#: Every 10 degrees, every 5 within 10 of +-30 and 27.5, 29 on both sides (the anomaly is at
#: +-30 only on the 5-degree grid). Runs at general angles average over nominal cycles and go to
#: run.max_cycles, which makes them the costly ones.
FULL_ANGLES = (-30.0, -29.0, -27.5, -25.0, -20.0, -10.0, 0.0, 10.0, 20.0, 25.0, 27.5, 29.0, 30.0)
FULL = Settings(FULL_ANGLES, FULL_RATES, STOKESIAN,
                {"max_cycles": 150}, {"kind": "auto", "rtol": 1e-7, "atol": 1e-10}, 16, True, 8,
                2e-3, 100)
QUICK = Settings((-30.0, 0.0, 30.0), (1e-3, 1.5e-3, 3e-3, 0.1), {"kind": "far_field"},
                 {"max_cycles": 12, "cycles": 2, "steady_tol": 1e-2},
                 {"kind": "auto", "rtol": 1e-6, "atol": 1e-9}, 5, False, 0, 2e-2, 10)


def settings_for(quick: bool, hydrodynamics: str | None = None) -> Settings:
    """FULL or QUICK, optionally with another hydrodynamics kind (stokesian gets STOKESIAN)."""
    s = QUICK if quick else FULL
    if hydrodynamics is None:
        return s
    hydro = STOKESIAN if hydrodynamics == "stokesian" else {"kind": hydrodynamics}
    return dataclasses.replace(s, hydrodynamics=hydro)


def scene(s: Settings, theta: float, **flow: float) -> dict[str, Any]:
    """Config mapping of the fcc111 scene at ``theta`` with flow ``shear_rate=`` or
    ``shear_stress=``."""
    mode = "rate" if "shear_rate" in flow else "stress"
    return {
        "lattice": {"kind": "fcc111", "phi": 0.33, "perturbation": 1e-3, "seed": 1,
                    "shear_angle": float(theta)},
        "potential": {"kind": "debye_huckel", "kappa": 2.0},
        "hydrodynamics": copy.deepcopy(s.hydrodynamics),
        "constraint": {"kind": "base"},
        "flow": {"mode": mode, **{k: float(v) for k, v in flow.items()}},
        "integrator": dict(s.integrator),
        "run": dict(s.run),
        "output": {"timeseries": False},
    }


def _sweep(out: Path, name: str, base: dict, axes: dict, workers: int | None,
           continuation: str = "none") -> list[dict]:
    from colloidkit.workflows.sweep import run_sweep

    path = out / "sweeps" / f"{name}.yaml"
    data = {"base": base, "axes": axes, "out": f"../{name}", "continuation": continuation}
    write_text(path, yaml.safe_dump(data))
    _, results = run_sweep(path, workers=workers, progress=False)
    return results


def _usable(summary: dict) -> bool:
    return ("failed" not in summary and summary.get("flowing", False)
            and summary.get("viscosity") is not None and (summary.get("shear_stress") or 0) > 0)


def _sigma(summary: dict, key: str) -> float:
    value = (summary.get("uncertainty") or {}).get(key)
    return float(value) if value is not None else 0.0


# ----------------------------------------------------------------------------- the map ---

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
                       if r["values"]["lattice.shear_angle"] == theta and _usable(r["summary"])),
                      key=lambda s: s["shear_rate"])
        found.append(Orientation(
            theta, np.array([s["shear_rate"] for s in runs]),
            np.array([s["shear_stress"] for s in runs]),
            np.array([_sigma(s, "shear_stress") for s in runs]),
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


# ------------------------------------------------------------------------- polycrystal ---

def _perturbed(grains: list[pc.Grain], sigmas: list[np.ndarray],
               rng: np.random.Generator) -> list[pc.Grain]:
    return [pc.Grain.from_samples(g.rates, g.stresses + s * rng.standard_normal(s.size), g.label)
            for g, s in zip(grains, sigmas, strict=True)]


def _mc_sigma(fn: Callable[[list[pc.Grain]], float | None], grains: list[pc.Grain],
              sigmas: list[np.ndarray], samples: int) -> float | None:
    """One-sigma spread of ``fn`` over grains resampled with their runs' stress uncertainties."""
    rng = np.random.default_rng(7)
    values = [fn(_perturbed(grains, sigmas, rng)) for _ in range(samples)]
    values = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.std(values, ddof=1)) if len(values) > 1 else None


def _ratio(jump: pc.Jump | None) -> float | None:
    return None if jump is None else jump.ratio


def _jump_dict(jump: pc.Jump | None, sigma: float | None) -> dict[str, Any] | None:
    if jump is None:
        return None
    return {"tau1": jump.tau1, "rate1": jump.rate1, "eta1": jump.eta1, "tau2": jump.tau2,
            "rate2": jump.rate2, "eta2": jump.eta2, "jump": jump.ratio, "jump_sigma": sigma,
            "resolved": jump.resolved}


def _ordering(cmp: pc.BoundComparison, mask: np.ndarray) -> dict[str, Any]:
    """How often eta_R <= eta_V holds on the comparable points selected by ``mask``."""
    use = mask & np.isfinite(cmp.voigt_viscosity)
    ratio = cmp.reuss_viscosity[use] / cmp.voigt_viscosity[use]
    return {"points": int(use.sum()), "reuss_le_voigt": int(cmp.reuss_le_voigt[use].sum()),
            "max_ratio_reuss_over_voigt": float(ratio.max()) if ratio.size else None}


def polycrystal(orients: list[Orientation], target: float, samples: int,
                fcc2_grid: Orientation | None = None) -> dict[str, Any]:
    """Voigt and Reuss curves and jumps of a random orientation; fcc1/fcc2 mixture fractions
    (also with ``fcc2_grid``, the fcc2 curve without its refinement runs, when given)."""
    use = [o for o in orients if o.rates.size >= 2]
    grains = [o.grain for o in use]
    sigmas = [o.sigmas for o in use]
    weights = pc.orientation_weights([o.theta for o in use])
    rates = np.unique(np.concatenate([o.rates for o in use]))
    stress_matrix = np.vstack([g.stress(rates) for g in grains])
    tau_v = pc.voigt(stress_matrix, weights)
    sig_v = np.sqrt((weights[:, None] ** 2 * np.vstack(
        [np.interp(rates, o.rates, o.sigmas) for o in use]) ** 2).sum(axis=0))
    lo = max(float(g.stresses.min()) for g in grains)
    hi = min(float(g.stresses.max()) for g in grains)
    out: dict[str, Any] = {
        "angles": [o.theta for o in use], "weights": weights.tolist(),
        "voigt": {"rates": rates.tolist(), "stress": tau_v.tolist(), "stress_sigma": sig_v.tolist(),
                  "viscosity": (tau_v / rates).tolist()},
    }
    vj = pc.voigt_jump(grains, weights)
    rj = pc.reuss_jump(grains, weights)
    out["voigt_jump"] = _jump_dict(vj, _mc_sigma(
        lambda gs: _ratio(pc.voigt_jump(gs, weights)), grains, sigmas, samples) if vj else None)
    out["reuss_jump"] = _jump_dict(rj, _mc_sigma(
        lambda gs: _ratio(pc.reuss_jump(gs, weights)), grains, sigmas, samples) if rj else None)
    checks = []
    if hi > lo:
        stresses = np.geomspace(lo, hi, 300)
        curves = {}
        for sweep in ("up", "down"):
            curve = curves[sweep] = pc.reuss(grains, weights, stresses, sweep)
            cmp = pc.reuss_vs_voigt(grains, weights, curve)
            out[f"reuss_{sweep}"] = {"stress": stresses.tolist(), "rate": curve.rates.tolist(),
                                     "viscosity": curve.viscosities.tolist(),
                                     "extrapolated": curve.extrapolated.tolist()}
            checks.append({"sweep": sweep, **_ordering(cmp, np.ones(cmp.rates.shape, bool)),
                           "single_valued": _ordering(cmp, cmp.single_valued)})
        both = ~curves["up"].extrapolated & ~curves["down"].extrapolated
        ratio = np.where(both, curves["up"].viscosities / curves["down"].viscosities, np.nan)
        if np.isfinite(ratio).any():
            k = int(np.nanargmax(ratio))
            out["reuss_branch_ratio"] = {"max": float(ratio[k]), "stress": float(stresses[k])}
    out["reuss_stress_range"] = [lo, hi]
    out["reuss_vs_voigt"] = checks
    by_theta = {o.theta: o for o in use}
    if FCC1 in by_theta and FCC2 in by_theta:
        out["mixture"] = mixture(by_theta[FCC1], by_theta[FCC2], target, samples)
        if fcc2_grid is not None and fcc2_grid.rates.size != by_theta[FCC2].rates.size:
            out["mixture_grid_only"] = mixture(by_theta[FCC1], fcc2_grid, target, 0)
    return out


def mixture(fcc1: Orientation, fcc2: Orientation, target: float,
            samples: int) -> dict[str, Any]:
    """fcc2 fraction of an fcc1/fcc2 mixture whose jump is ``target``, under both bounds, and the
    paper's recipe (target / fcc2's own jump); ``samples`` > 1: Monte-Carlo one sigma."""
    g1, g2 = fcc1.grain, fcc2.grain
    out: dict[str, Any] = {}
    for bound in ("voigt", "reuss"):
        res = pc.mixture_fraction(g1, g2, target, bound)

        def fraction(gs: list[pc.Grain], b: str = bound) -> float | None:
            return pc.mixture_fraction(gs[0], gs[1], target, b).fraction

        sigma = (_mc_sigma(fraction, [g1, g2], [fcc1.sigmas, fcc2.sigmas], samples // 4)
                 if res.fraction is not None and samples >= 8 else None)
        out[bound] = {"target": target, "fraction": res.fraction, "fraction_sigma": sigma,
                      "reason": res.reason, "jump_range": list(res.ratio_range),
                      "monotonic": res.monotonic, "jump": _jump_dict(res.jump, None)}
    j2 = g2.jump()
    out["paper_recipe"] = {"fraction": target / j2.ratio if j2 else None, "fcc2_jump":
                           j2.ratio if j2 else None,
                           "note": "the paper's estimate: experimental jump / simulated fcc2 jump"}
    return out


# -------------------------------------------------------------------------- hysteresis ---

def _yield_task(scene_data: dict, rel_tol: float) -> dict[str, Any]:
    """Static yield stress of a scene (run in a worker process)."""
    from colloidkit.workflows.properties import yield_stress

    t0 = time.perf_counter()
    ys = yield_stress(parse_config(scene_data), rel_tol=rel_tol)
    return {"yield_stress": ys.yield_stress, "lower": ys.lower, "upper": ys.upper,
            "half_width": (ys.upper - ys.lower) / 2, "runs": ys.runs, "rel_tol": rel_tol,
            "wall_time_s": time.perf_counter() - t0,
            "config_hash": parse_config(scene_data).hash()}


def _cached_run(cache: Path, scene_data: dict, lattice0: list | None = None) -> dict:
    """Run a scene (from ``lattice0`` if given) once; later calls read its summary back."""
    from colloidkit.engine.runner import RunFailed, run

    config = parse_config(scene_data)
    tag = config.hash() + ("" if lattice0 is None else json.dumps(lattice0))
    rdir = cache / hashlib.sha256(tag.encode()).hexdigest()[:16]
    if (rdir / "summary.json").exists():
        return json.loads((rdir / "summary.json").read_text())
    try:
        res = run(config, lattice0=None if lattice0 is None else np.array(lattice0))
        summary = res.summary
        summary["final_lattice"] = res.final_lattice.tolist()
    except RunFailed as exc:
        summary = {"failed": str(exc), "config_hash": config.hash()}
    write_run(rdir, summary, None, config.resolved(), config.hash())
    return summary


def _rate(summary: dict) -> float:
    return max(abs(summary.get("shear_rate") or 0.0), REST_RATE)


def sweep_points(results: list[dict]) -> list[dict[str, Any]]:
    """The controlled-stress runs of one sweep, in sweep order."""
    points = []
    for r in results:
        s = r["summary"]
        points.append({
            "stress": r["values"]["flow.shear_stress"], "rate": s.get("shear_rate"),
            "rate_sigma": _sigma(s, "shear_rate"), "viscosity": s.get("viscosity"),
            "viscosity_sigma": _sigma(s, "viscosity"), "flowing": bool(s.get("flowing")),
            "steady": bool(s.get("steady")), "failed": s.get("failed"), "key": r["key"],
            "config_hash": s.get("config_hash"), "wall_time_s": s.get("wall_time_s"),
            "final_lattice": s.get("final_lattice")})
    return points


def _factor(a: dict, b: dict) -> float:
    """Shear-rate factor between two runs; infinite between a flowing run and one at rest."""
    if a["flowing"] != b["flowing"]:
        return math.inf
    return math.exp(abs(math.log(_rate(b) / _rate(a))))


def jumps(points: list[dict]) -> list[dict[str, Any]]:
    """Consecutive runs (sweep order) between which the shear rate changes by more than
    JUMP_FACTOR (or the lattice starts or stops), largest first. Pairs at rest are skipped."""
    found = []
    for a, b in zip(points, points[1:], strict=False):
        if a["failed"] or b["failed"] or not (a["flowing"] or b["flowing"]):
            continue
        factor = _factor(a, b)
        if factor > JUMP_FACTOR:
            found.append({"before": a["stress"], "after": b["stress"], "factor": factor,
                          "flowing_before": a["flowing"], "flowing_after": b["flowing"],
                          "rate_before": a["rate"], "rate_after": b["rate"]})
    return sorted(found, key=lambda j: -j["factor"])


def _bisect_task(cache: str, scene_data: dict, jump: dict[str, Any], lattice0: list,
                 steps: int) -> dict[str, Any]:
    """Narrow a jump between stresses ``before`` (state ``lattice0``) and ``after`` by bisection
    in log(stress); each trial starts from the latest pre-jump state. A trial has jumped when it
    flows (or rests) like the post-jump run, or else its log rate is nearer the post-jump one."""
    before, after = jump["before"], jump["after"]
    pre = {"flowing": jump["flowing_before"], "rate": jump["rate_before"]}
    post = {"flowing": jump["flowing_after"], "rate": jump["rate_after"]}
    trials = []
    for _ in range(steps):
        mid = math.sqrt(before * after)
        s = _cached_run(Path(cache), apply_settings(scene_data, {"flow.shear_stress": mid}),
                        lattice0)
        if "failed" in s:
            break
        now = {"flowing": bool(s.get("flowing")), "rate": s.get("shear_rate")}
        if pre["flowing"] != post["flowing"]:
            jumped = now["flowing"] == post["flowing"]
        else:
            lr = math.log(_rate(now))
            jumped = abs(lr - math.log(_rate(post))) < abs(lr - math.log(_rate(pre)))
        trials.append({"stress": mid, **now, "jumped": jumped,
                       "wall_time_s": s.get("wall_time_s")})
        if jumped:
            after = mid
        else:
            before, lattice0, pre = mid, s["final_lattice"], now
    return {"before": before, "after": after, "stress": math.sqrt(before * after),
            "half_width": abs(after - before) / 2, "trials": trials}


def hysteresis(out: Path, s: Settings, orient30: Orientation, yield_data: dict[str, Any],
               workers: int | None) -> dict[str, Any]:
    """Controlled-stress sweeps of fcc2 up and down in stress, from half the grid's tau2* (or
    of its lowest stress) to 1.3 tau_sy and on with the same steps to STRESS_TOP tau_sy, and
    their jumps (the largest bisected)."""
    from colloidkit.workflows.sweep import local_pool

    jump30 = orient30.grain.jump() if orient30.rates.size >= 2 else None
    tau2 = jump30.tau2 if jump30 else float(orient30.stresses.min())
    tau_sy = yield_data["yield_stress"]
    grid = np.geomspace(0.5 * tau2, 1.3 * tau_sy, s.stress_points)
    step = grid[1] / grid[0]  # the same steps on, up to STRESS_TOP tau_sy (the flowing branch)
    extra = grid[-1] * step ** np.arange(1, 1 + int(math.log(STRESS_TOP / 1.3) / math.log(step)))
    stresses = [float(x) for x in np.concatenate([grid, extra])]
    base = scene(s, FCC2, shear_stress=stresses[0])
    axes = {"flow.shear_stress": stresses}
    parallel = (workers or os.cpu_count() or 1) > 1
    with ThreadPoolExecutor(2 if parallel else 1) as pool:
        futures = {d: pool.submit(_sweep, out, f"hysteresis_{d}", base, axes, 1, d)
                   for d in ("up", "down")}
        sweeps = {d: sweep_points(f.result()) for d, f in futures.items()}
    result: dict[str, Any] = {"stresses": stresses, "scene_hash": parse_config(base).hash()}
    found = {d: jumps(p) for d, p in sweeps.items()}
    if s.bisect_steps:
        with local_pool(2 if parallel else 1) as pool:
            tasks = {}
            for d, js in found.items():
                if js:
                    pre = next(p for p in sweeps[d] if p["stress"] == js[0]["before"])
                    tasks[d] = pool.submit(_bisect_task, str(out / "hysteresis_refine"), base,
                                           js[0], pre["final_lattice"], s.bisect_steps)
            for d, fut in tasks.items():
                found[d][0]["bisection"] = fut.result()
    up = {p["stress"]: p for p in sweeps["up"] if p["flowing"] and p["viscosity"]}
    result["both_flowing"] = [
        {"stress": p["stress"], "eta_up": up[p["stress"]]["viscosity"], "eta_down": p["viscosity"],
         "sigma": math.hypot(up[p["stress"]]["viscosity_sigma"], p["viscosity_sigma"])}
        for p in sweeps["down"] if p["flowing"] and p["viscosity"] and p["stress"] in up]
    for d in ("up", "down"):
        for p in sweeps[d]:
            p.pop("final_lattice")
        result[d] = {"points": sweeps[d], "jumps": found[d],
                     "jump": found[d][0] if found[d] else None}
    return result


def jump_stress(j: dict[str, Any] | None) -> tuple[float, float] | None:
    """(stress, half width) of a sweep's jump: the bisection's bracket, else the sweep's."""
    if j is None:
        return None
    if "bisection" in j:
        return j["bisection"]["stress"], j["bisection"]["half_width"]
    return math.sqrt(j["before"] * j["after"]), abs(j["after"] - j["before"]) / 2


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
        done[rate] = _cached_run(out / "refine", scene(s, FCC2, shear_rate=rate))
        return done[rate]["shear_stress"] if _usable(done[rate]) else math.nan

    for kind, key in (("max", "1"), ("min", "2")):
        i = int(np.argmin(abs(r - found[f"rate{key}"])))
        rate, value, _ = refine_extremum(stress_at, r[i - 1], r[i], r[i + 1], kind,
                                         rel_tol=0.05)
        found[f"tau{key}"], found[f"rate{key}"] = value, rate
        found[f"tau{key}_sigma"] = (_sigma(done[rate], "shear_stress") if rate in done
                                    else float(orient30.sigmas[i]))
        found[f"rate{key}_bracket"] = [float(r[i - 1]), float(r[i + 1])]
    found.update(how="golden-section search in log(rate), 5% bracket", runs=len(done),
                 wall_time_s=sum(d.get("wall_time_s") or 0.0 for d in done.values()),
                 samples=[{"rate": rate, "stress": d["shear_stress"],
                           "stress_sigma": _sigma(d, "shear_stress"),
                           "steady": bool(d.get("steady")), "config_hash": d.get("config_hash")}
                          for rate, d in sorted(done.items()) if _usable(d)])
    found["jump"] = (found["tau1"] / found["rate1"]) / (found["tau2"] / found["rate2"])
    return found


# ------------------------------------------------------------------------------ driver ---

def beyond(out: Path, quick: bool = False, workers: int | None = None,
           hydrodynamics: str | None = None, command: str = "colloidkit beyond",
           progress: Callable[[str], None] | None = None) -> Path:
    """Run the three studies, write ``out/beyond.md``, ``out/beyond.json`` and the figures
    (``out/figures``, PNG + CSV); return the report's path."""
    from colloidkit.workflows.sweep import local_pool

    say = progress or (lambda _msg: None)
    s = settings_for(quick, hydrodynamics)
    out = Path(out)
    t_wall, t_cpu = time.perf_counter(), time.process_time()
    yield_cache = out / "yield" / "fcc2.json"
    yield_scene = scene(s, FCC2, shear_rate=0.01)
    say(f"orientation map: {len(s.angles)} angles x {len(s.rates)} rates, "
        f"{s.hydrodynamics['kind']} hydrodynamics; fcc2 yield stress beside it")
    with local_pool(1) as side:
        ys_future = None if yield_cache.exists() else side.submit(_yield_task, yield_scene,
                                                                  s.yield_rel_tol)
        if ys_future is not None:  # kept the moment it is known: a killed study resumes
            ys_future.add_done_callback(lambda f: write_json(yield_cache, f.result()))
        results = _sweep(out, "orientation_map", scene(s, 0.0, shear_rate=s.rates[0]),
                         {"lattice.shear_angle": list(s.angles),
                          "flow.shear_rate": list(s.rates)}, workers)
        if ys_future is not None:
            write_json(yield_cache, ys_future.result())  # (the callback may still be writing)
    yield_data = json.loads(yield_cache.read_text())
    orients = orientations(results, s.angles)
    by_theta = {o.theta: o for o in orients}
    say(f"map done ({len(results)} runs, {time.perf_counter() - t_wall:.0f} s); "
        f"tau_sy(fcc2) = {yield_data['yield_stress']:.4g}")
    say("hysteresis: controlled-stress sweeps up and down"
        + (", fcc2 extrema refined beside them" if s.refine_extrema else ""))
    with ThreadPoolExecutor(1) as background:  # in this process, beside the sweeps' workers
        refining = background.submit(refine_fcc2, out, s, by_theta[FCC2])
        hyst = hysteresis(out, s, by_theta[FCC2], yield_data, workers)
        refined = refining.result()
    say("polycrystal bounds (the fcc2 curve with its refinement runs)")
    text = paper_tables()["text"]["fcc2_viscosity_ratio_at_extrema"]
    fcc2 = with_samples(by_theta[FCC2], refined.get("samples", []))
    poly = polycrystal([fcc2 if o.theta == FCC2 else o for o in orients],
                       float(text["experiment_Chen_1994a"]), s.mc_samples, by_theta[FCC2])
    children = os.times()
    cpu = time.process_time() - t_cpu + children.children_user + children.children_system
    data = {
        "colloidkit_version": __version__, "command": command, "quick": quick,
        "hydrodynamics": s.hydrodynamics, "settings": dataclasses.asdict(s),
        "base_scene": scene(s, 0.0, shear_rate=s.rates[0]),
        "wall_time_s": time.perf_counter() - t_wall, "cpu_time_s": cpu,
        "run_wall_time_s": _run_time(results, hyst, yield_data, refined),
        "orientations": [o.numbers() for o in orients],
        "map_runs": [{"theta": r["values"]["lattice.shear_angle"],
                      "rate": r["values"]["flow.shear_rate"], "key": r["key"],
                      "config_hash": r["summary"].get("config_hash"),
                      "stress": r["summary"].get("shear_stress"),
                      "stress_sigma": _sigma(r["summary"], "shear_stress"),
                      "viscosity": r["summary"].get("viscosity"),
                      "steady": r["summary"].get("steady"), "failed": r["summary"].get("failed"),
                      "wall_time_s": r["summary"].get("wall_time_s")} for r in results],
        "polycrystal": poly, "yield_stress": yield_data, "fcc2_extrema": refined,
        "hysteresis": hyst,
    }
    flags = [n["anomaly"] for n in data["orientations"]]
    data["anomaly_ranges"] = angular_ranges([o.theta for o in orients], flags)
    data["paper"] = _paper_values()
    write_json(out / "beyond.json", data)
    data = json.loads((out / "beyond.json").read_text())  # the figures read what was saved
    path = write_report(out, data, figures(out, data))
    say(f"done in {time.perf_counter() - t_wall:.0f} s")
    return path


def _run_time(results: list[dict], hyst: dict, yield_data: dict, refined: dict) -> float:
    """Sum of the wall times of every run used (resumed runs included)."""
    total = sum(r["summary"].get("wall_time_s") or 0.0 for r in results)
    total += sum(p.get("wall_time_s") or 0.0 for d in ("up", "down")
                 for p in hyst[d]["points"])
    for d in ("up", "down"):
        j = hyst[d]["jump"] or {}
        total += sum(t.get("wall_time_s") or 0.0 for t in j.get("bisection", {}).get("trials", []))
    return total + (yield_data.get("wall_time_s") or 0.0) + (refined.get("wall_time_s") or 0.0)


def _paper_values() -> dict[str, Any]:
    row = table_ii_row("fcc2", 0.33, 2.0)
    text = paper_tables()["text"]
    return {"fcc2": {k: row[k] for k in ("tau_sy", "tau1", "rate1", "tau2", "rate2", "eta_inf")},
            "fcc1": table_ii_row("fcc1", 0.33, 2.0),
            "jump": text["fcc2_viscosity_ratio_at_extrema"],
            "fcc2_fraction": text.get("fcc2_fraction_from_jump")}


# ----------------------------------------------------------------------------- figures ---

def _log_edges(values: np.ndarray) -> np.ndarray:
    """Cell edges geometrically half-way between sorted positive centres."""
    v = np.log(values)
    if v.size == 1:
        return np.exp(v[0] + np.array([-0.5, 0.5]))
    mid = 0.5 * (v[1:] + v[:-1])
    return np.exp(np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]]))


def _cost(data: dict[str, Any]) -> str:
    return (f"Cost: {data['run_wall_time_s']:.0f} s summed over the runs, {data['cpu_time_s']:.0f}"
            f" s CPU and {data['wall_time_s']:.0f} s wall in this invocation (resumed runs are "
            f"read back); colloidkit {data['colloidkit_version']}, "
            f"{data['hydrodynamics']['kind']} hydrodynamics.")


def _map_table(data: dict[str, Any]) -> dict[str, list]:
    runs = data["map_runs"]
    return {k: [r[k] for r in runs] for k in ("theta", "rate", "stress", "stress_sigma",
                                               "viscosity", "steady", "config_hash")}


def _rel_sigma_span(runs: list[dict]) -> str:
    rel = [r["stress_sigma"] / r["stress"] for r in runs if r["stress"]]
    return f"{min(rel):.1e}-{max(rel):.1e}" if rel else "n/a"


def map_figure(data: dict[str, Any]) -> Any:
    """eta(theta, rate) as cells on a log-rate axis, stress extrema marked (Plot)."""
    from colloidkit.plots.figures import Plot, log_ticks, new_figure

    runs = [r for r in data["map_runs"] if r["viscosity"] is not None and not r["failed"]]
    thetas = np.array(sorted({r["theta"] for r in data["map_runs"]}))
    rates = np.array(sorted({r["rate"] for r in data["map_runs"]}))
    grid = np.full((thetas.size, rates.size), np.nan)
    for r in runs:
        grid[np.searchsorted(thetas, r["theta"]), np.searchsorted(rates, r["rate"])] = \
            math.log10(r["viscosity"])
    unsteady = [r for r in runs if not r["steady"]]
    caption = (f"{len(runs)} of {len(data['map_runs'])} runs flowing with a viscosity; "
               f"{len(unsteady)} not steady after run.max_cycles (x: averages of the second half, "
               f"batch-means error). 1 sigma of the stress {_rel_sigma_span(runs)} relative. "
               "Triangles: stress maximum (up) and minimum (down) on the grid. Angles other than "
               "0 and +-30 average over nominal cycles (period_exact false). Rows are the computed "
               "angles, equally high whatever their spacing. " + _cost(data))
    fig, (ax,) = new_figure("Viscosity over shear angle and rate, fcc (111) layers, phi = 0.33, "
                            "kappa = 2", caption, size=(7.4, 5.0))
    row = {t: i for i, t in enumerate(thetas)}  # one row per computed angle, equal heights
    mesh = ax.pcolormesh(_log_edges(rates), np.arange(thetas.size + 1) - 0.5, grid,
                         cmap="viridis", shading="flat")
    fig.colorbar(mesh, ax=ax, label=r"$\log_{10}\,\eta$  [$\eta_s$]")
    for o in data["orientations"]:
        if o.get("rate1") is not None:
            ax.plot(o["rate1"], row[o["theta"]], "^", color="w", mec="k", ms=7)
            ax.plot(o["rate2"], row[o["theta"]], "v", color="w", mec="k", ms=7)
    if unsteady:
        ax.plot([r["rate"] for r in unsteady], [row[r["theta"]] for r in unsteady], "x", color="w",
                ms=4, mew=0.8)
    ax.set_xscale("log")
    ax.set_xlabel(r"shear rate $\dot\gamma$")
    ax.set_yticks(range(thetas.size), [f"{t:g}" for t in thetas])
    ax.set_ylabel(r"$\theta$ [deg], one row per angle  (0 fcc1, 30 fcc2, -30 fcc2 backwards)")
    log_ticks(ax)
    return Plot("orientation_map", fig, _map_table(data))


def _theta_colour(theta: float) -> Any:
    from matplotlib import colormaps

    return colormaps["coolwarm"]((theta + 30.0) / 60.0)


def curves_figure(data: dict[str, Any]) -> Any:
    """Stress vs rate and viscosity vs stress, one curve per theta (Plot)."""
    from colloidkit.plots.figures import Plot, log_ticks, new_figure

    runs = [r for r in data["map_runs"] if r["viscosity"] is not None and not r["failed"]]
    caption = ("Controlled rate; hollow: not steady. Error bars: 1 sigma of the stress "
               f"({_rel_sigma_span(runs)} relative, mostly smaller than the symbols). "
               + _cost(data))
    fig, axes = new_figure("Flow curves per shear angle (blue -30 ... red +30)", caption,
                           ncols=2, size=(9.4, 4.8))
    for theta in sorted({r["theta"] for r in runs}):
        mine = sorted((r for r in runs if r["theta"] == theta), key=lambda r: r["rate"])
        c = _theta_colour(theta)
        x = np.array([r["rate"] for r in mine])
        tau = np.array([r["stress"] for r in mine])
        err = np.array([r["stress_sigma"] for r in mine])
        eta = tau / x
        lw = 2.0 if theta in (FCC1, FCC2, -FCC2) else 0.9
        axes[0].errorbar(x, tau, yerr=err, color=c, lw=lw, label=f"{theta:g}")
        axes[1].plot(tau, eta, color=c, lw=lw)
        hollow = [i for i, r in enumerate(mine) if not r["steady"]]
        for ax, xs, ys in ((axes[0], x, tau), (axes[1], tau, eta)):
            ax.plot(xs, ys, "o", color=c, ms=3)
            ax.plot(xs[hollow], ys[hollow], "o", mfc="white", mec=c, ms=5)
    labels = ((r"shear rate $\dot\gamma$", r"shear stress $\tau$"),
              (r"shear stress $\tau$", r"viscosity $\eta$"))
    for ax, (xl, yl) in zip(axes, labels, strict=True):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.grid(True, which="both", lw=0.3, color="0.85")
        log_ticks(ax)
    axes[0].legend(title=r"$\theta$ [deg]", fontsize=6, ncol=2)
    return Plot("flow_curves", fig, _map_table(data))


def critical_figure(data: dict[str, Any]) -> Any:
    """Critical stresses and the viscosity jump vs theta, paper values at fcc2 (Plot)."""
    from colloidkit.plots.figures import Plot, log_ticks, new_figure

    rows = data["orientations"]
    paper = data["paper"]
    caption = ("Grid values (the extremum lies within one rate step, factor 1.25 in the dense "
               "part, of the point shown); error bars 1 sigma of the run's stress. Stars: this "
               "model's fcc2 tau_sy (bisection) and the refined extrema; grey: the paper's fcc2 "
               "values (Table II). " + _cost(data))
    fig, axes = new_figure("Critical stresses and viscosity jump vs shear angle", caption,
                           ncols=2, size=(9.0, 4.4))
    ax, bx = axes
    theta = np.array([o["theta"] for o in rows])

    def col(key: str) -> np.ndarray:
        return np.array([o.get(key) if o.get(key) is not None else np.nan for o in rows], float)

    ax.errorbar(theta, col("tau1"), yerr=col("tau1_sigma"), fmt="^-", label=r"$\tau_1^*$ (max)")
    ax.errorbar(theta, col("tau2"), yerr=col("tau2_sigma"), fmt="v-", label=r"$\tau_2^*$ (min)")
    ys = data["yield_stress"]
    ax.errorbar([FCC2], [ys["yield_stress"]], yerr=[ys["half_width"]], fmt="*", ms=10,
                color="k", label=r"$\tau_{sy}$ fcc2 (this model)")
    ref = data["fcc2_extrema"]
    if ref.get("runs"):
        ax.plot([FCC2, FCC2], [ref["tau1"], ref["tau2"]], "*", color="tab:red", ms=9,
                label="refined fcc2 extrema")
    p = paper["fcc2"]
    ax.plot([FCC2] * 3, [p["tau1"], p["tau2"], p["tau_sy"]], "o", mfc="none", mec="0.5",
            ms=8, label="paper fcc2")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\theta$ [deg]")
    ax.set_ylabel(r"stress  [$3\epsilon\psi^2/a^2$]")
    ax.legend(fontsize=6.5)
    bx.plot(theta, col("jump"), "o-", label=r"$\eta_1^*/\eta_2^*$ (this model)")
    flat = [o["theta"] for o in rows if not o["anomaly"]]
    bx.plot(flat, [1.0] * len(flat), "o", mfc="none", mec="tab:blue", ms=5,
            label="no stress maximum (no jump)")
    if ref.get("runs"):
        bx.plot([FCC2], [ref["jump"]], "*", color="tab:red", ms=9, label="refined fcc2")
    jump = paper["jump"]
    bx.axhline(jump["experiment_Chen_1994a"], color="0.5", ls="--", label="experiment (Chen)")
    bx.plot([FCC2], [jump["eta1_over_eta2"]], "o", mfc="none", mec="0.5", ms=8,
            label="paper fcc2")
    bx.set_yscale("log")
    bx.set_xlabel(r"$\theta$ [deg]")
    bx.set_ylabel("viscosity jump")
    bx.legend(fontsize=6.5)
    for a in axes:
        log_ticks(a)
    table = {k: col(k).tolist() for k in ("theta", "tau1", "tau1_sigma", "rate1", "tau2",
                                          "tau2_sigma", "rate2", "jump", "eta0", "eta_inf")}
    return Plot("critical_stresses", fig, table)


def polycrystal_figure(data: dict[str, Any]) -> Any:
    """Voigt and Reuss curves beside the single crystals (Plot)."""
    from colloidkit.plots.figures import Plot, log_ticks, new_figure

    poly = data["polycrystal"]
    table: dict[str, list] = {"curve": [], "rate": [], "stress": [], "viscosity": [],
                              "extrapolated": []}

    def add(name: str, rate: list, stress: list, extrap: list | None = None) -> None:
        table["curve"] += [name] * len(rate)
        table["rate"] += list(rate)
        table["stress"] += list(stress)
        table["viscosity"] += [t / r if r else math.inf for r, t in zip(rate, stress,
                                                                        strict=True)]
        table["extrapolated"] += list(extrap or [False] * len(rate))

    vj, rj = poly["voigt_jump"], poly["reuss_jump"]

    def jtext(j: dict | None) -> str:
        if j is None:
            return "none"
        sig = f" +- {j['jump_sigma']:.2g}" if j.get("jump_sigma") else ""
        return f"{j['jump']:.3g}{sig}"

    caption = (f"Random in-plane orientation: {len(poly['angles'])} grains, cell weights. Voigt: "
               "equal rate; Reuss: equal stress, up (low branches up to each grain's tau1*) and "
               "down (high branches down to its tau2*), shown where every grain is inside its "
               f"data. Jumps eta1*/eta2*: Voigt {jtext(vj)}, Reuss {jtext(rj)} (1 sigma from "
               "the runs' stress errors; the rate grid's resolution is not in it). " + _cost(data))
    fig, axes = new_figure("Polycrystal bounds and single crystals", caption, ncols=2,
                           size=(9.4, 4.8))
    runs = [r for r in data["map_runs"] if r["viscosity"] is not None and not r["failed"]]
    for theta in sorted({r["theta"] for r in runs}):
        mine = sorted((r for r in runs if r["theta"] == theta), key=lambda r: r["rate"])
        x, tau = [r["rate"] for r in mine], [r["stress"] for r in mine]
        special = {FCC1: ("tab:blue", "fcc1 (0)"), FCC2: ("tab:red", "fcc2 (30)")}
        c, label = special.get(theta, ("0.75", None))
        for ax, xs, ys in ((axes[0], x, tau), (axes[1], tau, np.divide(tau, x))):
            ax.plot(xs, ys, color=c, lw=1.6 if label else 0.7, label=label)
        add(f"theta={theta:g}", x, tau)
    v = poly["voigt"]
    for ax, xs, ys in ((axes[0], v["rates"], v["stress"]),
                       (axes[1], v["stress"], v["viscosity"])):
        ax.plot(xs, ys, color="k", lw=2, label="Voigt (equal rate)")
    add("voigt", v["rates"], v["stress"])
    for sweep, ls in (("up", "-"), ("down", "--")):
        cur = poly.get(f"reuss_{sweep}")
        if not cur:
            continue
        ok = ~np.array(cur["extrapolated"]) & (np.array(cur["rate"]) > 0)
        tau, rate = np.array(cur["stress"])[ok], np.array(cur["rate"])[ok]
        for ax, xs, ys in ((axes[0], rate, tau), (axes[1], tau, tau / rate)):
            ax.plot(xs, ys, color="tab:orange", ls=ls, lw=1.6, label=f"Reuss {sweep}")
        add(f"reuss_{sweep}", cur["rate"], cur["stress"], cur["extrapolated"])
    labels = ((r"(mean) shear rate $\dot\gamma$", r"shear stress $\tau$"),
              (r"shear stress $\tau$", r"viscosity $\eta$"))
    for ax, (xl, yl) in zip(axes, labels, strict=True):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.grid(True, which="both", lw=0.3, color="0.85")
        log_ticks(ax)
    axes[1].legend(fontsize=6.5)
    return Plot("polycrystal", fig, table)


def hysteresis_figure(data: dict[str, Any]) -> Any:
    """Viscosity vs stress of the up and down controlled-stress sweeps of fcc2 (Plot)."""
    from colloidkit.plots.figures import Plot, log_ticks, new_figure

    hyst = data["hysteresis"]
    table: dict[str, list] = {"sweep": [], "stress": [], "rate": [], "rate_sigma": [],
                              "viscosity": [], "viscosity_sigma": [], "flowing": [],
                              "steady": [], "config_hash": []}
    ref, ys = data["fcc2_extrema"], data["yield_stress"]
    points = [p for d in ("up", "down") for p in hyst[d]["points"]]
    rest = sum(not p["flowing"] for p in points)
    caption = (f"Controlled stress, fcc2, each run from the previous run's final lattice; "
               f"{rest} runs at rest (x at the top, up above down: no flow). Error bars 1 sigma. "
               "Grey: the controlled-rate fcc2 curve of the map; dotted: its tau1*, tau2* "
               f"({ref.get('how', 'grid')}); dash-dot: tau_sy = {ys['yield_stress']:.4g} +- "
               f"{ys['half_width']:.1g} (bisection, {ys['runs']} runs). Coloured bands: the jump "
               "brackets (bisection where done). " + _cost(data))
    fig, (ax,) = new_figure("Hysteresis of fcc2 under controlled stress: sweeps up and down",
                            caption, size=(7.4, 5.0))
    curve = sorted((r for r in data["map_runs"] if r["theta"] == FCC2 and r["viscosity"]
                    and not r["failed"]), key=lambda r: r["rate"])
    ax.plot([r["stress"] for r in curve], [r["viscosity"] for r in curve], "o-", color="0.6",
            ms=3, lw=1, label="controlled rate (map)")
    for d, marker, color in (("up", "^", "tab:red"), ("down", "v", "tab:blue")):
        pts = hyst[d]["points"]
        flowing = [p for p in pts if p["flowing"] and p["viscosity"]]
        ax.errorbar([p["stress"] for p in flowing], [p["viscosity"] for p in flowing],
                    yerr=[p["viscosity_sigma"] for p in flowing], fmt=marker + "-", color=color,
                    ms=6, lw=1.2, label=f"stress {d}")
        for p in pts:
            if not p["flowing"]:
                ax.plot(p["stress"], 1.0 if d == "up" else 0.965, "x", color=color, ms=7,
                        mew=1.5, clip_on=False, transform=ax.get_xaxis_transform())
            table["sweep"].append(d)
            for k in ("stress", "rate", "rate_sigma", "viscosity", "viscosity_sigma", "flowing",
                      "steady", "config_hash"):
                table[k].append(p[k])
        j = hyst[d]["jump"]
        if j is not None:
            lo, hi = sorted((j.get("bisection", j)["before"], j.get("bisection", j)["after"]))
            ax.axvspan(lo, hi, color=color, alpha=0.2, label=f"jump {d}")
    for key, ls in (("tau1", ":"), ("tau2", ":")):
        if ref.get(key):
            ax.axvline(ref[key], color="0.3", ls=ls, lw=1)
    ax.axvline(ys["yield_stress"], color="k", ls="-.", lw=1)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"shear stress $\tau$  [$3\epsilon\psi^2/a^2$]")
    ax.set_ylabel(r"viscosity $\eta$  [$\eta_s$]")
    ax.grid(True, which="both", lw=0.3, color="0.85")
    log_ticks(ax)
    ax.legend(fontsize=7)
    return Plot("hysteresis", fig, table)


def figures(out: Path, data: dict[str, Any]) -> list[Path]:
    """Write every figure (PNG + CSV) into ``out/figures``; a failing figure leaves ERROR.txt."""
    from colloidkit.plots.figures import write_plot

    paths = []
    for make in (map_figure, curves_figure, critical_figure, polycrystal_figure,
                 hysteresis_figure):
        try:
            paths.append(write_plot(make(data), out / "figures"))
        except (ValueError, KeyError, TypeError) as exc:  # a figure must not lose the numbers
            write_text(out / "figures" / f"ERROR-{make.__name__}.txt", f"{exc!r}\n")
    return paths


# ------------------------------------------------------------------------------ report ---

def _f(x: Any, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return f"{x:.{digits}g}" if isinstance(x, float | int) else str(x)


def _pm(x: Any, sigma: Any) -> str:
    return _f(x) if not sigma else f"{_f(x)} ± {_f(sigma, 2)}"


def _jump_line(name: str, j: dict | None) -> str:
    if j is None:
        return f"| {name} | no stress maximum and minimum | | | |"
    flag = "" if j["resolved"] else " (an extremum at the end of the data)"
    return (f"| {name} | {_pm(j['jump'], j.get('jump_sigma'))}{flag} | {_f(j['tau1'])} at "
            f"{_f(j['rate1'])} | {_f(j['tau2'])} at {_f(j['rate2'])} | "
            f"{_f(j['eta1'])} / {_f(j['eta2'])} |")


def _hyst_line(d: str, j: dict | None, ref: dict, ys: dict) -> str:
    if j is None:
        return f"| {d} | no jump (factor > {JUMP_FACTOR:g}) | | |"
    stress, half = jump_stress(j)
    kind = ("starts flowing" if j["flowing_after"] else "stops") if (
        j["flowing_before"] != j["flowing_after"]) else f"rate x{j['factor']:.3g}"
    how = (f"bisection, {len(j['bisection']['trials'])} runs" if "bisection" in j
           else "sweep bracket")
    near = {"tau1*": ref.get("tau1"), "tau2*": ref.get("tau2"), "tau_sy": ys["yield_stress"]}
    rel = ", ".join(f"{stress / v - 1:+.1%} vs {k}" for k, v in near.items() if v)
    return f"| {d} | {_pm(stress, half)} ({how}) | {kind} | {rel} |"


def write_report(out: Path, data: dict[str, Any], figure_paths: list[Path]) -> Path:
    """``out/beyond.md``: every number with its uncertainty, beside the paper's where it has one."""
    q = data["quick"]
    paper = data["paper"]
    hydro = data["hydrodynamics"]["kind"]
    lines = [
        f"# Beyond the paper: orientations, polycrystals, hysteresis{' — quick' if q else ''}",
        "",
        f"Made by `{data['command']}` with colloidkit {data['colloidkit_version']}: "
        f"{data['cpu_time_s']:.0f} s CPU, {data['wall_time_s']:.0f} s wall in this invocation; "
        f"{data['run_wall_time_s']:.0f} s summed over every run used. fcc (111) layers, "
        f"phi = 0.33, kappa = 2, base constraint, **{hydro}** hydrodynamics"
        + (" (quick mode: a pipeline check with few cycles, not the physics)." if q else "."),
        "± is one sigma from the runs (cycle spread, truncation) or half a bisection bracket. "
        "Paper values from `plugins/colloidkit_studies/reference/paper_tables.yaml`, "
        "for comparison only.",
        "", "## 1. Orientation map (controlled rate)", "",
        "| θ [deg] | weight | η0 | η∞ | anomaly | τ1* | γ̇1* | τ2* | γ̇2* | η1*/η2* | "
        "unsteady / points |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    weights = dict(zip(data["polycrystal"]["angles"], data["polycrystal"]["weights"],
                       strict=True))
    for o in data["orientations"]:
        lines.append(
            f"| {o['theta']:g} | {_f(weights.get(o['theta']), 3)} | {_f(o['eta0'])} | "
            f"{_f(o['eta_inf'])} | {_f(o['anomaly'])} | {_pm(o.get('tau1'), o.get('tau1_sigma'))}"
            f" | {_f(o.get('rate1'))} | {_pm(o.get('tau2'), o.get('tau2_sigma'))} | "
            f"{_f(o.get('rate2'))} | {_f(o.get('jump'))} | {o['unsteady_points']} / "
            f"{o['points']} |")
    ranges = data["anomaly_ranges"]
    thetas = sorted(o["theta"] for o in data["orientations"])

    def edges(a: float, b: float) -> str:
        out = [t for t in thetas if t < a][-1:] + [t for t in thetas if t > b][:1]
        return ", ".join(f"{t:g}" for t in out) or "none"

    lines += ["", "Stress falls somewhere (anomaly) for θ in "
              + ("; ".join(f"[{a:g}, {b:g}] (nearest grid angles without it: {edges(a, b)})"
                           for a, b in ranges) if ranges else "none of the grid") + ".", ""]
    ref = data["fcc2_extrema"]
    p2 = paper["fcc2"]
    lines += ["fcc2 (θ = 30) extrema " + f"({ref.get('how', '—')}, {ref.get('runs', 0)} extra runs)"
              f": τ1* = {_pm(ref.get('tau1'), ref.get('tau1_sigma'))} at γ̇ = "
              f"{_f(ref.get('rate1'))} (paper {p2['tau1']} at {p2['rate1']}), τ2* = "
              f"{_pm(ref.get('tau2'), ref.get('tau2_sigma'))} at {_f(ref.get('rate2'))} (paper "
              f"{p2['tau2']} at {p2['rate2']}); jump η1*/η2* = {_f(ref.get('jump'))} (paper "
              f"{paper['jump']['eta1_over_eta2']}).", ""]
    poly = data["polycrystal"]
    lines += ["## 2. Polycrystal of random in-plane orientation", "",
              "| bound | η1*/η2* | τ1* at γ̇ | τ2* at γ̇ | η1* / η2* |", "|---|---|---|---|---|",
              _jump_line("Voigt (equal rate)", poly["voigt_jump"]),
              _jump_line("Reuss (equal stress)", poly["reuss_jump"]),
              f"| experiment (Chen et al. 1994a) | {paper['jump']['experiment_Chen_1994a']} "
              "| | | |",
              ""]
    for c in poly["reuss_vs_voigt"]:
        sv = c["single_valued"]
        lines.append(f"- Reuss {c['sweep']} vs Voigt at the same mean rate: η_R ≤ η_V at "
                     f"{c['reuss_le_voigt']} of {c['points']} comparable stresses (largest "
                     f"η_R/η_V {_f(c['max_ratio_reuss_over_voigt'])}); where every grain is "
                     f"single-valued and rising: {sv['reuss_le_voigt']} of {sv['points']} "
                     f"(largest {_f(sv['max_ratio_reuss_over_voigt'])}).")
    if "reuss_branch_ratio" in poly:
        b = poly["reuss_branch_ratio"]
        lines.append(f"- Reuss, at one stress: the up branch is at most {_f(b['max'])} times as "
                     f"viscous as the down branch (at τ = {_f(b['stress'])}): the size of the "
                     "jump an equal-stress polycrystal shows.")
    frac = paper.get("fcc2_fraction") or {}
    lines += ["", f"fcc1/fcc2 mixture whose jump equals the experimental "
              f"{paper['jump']['experiment_Chen_1994a']} (fcc1: θ = 0, fcc2: θ = 30):", "",
              "| fcc2 curve | bound | fcc2 fraction | jump at f → 0+ … 1 | note |",
              "|---|---|---|---|---|"]
    for key, name in (("mixture", "grid + refinement runs"), ("mixture_grid_only", "grid only")):
        mix = poly.get(key)
        if not mix:
            continue
        for bound in ("voigt", "reuss"):
            m = mix[bound]
            lines.append(f"| {name} | {bound} | {_pm(m['fraction'], m['fraction_sigma'])} | "
                         f"{_f(m['jump_range'][0])} … {_f(m['jump_range'][1])} | {m['reason']} |")
        r = mix["paper_recipe"]
        lines.append(f"| {name} | paper's recipe ({_f(mix['voigt']['target'])} / fcc2 jump "
                     f"{_f(r['fcc2_jump'])}) | "
                     f"{_f(r['fraction'])} | | paper: {frac.get('text', '—')} "
                     f"({frac.get('from', '')}) |")
    hyst = data["hysteresis"]
    ys = data["yield_stress"]
    lines += ["", "## 3. Hysteresis of fcc2 under controlled stress", "",
              f"Static yield stress τ_sy = {_pm(ys['yield_stress'], ys['half_width'])} "
              f"(bisection, {ys['runs']} runs; paper {p2['tau_sy']}). Stresses "
              f"{_f(hyst['stresses'][0])} … {_f(hyst['stresses'][-1])}, "
              f"{len(hyst['stresses'])} per sweep.", "",
              "| sweep | jump stress | what happens | vs this model's τ1*, τ2*, τ_sy |",
              "|---|---|---|---|",
              _hyst_line("up", hyst["up"]["jump"], ref, ys),
              _hyst_line("down", hyst["down"]["jump"], ref, ys), ""]
    for b in hyst.get("both_flowing", []):
        lines.append(f"- τ = {_f(b['stress'])}, flowing in both sweeps: η up {_f(b['eta_up'])}, "
                     f"down {_f(b['eta_down'])} (difference "
                     f"{abs(b['eta_up'] - b['eta_down']) / max(b['sigma'], 1e-300):.3g} sigma).")
    for d in ("up", "down"):
        lines.append(f"- {d}: " + "; ".join(
            f"{_f(p['stress'], 3)} → " + (f"η {_f(p['viscosity'], 3)}" if p["flowing"]
                                         else "rest") + ("" if p["steady"] else " (unsteady)")
            for p in hyst[d]["points"]))
    lines += ["", "## Figures", ""]
    lines += [f"![{p.stem}]({os.path.relpath(p, out)})" for p in figure_paths]
    path = out / "beyond.md"
    write_text(path, "\n".join(lines) + "\n")
    return path
