"""An ablation of the main config: hydrodynamics kind x constraint at one shear rate, swept and
plotted as grouped bars (the same sweep as configs/sweeps/fcc2_full_ablation.yaml, shortened)."""

import csv
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from matplotlib.container import BarContainer, ErrorbarContainer
from matplotlib.text import Text

from colloidkit.plots.ablation import ABLATION_PANELS, ablation_figure, is_ablation
from colloidkit.plots.common import VISIBLE_ERROR, visible_errors
from colloidkit.plots.figures import plot_directory
from colloidkit.plots.sweeps import SweepRow, load_sweep
from colloidkit.workflows.sweep import run_sweep

ROOT = Path(__file__).resolve().parents[1]
KINDS = ["dilute", "far_field", "stokesian"]
CONSTRAINTS = ["base", "no_normal"]
#: At 0.05 the six runs take ~1.5 s each; 5 cycles at most leaves the base-constraint runs not
#: steady and the no_normal ones steady, so the figure shows both.
SHORT = {"flow.shear_rate": 0.05, "run.max_cycles": 5}


def _csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def ablation_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("ablation")
    spec = yaml.safe_load((ROOT / "configs" / "sweeps" / "fcc2_full_ablation.yaml").read_text())
    spec.update(base=str(ROOT / "configs" / "fcc2_full.yaml"), set=SHORT, out="out")
    (root / "ablation.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    run_sweep(root / "ablation.yaml", workers=2, progress=False)
    return root / "out"


@pytest.fixture(scope="module")
def figure(ablation_dir):
    return ablation_figure(load_sweep(ablation_dir)).figure


def test_the_sweep_switches_kinds_and_labels_its_columns(ablation_dir):
    rows = _csv(ablation_dir / "results.csv")
    assert list(rows[0])[:3] == ["hydrodynamics.kind", "constraint.kind", "key"]
    assert [(r["hydrodynamics.kind"], r["constraint.kind"]) for r in rows] == [
        (k, c) for k in KINDS for c in CONSTRAINTS]
    for r in rows:
        hydro = yaml.safe_load((ablation_dir / "runs" / r["key"] / "config.resolved.yaml")
                               .read_text())["hydrodynamics"]
        expected = {"dilute": {"kind": "dilute"},
                    "far_field": {"kind": "far_field", "ewald_tol": 1e-8},
                    "stokesian": {"kind": "stokesian", "ewald_tol": 1e-8,
                                  "lubrication_cutoff": 4.0}}[r["hydrodynamics.kind"]]
        assert hydro == expected
    assert {r["steady"] for r in rows} == {"True", "False"}  # both kinds of bar are drawn


def test_plot_makes_the_ablation_bars_whose_csv_is_the_sweep(ablation_dir):
    pngs = plot_directory(ablation_dir)
    assert [p.name for p in pngs] == ["ablation.png"]
    table, results = _csv(ablation_dir / "figures" / "ablation.csv"), _csv(
        ablation_dir / "results.csv")
    assert [r["key"] for r in table] == [r["key"] for r in results]
    for row, res in zip(table, results, strict=True):
        assert row["hydrodynamics.kind"] == res["hydrodynamics.kind"]
        assert row["status"] == ("ok" if res["steady"] == "True" else "unsteady")
        for key in ("viscosity", "viscosity_hydrodynamic", "viscosity_electrostatic", "N1",
                    "N2"):
            assert float(row[key]) == float(res[key])
            assert float(row[f"uncertainty.{key}"]) == float(res[f"uncertainty.{key}"])


def test_bars_per_combination_with_unsteady_runs_hatched(ablation_dir, figure):
    rows = load_sweep(ablation_dir)
    unsteady = [i for i, r in enumerate(rows) if r.status == "unsteady"]
    top, bottom = figure.axes[:2]
    for ax, n in ((top, 3), (bottom, 2)):
        bars = [p for c in ax.containers if isinstance(c, BarContainer) for p in c.patches]
        assert len(bars) == n * len(rows)
        hatched = sorted({round(b.get_x() + b.get_width() / 2) for b in bars if b.get_hatch()})
        assert hatched == unsteady
    heights = [p.get_height() for c in top.containers if isinstance(c, BarContainer)
               for p in c.patches]
    assert heights[:len(rows)] == pytest.approx([r.get("viscosity") for r in rows])
    legend = " ".join(t.get_text() for t in top.get_legend().get_texts())
    assert "not steady" in legend and "eta" in legend


def _error_bars(ax) -> list[ErrorbarContainer]:
    return [c for c in ax.containers if isinstance(c, ErrorbarContainer)]


def test_error_bars_of_the_sweep_are_the_visible_uncertainties(ablation_dir, figure):
    rows = load_sweep(ablation_dir)
    for ax, (keys, _) in zip(figure.axes, ABLATION_PANELS, strict=False):
        scale = max(abs(r.get(k)) for r in rows for k in keys)
        expected = sum(r.get(f"uncertainty.{k}") > VISIBLE_ERROR * scale for r in rows
                       for k in keys)
        assert len(_error_bars(ax)) == expected


VALUES = {"viscosity": 2.0, "viscosity_hydrodynamic": 1.8, "viscosity_electrostatic": 0.2,
          "N1": 0.1, "N2": -0.1}


def _synthetic(status: str, kind: str, constraint: str, sigma: float) -> SweepRow:
    values = {**VALUES, **{f"uncertainty.{k}": sigma for k in VALUES}}
    return SweepRow(f"{kind}-{constraint}", (("hydrodynamics.kind", kind),
                                                   ("constraint.kind", constraint)),
                          "rate", status, values, Path("."), {"wall_time_s": 1.0,
                                                              "rhs_evals": 10.0}, 0.05)


def test_error_bars_are_vertical_and_drawn_on_unsteady_bars_too():
    rows = [_synthetic("ok", "dilute", "base", 0.1), _synthetic("unsteady", "dilute", "no_normal",
                                                               0.1),
            _synthetic("ok", "stokesian", "base", 1e-16),
            _synthetic("failed", "stokesian", "no_normal", math.nan)]
    fig = ablation_figure(rows).figure
    bars = _error_bars(fig.axes[0])
    assert len(bars) == 2 * 3  # two runs with a visible sigma, three quantities each
    for container in bars:
        assert not container.has_xerr and container.has_yerr
        for segments in container.lines[2]:
            xs = np.array([seg[:, 0] for seg in segments.get_segments()])
            assert np.all(xs[:, 0] == xs[:, 1])  # vertical
    centres = sorted({round(float(c.lines[2][0].get_segments()[0][0, 0])) for c in bars})
    assert centres == [0, 1]  # the steady and the not-steady run, not the 1e-16 one
    texts = " ".join(" ".join(t.get_text().split()) for t in fig.findobj(Text))
    assert "failed" in texts and "10 of 15 error bars" in texts  # N1, N2 of the two as well


def test_axes_and_legends_name_the_swept_axes(figure):
    texts = " ".join(" ".join(t.get_text().split()) for t in figure.findobj(Text))
    assert "kind=" not in texts
    assert "hydrodynamics x constraint at controlled shear rate 0.05" in texts
    assert "constraint (upper row), grouped by hydrodynamics (lower row)" in texts
    for label in (*KINDS, *CONSTRAINTS):
        assert label in texts
    assert "error bars are large enough to draw" in texts


def test_visible_errors_drop_invisible_bars():
    assert visible_errors([1.0, 2.0], [1e-16, 0.1]) == [0.0, 0.1]
    assert visible_errors([1.0, 2.0], [1e-16, math.nan]) is None
    assert visible_errors([1.0, 0.0], [0.01, 0.01], scale=1.0) == [0.01, 0.01]


def _row(rate: float, kind: str) -> SweepRow:
    return SweepRow("k", (("hydrodynamics.kind", kind),), "rate", "ok", {}, Path("."),
                          control=rate)


def test_an_ablation_is_one_flow_setting_with_something_else_swept():
    assert is_ablation([_row(0.05, "dilute"), _row(0.05, "stokesian")])
    assert not is_ablation([_row(0.05, "dilute"), _row(0.1, "dilute")])
    assert not is_ablation([_row(0.05, "dilute")])
