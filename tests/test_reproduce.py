"""`colloidkit reproduce --quick`: every computed number beside the paper's, with the report;
and the pure logic of the Table III-V study (scaled grids, refinement, reduced averages)."""

import json
import math

import numpy as np
import pytest
from claims import ETA_INF, YIELD_STRESS

from colloidkit_studies.reference import paper_tables, table_ii_row
from colloidkit_studies.reproduce import reproduce
from colloidkit_studies.reproduce.curves import (
    fcc2_critical,
    paper_reduced,
    reduced_values,
    refinement_rates,
    scaled_rates,
    table_average,
    thinning_critical,
)
from colloidkit_studies.reproduce.fig4 import _fcc2_text_rows
from colloidkit_studies.reproduce.records import Critical, Curve, Report
from colloidkit_studies.reproduce.settings import REDUCED_KEYS


def _results(rates, stresses):
    return [{"values": {"flow.mode": "rate", "flow.shear_rate": r}, "key": str(i),
             "summary": {"steady": True, "flowing": True, "shear_rate": r, "shear_stress": t,
                         "viscosity": t / r, "N1": 0.0, "N2": 0.0,
                         "uncertainty": {"shear_stress": 1e-4}}}
            for i, (r, t) in enumerate(zip(rates, stresses, strict=True))]


def test_scaled_grid_is_geometric_in_reduced_rate():
    rates = scaled_rates(0.366, 2.388, 3e-3, 0.3, 9)
    reduced = np.array(rates) * 2.388 / 0.366
    assert reduced[0] == pytest.approx(3e-3) and reduced[-1] == pytest.approx(0.3)
    assert np.allclose(np.diff(np.log(reduced)), math.log(100) / 8)


def test_refinement_adds_midpoints_around_both_extrema_only():
    rates = np.geomspace(1e-3, 1e-1, 9)
    tau = np.array([1.0, 2.0, 3.0, 2.0, 1.5, 1.6, 2.5, 4.0, 8.0])  # max at 2, min at 4
    new = refinement_rates(rates[::-1], tau[::-1])  # order of the input does not matter
    expect = sorted({math.sqrt(rates[i] * rates[j]) for i, j in
                     ((2, 1), (2, 3), (4, 3), (4, 5))})
    assert new == pytest.approx(expect)
    assert refinement_rates(rates, np.sort(tau)) == []


def test_fcc2_critical_reads_extrema_brackets_and_plateau():
    rates = np.geomspace(1e-3, 1.0, 7)
    tau = np.array([0.02, 0.04, 0.03, 0.025, 0.2 * 2.2, 1.0 * 2.2, 2.2])
    tau[-3:] = rates[-3:] * 2.2  # Newtonian tail, eta_inf = 2.2
    c = fcc2_critical(_results(rates, tau))
    assert (c.rate1, c.tau1, c.rate2, c.tau2) == pytest.approx((rates[1], 0.04, rates[3], 0.025))
    assert c.rate1_halfwidth == pytest.approx((rates[2] - rates[0]) / 2)
    assert c.eta_inf == pytest.approx(2.2) and c.tau1_sigma == 1e-4
    assert fcc2_critical(_results(rates, np.sort(tau))).tau1 is None


def test_fcc2_text_rows_read_exponent_ratio_and_newtonian_tail():
    r = np.geomspace(1e-4, 1.0, 9)
    tau = np.where(r < 2e-3, 1.3 * np.sqrt(r), 2.25 * r)  # tau ~ rate^0.5, then Newtonian
    c = fcc2_critical(_results(r, tau))
    report = Report()
    _fcc2_text_rows(report, r, tau, tau / r, 2.25, c)
    rows = {x.name: x.computed for x in report.rows}
    assert rows["fcc2 d ln(tau)/d ln(rate) below rate1*/2"] == pytest.approx(0.5)
    assert rows["fcc2 eta1*/eta2* (viscosity at the stress max / at the min)"] == pytest.approx(
        (c.tau1 / c.rate1) / 2.25)
    assert rows["fcc2 Newtonian above 2 rate2*: max |eta/eta_inf - 1|"] == pytest.approx(0.0)


def test_thinning_critical_interpolates_start_and_end():
    rates = np.geomspace(1e-3, 10.0, 9)
    eta = 2.0 + 1.0 / (1.0 + rates / 0.1)  # eta0 ~ 3, eta_inf ~ 2
    eta[:2], eta[-2:] = eta[0], eta[-1]
    c = thinning_critical(_results(rates, rates * eta))
    assert c.eta0 == pytest.approx(eta[0], rel=0.02)
    assert c.eta_inf == pytest.approx(eta[-1], rel=0.02)
    assert rates[0] < c.rate1 < c.rate2 < rates[-1]
    assert c.tau1 == pytest.approx(c.rate1 * np.interp(np.log(c.rate1), np.log(rates),
                                                       eta), rel=0.05)


def test_reduced_values_scale_by_g0_and_eta_inf():
    c = Critical(tau1=0.048, rate1=0.0033, tau2=0.017, rate2=0.0055, eta_inf=2.25)
    red = reduced_values(0.366, 0.0727, c)
    assert red["tau1_over_G0"] == pytest.approx(0.048 / 0.366)
    assert red["rate2_eta_inf_over_G0"] == pytest.approx(0.0055 * 2.25 / 0.366)
    assert red["eta0_over_eta_inf"] is None
    # the paper's own Table II rows give its Table V values (comparison column)
    paper = paper_reduced(table_ii_row("fcc2", 0.33, 2.0))
    assert paper["tau_sy_over_G0"] == pytest.approx(0.199, abs=2e-3)
    assert paper["tau1_over_G0"] == pytest.approx(0.13, abs=0.01)


def test_table_average_is_mean_and_sample_std_like_the_paper():
    # Table III's tau_sy/G0 row reproduces its printed 0.189 +- 0.008
    rows = [{"tau_sy_over_G0": v} for v in (0.187, 0.192, 0.201, 0.185, 0.181)]
    mean, spread, n = table_average(rows)["tau_sy_over_G0"]
    assert (round(mean, 3), round(spread, 3), n) == (0.189, 0.008, 5)
    assert table_average([{"tau1_over_G0": 0.1, "rate1_eta_inf_over_G0": None}]) == {
        "tau1_over_G0": (0.1, None, 1)}
    assert set(paper_tables()["reduced_averages"]["bcc"]) <= set(REDUCED_KEYS)


def test_curve_matches_its_own_runs_only():
    c = Curve({"lattice.phi": 0.2, "potential.kappa": 2.0}, "rate", [1e-3])
    assert c.matches({"lattice.phi": 0.2, "potential.kappa": 2.0, "flow.mode": "rate"})
    assert not c.matches({"lattice.phi": 0.2, "potential.kappa": 2.0, "flow.mode": "stress"})
    assert not c.matches({"lattice.phi": 0.33, "potential.kappa": 2.0, "flow.mode": "rate"})


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    return out, reproduce(out, quick=True, workers=2)


def test_quick_reproduction_writes_report_with_paper_values(quick_report):
    out, path = quick_report
    text = path.read_text()
    assert "| quantity | computed |" in text and "CPU time" in text
    data = json.loads((out / "reproduce.json").read_text())
    names = {r["name"]: r for r in data["rows"]}
    # the 19 G0 values of Table II to their printed digits (3 significant figures)
    g0 = [r for n, r in names.items() if n.startswith("G0 ")]
    assert len(g0) == 19
    assert all(float(f"{r['computed']:.3g}") == pytest.approx(r["paper"]) for r in g0)
    # quick mode bisects tau_sy with dilute hydrodynamics (rel_tol 5e-3, half-width 0.25%):
    # CONVENTIONS.md's quasi-static values, and 3-19% below the paper's full-SD Table II.
    # Measured: -0.14%, -0.12%, +0.01%; 0.934, 0.934, 0.907 of the paper.
    for kind, quasi_static in (("bcc", 0.058537), ("fcc1", 0.027592), ("fcc2", 0.065904)):
        row = names[f"tau_sy {kind} 0.33/2"]
        assert abs(row["computed"] - quasi_static) <= (2.5e-3 + YIELD_STRESS.claimed) * quasi_static
        assert row["paper"] == table_ii_row(kind, 0.33, 2.0)["tau_sy"]
        assert 1 / 1.19 < row["computed"] / row["paper"] < 1 / 1.03
    # the quick versions of the new studies ran: fcc2 stresses, one extra row, Table V means
    assert "eta_inf fcc2 0.2/2" in names and "Table V mean τ_sy/G0" in names
    assert any(n.startswith("eta at") and n.endswith("fcc2 (stress)") for n in names)
    assert "Table V (fcc2)" in text
    # studies run concurrently, yet the report keeps the fixed order of its sections
    sections = list(dict.fromkeys(r["section"] for r in data["rows"]))
    firsts = [next(i for i, s in enumerate(sections) if s.startswith(p)) for p in
              ("Table II: shear modulus", "Static yield", "Fig. 4, Table II", "Fig. 11",
               "fcc2 transition against symmetry", "Table II, fcc2: the other rows")]
    assert firsts == sorted(firsts)
    assert set(data["study_wall_time_s"]) >= {"Tables III-V runs, fcc2", "Tables III-V report"}


def test_quick_reproduction_reads_the_physics(quick_report):
    out, _ = quick_report
    rows = {r["name"]: r for r in json.loads((out / "reproduce.json").read_text())["rows"]}
    # high-shear viscosity of fcc2 (rate 1, full SD): README "within 2% of Table II"
    # (measured -0.18%), recomputed here from the row's numbers
    eta = rows["eta_inf fcc2 0.33/2"]
    assert eta["paper"] == table_ii_row("fcc2", 0.33, 2.0)["eta_inf"]
    assert abs(eta["computed"] - eta["paper"]) <= ETA_INF.bound * eta["paper"]
    # Table I at low shear: N1 > 0 for bcc, fcc1; N2 > 0 for bcc, < 0 for fcc1 (signs)
    assert rows["N1 low_shear bcc"]["computed"] > 0 and rows["N2 low_shear bcc"]["computed"] > 0
    assert rows["N1 low_shear fcc1"]["computed"] > 0 > rows["N2 low_shear fcc1"]["computed"]
    # dilute hydrodynamics gives a monotonic curve in Fig. 11's setting
    assert rows["Fig. 11 dilute: anomaly present"]["computed"] == 0.0
    # Table I signs: N2 < 0 for fcc1 and fcc2 at high shear
    assert rows["N2 high_shear fcc2"]["computed"] < 0
    # controlled stress, full SD: at 10 tau_sy fcc2 flows on the high-shear plateau, so its
    # viscosity is Table II's eta_inf within the same claim (measured +1.5%, full run +1.2%)
    eta10 = rows["eta at 10 tau_sy fcc2 (stress)"]
    assert eta10["paper"] == table_ii_row("fcc2", 0.33, 2.0)["eta_inf"]
    assert abs(eta10["computed"] - eta10["paper"]) <= ETA_INF.bound * eta10["paper"]
    figures = list((out / "fig4" / "figures").glob("*.png"))
    assert {p.stem for p in figures} >= {"rheology", "viscosity_parts"}
    assert "Fig. 12 fcc1 rate 0.001: max tau_el" in rows
