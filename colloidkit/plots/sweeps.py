"""A sweep directory's table: results.csv read into rows (curve, mode, status, values), the
accuracy-and-cost caption of a sweep figure, curve labels and the CSV table behind each figure.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from colloidkit.plots.common import Table, fmt

#: Swept columns that are the curve's axis, not a property of the curve.
FLOW_AXES = ("flow.shear_rate", "flow.shear_stress", "flow.mode")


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
        """The value of column ``name``; NaN where the run has none."""
        return self.values.get(name, math.nan)


def number(text: str | None) -> float:
    """A CSV cell as a float; NaN when empty or not a number."""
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
    values = {k: number(v) for k, v in raw.items() if k not in axes and k != "key"}
    if status == "failed":
        values = {"shear_rate": number(str(flow.get("shear_rate", ""))),
                  "shear_stress": number(str(flow.get("shear_stress", "")))}
    elif status == "at_rest":
        values["shear_rate"] = values["viscosity"] = math.nan
    group = tuple((a, raw[a]) for a in axes if a not in FLOW_AXES)
    cost = {k: number(raw.get(k)) for k in ("wall_time_s", "rhs_evals")}
    control = number(str(flow.get("shear_stress" if mode == "stress" else "shear_rate", "")))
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
    return fmt(lo, digits) if lo == hi else f"{fmt(lo, digits)}-{fmt(hi, digits)}"


def _relative_sigma(row: SweepRow, key: str) -> float:
    value = row.get(key)
    return abs(row.get(f"uncertainty.{key}") / value) if value != 0.0 else math.nan


def measured(rows: list[SweepRow]) -> list[SweepRow]:
    """The rows that have averages: steady or not, but neither failed nor at rest."""
    return [r for r in rows if r.status in ("ok", "unsteady")]


def sweep_caption(rows: list[SweepRow], keys: Sequence[str],
                  unsteady: str = "grey, hollow",
                  failed: str = "grey x on an axis at the value they have") -> str:
    """Accuracy and cost of a sweep figure: ranges over its runs, and how many runs are what;
    ``unsteady`` and ``failed`` say how the figure marks those runs."""
    counts = {s: sum(r.status == s for r in rows) for s in ("ok", "unsteady", "at_rest", "failed")}
    done = measured(rows)
    spread = "; ".join(f"sigma({k})/|{k}| {_span([_relative_sigma(r, k) for r in done])}"
                       for k in keys)
    wall = [r.cost["wall_time_s"] for r in rows]
    total = sum(w for w in wall if math.isfinite(w))
    seeded = sum(r.get("roundoff_seeded_departures") > 0 for r in done)
    seeding = (f" {seeded} runs have slips seeded by round-off: their averages may depend on "
               "numerical noise beyond their sigma (docs/accuracy.md)." if seeded else "")
    return (f"{len(rows)} runs: {counts['ok']} steady, {counts['unsteady']} not steady "
            f"({unsteady}), {counts['at_rest']} at rest and {counts['failed']} failed "
            f"({failed}). 1 sigma over the runs: {spread}. Energy-balance "
            f"residual {_span([r.get('energy_balance_error') for r in done])}. Cost per run: "
            f"wall time {_span(wall, 3)} s (total {fmt(total, 3)} s), rhs evals "
            f"{_span([r.cost['rhs_evals'] for r in rows], 3)}.{seeding}")


def axis_name(column: str) -> str:
    """Short name of a swept column: ``hydrodynamics.kind`` -> ``hydrodynamics``, ``lattice.phi``
    -> ``phi``."""
    parts = column.split(".")
    return parts[-2] if parts[-1] == "kind" and len(parts) > 1 else parts[-1]


def curve_label(group: tuple[tuple[str, str], ...]) -> str:
    """Legend label of a curve: ``axis=value`` for each swept axis, e.g. ``hydrodynamics=dilute,
    phi=0.3``."""
    return ", ".join(f"{axis_name(k)}={v}" for k, v in group if v != "") or "all runs"


def sweep_table(rows: list[SweepRow], names: Sequence[str],
                extra: dict[str, Sequence[Any]]) -> Table:
    """The CSV behind a sweep figure: key, curve, mode, status, each of ``names`` with its one
    sigma, then the ``extra`` columns."""
    table: dict[str, Sequence[Any]] = {
        "key": [r.key for r in rows], "curve": [curve_label(r.group) for r in rows],
        "mode": [r.mode for r in rows], "status": [r.status for r in rows]}
    for n in names:
        table[n] = [r.get(n) for r in rows]
        table[f"uncertainty.{n}"] = [r.get(f"uncertainty.{n}") for r in rows]
    table.update(extra)
    return table

