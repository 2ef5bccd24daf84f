"""`colloidkit beyond --quick` end to end (far-field hydrodynamics, few cycles)."""

import csv
import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from colloidkit import polycrystal as pc
from colloidkit.beyond import QUICK, STRESS_TOP, beyond
from colloidkit.cli import cli

FIGURES = ("orientation_map", "flow_curves", "critical_stresses", "polycrystal", "hysteresis")


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("beyond")
    path = beyond(out, quick=True, workers=1)
    return out, path, json.loads((out / "beyond.json").read_text())


def grains_of(data):
    """Grains rebuilt from the JSON's map runs, as the polycrystal study used them."""
    out = []
    for theta in data["polycrystal"]["angles"]:
        runs = [r for r in data["map_runs"] if r["theta"] == theta and r["viscosity"]
                and not r["failed"]]
        out.append(pc.Grain.from_samples([r["rate"] for r in runs],
                                         [r["stress"] for r in runs]))
    return out


def test_quick_beyond_writes_report_json_and_figures(quick):
    out, path, data = quick
    text = path.read_text()
    for heading in ("## 1. Orientation map", "## 2. Polycrystal", "## 3. Hysteresis"):
        assert heading in text
    assert "**far_field** hydrodynamics" in text and "pipeline check" in text
    for name in FIGURES:
        assert (out / "figures" / f"{name}.png").stat().st_size > 10_000
        with open(out / "figures" / f"{name}.csv") as fh:
            assert len(list(csv.reader(fh))) > 1
        assert f"figures/{name}.png" in text
    assert data["colloidkit_version"] and data["cpu_time_s"] > 0
    assert len(data["map_runs"]) == len(QUICK.angles) * len(QUICK.rates)
    assert all(len(r["config_hash"]) == 16 for r in data["map_runs"])


def test_quick_numbers_are_finite_and_the_bounds_consistent(quick):
    _, _, data = quick
    poly = data["polycrystal"]
    w = np.array(poly["weights"])
    assert w.sum() == pytest.approx(1.0) and np.all(w > 0)
    grains = grains_of(data)
    # Voigt: a weighted mean, between the grains at every rate
    rates = np.array(poly["voigt"]["rates"])
    tau = np.vstack([g.stress(rates) for g in grains])
    voigt = np.array(poly["voigt"]["stress"])
    assert np.all(np.isfinite(voigt))
    assert np.all(tau.min(axis=0) * (1 - 1e-12) <= voigt)
    assert np.all(voigt <= tau.max(axis=0) * (1 + 1e-12))
    # Reuss at each stress: the harmonic mean of the grains' viscosities there, so between the
    # smallest and the weighted arithmetic mean of them (the AM-HM theorem)
    for sweep in ("up", "down"):
        cur = poly[f"reuss_{sweep}"]
        keep = ~np.array(cur["extrapolated"])
        assert keep.any()
        stress = np.array(cur["stress"])[keep]
        eta_r = np.array(cur["viscosity"])[keep]
        eta_i = np.vstack([stress / pc._branch_for(g, stress, sweep)[0] for g in grains])
        assert np.all(np.isfinite(eta_r))
        assert np.all(eta_i.min(axis=0) * (1 - 1e-9) <= eta_r)
        assert np.all(eta_r <= (w @ eta_i) * (1 + 1e-9))
    for check in poly["reuss_vs_voigt"]:
        assert 0 <= check["reuss_le_voigt"] <= check["points"]
    for bound in ("voigt", "reuss"):
        m = poly["mixture"][bound]
        assert m["fraction"] is None or 0.0 <= m["fraction"] <= 1.0
        assert m["fraction"] is not None or m["reason"]
    for o in data["orientations"]:
        assert all(v is None or math.isfinite(v) for v in o.values() if isinstance(v, float))
        if o.get("tau1") is not None:
            assert o["tau1"] > o["tau2"] > 0 and o["rate1"] < o["rate2"]


def test_quick_hysteresis_sweeps_in_order_from_rest_to_flow(quick):
    _, _, data = quick
    hyst, ys = data["hysteresis"], data["yield_stress"]
    assert ys["lower"] < ys["yield_stress"] < ys["upper"]
    up = [p["stress"] for p in hyst["up"]["points"]]
    down = [p["stress"] for p in hyst["down"]["points"]]
    assert up == sorted(up) and down == sorted(down, reverse=True)
    assert len(up) >= QUICK.stress_points
    assert ys["yield_stress"] < up[-1] <= STRESS_TOP * ys["yield_stress"]
    assert hyst["up"]["points"][-1]["flowing"]  # above the static yield stress it flows
    for d in ("up", "down"):
        j = hyst[d]["jump"]
        if j is not None:
            assert min(up) <= min(j["before"], j["after"]) < max(j["before"], j["after"]) <= max(up)


def test_beyond_command_rejects_zero_workers():
    result = CliRunner().invoke(cli, ["beyond", "--quick", "--workers", "0"])
    assert result.exit_code == 2 and "--workers" in result.output
