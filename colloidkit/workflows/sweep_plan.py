"""Sweep files and their plan: a base config plus axes expanded into chains of runs.

The sweep-file format is described key by key in ``SWEEP_FILE_KEYS`` and in
``colloidkit.workflows.sweep``. A point is keyed by its config hash (plus, under continuation,
the key of the run it starts from); every point is validated before any runs.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from colloidkit.config import (
    PLUGIN_SECTIONS,
    ConfigError,
    apply_settings,
    parse_config,
    read_yaml,
    resolve_section,
)

#: Every key of a sweep file and what it does (docs/config_reference.md is made from this).
SWEEP_FILE_KEYS = {
    "base": "required. The config every run starts from: a path (relative to the sweep file) or "
            "an inline mapping",
    "set": "optional mapping of dotted config keys to values, applied to `base` before the "
           "axes (e.g. `{run.max_cycles: 50}`)",
    "axes": "required mapping of dotted config keys to values: a list, `{log: [a, b], num: n}` "
            "or `{linear: [a, b], num: n}`. A key may be a whole section (a list of mappings, "
            "labelled in results.csv by `<section>.kind` and the keys that differ). Setting a "
            "model kind (`hydrodynamics.kind`, `constraint.kind`, `potential.kind`, "
            "`integrator.kind`) or `flow.mode` drops the parameters the new choice does not "
            "take (one note on stderr)",
    "combine": "`product` (default: every combination, first axis outermost) or `zip` (axes of "
               "equal length, taken together)",
    "continuation": "`none` (default; independent runs), `up` or `down`: along "
                    "`continuation_axis`, each run starts from the previous run's final lattice",
    "continuation_axis": "the axis continued along (default: `flow.shear_rate` or "
                         "`flow.shear_stress`, whichever is swept)",
    "out": "output directory, relative to the sweep file (default `runs/<sweep file stem>`): "
           "`results.csv` (one row per run: swept columns, `key`, then every summary key) and "
           "`runs/<key>/` (each run's summary.json, timeseries.h5, config.resolved.yaml)",
}
SWEEP_KEYS = set(SWEEP_FILE_KEYS)


class SweepError(RuntimeError):
    """A sweep that cannot run (bad sweep file, directory locked by another sweep, ...)."""


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: its swept values, full config data and key."""

    values: dict[str, Any]
    config: dict[str, Any]
    key: str
    start_from: str | None = None  # key of the run whose final lattice starts this one
    labels: dict[str, Any] | None = None  # table columns of the swept values (axis_labels)

    def columns(self) -> dict[str, Any]:
        """The swept values as results.csv columns."""
        return self.values if self.labels is None else self.labels

    def result(self, summary: dict[str, Any]) -> dict[str, Any]:
        """This point's entry in a sweep's results: values, columns, key and summary."""
        return {"values": self.values, "columns": self.columns(), "key": self.key,
                "summary": summary}


def axis_values(spec: Any, name: str) -> list[Any]:
    """An axis as a list: explicit list, {log: [a, b], num: n} or {linear: [a, b], num: n}."""
    if isinstance(spec, list):
        if not spec:
            raise ConfigError(f"axes.{name}: empty list")
        return spec
    if isinstance(spec, dict) and set(spec) in ({"log", "num"}, {"linear", "num"}):
        kind = "log" if "log" in spec else "linear"
        bounds, num = spec[kind], spec["num"]
        if not (isinstance(bounds, list) and len(bounds) == 2 and all(
                isinstance(b, int | float) and not isinstance(b, bool) for b in bounds)):
            raise ConfigError(f"axes.{name}.{kind}: expected two numbers [a, b], got {bounds!r}")
        if not isinstance(num, int) or isinstance(num, bool):
            raise ConfigError(f"axes.{name}.num: expected a whole number, got {num!r}")
        if num < 1:
            raise ConfigError(f"axes.{name}.num: must be >= 1")
        lo, hi = bounds
        if kind == "log":
            if lo <= 0 or hi <= 0:
                raise ConfigError(f"axes.{name}.log: bounds must be positive")
            return [float(v) for v in np.geomspace(lo, hi, num)]
        return [float(v) for v in np.linspace(lo, hi, num)]
    raise ConfigError(f"axes.{name}: expected a list or {{log|linear: [a, b], num: n}}")


def axis_labels(name: str, values: list[Any]) -> list[dict[str, Any]]:
    """results.csv columns of each value of an axis: ``{name: value}``, or, for an axis that
    sweeps a whole section (mappings), one ``name.key`` column per key that differs between the
    values, led by ``name.kind`` for a plugin section (so ``hydrodynamics: [{kind: dilute},
    ...]`` is labelled ``hydrodynamics.kind`` like the axis ``hydrodynamics.kind``)."""
    if not all(isinstance(v, dict) for v in values):
        return [{name: v} for v in values]
    if name in PLUGIN_SECTIONS:  # defaults filled, so {} and {kind: dilute} are the same
        values = [resolve_section(name, v) for v in values]
    keys = list(dict.fromkeys(k for v in values for k in v))
    # a key varies when the values that have it differ (a kind without it is left blank)
    varying = [k for k in keys
               if len({json.dumps(v[k], sort_keys=True) for v in values if k in v}) > 1]
    if name in PLUGIN_SECTIONS:
        varying = ["kind", *(k for k in varying if k != "kind")]
    shown = varying or keys
    return [{f"{name}.{k}": v.get(k) for k in shown} for v in values]


def _key(config_hash: str, start_from: str | None) -> str:
    if start_from is None:
        return config_hash
    return hashlib.sha256(f"{config_hash}<-{start_from}".encode()).hexdigest()[:16]


def plan(sweep_path: str | Path) -> tuple[list[list[RunSpec]], Path]:
    """Expand a sweep file into chains of runs (a chain runs in order; chains run in parallel)."""
    path = Path(sweep_path)
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: a sweep file is a mapping")
    unknown = set(data) - SWEEP_KEYS
    if unknown:
        raise ConfigError(f"{path}: unknown sweep keys {sorted(unknown)}; valid: "
                          f"{sorted(SWEEP_KEYS)}")
    base = data.get("base")
    if isinstance(base, str):
        base = read_yaml(path.parent / base)
    if not isinstance(base, dict):
        raise ConfigError(f"{path}: 'base' must be a config path or mapping")
    extra = data.get("set") or {}
    if not isinstance(extra, dict):
        raise ConfigError(f"{path}: 'set' must map dotted config keys to values")
    base = apply_settings(base, extra)
    axes = data.get("axes") or {}
    if not isinstance(axes, dict) or not axes:
        raise ConfigError(f"{path}: 'axes' must map config fields to values")
    names = list(axes)
    values = [axis_values(axes[n], n) for n in names]
    labels = [axis_labels(n, v) for n, v in zip(names, values, strict=True)]
    points = _combine([list(range(len(v))) for v in values], data.get("combine", "product"),
                      path)
    continuation = data.get("continuation", "none")
    if continuation not in ("none", "up", "down"):
        raise ConfigError(f"{path}: continuation must be none, up or down")
    chain_axis = data.get("continuation_axis") or next(
        (n for n in names if n in ("flow.shear_rate", "flow.shear_stress")), None)
    if continuation != "none" and chain_axis not in names:
        raise ConfigError(f"{path}: continuation needs continuation_axis among the axes")
    chains: dict[Any, list[tuple[dict[str, Any], dict[str, Any]]]] = {}
    for i, point in enumerate(points):
        vals = {n: values[a][j] for a, (n, j) in enumerate(zip(names, point, strict=True))}
        cols = {k: v for a, j in enumerate(point) for k, v in labels[a][j].items()}
        # independent runs are chains of one; under continuation a chain is one line along
        # the continuation axis with every other axis fixed
        group = i if continuation == "none" else tuple(
            (n, repr(v)) for n, v in vals.items() if n != chain_axis)
        chains.setdefault(group, []).append((vals, cols))
    notices: dict[str, None] = {}
    out_chains = []
    for members in chains.values():
        if continuation != "none":
            members.sort(key=lambda m: m[0][chain_axis], reverse=continuation == "down")
        previous = None
        chain = []
        for vals, cols in members:
            cfg_data = apply_settings(base, vals, notify=lambda d: notices.setdefault(d.notice()))
            config = _validated(cfg_data, vals, path)  # every run before any starts
            key = _key(config.hash(), previous)
            chain.append(RunSpec(vals, cfg_data, key, previous, cols))
            previous = key if continuation != "none" else None
        out_chains.append(chain)
    for notice in notices:
        print(f"{notice} (sweep {path.name})", file=sys.stderr)
    if "out" in data and not isinstance(data["out"], str):
        raise ConfigError(f"{path}: 'out' must be a directory path")
    out = Path(data["out"]) if "out" in data else Path("runs") / path.stem
    if "out" in data and not out.is_absolute():
        out = path.parent / out
    return out_chains, out


def _combine(indices: list[list[int]], combine: Any, path: Path) -> list[tuple[int, ...]]:
    """Points of the sweep as index tuples into each axis: ``product`` or ``zip``."""
    if combine == "product":
        return list(itertools.product(*indices))
    if combine == "zip":
        if len({len(v) for v in indices}) != 1:
            raise ConfigError(f"{path}: combine: zip needs axes of equal length")
        return list(zip(*indices, strict=True))
    raise ConfigError(f"{path}: combine must be 'product' or 'zip'")


def _validated(cfg_data: dict[str, Any], vals: dict[str, Any], path: Path):
    """The Config of one sweep point; a ConfigError names the point."""
    try:
        return parse_config(cfg_data)
    except ConfigError as exc:
        point = ", ".join(f"{n}={v}" for n, v in vals.items())
        raise ConfigError(f"{path}: sweep point {point}: {exc}") from None


def point_dir(out: Path, key: str) -> Path:
    """The run directory of the sweep point ``key`` under the sweep directory ``out``."""
    return out / "runs" / key


def slowest_first(chains: list[list[RunSpec]]) -> list[list[RunSpec]]:
    """Chains in submission order, the expected slowest first, so a pool's last runs are short.

    Controlled-stress chains lead (lowest stress, nearest the yield stress, first); then
    controlled-rate chains by sum(rate^-0.7), the growth of a run's evaluations as the rate
    falls (fcc2 full SD: 2.7e4 to steady state at 1e-2, 6.9e5 at 1e-4). Order only: results
    and resumption do not depend on it.
    """
    def rank(chain: list[RunSpec]) -> tuple[int, float]:
        flows = [spec.config.get("flow") or {} for spec in chain]
        if any(f.get("mode") == "stress" for f in flows):
            return 0, min(float(f.get("shear_stress") or 0.0) for f in flows)
        rates = [float(f.get("shear_rate") or 1.0) for f in flows]
        return 1, -sum(r ** -0.7 for r in rates)

    return sorted(chains, key=rank)
