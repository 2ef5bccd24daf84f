"""Sweeps: expansion, parallel runs, resume after SIGKILL, locking, continuation, dask."""

import csv
import json
import signal
import subprocess
import sys

import pytest
import yaml

from colloidkit.config import ConfigError
from colloidkit.workflows.sweep import SweepError, plan, run_sweep, slowest_first, sweep_lock

BASE = {
    "lattice": {"kind": "fcc1", "phi": 0.3, "perturbation": 1e-3, "seed": 1},
    "potential": {"kind": "debye_huckel", "kappa": 2.0},
    "hydrodynamics": {"kind": "dilute"},
    "flow": {"mode": "rate", "shear_rate": 0.5},
    "integrator": {"kind": "auto"},
}


def _sweep(tmp_path, axes, **extra):
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(BASE))
    data = {"base": "base.yaml", "axes": axes, "out": "out", **extra}
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_axes_expand_as_product_or_zip(tmp_path):
    path = _sweep(tmp_path, {"flow.shear_rate": {"log": [0.1, 1.0], "num": 3},
                             "lattice.kind": ["fcc1", "fcc2"]})
    chains, out = plan(path)
    assert len(chains) == 6 and out == tmp_path / "out"
    rates = sorted({c[0].values["flow.shear_rate"] for c in chains})
    assert rates == pytest.approx([0.1, 10**-0.5, 1.0])
    zipped = _sweep(tmp_path, {"flow.shear_rate": [0.1, 0.2], "lattice.phi": [0.2, 0.3]},
                    combine="zip")
    assert len(plan(zipped)[0]) == 2


def test_slowest_runs_are_submitted_first(tmp_path):
    rates = _sweep(tmp_path, {"flow.shear_rate": [0.1, 1e-3, 1.0, 1e-2]})
    order = [c[0].values["flow.shear_rate"] for c in slowest_first(plan(rates)[0])]
    assert order == [1e-3, 1e-2, 0.1, 1.0]
    mixed = _sweep(tmp_path, {"flow.mode": ["rate", "stress", "stress"],
                              "flow.shear_rate": [1e-4, None, None],
                              "flow.shear_stress": [None, 0.5, 0.05]}, combine="zip")
    order = [c[0].values["flow.shear_stress"] for c in slowest_first(plan(mixed)[0])]
    assert order == [0.05, 0.5, None]  # stress runs lead, nearest the yield stress first


def test_invalid_point_is_rejected_before_any_run(tmp_path):
    path = _sweep(tmp_path, {"lattice.phi": [0.3, 0.9]})
    with pytest.raises(ConfigError, match="largest phi"):
        plan(path)
    assert not (tmp_path / "out").exists()


def test_sweep_writes_tidy_table_and_resumes_without_recomputing(tmp_path):
    path = _sweep(tmp_path, {"flow.shear_rate": [0.5, 1.0, 2.0]})
    table, results = run_sweep(path, workers=2, progress=False)
    rows = list(csv.DictReader(table.open()))
    assert [float(r["flow.shear_rate"]) for r in rows] == [0.5, 1.0, 2.0]
    assert {"viscosity", "uncertainty.viscosity", "config_hash", "steady"} <= set(rows[0])
    stamps = {p: p.stat().st_mtime_ns for p in (tmp_path / "out" / "runs").glob("*/summary.json")}
    assert len(stamps) == 3
    run_sweep(path, workers=1, progress=False)
    assert stamps == {p: p.stat().st_mtime_ns for p in stamps}


#: The sweep in a child process that SIGKILLs itself at the moment the second run's
#: summary.json, written in full to its temporary name, would be renamed into place: exactly one
#: run finished, one half-done, four not started, whatever the machine's speed. Chains run in
#: this process (an executor that runs each at submission) so that the hook sees the writes.
_KILLED_SWEEP = """
import os, signal, sys
from concurrent.futures import Executor, Future
from colloidkit.workflows.sweep import run_sweep

real_replace = os.replace
finished = []

def replace(src, dst):
    if os.path.basename(dst) == "summary.json":
        if finished:
            os.kill(os.getpid(), signal.SIGKILL)
        finished.append(dst)
    return real_replace(src, dst)

os.replace = replace

class InProcess(Executor):
    def submit(self, fn, *args, **kwargs):
        future = Future()
        future.set_result(fn(*args, **kwargs))
        return future

run_sweep(sys.argv[1], executor=InProcess(), progress=False)
"""


def test_sweep_killed_mid_way_resumes_losing_nothing(tmp_path):
    path = _sweep(tmp_path, {"flow.shear_rate": [0.3, 0.5, 0.8, 1.2, 2.0, 3.0]})
    proc = subprocess.run([sys.executable, "-c", _KILLED_SWEEP, str(path)], timeout=600)
    assert proc.returncode == -signal.SIGKILL
    runs = tmp_path / "out" / "runs"
    done = {p: p.read_text() for p in runs.glob("*/summary.json")}
    assert len(done) == 1
    # the second run's summary exists only under its temporary name
    assert len(list(runs.glob("*/.summary.json.*.tmp"))) == 1
    _, results = run_sweep(path, workers=2, progress=False)
    assert len(results) == 6 and all(r["summary"]["steady"] for r in results)
    assert all(p.read_text() == text for p, text in done.items())  # finished runs untouched


def test_second_sweep_into_a_locked_directory_fails_clearly(tmp_path):
    out = tmp_path / "locked"
    with sweep_lock(out):
        code = ("from pathlib import Path; from colloidkit.workflows.sweep import sweep_lock\n"
                f"with sweep_lock(Path({str(out)!r})): pass")
        res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        assert res.returncode != 0 and "in use by another sweep" in res.stderr
    with sweep_lock(out):
        pass  # released


def test_continuation_starts_each_run_from_the_previous_final_lattice(tmp_path):
    path = _sweep(tmp_path, {"flow.shear_rate": [0.5, 1.0, 2.0]}, continuation="down")
    chains, _ = plan(path)
    assert len(chains) == 1
    chain = chains[0]
    assert [s.values["flow.shear_rate"] for s in chain] == [2.0, 1.0, 0.5]
    assert chain[0].start_from is None and chain[1].start_from == chain[0].key
    _, results = run_sweep(path, workers=1, progress=False)
    by_key = {r["key"]: r["summary"] for r in results}
    assert by_key[chain[1].key]["start_from"] == chain[0].key
    independent = _sweep(tmp_path, {"flow.shear_rate": [0.5, 1.0, 2.0]})
    keys = {s.key for c in plan(independent)[0] for s in c}
    assert chain[1].key not in keys  # a continued run is a different run


def test_sweep_on_a_dask_cluster_takes_the_same_path(tmp_path):
    distributed = pytest.importorskip("distributed")
    path = _sweep(tmp_path, {"flow.shear_rate": [0.5, 1.0]})
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        table, results = run_sweep(path, scheduler=cluster.scheduler_address, progress=False)
    assert len(results) == 2 and table.exists()
    summary = json.loads(next((tmp_path / "out" / "runs").glob("*/summary.json")).read_text())
    assert summary["steady"]


def test_bad_sweep_file_names_the_key(tmp_path):
    path = _sweep(tmp_path, {"flow.shear_rate": [0.5]}, combine="cartesian")
    with pytest.raises(ConfigError, match="combine"):
        plan(path)
    with pytest.raises(SweepError):
        with sweep_lock(tmp_path / "x"):
            with sweep_lock(tmp_path / "x"):
                pass


def test_kind_axis_drops_rejected_parameters_with_one_note_per_kind(tmp_path, capsys):
    path = _sweep(tmp_path, {"hydrodynamics.kind": ["stokesian", "dilute"],
                             "flow.shear_rate": [0.3, 0.5]},
                  set={"hydrodynamics": {"kind": "stokesian", "lubrication_cutoff": 3.5}})
    chains, _ = plan(path)
    specs = [spec for chain in chains for spec in chain]
    assert len(specs) == 4
    for spec in specs:
        assert spec.config["hydrodynamics"] == (
            {"kind": "dilute"} if spec.values["hydrodynamics.kind"] == "dilute"
            else {"kind": "stokesian", "lubrication_cutoff": 3.5})
    notes = [line for line in capsys.readouterr().err.splitlines() if line.startswith("note:")]
    assert notes == ["note: hydrodynamics.kind=dilute does not take lubrication_cutoff; dropped "
                     "from the config (sweep sweep.yaml)"]
    assert {"hydrodynamics.kind": "dilute", "flow.shear_rate": 0.3} in [s.columns() for s in specs]


def test_a_whole_swept_section_is_labelled_by_its_kind_and_varying_keys(tmp_path):
    path = _sweep(tmp_path, {"hydrodynamics": [{}, {"kind": "far_field"},
                                               {"kind": "stokesian", "ewald_tol": 1e-6}]})
    chains, _ = plan(path)
    assert [spec.columns() for chain in chains for spec in chain] == [
        {"hydrodynamics.kind": "dilute", "hydrodynamics.ewald_tol": None},
        {"hydrodynamics.kind": "far_field", "hydrodynamics.ewald_tol": 1e-8},
        {"hydrodynamics.kind": "stokesian", "hydrodynamics.ewald_tol": 1e-6}]
    same = _sweep(tmp_path, {"hydrodynamics": [{"kind": "dilute"}, {"kind": "far_field"}]})
    assert [s.columns() for c in plan(same)[0] for s in c] == [
        {"hydrodynamics.kind": "dilute"}, {"hydrodynamics.kind": "far_field"}]


def test_a_whole_swept_section_gets_kind_columns_in_the_table(tmp_path):
    path = _sweep(tmp_path, {"hydrodynamics": [{"kind": "dilute"}]},
                  set={"run.max_cycles": 2})
    table, _ = run_sweep(path, workers=1, progress=False)
    with open(table, newline="") as fh:
        header = next(csv.reader(fh))
    assert header[:2] == ["hydrodynamics.kind", "key"]


def test_an_invalid_point_names_the_point(tmp_path):
    path = _sweep(tmp_path, {"hydrodynamics.kind": ["dilute", "lubricated"]})
    with pytest.raises(ConfigError, match="sweep point hydrodynamics.kind=lubricated: "
                                          "hydrodynamics.kind: unknown hydrodynamics kind"):
        plan(path)
