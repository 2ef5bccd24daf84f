"""`colloidkit beyond --quick` end to end (far-field hydrodynamics, few cycles)."""

import csv
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from colloidkit_studies import polycrystal as pc
from colloidkit_studies.beyond import QUICK, beyond, scene
from colloidkit_studies.beyond.scene import FCC2, cached_run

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


def test_a_study_run_stores_the_numbers_of_the_sweep_run_of_its_scene(quick, tmp_path):
    out, _, data = quick
    rate = QUICK.rates[-1]
    mapped = next(r for r in data["map_runs"] if r["theta"] == FCC2 and r["rate"] == rate)
    summary = cached_run(tmp_path, scene(QUICK, FCC2, shear_rate=rate))
    assert summary["config_hash"] == mapped["config_hash"]
    assert (summary["shear_stress"], summary["viscosity"]) == (mapped["stress"],
                                                               mapped["viscosity"])
    assert len(summary["final_lattice"]) == 3
    again = cached_run(tmp_path, scene(QUICK, FCC2, shear_rate=rate))
    assert again["wall_time_s"] == summary["wall_time_s"]  # read back, not run again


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


def test_quick_hysteresis_jumps_are_rest_flow_at_the_yield_stress(quick):
    """What the sweeps computed, against what the study claims (docs/beyond.md, finding 4): no
    tau1*/tau2* loop under controlled stress; going up the lattice rests up to the static yield
    stress and then flows, coming down it flows down to it and then stops; on the flowing
    branch eta <rate> is the imposed stress and the viscosity thins, and far above yield the
    two sweeps reach the same state (history matters only near yield)."""
    _, _, data = quick
    hyst, ys = data["hysteresis"], data["yield_stress"]
    assert ys["lower"] < ys["yield_stress"] < ys["upper"]
    for d in ("up", "down"):
        points = [p for p in hyst[d]["points"] if not p["failed"]]
        assert len(points) >= QUICK.stress_points
        for p in points:
            if p["stress"] < ys["lower"]:
                assert not p["flowing"] and abs(p["rate"]) < 1e-6, (d, p)
            if p["stress"] > ys["upper"]:
                assert p["flowing"], (d, p)
            if p["flowing"]:
                assert p["viscosity"] * p["rate"] == pytest.approx(p["stress"], rel=1e-12)
        flowing = sorted((p["stress"], p["viscosity"]) for p in points if p["flowing"])
        assert len(flowing) >= 2
        assert all(b[1] < a[1] for a, b in zip(flowing, flowing[1:], strict=False))  # thins
        # the largest jump is the start (up) or stop (down) of flow, bracketing tau_sy
        jump = hyst[d]["jump"]
        assert jump["flowing_before"] is (d == "down") and jump["flowing_after"] is (d == "up")
        low, high = sorted((jump["before"], jump["after"]))
        assert low < ys["upper"] and high > ys["lower"]
    top = max(hyst["both_flowing"], key=lambda b: b["stress"])
    assert top["stress"] > 2 * ys["yield_stress"]
    assert abs(top["eta_up"] - top["eta_down"]) < 3 * top["sigma"]


def test_study_commands_come_from_the_plugin_hook_and_reject_zero_workers():
    for command in ("beyond", "reproduce"):
        res = subprocess.run([sys.executable, "-c", "from colloidkit.cli import main; main()",
                              command, "--quick", "--workers", "0"],
                             capture_output=True, text=True, timeout=300)
        assert res.returncode == 2 and "--workers" in res.stderr, res.stderr
