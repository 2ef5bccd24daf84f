"""Work-precision study: plan, references and outputs on a cheap dilute scene."""

from __future__ import annotations

import csv
import json

import yaml

from colloidkit.workflows.convergence import (
    LONG_WINDOW,
    NEVER_STEADY,
    response_error,
    settings,
    study,
)

SCENE = {
    "lattice": {"kind": "fcc2", "phi": 0.33, "perturbation": 1e-3, "seed": 1},
    "potential": {"kind": "debye_huckel", "kappa": 2.0},
    "hydrodynamics": {"kind": "dilute"},
    "constraint": {"kind": "base"},
    "flow": {"mode": "rate", "shear_rate": 0.5},
    "integrator": {"kind": "auto", "rtol": 1e-6, "atol": 1e-9},
}


def test_plan_separates_discretisation_and_averaging_knobs():
    plan = settings(SCENE, window=6)
    (k0, v0, r0, fixed), (k1, v1, r1, long) = plan[:2]
    assert (v0, v1) == ("fixed_window", "long_window") and r0 == r1 == ""
    assert fixed["run"] == {"steady_tol": NEVER_STEADY, "max_cycles": 6}
    assert long["run"]["max_cycles"] == LONG_WINDOW * 6
    assert fixed["integrator"]["rtol"] == 1e-10
    for knob, _, ref, data in plan[2:]:
        if knob.startswith(("integrator", "potential")):
            assert ref == "fixed_window" and data["run"]["max_cycles"] == 6
        else:
            assert ref == "long_window" and data["integrator"]["rtol"] == 1e-6
    # dilute hydrodynamics has neither Ewald nor lubrication knobs
    assert not any(k.startswith("hydrodynamics") for k, *_ in plan)
    assert plan[-1][0] == "defaults" and plan[-1][3] == SCENE


def test_long_window_keeps_the_scenes_lubrication_cutoff():
    """The cutoff is a model choice: only the fixed-window reference moves it (to 6)."""
    full = {**SCENE, "hydrodynamics": {"kind": "stokesian", "lubrication_cutoff": 4.0}}
    (_, _, _, fixed), (_, _, _, long) = settings(full, window=6)[:2]
    assert fixed["hydrodynamics"]["lubrication_cutoff"] == 6.0
    assert long["hydrodynamics"]["lubrication_cutoff"] == 4.0
    assert long["hydrodynamics"]["ewald_tol"] == fixed["hydrodynamics"]["ewald_tol"] == 1e-12


def test_study_writes_table_pareto_and_plot_with_errors_falling(tmp_path):
    cfg = tmp_path / "scene.yaml"
    cfg.write_text(yaml.safe_dump(SCENE))
    paths = study(cfg, tmp_path / "out", workers=1, window=4)
    rows = list(csv.DictReader(paths["table"].open()))
    rtol = {float(r["value"]): float(r["error_shear_stress"]) for r in rows
            if r["knob"] == "integrator.rtol"}
    # a tighter tolerance never makes the error much worse, and 1e-9 beats 1e-4 by far
    assert rtol[1e-9] < 1e-3 * rtol[1e-4]
    pareto = json.loads(paths["pareto"].read_text())
    assert set(pareto) == {"0.01", "0.001", "0.0001"}
    assert set(pareto["0.01"]) == {"discretisation", "averaging"}
    assert paths["plot"].stat().st_size > 1000


def test_controlled_stress_study_measures_the_viscosity_not_the_imposed_stress(tmp_path):
    """Under controlled stress the averaged stress is the imposed one for every setting; the
    study's measure (plot and Pareto) must be the response, the viscosity, whose error falls
    with the tolerance."""
    scene = {**SCENE, "flow": {"mode": "stress", "shear_stress": 1.0}}
    cfg = tmp_path / "scene.yaml"
    cfg.write_text(yaml.safe_dump(scene))
    paths = study(cfg, tmp_path / "out", workers=1, window=4)
    rows = [{k: (float(v) if k.startswith("error_") and v else v) for k, v in r.items()}
            for r in csv.DictReader(paths["table"].open())]
    rtol = {float(r["value"]): r for r in rows if r["knob"] == "integrator.rtol"}
    assert all(r["error_shear_stress"] == 0.0 for r in rtol.values())
    measured = {v: response_error(r) for v, r in rtol.items()}
    assert measured[1e-4] > 0.0 and measured[1e-9] < 1e-3 * measured[1e-4]
    picks = json.loads(paths["pareto"].read_text())
    strict = picks["0.0001"]["discretisation"]
    assert strict is None or strict["error_viscosity"] <= 1e-4
