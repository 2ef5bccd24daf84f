"""Faults: unwritable output, SIGKILL mid-run, NaN in integration, plugin failing at run time."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml
from conftest import BASE_CONFIG

from colloidkit.config import parse_config
from colloidkit.engine.runner import RunFailed, integrate
from colloidkit.geometry import lattice as lat
from colloidkit.io.files import OutputError, prepare_output_dir


def ck(*args, **kw):
    return subprocess.run([sys.executable, "-c", "from colloidkit.cli import main; main()",
                           *args], capture_output=True, text=True, timeout=600, **kw)


@pytest.mark.skipif(os.geteuid() == 0, reason="root can write anywhere")
def test_unwritable_output_directory_fails_before_the_run(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    with pytest.raises(OutputError, match="cannot write"):
        prepare_output_dir(ro / "run", force=False)


def test_output_path_that_is_a_file_fails_before_the_run(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump(BASE_CONFIG))
    res = ck("run", str(cfg), "--out", str(blocker / "run"), "--quiet")
    assert res.returncode == 2 and "cannot write" in res.stderr
    assert blocker.read_text() == "not a directory"


#: Run ``colloidkit run`` in a child that announces a point of the run by creating a marker file
#: and then waits for a signal, so the test kills it exactly there (no sleeping, no race):
#: "cycle" at the first completed cycle of the integration, "rename" with timeseries.h5 fully
#: written to its temporary file but not yet renamed into place (summary.json not written).
_PAUSING_RUN = """
import os, signal, sys
marker, stage = sys.argv[1], sys.argv[2]

def announce_and_wait():
    with open(marker, "w") as fh:
        fh.write(stage)
    while True:
        signal.pause()

if stage == "cycle":
    import colloidkit.engine.monitors.stability as stability
    def steady_state(*args, **kwargs):
        announce_and_wait()
    stability.steady_state = steady_state
else:
    real_replace = os.replace
    def replace(src, dst):
        if os.path.basename(dst) == "timeseries.h5":
            announce_and_wait()
        return real_replace(src, dst)
    os.replace = replace
from colloidkit.cli import main
sys.argv = ["colloidkit", *sys.argv[3:]]
main()
"""


def _wait_for(path, proc, timeout=600.0):
    """Block until ``path`` exists (the child reached its stage) or the child has exited."""
    import select

    deadline = time.monotonic() + timeout
    while not path.exists():
        assert proc.poll() is None, f"the run exited ({proc.returncode}) before its stage"
        assert time.monotonic() < deadline, "the run never reached its stage"
        select.select([], [], [], 0.05)


@pytest.mark.parametrize("stage", ["cycle", "rename"])
def test_run_killed_mid_way_leaves_no_half_written_files_and_reruns(tmp_path, stage):
    rate = 0.002 if stage == "cycle" else 0.5  # "rename" needs the run to finish integrating
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump({**BASE_CONFIG, "flow": {"mode": "rate", "shear_rate": rate}}))
    out, marker = tmp_path / "run", tmp_path / "reached"
    proc = subprocess.Popen([sys.executable, "-c", _PAUSING_RUN, str(marker), stage, "run",
                             str(cfg), "--out", str(out), "--quiet"], start_new_session=True)
    try:
        _wait_for(marker, proc)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert proc.returncode == -signal.SIGKILL  # killed at its stage, not finished
    leftovers = {p.name for p in out.glob("*")} if out.exists() else set()
    assert leftovers == set()  # the run directory appears whole or not at all
    stages = list(tmp_path.glob(".run.new-*"))
    if stage == "rename":  # the series was written in full, in the new directory beside out
        assert any(p.name.startswith(".timeseries.h5.") for p in stages[0].iterdir())
    quick = tmp_path / "quick.yaml"
    quick.write_text(yaml.safe_dump({**BASE_CONFIG, "flow": {"mode": "rate",
                                                             "shear_rate": 0.5}}))
    res = ck("run", str(quick), "--out", str(out), "--quiet")  # nothing to force over
    assert res.returncode == 0, res.stderr
    assert (out / "summary.json").exists() and (out / "timeseries.h5").exists()
    assert list(tmp_path.glob(".run.new-*")) == []  # the killed run's directory is removed


def test_nan_during_integration_is_a_clear_error_with_partial_series(base_config,
                                                                     builtin_registry):
    from colloidkit.engine.runner import build_scene
    from colloidkit.engine.simulation import Simulation

    config = parse_config(base_config, builtin_registry)
    scene, integrator = build_scene(config, builtin_registry)
    calls = {"n": 0}
    original = scene.potential.energy_and_stress

    def failing(x):
        calls["n"] += 1
        v, s = original(x)
        return (v, s * np.nan) if calls["n"] > 200 else (v, s)

    scene.potential.energy_and_stress = failing
    with pytest.raises(RunFailed) as err:
        Simulation(config, builtin_registry, scene=scene, integrator=integrator).run()
    assert "t = " in str(err.value)
    assert len(err.value.series["t"]) >= 2  # what was computed is kept


def test_hydrodynamics_plugin_failing_at_run_time_names_itself(base_config, builtin_registry):
    from colloidkit.core.interfaces import Hydrodynamics

    class Broken(Hydrodynamics):
        name = "broken_hydro"

        def resistance(self, lattice):
            raise FloatingPointError("broken_hydro: resistance diverged")

    builtin_registry.add("hydrodynamics", Broken, "test:broken")
    base_config["hydrodynamics"] = {"kind": "broken_hydro"}
    try:
        with pytest.raises(RunFailed, match="broken_hydro"):
            integrate(parse_config(base_config, builtin_registry), reg=builtin_registry)
    finally:
        del builtin_registry.models["hydrodynamics"]["broken_hydro"]


def test_extended_xyz_export_is_readable_and_periodic(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump({**BASE_CONFIG, "flow": {"mode": "rate", "shear_rate": 0.5}}))
    out = tmp_path / "run"
    assert ck("run", str(cfg), "--out", str(out), "--quiet").returncode == 0
    res = ck("export", str(out), "--block", "2", "--every", "50")
    assert res.returncode == 0, res.stderr
    lines = (out / "trajectory.xyz").read_text().splitlines()
    assert lines[0] == "8" and 'Lattice="' in lines[1] and "strain=" in lines[1]
    first = np.array([[float(v) for v in ln.split()[1:]] for ln in lines[2:10]])
    assert np.allclose(first[0], 0.0)
    d = np.linalg.norm(first[1:] - first[0], axis=1)
    assert d.min() > 2.0  # no overlapping spheres in the block


def _fake_distribution(root, module_source):
    """A distribution on sys.path with a `colloidkit` entry point to module `brokenplug`."""
    info = root / "brokenplug-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: brokenplug\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[colloidkit]\nbroken = brokenplug\n")
    (root / "brokenplug.py").write_text(module_source)


def test_plugin_failing_on_import_is_listed_broken_and_others_still_work(tmp_path):
    _fake_distribution(tmp_path, "raise ImportError('brokenplug needs libfoo')\n")
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    res = ck("plugins", env=env)
    assert res.returncode == 0
    assert "BROKEN" in res.stdout and "brokenplug" in res.stdout and "libfoo" in res.stdout
    assert "debye_huckel" in res.stdout  # the other plugins still load
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump({**BASE_CONFIG, "flow": {"mode": "rate", "shear_rate": 0.5}}))
    assert ck("validate", str(cfg), env=env).returncode == 0


def test_particles_driven_into_contact_fail_with_the_cause_and_partial_series(tmp_path):
    data = {**BASE_CONFIG, "lattice": {"kind": "fcc2", "phi": 0.42},
            "hydrodynamics": {"kind": "stokesian"}, "flow": {"mode": "rate", "shear_rate": 1.0}}
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    res = ck("run", str(cfg), "--out", str(out), "--quiet")
    assert res.returncode == 3
    assert "driven towards contact" in res.stderr and "t = " in res.stderr
    assert (out / "timeseries.partial.h5").exists() and not (out / "summary.json").exists()


def test_full_disk_is_refused_before_the_run(tmp_path, monkeypatch):
    import shutil
    from collections import namedtuple

    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda p: usage(10**9, 10**9 - 1000, 1000))
    with pytest.raises(OutputError, match="not enough free space"):
        prepare_output_dir(tmp_path / "run", force=False)


def _integrate(**sections):
    data = {**BASE_CONFIG, **sections}
    return integrate(parse_config(data))


def test_spheres_pushed_through_each_other_stop_the_run_with_the_cause():
    """fcc_cubic at phi = 0.42 with its layer spacing held (no_normal): the sliding layers pass
    over sites closer than contact, and dilute hydrodynamics have no lubrication to stop them.
    The run must stop at the first overlapping state, not report averages of a state that
    cannot exist; the series up to it is kept."""
    with pytest.raises(RunFailed, match="spheres overlap") as info:
        _integrate(lattice={"kind": "fcc_cubic", "phi": 0.42},
                   constraint={"kind": "no_normal"}, flow={"mode": "rate", "shear_rate": 1.0})
    assert "dilute" in str(info.value) and "t = " in str(info.value)
    x = info.value.series["X"]
    assert len(x) > 1 and all(lat.nearest_neighbour_distance(xk) > 2.0 for xk in x[:-1])
    assert lat.nearest_neighbour_distance(x[-1]) < 2.0


def test_cell_volume_drift_from_a_far_too_loose_tolerance_stops_the_run():
    """Every flow conserves det X; at rtol 1e-3 explicit steps let it drift by > 1% within ~30
    strain units, and the run must stop naming integration error rather than average a
    lattice at another phi."""
    with pytest.raises(RunFailed, match="cell volume changed .*integration error"):
        _integrate(integrator={"kind": "cash_karp", "rtol": 1e-3, "atol": 1e-6})


def test_energy_balance_residual_above_its_tolerance_is_flagged():
    """The eq. 17 residual is integration error: 3e-4 at rtol 1e-4, flagged against a 1e-4
    tolerance; at rtol 1e-7 it falls below that and the flag goes."""
    run = {"energy_balance_tol": 1e-4}
    loose = _integrate(integrator={"kind": "cash_karp", "rtol": 1e-4, "atol": 1e-7},
                       run=run).summary
    tight = _integrate(integrator={"kind": "cash_karp", "rtol": 1e-7, "atol": 1e-10},
                       run=run).summary
    assert loose["energy_balance_error"] > 1e-4
    assert any("energy balance residual" in f and "integration error" in f
               for f in loose["flags"])
    assert tight["energy_balance_error"] < 1e-4
    assert not any("energy balance" in f for f in tight["flags"])


def test_cell_volume_drift_is_reported_and_flagged_above_1e_3():
    """rtol 1e-4 lets det X drift by ~3e-3 in this scene: reported and flagged, not stopped;
    the default tolerances keep it orders of magnitude lower and unflagged."""
    loose = _integrate(integrator={"kind": "cash_karp", "rtol": 1e-4, "atol": 1e-7}).summary
    tight = _integrate().summary
    assert 1e-3 < loose["volume_drift"] < 1e-2
    assert any("cell volume changed by up to" in f for f in loose["flags"])
    assert tight["volume_drift"] < 1e-2 * loose["volume_drift"]
    assert not any("cell volume" in f for f in tight["flags"])
