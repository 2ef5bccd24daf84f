"""The run store: a run, its summary and its directory as one step, with the engine's run
replaced by a stand-in so that only the storing is tested (what is written, what is read back,
what a failure leaves)."""

import json
from types import SimpleNamespace

import h5py
import numpy as np
import pytest

import colloidkit.engine.runner as runner
from colloidkit.config import parse_config
from colloidkit.io.files import read_summary
from colloidkit.workflows.run_store import FailedRun, RunRaised, run_point, run_to_dir

SERIES = {"t": np.array([0.0, 0.5, 1.0]), "shear_rate": np.array([0.05, 0.05, 0.05])}


@pytest.fixture
def config(base_config, builtin_registry):
    return parse_config(base_config, builtin_registry)


def _engine(monkeypatch, outcome):
    """Replace the engine's run by one that records its calls and returns or raises
    ``outcome``."""
    calls = []

    def run(config, lattice0=None, reg=None, progress=None):
        calls.append(lattice0)
        if isinstance(outcome, BaseException):
            raise outcome
        return SimpleNamespace(summary={"viscosity": 2.5, "config_hash": config.hash()},
                               series=SERIES, final_lattice=np.eye(3))

    monkeypatch.setattr(runner, "run", run)
    return calls


def test_a_point_is_written_with_its_final_lattice_and_read_back_not_rerun(tmp_path,
                                                                           monkeypatch, config):
    calls = _engine(monkeypatch, None)
    out = tmp_path / "point"
    summary = run_point(config, out, np.eye(3), extra={"sweep_key": "k", "start_from": None})
    assert list(summary) == ["viscosity", "config_hash", "final_lattice", "sweep_key",
                             "start_from"]
    assert summary["final_lattice"] == np.eye(3).tolist()
    assert {p.name for p in out.iterdir()} == {"summary.json", "timeseries.h5",
                                               "config.resolved.yaml"}
    assert read_summary(out) == json.loads(json.dumps(summary))
    assert run_point(config, out) == read_summary(out)
    assert len(calls) == 1  # the second call read the stored run back


def test_a_point_that_fails_is_stored_as_failed_and_counts_as_done(tmp_path, monkeypatch,
                                                                    config):
    calls = _engine(monkeypatch, runner.RunFailed("NaN in the stress", SERIES))
    out = tmp_path / "point"
    summary = run_point(config, out, extra={"sweep_key": "k"})
    assert summary == {"failed": "NaN in the stress", "config_hash": config.hash(),
                       "sweep_key": "k"}
    assert read_summary(out) == summary and not (out / "timeseries.h5").exists()
    run_point(config, out)
    assert len(calls) == 1


def test_a_point_whose_model_raises_writes_nothing_and_names_the_exception(tmp_path,
                                                                           monkeypatch, config):
    _engine(monkeypatch, ZeroDivisionError("plugin bug"))
    out = tmp_path / "point"
    with pytest.raises(RunRaised, match="ZeroDivisionError: plugin bug"):
        run_point(config, out)
    assert not out.exists()


def test_a_run_without_timeseries_output_writes_none(tmp_path, monkeypatch, base_config,
                                                     builtin_registry):
    _engine(monkeypatch, None)
    config = parse_config({**base_config, "output": {"timeseries": False}}, builtin_registry)
    run_to_dir(config, tmp_path / "run")
    assert {p.name for p in (tmp_path / "run").iterdir()} == {"summary.json",
                                                              "config.resolved.yaml"}


def test_a_failed_run_leaves_its_partial_series_in_place_of_the_directory(tmp_path, monkeypatch,
                                                                          config):
    _engine(monkeypatch, runner.RunFailed("NaN in the stress", SERIES))
    out = tmp_path / "run"
    out.mkdir()
    (out / "summary.json").write_text("{}")  # an earlier run's outputs are replaced as a whole
    with pytest.raises(FailedRun, match="NaN in the stress; time series so far saved") as err:
        run_to_dir(config, out)
    assert err.value.partial == out / "timeseries.partial.h5"
    assert [p.name for p in out.iterdir()] == ["timeseries.partial.h5"]
    with h5py.File(err.value.partial) as h5:
        assert h5.attrs["config_hash"] == config.hash()
        assert np.array_equal(h5["t"][:], SERIES["t"])
