"""The ``colloidkit beyond`` driver: the orientation map with the fcc2 yield stress beside it,
then the hysteresis sweeps with the fcc2 extrema refined beside them, then the polycrystal
bounds; ``beyond.json`` holds every number, the figures and ``beyond.md`` are made from it.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from colloidkit import __version__
from colloidkit.config import parse_config
from colloidkit.io.files import write_json
from colloidkit_studies.beyond.bounds import polycrystal
from colloidkit_studies.beyond.figures import figures
from colloidkit_studies.beyond.hysteresis import hysteresis
from colloidkit_studies.beyond.orientations import (
    angular_ranges,
    orientations,
    refine_fcc2,
    with_samples,
)
from colloidkit_studies.beyond.report import write_report
from colloidkit_studies.beyond.scene import FCC2, scene, settings_for, sigma, sweep
from colloidkit_studies.reference import paper_tables, table_ii_row


def _yield_task(scene_data: dict, rel_tol: float) -> dict[str, Any]:
    """Static yield stress of a scene (run in a worker process)."""
    from colloidkit.workflows.properties import yield_stress

    t0 = time.perf_counter()
    ys = yield_stress(parse_config(scene_data), rel_tol=rel_tol)
    return {"yield_stress": ys.yield_stress, "lower": ys.lower, "upper": ys.upper,
            "half_width": (ys.upper - ys.lower) / 2, "runs": ys.runs, "rel_tol": rel_tol,
            "wall_time_s": time.perf_counter() - t0,
            "config_hash": parse_config(scene_data).hash()}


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
        results = sweep(out, "orientation_map", scene(s, 0.0, shear_rate=s.rates[0]),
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
                      "stress_sigma": sigma(r["summary"], "shear_stress"),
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

