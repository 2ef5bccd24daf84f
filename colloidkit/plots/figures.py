"""Figures of a run or a sweep directory: PNG plus the data behind each as CSV (same stem).

``plot_directory(path)`` writes into ``path/figures/``. A run directory (summary.json +
timeseries.h5) gives stress vs time (paper Fig. 12), the lattice trajectory over the base layer
(Figs. 5-7), the stored-energy contours under it (Fig. 13) and N1, N2 vs time. A sweep directory
(results.csv + runs/) gives the rheology curves (Fig. 4), the viscosity decomposition (Fig. 14),
the collapsed curves (Figs. 8-10) and, when ``hydrodynamics.kind`` is swept, the hydrodynamics
ablation (Fig. 11). Every figure carries a caption with its accuracy (one-sigma uncertainty of
the plotted averages, energy-balance residual) and cost (wall time, rhs evaluations).

Figures are built on ``matplotlib.figure.Figure`` directly (Agg canvas, no pyplot state).
"""

from __future__ import annotations

import csv
import io
import json
import math
import textwrap
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from colloidkit.geometry import lattice as lat
from colloidkit.io.files import atomic_path, write_text

#: Swept columns that are the curve's axis, not a property of the curve.
FLOW_AXES = ("flow.shear_rate", "flow.shear_stress", "flow.mode")
#: Paper Fig. 11 symbols per hydrodynamics kind.
HYDRO_MARKERS = {"stokesian": "^", "far_field": "s", "dilute": "v"}
MARKERS = ("o", "s", "D", "^", "v", "<", ">", "p", "h", "*")
COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
          "tab:pink", "tab:olive", "tab:cyan")
GREY = "0.55"
#: Grid points along the longer side of the stored-energy map.
ENERGY_GRID = 81
#: Cycles drawn in the time plots (ending where the averaging window ends).
SHOWN_CYCLES = 4

Table = dict[str, Sequence[Any]]


@dataclass
class Plot:
    """One figure and the table behind it (equal-length columns)."""

    name: str
    figure: Figure
    table: Table


# --------------------------------------------------------------------------------- common ---

def log_ticks(ax) -> None:
    """Readable log axes: 1-2-5 labels on axes spanning under 2 decades, no minor labels."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    for axis, (lo, hi) in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        if axis.get_scale() != "log":
            continue
        if lo > 0 and math.log10(hi / lo) < 2.0:
            axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            axis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
        axis.set_minor_formatter(NullFormatter())


def _fmt(value: float | None, digits: int = 4) -> str:
    return "n/a" if value is None or not math.isfinite(value) else f"{value:.{digits}g}"


def new_figure(title: str, caption: str, ncols: int = 1,
                size: tuple[float, float] = (6.4, 4.6), nrows: int = 1,
                **subplots: Any) -> tuple[Figure, list]:
    """A constrained-layout figure with a title and a wrapped caption under the axes."""
    fig = Figure(figsize=size, layout="constrained", dpi=110)
    FigureCanvasAgg(fig)
    axes = list(np.ravel(fig.subplots(nrows, ncols, squeeze=False, **subplots)))
    fig.suptitle(title, fontsize=10)
    wrapped = "\n".join(textwrap.wrap(caption, width=int(size[0] * 17)))
    fig.supxlabel(wrapped, x=0.01, ha="left", fontsize=6.5, color="0.25")
    return fig, axes


def _table_csv(table: Table) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(list(table))
    writer.writerows(zip(*table.values(), strict=True))
    return buf.getvalue()


def write_plot(plot: Plot, out: Path) -> Path:
    """Write ``plot`` as out/<name>.png and out/<name>.csv, each atomically."""
    png = out / f"{plot.name}.png"
    with atomic_path(png) as tmp:
        plot.figure.savefig(tmp, format="png")
    write_text(out / f"{plot.name}.csv", _table_csv(plot.table))
    return png


# ------------------------------------------------------------------------------------ run ---

@dataclass
class RunData:
    """What the run figures read: summary.json, the time series and the resolved config."""

    path: Path
    summary: dict[str, Any]
    series: dict[str, np.ndarray]
    config_path: Path

    def window(self) -> np.ndarray:
        """Boolean mask of the stored steps inside the averaging window (whole cycles)."""
        return _cycles_mask(self.series["strain"], self.summary, self.summary.get("cycles") or 0)

    def shown(self) -> np.ndarray:
        """Mask of the steps drawn in time plots: the last SHOWN_CYCLES cycles."""
        return _cycles_mask(self.series["strain"], self.summary, SHOWN_CYCLES)


def _cycles_mask(strain: np.ndarray, summary: dict[str, Any], cycles: int) -> np.ndarray:
    """Steps in the last ``cycles`` whole cycles before the averaging window ends; all if none."""
    period = summary.get("strain_period")
    if not period or not summary.get("cycles"):
        return np.ones(len(strain), bool)
    end = math.floor(summary["final_strain"] / period + 1e-9) * period
    start = max(end - cycles * period, 0.0)
    tol = 1e-9 * period
    return (strain >= start - tol) & (strain <= end + tol)


def load_run(path: Path) -> RunData:
    """A run directory's data; InconsistentRun (a ValueError) when its files carry different
    config hashes."""
    import h5py

    from colloidkit.io.files import check_run_files

    check_run_files(path)
    summary = json.loads((path / "summary.json").read_text())
    with h5py.File(path / "timeseries.h5", "r") as h5:
        series = {name: np.asarray(h5[name]) for name in h5}
    return RunData(path, summary, series, path / "config.resolved.yaml")


def run_caption(summary: dict[str, Any], keys: Sequence[str]) -> str:
    """Accuracy and cost line of a run figure: averages ± 1 sigma, residual, cost, provenance."""
    unc = summary.get("uncertainty") or {}
    cycles = summary.get("cycles") or 0
    state = "steady" if summary.get("steady") and summary.get("flowing") else (
        "at rest" if not summary.get("flowing", True) else "NOT steady")
    parts = [f"Averages over the last {cycles} cycle(s) ({state}; period x"
             f"{summary.get('period_multiplicity', 1)}): "
             + ", ".join(f"<{k}> = {_fmt(summary.get(k))} ± {_fmt(unc.get(k), 2)}" for k in keys)
             + " (1 sigma)."]
    parts.append(f"Energy-balance residual {_fmt(summary.get('energy_balance_error'), 2)}.")
    parts.append(f"Cost: wall time {_fmt(summary.get('wall_time_s'), 3)} s, "
                 f"{summary.get('rhs_evals', 'n/a')} rhs evals, {summary.get('steps', 'n/a')} "
                 "steps.")
    parts.append(f"colloidkit {summary.get('colloidkit_version', '?')}, "
                 f"config {summary.get('config_hash', '?')}.")
    parts += [f"Flag: {f}." for f in summary.get("flags") or []]
    return " ".join(parts)


def _mean_of(summary: dict[str, Any], key: str) -> float:
    """Window average of a plotted series: S12 and N1, N2 from the summary, T12 and tau_el as
    their viscosity times the mean shear rate (exact in both flow modes)."""
    rate = summary.get("shear_rate")
    viscosity = {"T12": "viscosity_hydrodynamic", "tau_el": "viscosity_electrostatic"}
    if key in viscosity:
        eta = summary.get(viscosity[key])
        value = None if eta is None or rate is None else eta * rate
    else:
        value = summary.get("shear_stress" if key == "S12" else key)
    return math.nan if value is None else float(value)


def _time_plot(run: RunData, curves: dict[str, np.ndarray], title: str, ylabel: str,
               caption_keys: Sequence[str], name: str, floor: float = 0.0) -> Plot:
    """Series vs time over the shown cycles, their window averages dashed.

    Curves that all stay below ``floor`` in magnitude are round-off: the axis then spans
    +-floor and says so, instead of magnifying the noise.
    """
    shown, window = run.shown(), run.window()
    inside = shown & window
    t = run.series["t"]
    caption = (f"Last {SHOWN_CYCLES} cycles shown (shaded: averaging window, where shorter). "
               + run_caption(run.summary, caption_keys))
    fig, (ax,) = new_figure(title, caption, size=(7.4, 4.6))
    table: dict[str, Sequence[Any]] = {"t": t[shown], "strain": run.series["strain"][shown]}
    for (label, values), color in zip(curves.items(), COLORS, strict=False):
        mean = _mean_of(run.summary, label)
        ax.plot(t[shown], values[shown], color=color, lw=1.2, label=label)
        if math.isfinite(mean) and inside.any():
            ax.plot(t[inside][[0, -1]], [mean, mean], color=color, ls="--", lw=1,
                    label=f"<{label}> = {mean:.4g}")
        table[label] = values[shown]
        table[f"mean_{label}"] = np.full(shown.sum(), mean)
    table["in_window"] = window[shown]
    if inside.any() and (shown & ~window).any():
        ax.axvspan(*t[inside][[0, -1]], color="0.93", zorder=0, label="averaging window")
    ax.axhline(0.0, color="0.7", lw=0.6)
    largest = max(float(np.max(np.abs(v[shown]), initial=0.0)) for v in curves.values())
    if largest < floor:
        ax.set_ylim(-floor, floor)
        ax.text(0.5, 0.6, f"zero to round-off: all |values| <= {largest:.1g}",
                transform=ax.transAxes, ha="center", fontsize=8, color="0.3")
    ax.set_xlabel(r"time $t$  [$\eta_s a^2/3\epsilon\psi^2$]")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    return Plot(name, fig, table)


def stress_figure(run: RunData) -> Plot:
    """Shear stress with its hydrodynamic and electrostatic parts vs time (paper Fig. 12)."""
    s = run.series
    curves = {"S12": s["S"][:, 0, 1], "T12": s["T12"], "tau_el": s["tau_el"]}
    return _time_plot(run, curves, "Shear stress vs time: total, hydrodynamic T12, "
                      "electrostatic tau_el (cf. paper Fig. 12)",
                      r"stress  [$3\epsilon\psi^2/a^2$]",
                      ("shear_stress", "viscosity_hydrodynamic", "viscosity_electrostatic"),
                      "stress_time")


def normal_stress_figure(run: RunData) -> Plot:
    """First and second normal stress differences vs time."""
    curves = {"N1": run.series["N1"], "N2": run.series["N2"]}
    floor = 1e-9 * float(np.max(np.abs(run.series["S"]), initial=0.0))
    return _time_plot(run, curves, "Normal stress differences N1 = S11-S22, N2 = S22-S33",
                      r"$N_1, N_2$  [$3\epsilon\psi^2/a^2$]", ("N1", "N2"), "normal_stresses",
                      floor)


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


def _draw_layer(ax, layer: Layer, filled: bool = True, color: str = "tab:red") -> None:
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


def _figure_size(layer: Layer, extra_width: float = 0.0) -> tuple[float, float]:
    x0, x1, z0, z1 = layer.bounds()
    width = 6.0 + extra_width
    return width, float(np.clip(6.0 * (z1 - z0) / (x1 - x0), 3.0, 7.0)) + 1.6


def trajectory_figure(run: RunData, layer: Layer) -> Plot:
    """x3 projected on the flow-vorticity plane over the base layer (paper Figs. 5-7)."""
    caption = ("Base layer of the initial lattice; x3 of every cycle of the averaging window "
               "drawn over the same base particles. "
               + run_caption(run.summary, ("shear_stress", "viscosity")))
    fig, (ax,) = new_figure("Lattice trajectory of x3 over the base layer (cf. paper Figs. 5-7)",
                             caption, size=_figure_size(layer))
    _draw_layer(ax, layer)
    ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    pts = layer.points()
    nan = [math.nan] * len(pts)
    table = {"kind": ["trajectory"] * len(layer.t) + ["base_particle"] * len(pts),
             "t": [*layer.t, *nan], "strain": [*layer.strain, *nan],
             "cycle": [*layer.cycle, *[-1] * len(pts)],
             "x31": [*layer.path[:, 0], *pts[:, 0]], "x33": [*layer.path[:, 1], *pts[:, 1]],
             **{f"x3_cell_{i + 1}": [*layer.x3[:, i], *nan] for i in range(3)}}
    return Plot("trajectory", fig, table)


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
                             "(cf. paper Fig. 13)", caption, size=_figure_size(layer, 1.2))
    cs = ax.contour(gx, gz, v, levels=levels, cmap="viridis", linewidths=0.8, zorder=2)
    _draw_layer(ax, layer, filled=False)
    fig.colorbar(cs, ax=ax, shrink=0.8, label=r"$V$  [$3\epsilon\psi^2/a^2$]")
    ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    n, m = len(layer.t), gx.size
    table = {"kind": ["grid"] * m + ["trajectory"] * n,
             "x31": [*gx.ravel(), *layer.path[:, 0]], "x33": [*gz.ravel(), *layer.path[:, 1]],
             "V": [*v.ravel(), *layer.energy]}
    return Plot("energy_contours", fig, table)


def run_figures(run: RunData) -> list[Plot]:
    """Every figure that applies to one run."""
    plots = [stress_figure(run), normal_stress_figure(run)]
    layer = base_layer(run)
    if layer is not None:
        plots.append(trajectory_figure(run, layer))
        if run.config_path.exists():
            from colloidkit.config import load_config
            from colloidkit.engine.runner import build_components

            potential = build_components(load_config(run.config_path))[0]
            plots.append(energy_figure(run, layer, potential))
    return plots


# ---------------------------------------------------------------------------------- sweep ---

@dataclass
class SweepRow:
    """One results.csv row: its curve (group, mode), status and the numbers the figures use."""

    key: str
    group: tuple[tuple[str, str], ...]
    mode: str
    status: str  # ok | unsteady | at_rest | failed
    values: dict[str, float]
    config_path: Path
    cost: dict[str, float] = field(default_factory=dict)
    control: float = math.nan  # the configured shear_rate (mode rate) or shear_stress

    def get(self, name: str) -> float:
        return self.values.get(name, math.nan)


def _number(text: str | None) -> float:
    try:
        return float(text) if text not in (None, "") else math.nan
    except ValueError:
        return math.nan


def _row(raw: dict[str, str], axes: list[str], runs: Path) -> SweepRow:
    """A SweepRow from a raw CSV row; what a failed or at-rest run lacks stays NaN."""
    cfg_path = runs / raw["key"] / "config.resolved.yaml"
    cfg = yaml.safe_load(cfg_path.read_text()) if cfg_path.exists() else {}
    flow = cfg.get("flow", {})
    mode = raw.get("flow.mode") or flow.get("mode", "rate")
    if raw.get("failed"):
        status = "failed"
    elif raw.get("flowing") == "False":
        status = "at_rest"
    else:
        status = "ok" if raw.get("steady") == "True" else "unsteady"
    values = {k: _number(v) for k, v in raw.items() if k not in axes and k != "key"}
    if status == "failed":
        values = {"shear_rate": _number(str(flow.get("shear_rate", ""))),
                  "shear_stress": _number(str(flow.get("shear_stress", "")))}
    elif status == "at_rest":
        values["shear_rate"] = values["viscosity"] = math.nan
    group = tuple((a, raw[a]) for a in axes if a not in FLOW_AXES)
    cost = {k: _number(raw.get(k)) for k in ("wall_time_s", "rhs_evals")}
    control = _number(str(flow.get("shear_stress" if mode == "stress" else "shear_rate", "")))
    return SweepRow(raw["key"], group, mode, status, values, cfg_path, cost, control)


def load_sweep(path: Path) -> list[SweepRow]:
    """The rows of results.csv; swept columns are the ones before ``key``."""
    with open(path / "results.csv", newline="") as fh:
        reader = csv.DictReader(fh)
        columns = reader.fieldnames or []
        if "key" not in columns:
            raise ValueError(f"{path / 'results.csv'}: no 'key' column; not a sweep table")
        axes = columns[:columns.index("key")]
        return [_row(raw, axes, path / "runs") for raw in reader]


def _span(values: Sequence[float], digits: int = 2) -> str:
    v = [x for x in values if math.isfinite(x)]
    if not v:
        return "n/a"
    lo, hi = min(v), max(v)
    return _fmt(lo, digits) if lo == hi else f"{_fmt(lo, digits)}-{_fmt(hi, digits)}"


def _relative_sigma(row: SweepRow, key: str) -> float:
    value = row.get(key)
    return abs(row.get(f"uncertainty.{key}") / value) if value != 0.0 else math.nan


def sweep_caption(rows: list[SweepRow], keys: Sequence[str],
                  unsteady: str = "grey, hollow",
                  failed: str = "grey x on an axis at the value they have") -> str:
    """Accuracy and cost of a sweep figure: ranges over its runs, and how many runs are what;
    ``unsteady`` and ``failed`` say how the figure marks those runs."""
    counts = {s: sum(r.status == s for r in rows) for s in ("ok", "unsteady", "at_rest", "failed")}
    measured = [r for r in rows if r.status in ("ok", "unsteady")]
    spread = "; ".join(f"sigma({k})/|{k}| {_span([_relative_sigma(r, k) for r in measured])}"
                       for k in keys)
    wall = [r.cost["wall_time_s"] for r in rows]
    total = sum(w for w in wall if math.isfinite(w))
    seeded = sum(r.get("roundoff_seeded_departures") > 0 for r in measured)
    seeding = (f" {seeded} runs have slips seeded by round-off: their averages may depend on "
               "numerical noise beyond their sigma (docs/accuracy.md)." if seeded else "")
    return (f"{len(rows)} runs: {counts['ok']} steady, {counts['unsteady']} not steady "
            f"({unsteady}), {counts['at_rest']} at rest and {counts['failed']} failed "
            f"({failed}). 1 sigma over the runs: {spread}. Energy-balance "
            f"residual {_span([r.get('energy_balance_error') for r in measured])}. Cost per run: "
            f"wall time {_span(wall, 3)} s (total {_fmt(total, 3)} s), rhs evals "
            f"{_span([r.cost['rhs_evals'] for r in rows], 3)}.{seeding}")


def axis_name(column: str) -> str:
    """Short name of a swept column: ``hydrodynamics.kind`` -> ``hydrodynamics``, ``lattice.phi``
    -> ``phi``."""
    parts = column.split(".")
    return parts[-2] if parts[-1] == "kind" and len(parts) > 1 else parts[-1]


def _label(group: tuple[tuple[str, str], ...]) -> str:
    return ", ".join(f"{axis_name(k)}={v}" for k, v in group if v != "") or "all runs"


@dataclass(frozen=True)
class Panel:
    """What one rheology panel plots: x and y (with their 1-sigma) as functions of a row."""

    x: Callable[[SweepRow], float]
    y: Callable[[SweepRow], float]
    xerr: Callable[[SweepRow], float]
    yerr: Callable[[SweepRow], float]
    xlabel: str
    ylabel: str


def _field(name: str, scale: Callable[[SweepRow], float] = lambda r: 1.0
           ) -> Callable[[SweepRow], float]:
    return lambda r: r.get(name) * scale(r)


def _positive(v: float) -> bool:
    return math.isfinite(v) and v > 0.0


def _draw_curve(ax, rows: list[SweepRow], panel: Panel, color: str, marker: str) -> None:
    """One curve: steady runs joined in the order of the controlled value, with error bars; the
    rest grey and hollow, or an x on the axis of the one coordinate they have."""
    filled = rows[0].mode == "stress"
    control = "shear_stress" if filled else "shear_rate"
    good = sorted((r for r in rows if r.status == "ok" and _positive(panel.x(r))
                   and _positive(panel.y(r))), key=lambda r: r.get(control))
    if good:
        xs, ys = [panel.x(r) for r in good], [panel.y(r) for r in good]
        ax.errorbar(xs, ys, xerr=visible_errors(xs, [panel.xerr(r) for r in good]),
                    yerr=visible_errors(ys, [panel.yerr(r) for r in good]), color=color,
                    marker=marker, ms=5, lw=1, capsize=2, mfc=color if filled else "white")
    for r in rows:
        if r.status == "ok":
            continue
        x, y = panel.x(r), panel.y(r)
        if _positive(x) and _positive(y):
            ax.plot(x, y, marker=marker, ls="none", ms=6, mec=GREY, mfc="none", mew=1.2)
        elif _positive(x):
            ax.plot(x, 0.0, "x", color=GREY, ms=6, transform=ax.get_xaxis_transform(),
                    clip_on=False)
        elif _positive(y):
            ax.plot(0.0, y, "x", color=GREY, ms=6, transform=ax.get_yaxis_transform(),
                    clip_on=False)


#: Smallest error bar drawn, relative to the value (log axes) or to the panel's largest |value|.
VISIBLE_ERROR = 2e-3


def visible_errors(values: Sequence[float], errors: Sequence[float],
                   scale: float | None = None) -> list[float] | None:
    """The one-sigma errors worth drawing: those above VISIBLE_ERROR times ``scale`` (default:
    each value's own magnitude, right for log axes), 0 otherwise; None if none is visible, so
    that no zero-length bars or caps are drawn (a controlled rate's 1e-16 spread, say)."""
    out = []
    for v, e in zip(values, errors, strict=True):
        ref = abs(v) if scale is None else scale
        out.append(float(e) if math.isfinite(e) and e > VISIBLE_ERROR * ref else 0.0)
    return out if any(out) else None


def _curves(rows: list[SweepRow], by: Callable[[SweepRow], Any]) -> dict[Any, list[SweepRow]]:
    out: dict[Any, list[SweepRow]] = {}
    for r in rows:
        out.setdefault((by(r), r.mode), []).append(r)
    return out


def _rheology_axes(axes: list, rows: list[SweepRow], panels: Sequence[Panel],
                   by: Callable[[SweepRow], Any], label: Callable[[Any], str],
                   marker_of: Callable[[Any, int], str]) -> None:
    """Draw every curve on every panel, log-log, with one legend for groups and modes."""
    groups = list(dict.fromkeys(by(r) for r in rows))
    for (group, _mode), members in _curves(rows, by).items():
        i = groups.index(group)
        for ax, panel in zip(axes, panels, strict=True):
            _draw_curve(ax, members, panel, COLORS[i % len(COLORS)], marker_of(group, i))
    for ax, panel in zip(axes, panels, strict=True):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(panel.xlabel)
        ax.set_ylabel(panel.ylabel)
        ax.grid(True, which="both", lw=0.3, color="0.85")
        log_ticks(ax)
    handles = [Line2D([], [], color=COLORS[i % len(COLORS)], marker=marker_of(g, i), ms=5,
                      label=label(g)) for i, g in enumerate(groups)]
    axes[-1].legend(handles=handles + _status_handles(rows), fontsize=6.5, loc="best")


def _status_handles(rows: list[SweepRow]) -> list[Line2D]:
    """Legend entries for the modes (when both occur) and the runs drawn grey."""
    handles = []
    if len({r.mode for r in rows}) == 2:
        handles += [Line2D([], [], ls="none", marker="o", mfc="white", mec="k", label="rate"),
                    Line2D([], [], ls="none", marker="o", mfc="k", mec="k", label="stress")]
    if any(r.status == "unsteady" for r in rows):
        handles.append(Line2D([], [], ls="none", marker="o", mfc="none", mec=GREY,
                              label="not steady"))
    if any(r.status in ("failed", "at_rest") for r in rows):
        handles.append(Line2D([], [], ls="none", marker="x", color=GREY,
                              label="failed / at rest"))
    return handles


def _table(rows: list[SweepRow], names: Sequence[str], extra: dict[str, Sequence[Any]]) -> Table:
    table: dict[str, Sequence[Any]] = {
        "key": [r.key for r in rows], "curve": [_label(r.group) for r in rows],
        "mode": [r.mode for r in rows], "status": [r.status for r in rows]}
    for n in names:
        table[n] = [r.get(n) for r in rows]
        table[f"uncertainty.{n}"] = [r.get(f"uncertainty.{n}") for r in rows]
    table.update(extra)
    return table


RATE_STRESS = Panel(_field("shear_rate"), _field("shear_stress"),
                    _field("uncertainty.shear_rate"), _field("uncertainty.shear_stress"),
                    r"shear rate $\dot\gamma$", r"shear stress $\tau$")
STRESS_VISCOSITY = Panel(_field("shear_stress"), _field("viscosity"),
                         _field("uncertainty.shear_stress"), _field("uncertainty.viscosity"),
                         r"shear stress $\tau$", r"viscosity $\eta$")
RHEOLOGY_KEYS = ("shear_rate", "shear_stress", "viscosity")


def rheology_figure(rows: list[SweepRow]) -> Plot:
    """Stress vs rate and viscosity vs stress, log-log, one curve per group (paper Fig. 4)."""
    fig, axes = new_figure("Rheology: (a) stress vs rate, (b) viscosity vs stress; open = "
                            "controlled rate, closed = controlled stress (cf. paper Fig. 4)",
                            sweep_caption(rows, ("shear_stress", "viscosity")), ncols=2,
                            size=(9.0, 4.6))
    _rheology_axes(axes, rows, (RATE_STRESS, STRESS_VISCOSITY), lambda r: r.group, _label,
                   lambda _g, i: MARKERS[i % len(MARKERS)])
    return Plot("rheology", fig, _table(rows, RHEOLOGY_KEYS, {}))


def hydrodynamics_figure(rows: list[SweepRow]) -> Plot:
    """The rheology curves with one curve per ``hydrodynamics.kind`` (paper Fig. 11)."""
    def kind(r: SweepRow) -> tuple:
        return tuple(sorted(r.group, key=lambda kv: kv[0] != "hydrodynamics.kind"))

    fig, axes = new_figure("Effect of the hydrodynamic approximation (cf. paper Fig. 11)",
                            sweep_caption(rows, ("shear_stress", "viscosity")), ncols=2,
                            size=(9.0, 4.6))
    _rheology_axes(axes, rows, (RATE_STRESS, STRESS_VISCOSITY), kind, _label,
                   lambda g, i: HYDRO_MARKERS.get(dict(g)["hydrodynamics.kind"],
                                                  MARKERS[i % len(MARKERS)]))
    return Plot("hydrodynamics", fig, _table(rows, RHEOLOGY_KEYS, {}))


VISCOSITY_PARTS = {"viscosity": "total", "viscosity_hydrodynamic": "hydrodynamic",
                   "viscosity_electrostatic": "electrostatic"}


def viscosity_parts_figure(rows: list[SweepRow]) -> Plot:
    """Total, hydrodynamic and electrostatic viscosity vs shear rate, a panel per group
    (paper Fig. 14)."""
    groups = list(dict.fromkeys(r.group for r in rows))
    ncols = min(len(groups), 3)
    nrows = -(-len(groups) // ncols)
    fig, axes = new_figure("Viscosity and its hydrodynamic and electrostatic parts "
                            "(cf. paper Fig. 14)", sweep_caption(rows, tuple(VISCOSITY_PARTS)),
                            ncols=ncols, nrows=nrows, size=(4.0 + 2.6 * ncols, 1.6 + 3.2 * nrows),
                            sharex=True, sharey=True)
    values = [r.get(n) for r in rows if r.status in ("ok", "unsteady") for n in VISCOSITY_PARTS]
    log_y = all(v > 0.0 for v in values if math.isfinite(v))
    for ax, group in zip(axes, groups, strict=False):
        for (_g, _mode), members in _curves([r for r in rows if r.group == group],
                                            lambda r: r.group).items():
            for name, color in zip(VISCOSITY_PARTS, COLORS, strict=False):
                panel = Panel(_field("shear_rate"), _field(name), _field("uncertainty.shear_rate"),
                              _field(f"uncertainty.{name}"), "", "")
                _draw_curve(ax, members, panel, color, "o")
        ax.set_xscale("log")
        ax.set_yscale("log" if log_y else "linear")
        ax.set_title(_label(group), fontsize=8)
        ax.set_xlabel(r"shear rate $\dot\gamma$")
        ax.grid(True, which="both", lw=0.3, color="0.85")
    for ax in axes[len(groups):]:
        ax.set_visible(False)
    axes[0].set_ylabel(r"viscosity  [$\eta_s$]")
    handles = [Line2D([], [], color=c, marker="o", label=lbl)
               for lbl, c in zip(VISCOSITY_PARTS.values(), COLORS, strict=False)]
    axes[0].legend(handles=handles + _status_handles(rows), fontsize=7, loc="best")
    for ax in axes:
        log_ticks(ax)
    return Plot("viscosity_parts", fig, _table(rows, tuple(VISCOSITY_PARTS), {}))


@dataclass(frozen=True)
class Scale:
    """Per-curve scales of the collapse: G0 of its lattice and eta_inf at its highest rate."""

    g0: float
    eta_inf: float
    rate: float


def collapse_scales(rows: list[SweepRow],
                    modulus: Callable[[Path], float]) -> dict[tuple, Scale]:
    """Scales of every group with at least two steady runs (``modulus`` maps a config to G0)."""
    scales = {}
    for group in dict.fromkeys(r.group for r in rows):
        good = [r for r in rows if r.group == group and r.status == "ok"
                and _positive(r.get("shear_rate")) and _positive(r.get("viscosity"))]
        if len(good) >= 2 and good[0].config_path.exists():
            top = max(good, key=lambda r: r.get("shear_rate"))
            scales[group] = Scale(modulus(top.config_path), top.get("viscosity"),
                                  top.get("shear_rate"))
    return scales


def static_modulus(config_path: Path) -> float:
    """G0 of a run's resolved config, as ``colloidkit properties`` reports it."""
    from colloidkit.config import load_config
    from colloidkit.workflows.properties import static_properties

    return float(static_properties(load_config(config_path))["G0"])


def collapsed_figure(rows: list[SweepRow], scales: dict[tuple, Scale]) -> Plot:
    """Stress/G0 vs rate eta_inf/G0 and eta/eta_inf vs stress/G0 (paper Figs. 8-10)."""
    shown = [r for r in rows if r.group in scales]

    def s(r: SweepRow) -> Scale:
        return scales[r.group]

    def label(group: tuple) -> str:
        sc = scales[group]
        return f"{_label(group)}: G0={sc.g0:.3g}, eta_inf~{sc.eta_inf:.3g} (rate {sc.rate:.3g})"

    panels = (
        Panel(_field("shear_rate", lambda r: s(r).eta_inf / s(r).g0),
              _field("shear_stress", lambda r: 1.0 / s(r).g0),
              _field("uncertainty.shear_rate", lambda r: s(r).eta_inf / s(r).g0),
              _field("uncertainty.shear_stress", lambda r: 1.0 / s(r).g0),
              r"$\dot\gamma\,\eta_\infty/G_0$", r"$\tau/G_0$"),
        Panel(_field("shear_stress", lambda r: 1.0 / s(r).g0),
              _field("viscosity", lambda r: 1.0 / s(r).eta_inf),
              _field("uncertainty.shear_stress", lambda r: 1.0 / s(r).g0),
              _field("uncertainty.viscosity", lambda r: 1.0 / s(r).eta_inf),
              r"$\tau/G_0$", r"$\eta/\eta_\infty$"))
    left_out = len(rows) - len(shown)
    caption = ("eta_inf is ESTIMATED as the viscosity of the steady run at the highest shear "
               "rate of each curve (not an extrapolated limit); G0 from the static properties "
               "of the resolved config. "
               + (f"{left_out} runs of curves with < 2 steady runs left out. " if left_out else "")
               + sweep_caption(shown, ("shear_stress", "viscosity")))
    fig, axes = new_figure("Collapsed rheology, scaled by G0 and eta_inf (cf. paper Figs. 8-10)",
                            caption, ncols=2, size=(9.0, 4.8))
    _rheology_axes(axes, shown, panels, lambda r: r.group, label,
                   lambda _g, i: MARKERS[i % len(MARKERS)])
    extra = {"G0": [s(r).g0 for r in shown], "eta_inf": [s(r).eta_inf for r in shown],
             "reduced_rate": [panels[0].x(r) for r in shown],
             "reduced_stress": [panels[0].y(r) for r in shown],
             "reduced_viscosity": [panels[1].y(r) for r in shown]}
    return Plot("collapsed", fig, _table(shown, RHEOLOGY_KEYS, extra))


def is_ablation(rows: list[SweepRow]) -> bool:
    """True when every run has the same flow (one mode, one configured rate or stress) and
    something else is swept: an ablation, drawn as bars per combination, not as curves."""
    controls = {(r.mode, r.control) for r in rows}
    return len(rows) >= 2 and bool(rows[0].group) and len(controls) == 1


#: Bars of the ablation figure: panel -> {summary key: legend label}.
ABLATION_PANELS = (
    ({"viscosity": r"$\eta$ (total)", "viscosity_hydrodynamic": r"$\eta_{hyd}$",
      "viscosity_electrostatic": r"$\eta_{el}$"}, r"viscosity  [$\eta_s$]"),
    ({"N1": r"$N_1$", "N2": r"$N_2$"}, r"$N_1, N_2$  [$3\epsilon\psi^2/a^2$]"),
)
UNSTEADY_HATCH = "////"


def _measured(rows: list[SweepRow]) -> list[SweepRow]:
    return [r for r in rows if r.status in ("ok", "unsteady")]


def _panel_scale(rows: list[SweepRow], keys: Sequence[str]) -> float:
    """Largest |value| of ``keys`` over the measured runs: the reference of visible errors."""
    return max((abs(r.get(k)) for r in _measured(rows) for k in keys
                if math.isfinite(r.get(k))), default=0.0)


def _bar_panel(ax, rows: list[SweepRow], keys: dict[str, str]) -> int:
    """Grouped bars of ``keys`` per run (one group per combination, x = 0, 1, ...), one-sigma
    error bars where visible; not-steady runs hatched, failed and at-rest runs named.
    Returns the number of error bars drawn."""
    width = 0.8 / len(keys)
    measured = _measured(rows)
    scale = _panel_scale(rows, keys)
    drawn = 0
    for j, (key, color) in enumerate(zip(keys, COLORS, strict=False)):
        for i, r in enumerate(rows):
            if r not in measured or not math.isfinite(r.get(key)):
                continue
            x = i + (j - (len(keys) - 1) / 2) * width
            unsteady = r.status == "unsteady"
            ax.bar(x, r.get(key), width, color=color, alpha=0.55 if unsteady else 1.0,
                   hatch=UNSTEADY_HATCH if unsteady else None, edgecolor="0.2", lw=0.6)
            err = visible_errors([r.get(key)], [r.get(f"uncertainty.{key}")], scale)
            if err is not None:
                ax.errorbar(x, r.get(key), yerr=err, fmt="none", ecolor="k", elinewidth=1,
                            capsize=3)
                drawn += 1
    for i, r in enumerate(rows):
        if r.status in ("failed", "at_rest"):
            ax.text(i, 0.0, "failed" if r.status == "failed" else "at rest", rotation=90,
                    ha="center", va="bottom", fontsize=7, color="0.3",
                    transform=ax.get_xaxis_transform())
    for _, _, b in _blocks(rows)[:-1]:
        ax.axvline(b + 0.5, color="0.75", lw=0.6)
    ax.axhline(0.0, color="0.4", lw=0.6)
    ax.grid(True, axis="y", lw=0.3, color="0.85")
    ax.set_xlim(-0.6, len(rows) - 0.4)
    return drawn


def _blocks(rows: list[SweepRow]) -> list[tuple[str, int, int]]:
    """Runs of consecutive rows with the same values of all but the last swept axis:
    (label, first index, last index)."""
    blocks: list[tuple[str, int, int]] = []
    for i, r in enumerate(rows):
        label = ", ".join(v for _, v in r.group[:-1])
        if blocks and blocks[-1][0] == label:
            blocks[-1] = (label, blocks[-1][1], i)
        else:
            blocks.append((label, i, i))
    return blocks


def _category_labels(ax, rows: list[SweepRow]) -> None:
    """Label the combinations under ``ax`` and name the axes: the last swept axis per bar
    group, the axes before it once per block of groups, blocks separated by ticks."""
    names = [axis_name(k) for k, _ in rows[0].group]
    inner = [dict(r.group)[rows[0].group[-1][0]] for r in rows]
    ax.set_xticks(range(len(rows)), labels=inner, fontsize=8)
    if len(names) == 1:
        ax.set_xlabel(names[0])
        return
    blocks = _blocks(rows)
    sec = ax.secondary_xaxis(location=0)
    sec.set_xticks([0.5 * (a + b) for _, a, b in blocks],
                   labels=[f"\n{label}" for label, _, _ in blocks], fontsize=8.5)
    sec.tick_params("x", length=0, pad=8)
    edges = ax.secondary_xaxis(location=0)
    edges.set_xticks([b + 0.5 for _, _, b in blocks[:-1]], labels=[])
    edges.tick_params("x", length=30, width=0.8, color="0.5")
    sec.set_xlabel(f"{names[-1]} (upper row), grouped by {', '.join(names[:-1])} (lower row)")


def ablation_figure(rows: list[SweepRow]) -> Plot:
    """Grouped bars of eta, eta_hyd, eta_el (top) and N1, N2 (bottom) for each combination of an
    ablation (``is_ablation``), one-sigma error bars; not-steady runs hatched."""
    mode, control = rows[0].mode, rows[0].control
    flow = f"controlled {'shear stress' if mode == 'stress' else 'shear rate'} {control:.4g}"
    keys = tuple(k for keys, _ in ABLATION_PANELS for k in keys)
    caption = (f"All runs at {flow}. Error bars: the one-sigma uncertainty of summary.json, drawn "
               f"where larger than {VISIBLE_ERROR:.1%} of the panel's largest |value|. "
               + sweep_caption(rows, ("viscosity", "N1", "N2"), unsteady="hatched, pale",
                               failed="no bar, named"))
    names = " x ".join(axis_name(k) for k, _ in rows[0].group)
    fig, axes = new_figure(f"Ablation: {names} at {flow}", caption, nrows=2,
                            size=(max(6.4, 2.0 + 0.95 * len(rows)), 7.2), sharex=True)
    drawn = 0
    for ax, (panel_keys, ylabel) in zip(axes, ABLATION_PANELS, strict=True):
        drawn += _bar_panel(ax, rows, panel_keys)
        ax.set_ylabel(ylabel)
        handles = [Patch(facecolor=c, edgecolor="0.2", label=lbl)
                   for lbl, c in zip(panel_keys.values(), COLORS, strict=False)]
        if any(r.status == "unsteady" for r in rows):
            handles.append(Patch(facecolor="white", edgecolor="0.2", hatch=UNSTEADY_HATCH,
                                 label="not steady"))
        ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[0].tick_params("x", labelbottom=False)
    _category_labels(axes[-1], rows)
    bars = len(_measured(rows)) * len(keys)
    fig.supxlabel("\n".join(textwrap.wrap(
        f"{drawn} of {bars} error bars are large enough to draw. " + caption,
        width=int(fig.get_figwidth() * 17))), x=0.01, ha="left", fontsize=6.5, color="0.25")
    columns = {axis: [dict(r.group).get(axis, "") for r in rows] for axis, _ in rows[0].group}
    return Plot("ablation", fig, _table(rows, keys, columns))


#: Sweep axes that set what breaks a symmetric orbit (the band figure spans their values).
SYMMETRY_AXES = ("run.symmetry_breaking", "lattice.noise")


def symmetry_band_figure(rows: list[SweepRow], axis: str) -> Plot:
    """Stress vs rate at controlled rate: at each rate the band between the smallest and largest
    stress over the values of ``axis`` (a symmetry-breaking level), each level's points on it.
    Where the band is wide the averages depend on what breaks the symmetry."""
    rated = [r for r in rows if r.mode == "rate" and _positive(r.get("shear_stress"))]
    levels = sorted({dict(r.group)[axis] for r in rated}, key=_number)
    others = tuple(a for a, _ in rows[0].group if a != axis)
    caption = (f"Band: the range of the shear stress over {axis_name(axis)} = "
               f"{', '.join(levels)} at each rate (one-sigma error bars on the points). "
               + sweep_caption(rated, ("shear_stress",)))
    fig, axes = new_figure(f"Shear stress against the symmetry-breaking level ({axis})",
                           caption, size=(6.4, 4.8))
    ax = axes[0]
    curves: dict[tuple, list[SweepRow]] = {}
    for r in rated:
        curves.setdefault(tuple(v for a, v in r.group if a in others), []).append(r)
    for i, members in enumerate(curves.values()):
        by_rate: dict[float, list[float]] = {}
        for r in members:
            by_rate.setdefault(r.get("shear_rate"), []).append(r.get("shear_stress"))
        x = sorted(by_rate)
        ax.fill_between(x, [min(by_rate[v]) for v in x], [max(by_rate[v]) for v in x],
                        color=COLORS[i % len(COLORS)], alpha=0.25, lw=0)
    for j, level in enumerate(levels):
        pts = sorted((r for r in rated if dict(r.group)[axis] == level),
                     key=lambda r: r.get("shear_rate"))
        ys = [r.get("shear_stress") for r in pts]
        ax.errorbar([r.get("shear_rate") for r in pts], ys,
                    yerr=visible_errors(ys, [r.get("uncertainty.shear_stress") for r in pts]),
                    ls="none", marker=MARKERS[j % len(MARKERS)], ms=5, capsize=2,
                    color="0.2", mfc="white", label=f"{axis_name(axis)} = {level}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"shear rate $\dot\gamma$")
    ax.set_ylabel(r"shear stress $\tau$")
    ax.grid(True, which="both", lw=0.3, color="0.85")
    log_ticks(ax)
    ax.legend(fontsize=7, loc="best")
    return Plot("symmetry_band", fig, _table(rated, ("shear_stress",), {}))


def sweep_figures(path: Path, rows: list[SweepRow]) -> list[Plot]:
    """Every figure that applies to a sweep: the ablation bars when all runs share one flow
    (``is_ablation``), otherwise the curves."""
    if not rows:
        raise ValueError(f"{path / 'results.csv'} has no rows")
    if is_ablation(rows):
        return [ablation_figure(rows)]
    plots = [rheology_figure(rows), viscosity_parts_figure(rows)]
    scales = collapse_scales(rows, static_modulus)
    if scales:
        plots.append(collapsed_figure(rows, scales))
    if any(k == "hydrodynamics.kind" for k, _ in rows[0].group):
        plots.append(hydrodynamics_figure(rows))
    for axis in SYMMETRY_AXES:
        if any(k == axis for k, _ in rows[0].group):
            plots.append(symmetry_band_figure(rows, axis))
    return plots


# ---------------------------------------------------------------------------------- entry ---

def _missing(path: Path, names: Sequence[str]) -> list[str]:
    return [n for n in names if not (path / n.rstrip("/")).exists()]


def plot_directory(path: Path) -> list[Path]:
    """Make every figure that applies to a run or sweep directory; return the PNGs written.

    Figures (PNG) and their data (CSV, same stem) go to ``path/figures/``, written atomically.
    Raises ValueError naming what is missing when ``path`` is neither kind of directory.
    """
    path = Path(path)
    run_missing = _missing(path, ("summary.json", "timeseries.h5"))
    sweep_missing = _missing(path, ("results.csv", "runs/"))
    if not run_missing:
        plots = run_figures(load_run(path))
    elif not sweep_missing:
        plots = sweep_figures(path, load_sweep(path))
    else:
        failed = ""
        if "summary.json" not in run_missing:
            reason = json.loads((path / "summary.json").read_text()).get("failed")
            failed = f" (the run failed: {reason})" if reason else ""
        raise ValueError(
            f"{path} is neither a run directory (missing {', '.join(run_missing)}){failed} nor "
            f"a sweep directory (missing {', '.join(sweep_missing)})")
    return [write_plot(p, path / "figures") for p in plots]
