"""``beyond.md``, the report of ``colloidkit beyond``, written from ``beyond.json`` alone: every
number with its one-sigma uncertainty, beside the paper's where the paper has one.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

from colloidkit.io.files import write_text
from colloidkit_studies.beyond.hysteresis import jump_stress
from colloidkit_studies.beyond.scene import JUMP_FACTOR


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


def _header(data: dict[str, Any]) -> list[str]:
    """Title, provenance and scene of the report."""
    q = data["quick"]
    hydro = data["hydrodynamics"]["kind"]
    return [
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
    ]


def _map_section(data: dict[str, Any]) -> list[str]:
    """Section 1: per-angle numbers, the angular ranges of the anomaly, the fcc2 extrema."""
    paper = data["paper"]
    lines = [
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
    return lines


def _polycrystal_section(data: dict[str, Any]) -> list[str]:
    """Section 2: the Voigt and Reuss jumps, their ordering, the mixture fractions."""
    paper = data["paper"]
    poly = data["polycrystal"]
    lines = ["## 2. Polycrystal of random in-plane orientation", "",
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
    return lines


def _hysteresis_section(data: dict[str, Any]) -> list[str]:
    """Section 3: the yield stress, the jumps of both sweeps and every point of them."""
    hyst = data["hysteresis"]
    ys = data["yield_stress"]
    ref = data["fcc2_extrema"]
    lines = ["", "## 3. Hysteresis of fcc2 under controlled stress", "",
             f"Static yield stress τ_sy = {_pm(ys['yield_stress'], ys['half_width'])} "
             f"(bisection, {ys['runs']} runs; paper {data['paper']['fcc2']['tau_sy']}). Stresses "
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
    return lines


def write_report(out: Path, data: dict[str, Any], figure_paths: list[Path]) -> Path:
    """``out/beyond.md``: every number with its uncertainty, beside the paper's where it has one."""
    lines = [*_header(data), *_map_section(data), *_polycrystal_section(data),
             *_hysteresis_section(data), "", "## Figures", ""]
    lines += [f"![{p.stem}]({os.path.relpath(p, out)})" for p in figure_paths]
    path = out / "beyond.md"
    write_text(path, "\n".join(lines) + "\n")
    return path
