"""Hysteresis of fcc2 under controlled stress: sweeps up and down in stress, each run starting
from the previous run's final lattice, their jumps in shear rate, the largest refined by
bisection.

Units: stress 3 eps psi^2/a^2, rates 3 eps psi^2/(eta_s a^2), viscosity eta_s.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from colloidkit.config import apply_settings, parse_config
from colloidkit_studies.beyond.orientations import Orientation
from colloidkit_studies.beyond.scene import (
    FCC2,
    JUMP_FACTOR,
    REST_RATE,
    STRESS_TOP,
    Settings,
    cached_run,
    scene,
    sigma,
    sweep,
)


def _rate(summary: dict) -> float:
    return max(abs(summary.get("shear_rate") or 0.0), REST_RATE)


def sweep_points(results: list[dict]) -> list[dict[str, Any]]:
    """The controlled-stress runs of one sweep, in sweep order."""
    points = []
    for r in results:
        s = r["summary"]
        points.append({
            "stress": r["values"]["flow.shear_stress"], "rate": s.get("shear_rate"),
            "rate_sigma": sigma(s, "shear_rate"), "viscosity": s.get("viscosity"),
            "viscosity_sigma": sigma(s, "viscosity"), "flowing": bool(s.get("flowing")),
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
        s = cached_run(Path(cache), apply_settings(scene_data, {"flow.shear_stress": mid}),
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
        futures = {d: pool.submit(sweep, out, f"hysteresis_{d}", base, axes, 1, d)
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

