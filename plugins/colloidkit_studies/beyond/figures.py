"""Figures of ``colloidkit beyond``, drawn from ``beyond.json`` alone: the orientation map, flow
curves per angle, critical stresses against angle, polycrystal bounds, and the hysteresis of
fcc2. Each is written as PNG with the CSV of what it shows (``colloidkit.plots.figures``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from colloidkit.io.files import write_text
from colloidkit_studies.beyond.scene import FCC1, FCC2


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
    from colloidkit.plots.common import Plot, log_ticks, new_figure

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
    from colloidkit.plots.common import Plot, log_axes, new_figure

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
    log_axes(axes[0], r"shear rate $\dot\gamma$", r"shear stress $\tau$")
    log_axes(axes[1], r"shear stress $\tau$", r"viscosity $\eta$")
    axes[0].legend(title=r"$\theta$ [deg]", fontsize=6, ncol=2)
    return Plot("flow_curves", fig, _map_table(data))


def critical_figure(data: dict[str, Any]) -> Any:
    """Critical stresses and the viscosity jump vs theta, paper values at fcc2 (Plot)."""
    from colloidkit.plots.common import Plot, log_ticks, new_figure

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
    from colloidkit.plots.common import Plot, log_axes, new_figure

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
    log_axes(axes[0], r"(mean) shear rate $\dot\gamma$", r"shear stress $\tau$")
    log_axes(axes[1], r"shear stress $\tau$", r"viscosity $\eta$")
    axes[1].legend(fontsize=6.5)
    return Plot("polycrystal", fig, table)


def hysteresis_figure(data: dict[str, Any]) -> Any:
    """Viscosity vs stress of the up and down controlled-stress sweeps of fcc2 (Plot)."""
    from colloidkit.plots.common import Plot, log_axes, new_figure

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
    log_axes(ax, r"shear stress $\tau$  [$3\epsilon\psi^2/a^2$]", r"viscosity $\eta$  [$\eta_s$]")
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
