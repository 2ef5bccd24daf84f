"""Figures of a run and of a sweep directory: PNG + CSV written, the CSV is the run's data."""

import csv
import json
import math
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from conftest import BASE_CONFIG
from matplotlib.text import Text

from colloidkit.cli import cli
from colloidkit.config import load_config, parse_config
from colloidkit.engine.runner import build_components, integrate
from colloidkit.io.files import write_run
from colloidkit.plots.common import MARKERS
from colloidkit.plots.curves import hydrodynamics_figure
from colloidkit.plots.energy import energy_figure
from colloidkit.plots.figures import plot_directory, run_figures
from colloidkit.plots.runs import load_run, stress_figure
from colloidkit.plots.sweeps import SweepRow, curve_label, load_sweep, sweep_caption
from colloidkit.plots.symmetry import symmetry_band_figure
from colloidkit.plots.trajectory import base_layer
from colloidkit.workflows.properties import static_properties
from colloidkit.workflows.sweep import run_sweep

FCC1 = {**BASE_CONFIG, "lattice": {"kind": "fcc1", "phi": 0.33, "perturbation": 1e-3, "seed": 1},
        "flow": {"mode": "rate", "shear_rate": 0.5}}
RUN_FIGURES = ("stress_time", "normal_stresses", "trajectory", "energy_contours")
SWEEP_FIGURES = ("rheology", "viscosity_parts", "collapsed", "hydrodynamics")


def _csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _column(rows, name):
    return np.array([float(r[name]) if r[name] != "" else math.nan for r in rows])


def _texts(figure):
    return " ".join(t.get_text() for t in figure.findobj(Text))


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    config = parse_config(FCC1)
    result = integrate(config)
    out = tmp_path_factory.mktemp("run")
    write_run(out, result.summary, result.series, config.resolved(), config.hash())
    return out


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("sweep")
    spec = {"base": FCC1,
            "axes": {"hydrodynamics.kind": ["dilute"], "flow.shear_rate": [0.2, 0.5, 1.0]},
            "out": "out"}
    (root / "sweep.yaml").write_text(yaml.safe_dump(spec))
    run_sweep(root / "sweep.yaml", workers=1, progress=False)
    return root / "out"


@pytest.fixture(scope="module")
def run_pngs(run_dir):
    return plot_directory(run_dir)


@pytest.fixture(scope="module")
def sweep_pngs(sweep_dir):
    return plot_directory(sweep_dir)


def test_run_directory_gives_every_run_figure_as_png_and_csv(run_dir, run_pngs):
    assert run_pngs == [run_dir / "figures" / f"{name}.png" for name in RUN_FIGURES]
    for png in run_pngs:
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert png.with_suffix(".csv").stat().st_size > 0
    assert not list((run_dir / "figures").glob(".*.tmp"))


def test_stress_csv_is_the_time_series_and_its_average_the_summary(run_dir, run_pngs):
    summary = json.loads((run_dir / "summary.json").read_text())
    rows = _csv(run_dir / "figures" / "stress_time.csv")
    with h5py.File(run_dir / "timeseries.h5") as h5:
        t, s12, t12, tau_el = (np.asarray(h5["t"]), np.asarray(h5["S"])[:, 0, 1],
                               np.asarray(h5["T12"]), np.asarray(h5["tau_el"]))
    idx = np.searchsorted(t, _column(rows, "t"))
    assert np.array_equal(t[idx], _column(rows, "t"))
    assert np.array_equal(_column(rows, "S12"), s12[idx])
    assert np.array_equal(_column(rows, "T12"), t12[idx])
    assert np.array_equal(_column(rows, "tau_el"), tau_el[idx])
    assert np.all(_column(rows, "mean_S12") == summary["shear_stress"])
    mean_t12 = summary["viscosity_hydrodynamic"] * summary["shear_rate"]
    assert np.allclose(_column(rows, "mean_T12"), mean_t12, rtol=1e-12)
    # the last cycles of the averaging window are shown, ending where it ends
    window = [r["in_window"] == "True" for r in rows]
    assert window[-1] and any(window)


def test_normal_stress_csv_averages_are_the_summary(run_dir, run_pngs):
    summary = json.loads((run_dir / "summary.json").read_text())
    rows = _csv(run_dir / "figures" / "normal_stresses.csv")
    assert np.all(_column(rows, "mean_N1") == summary["N1"])
    assert np.all(_column(rows, "mean_N2") == summary["N2"])


def test_trajectory_csv_is_x3_cell_over_the_window_with_the_base_layer(run_dir, run_pngs):
    rows = _csv(run_dir / "figures" / "trajectory.csv")
    traj = [r for r in rows if r["kind"] == "trajectory"]
    base = [r for r in rows if r["kind"] == "base_particle"]
    with h5py.File(run_dir / "timeseries.h5") as h5:
        t, x3 = np.asarray(h5["t"]), np.asarray(h5["x3_cell"])
    idx = np.searchsorted(t, _column(traj, "t"))
    for i in range(3):
        assert np.array_equal(_column(traj, f"x3_cell_{i + 1}"), x3[idx, i])
    # the drawn path differs from x3_cell by in-plane lattice vectors only
    shift = np.column_stack([_column(traj, "x31") - x3[idx, 0], _column(traj, "x33") - x3[idx, 2]])
    centres = np.column_stack([_column(base, "x31"), _column(base, "x33")])
    assert np.min(np.hypot(*centres.T)) < 1e-12  # the reference particle is drawn
    assert all(np.min(np.hypot(*(centres - s).T)) < 1e-6 for s in shift)


def test_energy_map_is_the_runs_potential(run_dir, run_pngs):
    rows = [r for r in _csv(run_dir / "figures" / "energy_contours.csv") if r["kind"] == "grid"]
    run = load_run(run_dir)
    layer = base_layer(run)
    potential = build_components(load_config(run_dir / "config.resolved.yaml"))[0]
    a, b = layer.in_plane.T
    r = rows[len(rows) // 3]
    x3 = np.array([float(r["x31"]), layer.height, float(r["x33"])])
    assert float(r["V"]) == pytest.approx(potential.energy(np.column_stack([a, b, x3])),
                                          rel=1e-12)
    assert math.isfinite(float(r["V"]))


def test_caption_states_uncertainty_wall_time_and_provenance(run_dir):
    summary = json.loads((run_dir / "summary.json").read_text())
    figure = stress_figure(load_run(run_dir)).figure
    text = _texts(figure).replace("\n", " ")
    assert f"{summary['shear_stress']:.4g} ± {summary['uncertainty']['shear_stress']:.2g}" in text
    assert f"energy-balance residual {summary['energy_balance_error']:.2g}" in text.lower()
    assert f"wall time {summary['wall_time_s']:.3g} s" in text
    assert f"{summary['rhs_evals']} rhs evals" in text
    assert summary["config_hash"] in text and summary["colloidkit_version"] in text


def test_unlayered_lattice_has_no_trajectory(run_dir):
    run = load_run(run_dir)
    run.series["x3_cell"] = np.full_like(run.series["x3_cell"], np.nan)
    assert base_layer(run) is None
    assert [p.name for p in run_figures(run)] == ["stress_time", "normal_stresses"]


def test_sweep_directory_gives_every_sweep_figure(sweep_dir, sweep_pngs):
    assert sweep_pngs == [sweep_dir / "figures" / f"{name}.png" for name in SWEEP_FIGURES]
    table = _csv(sweep_dir / "results.csv")
    rows = _csv(sweep_dir / "figures" / "rheology.csv")
    assert [r["key"] for r in rows] == [r["key"] for r in table]
    for name in ("shear_rate", "shear_stress", "viscosity", "uncertainty.shear_stress"):
        assert np.array_equal(_column(rows, name), _column(table, name))
    assert {r["status"] for r in rows} == {"ok"}


def test_collapse_uses_g0_of_the_config_and_eta_at_the_highest_rate(sweep_dir, sweep_pngs):
    table = _csv(sweep_dir / "results.csv")
    rows = _csv(sweep_dir / "figures" / "collapsed.csv")
    top = max(table, key=lambda r: float(r["shear_rate"]))
    g0 = static_properties(load_config(sweep_dir / "runs" / top["key"] / "config.resolved.yaml"))
    assert np.all(_column(rows, "eta_inf") == float(top["viscosity"]))
    assert np.allclose(_column(rows, "G0"), g0["G0"], rtol=1e-12)
    assert np.allclose(_column(rows, "reduced_rate"),
                       _column(rows, "shear_rate") * float(top["viscosity"]) / g0["G0"])
    assert np.allclose(_column(rows, "reduced_stress"), _column(rows, "shear_stress") / g0["G0"])


def test_failed_and_unsteady_rows_are_marked_and_counted(sweep_dir, sweep_pngs, tmp_path):
    copy = tmp_path / "sweep"
    shutil.copytree(sweep_dir, copy, ignore=shutil.ignore_patterns("figures"))
    table = _csv(copy / "results.csv")
    columns = [*table[0], "failed"]
    keep = {"hydrodynamics.kind", "flow.shear_rate", "key", "config_hash"}
    table[0] = {k: (v if k in keep else "") for k, v in table[0].items()} | {
        "failed": "integration failed at t = 1"}
    table[1]["steady"] = "False"
    table[2]["roundoff_seeded_departures"] = "4"
    with open(copy / "results.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        writer.writerows(table)
    rows = load_sweep(copy)
    assert [r.status for r in rows] == ["failed", "unsteady", "ok"]
    assert rows[0].get("shear_rate") == pytest.approx(0.2)
    caption = sweep_caption(rows, ("shear_stress",))
    assert "3 runs: 1 steady, 1 not steady" in caption and "0 at rest and 1 failed" in caption
    assert "1 runs have slips seeded by round-off" in caption
    assert "seeded" not in sweep_caption(rows[:2], ("shear_stress",))
    pngs = plot_directory(copy)
    # one steady run per curve is too few for a collapse
    assert [p.stem for p in pngs] == ["rheology", "viscosity_parts", "hydrodynamics"]
    statuses = [r["status"] for r in _csv(copy / "figures" / "rheology.csv")]
    assert statuses == ["failed", "unsteady", "ok"]


def test_a_directory_that_is_neither_names_what_is_missing(tmp_path):
    with pytest.raises(ValueError) as err:
        plot_directory(tmp_path)
    for name in ("summary.json", "timeseries.h5", "results.csv", "runs/"):
        assert name in str(err.value)
    (tmp_path / "summary.json").write_text(json.dumps({"failed": "integration failed at t = 3"}))
    with pytest.raises(ValueError, match="the run failed: integration failed at t = 3"):
        plot_directory(tmp_path)


def test_cli_plot_command(run_dir, run_pngs):
    result = CliRunner().invoke(cli, ["plot", str(run_dir)])
    assert result.exit_code == 0, result.output
    assert result.output.count("wrote ") == len(RUN_FIGURES)


def test_energy_contour_title_names_the_potential_kind(run_dir):
    run = load_run(run_dir)
    potential = build_components(load_config(run_dir / "config.resolved.yaml"))[0]
    figure = energy_figure(run, base_layer(run), potential).figure
    assert figure.get_suptitle().startswith("Stored energy V of the debye_huckel potential")


def test_curve_labels_name_the_swept_axis_not_kind():
    group = (("hydrodynamics.kind", "dilute"), ("constraint.kind", "base"), ("lattice.phi", "0.3"))
    assert curve_label(group) == "hydrodynamics=dilute, constraint=base, phi=0.3"


def _symmetry_sweep(root):
    """A sweep table over run.symmetry_breaking x shear rate, stress rising with the level."""
    rates, levels = (0.01, 0.1), ("1e-06", "1e-04")
    columns = ["flow.shear_rate", "run.symmetry_breaking", "key", "shear_rate", "shear_stress",
               "uncertainty.shear_stress", "viscosity", "steady", "flowing", "wall_time_s",
               "rhs_evals"]
    table = []
    for rate in rates:
        for j, level in enumerate(levels):
            key = f"r{rate}-l{level}"
            run = root / "runs" / key
            run.mkdir(parents=True)
            (run / "config.resolved.yaml").write_text(yaml.safe_dump(
                {"flow": {"mode": "rate", "shear_rate": rate}}))
            stress = rate * (2.0 + j)
            table.append({"flow.shear_rate": rate, "run.symmetry_breaking": level, "key": key,
                          "shear_rate": rate, "shear_stress": stress,
                          "uncertainty.shear_stress": 0.01 * stress, "viscosity": stress / rate,
                          "steady": "False", "flowing": "True", "wall_time_s": 1.0,
                          "rhs_evals": 100})
    with open(root / "results.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        writer.writerows(table)
    return table


def test_symmetry_band_spans_the_stress_over_the_breaking_levels_at_each_rate(tmp_path):
    table = _symmetry_sweep(tmp_path)
    pngs = plot_directory(tmp_path)
    assert [p.stem for p in pngs] == ["rheology", "viscosity_parts", "symmetry_band"]
    band = _csv(tmp_path / "figures" / "symmetry_band.csv")
    assert sorted(r["key"] for r in band) == sorted(r["key"] for r in table)
    rows = load_sweep(tmp_path)
    figure = symmetry_band_figure(rows, "run.symmetry_breaking").figure
    (fill,) = figure.axes[0].collections[:1]
    ys = fill.get_paths()[0].vertices[:, 1]
    stresses = [r["shear_stress"] for r in table]
    assert min(ys) == pytest.approx(min(stresses)) and max(ys) == pytest.approx(max(stresses))
    assert "symmetry_breaking = 1e-06, 1e-04" in _texts(figure)


def _kind_rows(kinds, constraints=("base",)):
    """Steady rate-controlled rows of a hydrodynamics.kind x constraint.kind sweep."""
    rows = []
    for kind in kinds:
        for constraint in constraints:
            for rate in (0.1, 1.0):
                values = {"shear_rate": rate, "shear_stress": 2.0 * rate, "viscosity": 2.0,
                          "uncertainty.shear_rate": 0.0, "uncertainty.shear_stress": 0.01,
                          "uncertainty.viscosity": 0.01}
                group = (("hydrodynamics.kind", kind), ("constraint.kind", constraint))
                rows.append(SweepRow(f"{kind}-{constraint}-{rate}", group, "rate", "ok", values,
                                     Path("unused"), {"wall_time_s": 1.0, "rhs_evals": 100.0},
                                     rate))
    return rows


def _legend_markers(plot):
    legend = plot.figure.axes[-1].get_legend()
    return {t.get_text(): h.get_marker() for t, h in zip(legend.get_texts(), legend.legend_handles,
                                                           strict=True)}


def test_hydrodynamics_markers_follow_the_sorted_kinds_so_unknown_kinds_get_one():
    markers = _legend_markers(hydrodynamics_figure(_kind_rows(("zeta", "alpha"),
                                                              ("base", "other"))))
    assert markers == {"hydrodynamics=alpha, constraint=base": MARKERS[0],
                       "hydrodynamics=alpha, constraint=other": MARKERS[0],
                       "hydrodynamics=zeta, constraint=base": MARKERS[1],
                       "hydrodynamics=zeta, constraint=other": MARKERS[1]}
