"""Work-precision study of one scene: error of the time averages against run time, per knob.

The knobs are declared by the scene's components: each component class (potential,
hydrodynamics, integrator) may list ``convergence_knobs``, {parameter: knob} with the knob a
mapping of

* ``values``: the settings the study runs (may be empty);
* ``reference``: the tight setting of both references;
* ``long_reference`` (optional): the long-window reference's setting instead;
* ``model_choice`` (optional, True): the long-window reference keeps the scene's own value (a
  model choice such as the lubrication cutoff, measured by its own fixed-window rows);
* ``with`` (optional): further parameters of the same section set alongside each value (the
  integrator methods compared at one tolerance).

Two kinds of knob, two references:

* discretisation knobs (every declared knob with values) are varied one at a time from the
  tight settings and averaged over the same fixed window (``window`` cycles, the second half
  averaged), so the difference from the fixed-window reference is their error alone, not a
  difference of averaging windows;
* averaging knobs (``run.steady_tol``, ``run.cycles``) and all defaults together (the scene as
  configured) are compared with the long-window reference (``LONG_WINDOW`` times as many
  cycles): their error is that of the finite averaging window plus the numerics, the error a
  user gets for the model configured. Both references average the second half of their window
  with smooth weights (``analysis.unsteady_averages``), accurate for quasi-periodic motion.

For each setting: relative error of the time-averaged shear stress, viscosity, N1, N2; wall
time; right-hand-side evaluations. Outputs: ``convergence.csv``, ``work_precision.png``
(log-log error vs wall time, one curve per knob) and ``pareto.json`` (for 1e-2, 1e-3, 1e-4 in
stress and viscosity: the cheapest discretisation and the cheapest averaging setting).
"""

from __future__ import annotations

import copy
import csv
import io
import json
from pathlib import Path
from typing import Any

from colloidkit.config import apply_overrides, apply_settings, parse_config, read_yaml
from colloidkit.core.registry import registry
from colloidkit.io.files import write_json, write_text
from colloidkit.workflows.sweep import RunSpec, local_pool, run_chain, sweep_lock

#: The sections whose component classes declare knobs, in the order the study runs them.
KNOB_SECTIONS = ("integrator", "potential", "hydrodynamics")
#: A steady tolerance no run meets: the run goes to max_cycles and averages its second half.
NEVER_STEADY = 1e-14
#: The long-window reference runs this many times the study's window, at settings whose
#: discretisation error (the fixed-window rows show it) is far below its averaging error.
LONG_WINDOW = 4
AVERAGING_KNOBS: dict[str, list[Any]] = {
    "run.steady_tol": [1e-1, 1e-2, 1e-3, 1e-4],
    "run.cycles": [1, 2, 3, 5],
}
COMPARED = ("shear_stress", "viscosity", "N1", "N2")
#: Where the log-scale plot draws an error of exactly 0 (a run identical to its reference).
ZERO_ERROR_DRAWN_AT = 1e-16
TARGETS = (1e-2, 1e-3, 1e-4)


def declared_knobs(base: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """{"section.parameter": knob} of the scene's components (module docstring)."""
    config = parse_config(base)
    reg = registry()
    knobs = {}
    for section in KNOB_SECTIONS:
        cls = reg.get(section, getattr(config, section).kind)
        for name, knob in getattr(cls, "convergence_knobs", {}).items():
            knobs[f"{section}.{name}"] = knob
    return knobs


def references(knobs: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The tight settings of both references: each knob's ``reference``."""
    return {k: v["reference"] for k, v in knobs.items() if "reference" in v}


def settings(base: dict[str, Any], window: int = 60
             ) -> list[tuple[str, Any, str, dict[str, Any]]]:
    """(knob, value, reference name, config data) of every run of the study; the first two are
    the references "fixed_window" and "long_window" (reference name "" for themselves)."""
    knobs = declared_knobs(base)
    tight = references(knobs)
    long = apply_settings(base, {
        **{k: v.get("long_reference", tight[k]) for k, v in knobs.items()
           if k in tight and not v.get("model_choice")},
        "run.steady_tol": NEVER_STEADY, "run.max_cycles": LONG_WINDOW * window})
    fixed = apply_settings(base, {**tight, "run.steady_tol": NEVER_STEADY,
                                  "run.max_cycles": window})
    out = [("reference", "fixed_window", "", fixed), ("reference", "long_window", "", long)]
    for knob, spec in knobs.items():
        section = knob.split(".")[0]
        extra = {f"{section}.{name}": value for name, value in spec.get("with", {}).items()}
        for v in spec["values"]:
            out.append((knob, v, "fixed_window", apply_settings(fixed, {knob: v, **extra})))
    for knob, values in AVERAGING_KNOBS.items():
        for v in values:
            out.append((knob, v, "long_window", apply_settings(base, {knob: v})))
    out.append(("defaults", "all", "long_window", copy.deepcopy(base)))
    return out


def study(config_path: str | Path, out: Path, workers: int | None = None,
          overrides: list[str] | None = None, window: int = 60) -> dict[str, Path]:
    """Run the study into ``out`` (resumable) and write its table, plot and Pareto choices."""
    base = apply_overrides(read_yaml(config_path), overrides or [])
    plan = settings(base, window)
    specs = [RunSpec({knob: value}, data, parse_config(data).hash())
             for knob, value, _, data in plan]
    with sweep_lock(out):
        with local_pool(workers) as pool:
            futures = [pool.submit(run_chain, [spec], str(out)) for spec in specs]
            summaries = [f.result()[0]["summary"] for f in futures]
    refs = {"fixed_window": summaries[0], "long_window": summaries[1]}
    rows = []
    for (knob, value, ref_name, _), s in zip(plan, summaries, strict=True):
        ref = refs.get(ref_name or "long_window")
        row = {"knob": knob, "value": value, "reference": ref_name or "—",
               "wall_time_s": s.get("wall_time_s"), "rhs_evals": s.get("rhs_evals"),
               "cycles": s.get("cycles"), "steady": s.get("steady")}
        for key in COMPARED:
            a, b = s.get(key), ref.get(key)
            row[f"error_{key}"] = (abs(a - b) / abs(b) if a is not None and b not in (None, 0)
                                   else None)
        rows.append(row)
    for key in COMPARED:  # the fixed window against the long one: the averaging error of the
        rows[0][f"error_{key}"] = None  # window, not a discretisation error; left out
    paths = {"table": _table(out, rows), "pareto": _pareto(out, rows),
             "plot": _plot(out, rows, config_path, window, references(declared_knobs(base)))}
    return paths


def _table(out: Path, rows: list[dict]) -> Path:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    write_text(out / "convergence.csv", buf.getvalue())
    return out / "convergence.csv"


def response_error(row: dict) -> float | None:
    """The larger relative error of the time-averaged shear stress and viscosity: under
    controlled rate the two are equal, under controlled stress the stress is exact and the
    viscosity carries the error of the response (None if either is missing)."""
    tau, eta = row["error_shear_stress"], row["error_viscosity"]
    return None if tau is None or eta is None else max(tau, eta)


def _pareto(out: Path, rows: list[dict]) -> Path:
    """For each target: the cheapest discretisation setting (fixed-window rows) and the cheapest
    averaging setting (long-window rows) whose stress and viscosity errors are below it. The
    two errors add, so a run meeting a target needs both choices."""
    choice: dict[str, dict] = {}
    for target in TARGETS:
        picks = {}
        for group in ("fixed_window", "long_window"):
            ok = [r for r in rows[2:] if r["reference"] == group
                  and (err := response_error(r)) is not None and err <= target]
            best = min(ok, key=lambda r: r["wall_time_s"], default=None)
            picks["discretisation" if group == "fixed_window" else "averaging"] = (
                None if best is None else {k: best[k] for k in (
                    "knob", "value", "wall_time_s", "error_shear_stress", "error_viscosity")})
        choice[f"{target:g}"] = picks
    write_json(out / "pareto.json", choice)
    return out / "pareto.json"


def _plot(out: Path, rows: list[dict], config_path: str | Path, window: int,
          reference: dict[str, Any]) -> Path:
    from matplotlib.figure import Figure

    from colloidkit.io.files import atomic_path

    fig = Figure(figsize=(7, 5))
    ax = fig.add_subplot()
    knobs = dict.fromkeys(r["knob"] for r in rows[2:])
    for knob in knobs:
        pts = [(r["wall_time_s"], max(err, ZERO_ERROR_DRAWN_AT))
               for r in rows if r["knob"] == knob and (err := response_error(r)) is not None]
        if pts:
            pts.sort()
            ax.loglog(*zip(*pts, strict=True), marker="o", label=knob)
    ax.axvline(rows[0]["wall_time_s"], color="0.6", ls=":", label="fixed-window reference cost")
    for target in TARGETS:
        ax.axhline(target, color="0.85", lw=0.8)
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("relative error of time-averaged τ and η (the larger)")
    ax.set_title(f"work-precision: {Path(config_path).name}")
    ax.legend(fontsize=7)
    fig.text(0.01, 0.01, f"reference: {json.dumps(reference)}, window {window} cycles "
             f"(long: {LONG_WINDOW * window}); {len(rows)} runs; an error of 0 is drawn at "
             f"{ZERO_ERROR_DRAWN_AT:g}", fontsize=6)
    path = out / "work_precision.png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    return path
