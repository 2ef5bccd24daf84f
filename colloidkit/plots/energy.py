"""The stored energy V of a run's potential over the flow-vorticity plane, with the base layer
held and x3's height at its window average, and x3's path on top (paper Fig. 13).

V in 3εψ²/a², lengths in a.
"""

from __future__ import annotations

import numpy as np

from colloidkit.plots.common import Plot, new_figure
from colloidkit.plots.runs import RunData, run_caption
from colloidkit.plots.trajectory import Layer, draw_layer, layer_figure_size

#: Grid points along the longer side of the stored-energy map.
ENERGY_GRID = 81


def energy_map(potential, layer: Layer, height: float,
               n: int = ENERGY_GRID) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """V over the view with the base layer and the layer height fixed, x3's e1, e3 parts varied.

    Returns (x31 grid, x33 grid, V); V is NaN where x3 would overlap a base-layer particle.
    """
    x0, x1, z0, z1 = layer.bounds()
    nz = max(int(n * (z1 - z0) / (x1 - x0)), 11)
    gx, gz = np.meshgrid(np.linspace(x0, x1, n), np.linspace(z0, z1, nz))
    a, b = layer.in_plane[:, 0], layer.in_plane[:, 1]
    if np.linalg.det(np.column_stack([a, b, [0.0, 1.0, 0.0]])) < 0:
        a, b = b, a
    pts = layer.points()
    values = np.full(gx.shape, np.nan)
    for idx in np.ndindex(gx.shape):
        p = np.array([gx[idx], height, gz[idx]])
        if np.min((pts[:, 0] - p[0]) ** 2 + (pts[:, 1] - p[2]) ** 2) + height**2 > 4.0:
            values[idx] = potential.energy(np.column_stack([a, b, p]))
    return gx, gz, values


def energy_figure(run: RunData, layer: Layer, potential) -> Plot:
    """Stored-energy contours V(x31, x33) with the trajectory on top (paper Fig. 13)."""
    gx, gz, v = energy_map(potential, layer, layer.height)
    finite = v[np.isfinite(v)]
    levels = np.linspace(finite.min(), np.quantile(finite, 0.9), 16)
    caption = (f"V with the base layer of the initial lattice and x3's height held at its window "
               f"average h = {layer.height:.4g} a, x3's flow and vorticity parts varied on a "
               f"{gx.shape[1]}x{gx.shape[0]} grid; contour interval {levels[1] - levels[0]:.3g} "
               "(top decile of V left blank). "
               + run_caption(run.summary, ("shear_stress", "viscosity")))
    kind = getattr(potential, "name", type(potential).__name__)
    fig, (ax,) = new_figure(f"Stored energy V of the {kind} potential and the x3 trajectory "
                             "(cf. paper Fig. 13)", caption,
                             size=layer_figure_size(layer, 1.2))
    cs = ax.contour(gx, gz, v, levels=levels, cmap="viridis", linewidths=0.8, zorder=2)
    draw_layer(ax, layer, filled=False)
    fig.colorbar(cs, ax=ax, shrink=0.8, label=r"$V$  [$3\epsilon\psi^2/a^2$]")
    ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    n, m = len(layer.t), gx.size
    table = {"kind": ["grid"] * m + ["trajectory"] * n,
             "x31": [*gx.ravel(), *layer.path[:, 0]], "x33": [*gz.ravel(), *layer.path[:, 1]],
             "V": [*v.ravel(), *layer.energy]}
    return Plot("energy_contours", fig, table)
