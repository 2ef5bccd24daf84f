"""Structure figures of a run with N particles per cell (``positions`` in timeseries.h5): the
simulated scattering pattern of a beam along the gradient (Ackerson's geometry) and along the
vorticity, the layers' motion relative to the affine shear, and bond order (freud, optional).

Lengths in a, wave vectors in 1/a; e1 flow, e2 gradient, e3 vorticity. The analysis is
``colloidkit.analysis.structure``.
"""

from __future__ import annotations

import importlib.util

import numpy as np

from colloidkit.analysis import structure as st
from colloidkit.plots.common import COLORS, Plot, new_figure
from colloidkit.plots.runs import RunData, run_caption

#: Most frames the bond-order figure evaluates (freud per frame), evenly spaced.
BOND_ORDER_FRAMES = 120
#: Reference values of perfect crystals (12 nearest neighbours for fcc; tests/test_structure.py).
FCC_Q6, FCC_Q4 = 0.5745, 0.1909
AXIS_NAMES = ("k1 (flow)", "k2 (gradient)", "k3 (vorticity)")


def has_positions(run: RunData) -> bool:
    """True for a run that stored particle positions (several particles per cell)."""
    return "positions" in run.series


def averaging_frames(run: RunData) -> np.ndarray:
    """Indices of the averaging window's frames (all frames when the window is empty)."""
    window = run.window()
    return np.flatnonzero(window) if window.any() else np.arange(len(run.series["strain"]))


def scattering_figure(run: RunData, plane: str = "flow-vorticity") -> Plot:
    """log10 S(k) of ``plane`` averaged over the averaging window, the Bragg spots as marks."""
    s, frames = run.series, averaging_frames(run)
    pat = st.scattering_pattern(s["positions"], s["X"], s["strain"], frames, plane)
    beam = "gradient e2" if plane == "flow-vorticity" else "vorticity e3"
    lo, hi = pat.strain_window
    title = (f"Simulated scattering, beam along the {beam}: log10 S(k)\nN = {pat.count}, "
             f"averaged over strain {lo:.3g}-{hi:.3g} ({pat.frames} frames)")
    how = ("each spot the reciprocal vector on its k2 rod closest to k2 = 0 at each frame"
           if plane == "flow-vorticity" else
           "vectors with k3 = 0 followed with the shear, drawn at their initial k1, k2")
    caption = (f"S(k) = |sum_j exp(i k.r_j)|^2 / N on the reciprocal lattice of the simulation "
               f"cell ({how}); S = N for a perfect crystal's Bragg spot, about 1 for disorder; "
               f"forward beam k = 0 left out. Max <S> = {pat.S.max():.4g}. "
               + run_caption(run.summary, ("shear_stress", "viscosity")))
    fig, (ax,) = new_figure(title, caption, size=(6.6, 6.0))
    floor = 1e-3
    logs = np.log10(np.maximum(pat.S, floor))
    order = np.argsort(logs)
    size = 12.0 + 110.0 * np.clip(pat.S / pat.count, 0.0, 1.0)
    art = ax.scatter(pat.q[order, 0], pat.q[order, 1], c=logs[order], s=size[order],
                     cmap="inferno", vmin=np.log10(floor), vmax=np.log10(pat.count),
                     marker="o", edgecolors="none")
    ax.plot([0.0], [0.0], "x", color="tab:cyan", ms=6, label="forward beam (k = 0)")
    ax.set_facecolor("0.12")
    ax.set_aspect("equal")
    ax.set_xlabel(f"{AXIS_NAMES[pat.axes[0]]}  [1/a]")
    ax.set_ylabel(f"{AXIS_NAMES[pat.axes[1]]}  [1/a]")
    fig.colorbar(art, ax=ax, label=f"log10 <S(k)>  (floor {floor:g}, top log10 N)", shrink=0.8)
    ax.legend(fontsize=7, loc="upper right")
    names = ("k1", "k2", "k3")
    table = {f"{names[pat.axes[0]]}": pat.q[:, 0], f"{names[pat.axes[1]]}": pat.q[:, 1],
             "S_mean": pat.S, "S_std": pat.S_std}
    return Plot(f"scattering_{plane.replace('-', '_')}", fig, table)


def layer_figure(run: RunData) -> Plot:
    """Each layer's mean displacement along e1, e3 (and e2) relative to the affine motion of
    its initial positions, against strain."""
    s = run.series
    motion = st.layer_motion(s["positions"], s["X"], s["strain"])
    layers, disp = motion.layers, motion.displacement
    everyone = np.einsum("tlc,l->tc", disp, layers.count) / layers.count.sum()
    title = (f"Layer motion relative to the affine shear: {len(layers.count)} layer(s) normal to "
             f"e2, N = {int(layers.count.sum())}")
    caption = ("Per layer (labelled at strain 0 by x2 mod the cell's e2 period "
               f"H = {layers.period:.4g} a) the mean of r_j(t) - r_j(0) - gamma x2_j(0) e1 over "
               "its particles, trajectories unwrapped; dashed: all particles. An affine "
               "trajectory is 0; sliding layers separate in e1, a zig-zag shows in e3. "
               + run_caption(run.summary, ("shear_stress", "viscosity")))
    fig, axes = new_figure(title, caption, nrows=3, size=(7.4, 7.4), sharex=True)
    g = motion.strain - motion.strain[0]
    table = {"strain": motion.strain}
    for comp, ax, name in zip((0, 2, 1), axes, ("e1 (flow)", "e3 (vorticity)", "e2 (gradient)"),
                              strict=True):
        for i, color in zip(range(len(layers.count)), COLORS * 10, strict=False):
            ax.plot(g, disp[:, i, comp], color=color, lw=1.2,
                    label=f"layer {i}: x2 = {layers.height[i]:.3g}, {layers.count[i]} particles")
            table[f"layer{i}_u{comp + 1}"] = disp[:, i, comp]
        ax.plot(g, everyone[:, comp], color="k", ls="--", lw=0.9, label="all particles")
        table[f"all_u{comp + 1}"] = everyone[:, comp]
        ax.axhline(0.0, color="0.7", lw=0.6)
        ax.set_ylabel(f"{name} [a]")
    axes[0].legend(fontsize=6.5, loc="center left", bbox_to_anchor=(1.01, 0.5))
    axes[-1].set_xlabel(r"strain $\gamma - \gamma_0$")
    return Plot("layer_motion", fig, table)


def bond_order_figure(run: RunData) -> Plot:
    """Mean q4, q6 (12 nearest neighbours) and in-layer |psi6| against strain (freud)."""
    s = run.series
    count = len(s["strain"])
    frames = np.unique(np.linspace(0, count - 1, min(count, BOND_ORDER_FRAMES)).astype(int))
    layers = st.identify_layers(s["X"][0], s["positions"][0])
    bo = st.bond_order(s["positions"], s["X"], frames, layers)
    title = ("Bond order against strain: Steinhardt q4, q6 and in-layer |psi6|, "
             f"N = {s['positions'].shape[1]}")
    caption = (f"q_l over the {bo.neighbours} nearest neighbours of each particle, averaged over "
               "particles; |psi6| over the 6 nearest in-layer neighbours (bond angles in the "
               f"e1-e3 plane), averaged over particles and the {len(layers.count)} layer(s). "
               f"Perfect fcc: q6 = {FCC_Q6}, q4 = {FCC_Q4}; a perfect hexagonal layer |psi6| = 1. "
               f"{len(frames)} frames, freud. "
               + run_caption(run.summary, ("shear_stress", "viscosity")))
    fig, (ax,) = new_figure(title, caption, size=(7.4, 4.6))
    g = s["strain"][frames]
    for values, label, color in ((bo.q6, "q6", COLORS[0]), (bo.q4, "q4", COLORS[1]),
                                 (bo.psi6, "|psi6| (in-layer)", COLORS[2])):
        ax.plot(g, values, color=color, lw=1.2, label=label)
    for ref, color in ((FCC_Q6, COLORS[0]), (FCC_Q4, COLORS[1])):
        ax.axhline(ref, color=color, ls=":", lw=0.8)
    ax.set_xlabel(r"strain $\gamma$")
    ax.set_ylabel("order parameter")
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    table = {"strain": g, "frame": frames, "q4": bo.q4, "q6": bo.q6, "psi6": bo.psi6}
    return Plot("bond_order", fig, table)


def structure_figures(run: RunData) -> list[Plot]:
    """The structure figures of a run with positions (none otherwise); bond order only when
    freud is installed (``pip install colloidkit[structure]``)."""
    if not has_positions(run):
        return []
    plots = [scattering_figure(run, "flow-vorticity"), scattering_figure(run, "flow-gradient"),
             layer_figure(run)]
    if importlib.util.find_spec("freud") is not None:
        plots.append(bond_order_figure(run))
    return plots
