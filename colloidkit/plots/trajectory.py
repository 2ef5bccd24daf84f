"""The base layer of a run's initial lattice and x3's path over it in the flow-vorticity plane,
every cycle of the averaging window drawn over the same base particles (paper Figs. 5-7).

Lengths in units of the sphere radius a; e1 is the flow, e2 the gradient, e3 the vorticity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from colloidkit.geometry import lattice as lat
from colloidkit.plots.common import Plot, new_figure
from colloidkit.plots.runs import RunData, run_caption


@dataclass
class Layer:
    """The base layer (in-plane basis, 3x2) and x3 over the averaging window, cycles overlaid.

    ``path`` is x3's (e1, e3) part made continuous (the cell reductions undone) and each cycle
    (``cycle`` numbers them) shifted by the in-plane lattice vector that brings its start next to
    the first cycle's, so every cycle is drawn over the same base-layer particles. ``height`` is
    x3's mean e2 part; ``x3`` (the stored x3_cell), ``t``, ``strain`` and ``energy`` are the
    run's values at the path points.
    """

    in_plane: np.ndarray
    x3: np.ndarray
    path: np.ndarray
    cycle: np.ndarray
    height: float
    t: np.ndarray
    strain: np.ndarray
    energy: np.ndarray

    def bounds(self) -> tuple[float, float, float, float]:
        """(x31 min, x31 max, x33 min, x33 max) of the view: the path, a neighbour row, a radius."""
        lo, hi = self.path.min(axis=0), self.path.max(axis=0)
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo) + 1.5
        half[1] = max(half[1], 0.5 * np.linalg.norm(self.in_plane, axis=0).min() + 1.5)
        return mid[0] - half[0], mid[0] + half[0], mid[1] - half[1], mid[1] + half[1]

    def points(self) -> np.ndarray:
        """Base-layer lattice points (e1, e3) whose particles reach into the view."""
        x0, x1, z0, z1 = self.bounds()
        basis = self.in_plane[[0, 2]]
        reach = int(np.ceil(max(abs(x0), abs(x1), abs(z0), abs(z1))
                            / np.linalg.norm(basis, axis=0).min())) + 2
        ij = np.array([(i, j) for i in range(-reach, reach + 1)
                       for j in range(-reach, reach + 1)], float)
        pts = ij @ basis.T
        keep = ((pts[:, 0] > x0 - 1) & (pts[:, 0] < x1 + 1) & (pts[:, 1] > z0 - 1)
                & (pts[:, 1] < z1 + 1))
        return pts[keep]


def _nearest_lattice_vector(basis: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The 2-D lattice vector (columns of ``basis``) closest to ``v``."""
    c = np.floor(np.linalg.solve(basis, v))
    cands = [basis @ (c + d) for d in np.ndindex(2, 2)]
    return min(cands, key=lambda w: float(np.sum((w - v) ** 2)))


def overlaid_path(x3: np.ndarray, cycle: np.ndarray, in_plane: np.ndarray) -> np.ndarray:
    """x3's (e1, e3) part unwrapped, each cycle shifted onto the first (see Layer)."""
    basis = in_plane[[0, 2]]
    p = x3[:, [0, 2]]
    jumps = [_nearest_lattice_vector(basis, d) for d in np.diff(p, axis=0)]
    p = p - np.cumsum([np.zeros(2), *jumps], axis=0)
    for c in np.unique(cycle):
        seg = cycle == c
        p[seg] -= _nearest_lattice_vector(basis, p[seg][0] - p[0])
    return p


def base_layer(run: RunData) -> Layer | None:
    """The layer frame of the initial lattice and x3 over the averaging window (None: unlayered)."""
    frame = lat.layer_frame(run.series["X"][0])
    window = run.window() & np.all(np.isfinite(run.series["x3_cell"]), axis=1)
    if frame is None or not window.any():
        return None
    x3, strain = run.series["x3_cell"][window], run.series["strain"][window]
    period = run.summary.get("strain_period") or math.inf
    cycle = np.floor((strain - strain[0]) / period + 1e-9).astype(int)
    return Layer(frame[0], x3, overlaid_path(x3, cycle, frame[0]), cycle, float(x3[:, 1].mean()),
                 run.series["t"][window], strain, run.series["V"][window])


def draw_layer(ax, layer: Layer, filled: bool = True, color: str = "tab:red") -> None:
    """Base-layer particles (radius 1) and the x3 trajectory, flow horizontal, vorticity up."""
    from matplotlib.patches import Circle

    for i, (x, z) in enumerate(layer.points()):
        ref = abs(x) < 1e-9 and abs(z) < 1e-9
        style = (dict(facecolor="0.75" if ref else "0.88", edgecolor="0.35", zorder=1.5)
                 if filled else dict(facecolor=(0, 0, 0, 0.05), edgecolor="k", ls="--", zorder=1))
        ax.add_patch(Circle((x, z), 1.0, lw=0.8, **style,
                            label="base-layer particle (radius a)" if i == 0 else None))
    for c in np.unique(layer.cycle):
        seg = layer.path[layer.cycle == c]
        ax.plot(seg[:, 0], seg[:, 1], color=color, lw=1.4, zorder=3,
                label="x3 over the averaging window" if c == layer.cycle[0] else None)
    ax.plot(*layer.path[0], "o", color=color, ms=4, zorder=4, label="window start")
    x0, x1, z0, z1 = layer.bounds()
    ax.set_xlim(x0, x1)
    ax.set_ylim(z0, z1)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x_{31}$ (flow)  [$a$]")
    ax.set_ylabel(r"$x_{33}$ (vorticity)  [$a$]")


def layer_figure_size(layer: Layer, extra_width: float = 0.0) -> tuple[float, float]:
    """Figure size (inches) that keeps the view's aspect, ``extra_width`` added for a colorbar."""
    x0, x1, z0, z1 = layer.bounds()
    width = 6.0 + extra_width
    return width, float(np.clip(6.0 * (z1 - z0) / (x1 - x0), 3.0, 7.0)) + 1.6


def trajectory_figure(run: RunData, layer: Layer) -> Plot:
    """x3 projected on the flow-vorticity plane over the base layer (paper Figs. 5-7)."""
    caption = ("Base layer of the initial lattice; x3 of every cycle of the averaging window "
               "drawn over the same base particles. "
               + run_caption(run.summary, ("shear_stress", "viscosity")))
    fig, (ax,) = new_figure("Lattice trajectory of x3 over the base layer (cf. paper Figs. 5-7)",
                             caption, size=layer_figure_size(layer))
    draw_layer(ax, layer)
    ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    pts = layer.points()
    nan = [math.nan] * len(pts)
    table = {"kind": ["trajectory"] * len(layer.t) + ["base_particle"] * len(pts),
             "t": [*layer.t, *nan], "strain": [*layer.strain, *nan],
             "cycle": [*layer.cycle, *[-1] * len(pts)],
             "x31": [*layer.path[:, 0], *pts[:, 0]], "x33": [*layer.path[:, 1], *pts[:, 1]],
             **{f"x3_cell_{i + 1}": [*layer.x3[:, i], *nan] for i in range(3)}}
    return Plot("trajectory", fig, table)
