"""An ablation (every run at one flow, model kinds or parameters swept): grouped bars of the
viscosity and its parts, and of N1, N2, per combination, with one-sigma error bars.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence

from matplotlib.patches import Patch

from colloidkit.plots.common import COLORS, VISIBLE_ERROR, Plot, new_figure, visible_errors
from colloidkit.plots.sweeps import SweepRow, axis_name, measured, sweep_caption, sweep_table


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


def _panel_scale(rows: list[SweepRow], keys: Sequence[str]) -> float:
    """Largest |value| of ``keys`` over the measured runs: the reference of visible errors."""
    return max((abs(r.get(k)) for r in measured(rows) for k in keys
                if math.isfinite(r.get(k))), default=0.0)


def _bar_panel(ax, rows: list[SweepRow], keys: dict[str, str]) -> int:
    """Grouped bars of ``keys`` per run (one group per combination, x = 0, 1, ...), one-sigma
    error bars where visible; not-steady runs hatched, failed and at-rest runs named.
    Returns the number of error bars drawn."""
    width = 0.8 / len(keys)
    done = measured(rows)
    scale = _panel_scale(rows, keys)
    drawn = 0
    for j, (key, color) in enumerate(zip(keys, COLORS, strict=False)):
        for i, r in enumerate(rows):
            if r not in done or not math.isfinite(r.get(key)):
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
    bars = len(measured(rows)) * len(keys)
    fig.supxlabel("\n".join(textwrap.wrap(
        f"{drawn} of {bars} error bars are large enough to draw. " + caption,
        width=int(fig.get_figwidth() * 17))), x=0.01, ha="left", fontsize=6.5, color="0.25")
    columns = {axis: [dict(r.group).get(axis, "") for r in rows] for axis, _ in rows[0].group}
    return Plot("ablation", fig, sweep_table(rows, keys, columns))
