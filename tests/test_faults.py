"""Fault injection, for real: killed and signalled processes, a file-size limit standing in for a
full disk, broken input files, misbehaving plugin models. Every wait is on an event (a file
appearing, a lock waiter in /proc/locks, a process ending); deadlines only turn a hang into a
failure."""

import csv
import fcntl
import json
import os
import resource
import select
import signal
import subprocess
import sys
import time

import h5py
import pytest
import yaml
from conftest import BASE_CONFIG

QUICK = {**BASE_CONFIG, "flow": {"mode": "rate", "shear_rate": 0.5}, "run": {"max_cycles": 2}}
DEADLINE_S = 300.0

#: Potentials built on debye_huckel that misbehave; "in a worker" means a sweep's worker process
#: (the sweep parent evaluates them normally when it warms the kernels).
FAULT_PLUGIN = '''
import multiprocessing, os, signal
import numpy as np
from colloidkit.core.hookspecs import hookimpl
from colloidkit_builtin.electrostatics.debye_huckel import DebyeHuckel


def _in_worker():
    return multiprocessing.parent_process() is not None


class Stall(DebyeHuckel):
    """In a worker: announce itself by a file named after its pid, then wait for a signal."""
    name = "stall"

    def energy_and_stress(self, lattice):
        if _in_worker():
            open(os.path.join(os.environ["FAULT_DIR"], f"stall-{os.getpid()}"), "w").close()
            while True:
                signal.pause()
        return super().energy_and_stress(lattice)


class Explode(DebyeHuckel):
    """In a worker: raise."""
    name = "explode"

    def energy_and_stress(self, lattice):
        if _in_worker():
            raise RuntimeError("explode: model failed")
        return super().energy_and_stress(lattice)


class NanStress(DebyeHuckel):
    name = "nan_stress"

    def energy_and_stress(self, lattice):
        v, s = super().energy_and_stress(lattice)
        return v, s * np.nan


class NanModulus(DebyeHuckel):
    name = "nan_modulus"

    def modulus(self, lattice):
        return float("nan")


class LateNan(DebyeHuckel):
    """The stress turns NaN after 50 evaluations: the run fails part way."""
    name = "late_nan"
    calls = 0

    def energy_and_stress(self, lattice):
        type(self).calls += 1
        v, s = super().energy_and_stress(lattice)
        return (v, s * np.nan) if type(self).calls > 50 else (v, s)


@hookimpl
def colloidkit_register_potentials():
    return [Stall, Explode, NanStress, NanModulus, LateNan]
'''


def _distribution(root, name, source):
    """A distribution on ``root`` with a ``colloidkit`` entry point to module ``name``."""
    root.mkdir(exist_ok=True)
    info = root / f"{name}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[colloidkit]\n{name} = {name}\n")
    (root / f"{name}.py").write_text(source)


@pytest.fixture
def fault_env(tmp_path):
    """Environment with the fault plugin installed; FAULT_DIR collects its announcements."""
    _distribution(tmp_path / "site", "faultplug", FAULT_PLUGIN)
    (tmp_path / "events").mkdir()
    return {**os.environ, "PYTHONPATH": str(tmp_path / "site"),
            "FAULT_DIR": str(tmp_path / "events")}


def ck(*args, **kw):
    return subprocess.run([sys.executable, "-c", "from colloidkit.cli import main; main()",
                           *map(str, args)], capture_output=True, text=True, timeout=DEADLINE_S,
                          **kw)


def ck_popen(*args, **kw):
    return subprocess.Popen([sys.executable, "-c", "from colloidkit.cli import main; main()",
                             *map(str, args)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, **kw)


def _config(tmp_path, name="c.yaml", **sections):
    path = tmp_path / name
    path.write_text(yaml.safe_dump({**QUICK, **sections}))
    return path


def _wait_until(predicate, what, proc=None):
    """Block until ``predicate()``; fail if ``proc`` exits first or the deadline passes."""
    deadline = time.monotonic() + DEADLINE_S
    while not predicate():
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"exited ({proc.returncode}) before {what}: "
                                 f"{proc.stderr.read() if proc.stderr else ''}")
        assert time.monotonic() < deadline, f"never: {what}"
        select.select([], [], [], 0.02)


def _alive(pid):
    """Whether process ``pid`` exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _children(pid):
    """Pids whose parent is ``pid``."""
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as fh:
                    fields = fh.read().rsplit(")", 1)[1].split()
            except (FileNotFoundError, ProcessLookupError):
                continue
            if int(fields[1]) == pid:
                out.append(int(entry))
    return out


def _files(run_dir):
    return {p.name: p.read_bytes() for p in run_dir.iterdir() if p.is_file()}


def _rows(table):
    with open(table, newline="") as fh:
        return list(csv.DictReader(fh))


# ------------------------------------------------------------ a run directory is one run ---

#: ``colloidkit`` in a child that announces (marker file) when summary.json is about to be
#: renamed into the new directory, i.e. config and series of the new run are written, and waits
#: there to be killed.
_PAUSE_BEFORE_SUMMARY = """
import os, signal, sys
marker = sys.argv[1]
real_replace = os.replace
def replace(src, dst):
    if os.path.basename(dst) == "summary.json":
        open(marker, "w").close()
        while True:
            signal.pause()
    return real_replace(src, dst)
os.replace = replace
from colloidkit.cli import main
sys.argv = ["colloidkit", *sys.argv[2:]]
main()
"""


def test_forced_rerun_killed_mid_write_leaves_the_old_run_whole(tmp_path):
    out, marker = tmp_path / "run", tmp_path / "reached"
    assert ck("run", _config(tmp_path), "--out", out, "--quiet").returncode == 0
    before = _files(out)
    other = _config(tmp_path, "other.yaml", flow={"mode": "rate", "shear_rate": 0.3})
    proc = subprocess.Popen([sys.executable, "-c", _PAUSE_BEFORE_SUMMARY, str(marker), "run",
                             str(other), "--out", str(out), "--quiet", "--force"])
    try:
        _wait_until(marker.exists, "the new run's files were written", proc)
    finally:
        proc.kill()
        proc.wait()
    assert _files(out) == before  # not a byte of the old run changed, nothing added
    res = ck("run", other, "--out", out, "--quiet", "--force")
    assert res.returncode == 0, res.stderr
    new = json.loads((out / "summary.json").read_text())["config_hash"]
    assert new != json.loads(before["summary.json"])["config_hash"]
    with h5py.File(out / "timeseries.h5") as h5:
        assert h5.attrs["config_hash"] == new
    assert sorted(p.name for p in tmp_path.glob(".run.*")) == []  # the dead stage is gone


def _limit_file_size():
    """In the child: writes beyond 1.5 kB fail (EFBIG), as on a full disk."""
    resource.setrlimit(resource.RLIMIT_FSIZE, (1_500, 1_500))
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)


def test_full_disk_ends_with_a_clear_message_and_the_old_run_intact(tmp_path):
    out = tmp_path / "run"
    assert ck("run", _config(tmp_path), "--out", out, "--quiet").returncode == 0
    before = _files(out)
    other = _config(tmp_path, "other.yaml", flow={"mode": "rate", "shear_rate": 0.3})
    res = ck("run", other, "--out", out, "--quiet", "--force", preexec_fn=_limit_file_size)
    assert res.returncode == 3 and "Traceback" not in res.stderr
    assert "cannot write the outputs" in res.stderr and "previous outputs" in res.stderr
    assert _files(out) == before
    assert list(tmp_path.glob(".run.*")) == []


def test_forced_rerun_without_timeseries_keeps_no_old_series(tmp_path):
    out = tmp_path / "run"
    assert ck("run", _config(tmp_path), "--out", out, "--quiet").returncode == 0
    assert (out / "timeseries.h5").exists()
    res = ck("run", _config(tmp_path, "nots.yaml", output={"timeseries": False}), "--out", out,
             "--quiet", "--force")
    assert res.returncode == 0, res.stderr
    assert not (out / "timeseries.h5").exists()
    res = ck("export", out)
    assert res.returncode == 2 and "no timeseries.h5" in res.stderr


def test_readers_refuse_files_of_different_runs(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    assert ck("run", _config(tmp_path), "--out", a, "--quiet").returncode == 0
    other = _config(tmp_path, "other.yaml", flow={"mode": "rate", "shear_rate": 0.3})
    assert ck("run", other, "--out", b, "--quiet").returncode == 0
    (a / "timeseries.h5").write_bytes((b / "timeseries.h5").read_bytes())
    for command in ("plot", "export"):
        res = ck(command, a)
        assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
        assert "from different runs" in res.stderr
    assert not (a / "trajectory.xyz").exists() and not (a / "figures").exists()


def test_failed_run_keeps_its_partial_series_with_its_config(tmp_path, fault_env):
    out = tmp_path / "run"
    cfg = _config(tmp_path, potential={"kind": "late_nan", "kappa": 2.0})
    res = ck("run", cfg, "--out", out, "--quiet", env=fault_env)
    assert res.returncode == 3 and "Traceback" not in res.stderr, res.stderr
    with h5py.File(out / "timeseries.partial.h5") as h5:
        config = yaml.safe_load(h5.attrs["config"])
        assert config["potential"]["kind"] == "late_nan"
        assert h5.attrs["config_hash"] in h5.attrs["config"]


# ----------------------------------------------------------------------- sweeps and signals ---

def _stall_sweep(tmp_path, *potentials):
    """A sweep over whole potential sections (fast points, stall and explode from the plugin)."""
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({
        "base": QUICK, "out": "out",
        "axes": {"potential": [{"kind": k, "kappa": 2.0} for k in potentials]}}))
    return path, tmp_path / "out"


def _start_stalled_sweep(tmp_path, fault_env):
    """A 2-worker sweep with one point stalled in a worker and the other finished; returns
    (process, stalled worker pid, out)."""
    path, out = _stall_sweep(tmp_path, "stall", "debye_huckel")
    proc = ck_popen("sweep", path, "--workers", "2", env=fault_env, start_new_session=True)
    events = tmp_path / "events"
    _wait_until(lambda: any(events.glob("stall-*")), "the stall point started", proc)
    _wait_until(lambda: any(out.glob("runs/*/summary.json")), "the other point finished", proc)
    pid = int(next(events.glob("stall-*")).name.split("-")[1])
    return proc, pid, out


@pytest.mark.parametrize("how", ["SIGINT to the process group", "SIGTERM to the sweep"])
def test_signal_stops_a_sweep_keeping_finished_points(tmp_path, fault_env, how):
    proc, stalled, out = _start_stalled_sweep(tmp_path, fault_env)
    workers = _children(proc.pid)
    if how.startswith("SIGINT"):
        os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C in a terminal does
        sig = signal.SIGINT
    else:
        os.kill(proc.pid, signal.SIGTERM)
        sig = signal.SIGTERM
    _, stderr = proc.communicate(timeout=DEADLINE_S)
    assert proc.returncode == 128 + sig, stderr
    assert "Traceback" not in stderr and f"stopped by {sig.name}" in stderr
    rows = _rows(out / "results.csv")
    assert [r["potential.kind"] for r in rows] == ["debye_huckel"]
    assert rows[0]["shear_stress"]
    assert len(list(out.glob("runs/*/summary.json"))) == 1  # the stalled point never finished
    _wait_until(lambda: not any(_alive(p) for p in [stalled, *workers]), "the workers ended")


def test_workers_die_with_a_killed_sweep_and_free_their_points(tmp_path, fault_env):
    proc, stalled, out = _start_stalled_sweep(tmp_path, fault_env)
    workers = _children(proc.pid)
    assert stalled in workers
    proc.kill()
    proc.wait()
    _wait_until(lambda: not any(_alive(p) for p in workers), "the orphaned workers ended")
    for lock in out.glob(".locks/*.lock"):
        with open(lock) as fh:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)  # nobody holds a point
    assert len(list(out.glob("runs/*/summary.json"))) == 1


def _lock_waiters(path):
    """Processes blocked waiting for a lock on ``path`` (from /proc/locks)."""
    inode = os.stat(path).st_ino
    waiting = []
    with open("/proc/locks") as fh:
        for line in fh:
            fields = line.split()
            if "->" in fields and int(fields[fields.index("->") + 5].split(":")[-1]) == inode:
                waiting.append(int(fields[fields.index("->") + 4]))
    return waiting


def test_a_point_being_computed_elsewhere_is_waited_for_not_recomputed(tmp_path):
    from colloidkit.config import parse_config
    from colloidkit.io.files import write_run
    from colloidkit.workflows.sweep import plan

    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({"base": QUICK, "out": "out",
                                    "axes": {"flow.shear_rate": [0.5]}}))
    (spec,), = plan(path)[0]
    out = tmp_path / "out"
    lock = out / ".locks" / f"{spec.key}.lock"
    lock.parent.mkdir(parents=True)
    with open(lock, "a") as held:
        fcntl.flock(held, fcntl.LOCK_EX)  # another process is computing this point
        proc = ck_popen("sweep", path, "--workers", "1")
        _wait_until(lambda: _lock_waiters(lock), "the sweep waits for the point", proc)
        config = parse_config(spec.config)
        write_run(out / "runs" / spec.key, {"shear_stress": 123.0, "sweep_key": spec.key,
                                            "config_hash": config.hash()},
                  None, config.resolved(), config.hash())
    _, stderr = proc.communicate(timeout=DEADLINE_S)
    assert proc.returncode == 0, stderr
    assert [r["shear_stress"] for r in _rows(out / "results.csv")] == ["123.0"]


def test_failing_point_is_recorded_and_another_sweeps_directory_refused(tmp_path, fault_env):
    path, out = _stall_sweep(tmp_path, "explode", "debye_huckel")
    for _ in range(2):  # the failed point is retried on a rerun; the table is written each time
        res = ck("sweep", path, "--workers", "1", env=fault_env)
        assert res.returncode == 0 and "1 failed" in res.stdout, res.stderr
        rows = {r["potential.kind"]: r for r in _rows(out / "results.csv")}
        assert "explode: model failed" in rows["explode"]["failed"]
        assert rows["debye_huckel"]["shear_stress"] and not rows["debye_huckel"]["failed"]
    table = (out / "results.csv").read_text()
    other = tmp_path / "other.yaml"
    other.write_text(yaml.safe_dump({"base": QUICK, "out": "out",
                                     "axes": {"flow.shear_rate": [0.4]}}))
    res = ck("sweep", other, "--workers", "1", env=fault_env)
    assert res.returncode == 2 and "another sweep" in res.stderr, res.stderr
    assert (out / "results.csv").read_text() == table


# --------------------------------------------------------------------------- broken input ---

BAD_CONFIG_BYTES = {
    "latin1 comment": (yaml.safe_dump(QUICK) + "# caf\xe9\n").encode("latin-1"),
    "utf-16": yaml.safe_dump(QUICK).encode("utf-16"),
    "random bytes": bytes(range(128, 256)) * 3,
    "duplicate key": (yaml.safe_dump(QUICK) + "flow: {mode: rate, shear_rate: 0.1}\n").encode(),
    "yaml date": yaml.safe_dump(QUICK).replace("seed: 1", "seed: 2024-01-01").encode(),
    "binary value": yaml.safe_dump(QUICK).replace("seed: 1", "seed: !!binary aGk=").encode(),
}
BAD_CONFIG_MESSAGES = {"latin1 comment": "not UTF-8", "utf-16": "UTF-16",
                       "random bytes": "not UTF-8", "duplicate key": "duplicate key 'flow'",
                       "yaml date": "lattice.seed: 2024-01-01 is a YAML date",
                       "binary value": "lattice.seed: a !!binary value"}


@pytest.mark.parametrize("case", list(BAD_CONFIG_BYTES))
def test_unreadable_config_is_one_clear_error(tmp_path, case):
    cfg = tmp_path / "c.yaml"
    cfg.write_bytes(BAD_CONFIG_BYTES[case])
    for command in ("validate", "run"):
        res = ck(command, cfg, *(["--out", tmp_path / "run"] if command == "run" else []))
        assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
        assert BAD_CONFIG_MESSAGES[case] in res.stderr
        assert len(res.stderr.strip().splitlines()) == 1


NO_E2_LAYERS = {"kind": "basis", "phi": 0.33, "vectors": [
    [2.2676, -0.4478, 1.2302], [2.2676, 0.4478, -1.2302], [1.5117, 2.009, 0.7312]]}
RUNTIME_FAULTS = {
    "negative seed": (["--set", "lattice.seed=-1"], "lattice.seed"),
    "no layers normal to e2": (["--set", f"lattice={json.dumps(NO_E2_LAYERS)}"], "run.period"),
    "cycle far too short": (["--set", "run.period=1e-12"], "run.period"),
    "nan stress": (["--set", "potential.kind=nan_stress"], "'nan_stress'"),
    "lattice sum too long-ranged": (["--set", "potential.kappa=1e-6"], "'debye_huckel'"),
}


@pytest.mark.parametrize("case", list(RUNTIME_FAULTS))
def test_validate_refuses_what_run_cannot_do(tmp_path, fault_env, case):
    overrides, field = RUNTIME_FAULTS[case]
    cfg = _config(tmp_path)
    for command in ("validate", "run", "properties"):
        extra = ["--out", tmp_path / "run"] if command == "run" else []
        res = ck(command, cfg, *overrides, *extra, env=fault_env)
        assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
        assert field in res.stderr
    assert not (tmp_path / "run").exists()


def test_a_sweep_point_valid_only_after_a_fix_is_refused_before_any_run(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({"base": QUICK, "out": "out",
                                    "axes": {"lattice.seed": [1, -1]}}))
    res = ck("sweep", path, "--workers", "1")
    assert res.returncode == 2 and "lattice.seed=-1" in res.stderr, res.stderr
    assert not (tmp_path / "out").exists()


BAD_SWEEPS = {
    "one bound": ({"flow.shear_rate": {"log": [0.1], "num": 3}}, {}, "two numbers"),
    "string bounds": ({"flow.shear_rate": {"linear": ["a", "b"], "num": 3}}, {},
                      "two numbers"),
    "num: many": ({"flow.shear_rate": {"log": [0.1, 0.5], "num": "many"}}, {},
                  "whole number"),
    "out is a file": ({"flow.shear_rate": [0.5]}, {"out": "blocker"}, "is a file"),
}


@pytest.mark.parametrize("case", list(BAD_SWEEPS))
def test_bad_sweep_file_is_one_clear_error(tmp_path, case):
    axes, extra, message = BAD_SWEEPS[case]
    (tmp_path / "blocker").write_text("a file")
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({"base": QUICK, "axes": axes, "out": "out", **extra}))
    res = ck("sweep", path)
    assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
    assert message in res.stderr


@pytest.mark.skipif(os.geteuid() == 0, reason="root can write anywhere")
def test_read_only_sweep_directory_is_one_clear_error(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({"base": QUICK, "axes": {"flow.shear_rate": [0.5]},
                                    "out": "ro/out"}))
    res = ck("sweep", path)
    assert res.returncode == 2 and "cannot write" in res.stderr


@pytest.mark.parametrize("args", [["sweep", "s.yaml", "--workers", "-2"],
                                  ["export", ".", "--every", "0"],
                                  ["export", ".", "--block", "0"]])
def test_out_of_range_options_exit_2(tmp_path, args):
    (tmp_path / "s.yaml").write_text(yaml.safe_dump({"base": QUICK,
                                                     "axes": {"flow.shear_rate": [0.5]}}))
    res = ck(*args, cwd=tmp_path)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "is not in the range" in res.stderr


# ------------------------------------------------------------------------ unclear messages ---

def test_nan_modulus_is_null_in_properties_json(tmp_path, fault_env):
    res = ck("properties", _config(tmp_path), "--set", "potential.kind=nan_modulus", "--json",
             env=fault_env)
    assert res.returncode == 0, res.stderr

    def refuse(token):
        raise AssertionError(f"{token} is not JSON")

    assert json.loads(res.stdout, parse_constant=refuse)["G0"] is None


def test_unknown_kind_names_the_plugins_that_failed_to_load(tmp_path):
    _distribution(tmp_path / "site", "brokenplug", "raise ImportError('needs libfoo')\n")
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "site")}
    res = ck("validate", _config(tmp_path), "--set", "potential.kind=foo", env=env)
    assert res.returncode == 2
    assert "unknown potential kind 'foo'" in res.stderr
    assert "failed to load" in res.stderr and "brokenplug" in res.stderr and "libfoo" in res.stderr


def test_run_into_a_directory_holding_other_files_is_refused_not_emptied(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    res = ck("run", _config(tmp_path), "--out", out, "--quiet", "--force")
    assert res.returncode == 2 and "notes.txt" in res.stderr
    assert (out / "notes.txt").read_text() == "keep me"


def test_plugin_whose_commands_fail_to_register_does_not_break_the_others(tmp_path):
    source = ("from colloidkit.core.hookspecs import hookimpl\n\n"
              "@hookimpl\ndef colloidkit_register_commands(cli):\n"
              "    raise RuntimeError('badcmd: no commands today')\n")
    _distribution(tmp_path / "site", "badcmd", source)
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "site")}
    res = ck("validate", _config(tmp_path), env=env)
    assert res.returncode == 0 and "config_hash" in res.stdout
    assert "badcmd" in res.stderr and "no commands today" in res.stderr


_COLLIDING_PLUGIN = ("from colloidkit.core.hookspecs import hookimpl\n"
                     "from colloidkit_builtin.electrostatics.debye_huckel import DebyeHuckel\n\n"
                     "class Mine(DebyeHuckel):\n    name = 'debye_huckel'\n\n"
                     "@hookimpl\ndef colloidkit_register_potentials():\n    return [Mine]\n")
_WRONG_BASE_PLUGIN = ("from colloidkit.core.hookspecs import hookimpl\n\n"
                      "class Mine:\n    name = 'mine'\n\n"
                      "@hookimpl\ndef colloidkit_register_potentials():\n    return [Mine]\n")


@pytest.mark.parametrize(("name", "source", "broken_text"), [
    ("wrongbase", _WRONG_BASE_PLUGIN, "not a Potential"),
    ("exiter", "import sys\nsys.exit(3)\n", "SystemExit"),
])
def test_a_broken_plugin_is_listed_and_every_command_still_works(tmp_path, name, source,
                                                                 broken_text):
    _distribution(tmp_path / "site", name, source)
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "site")}
    listed = ck("plugins", "--json", env=env)
    assert listed.returncode == 0, listed.stderr
    broken = {b["provider"]: b["error"] for b in json.loads(listed.stdout)["broken"]}
    assert broken_text in broken[f"{name}:{name}"]
    assert ck("--help", env=env).returncode == 0
    assert ck("validate", _config(tmp_path), env=env).returncode == 0


def test_a_name_two_plugins_claim_is_refused_only_where_it_is_used(tmp_path):
    _distribution(tmp_path / "site", "collide", _COLLIDING_PLUGIN)
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "site")}
    listed = ck("plugins", "--json", env=env)
    assert listed.returncode == 0
    conflict, = json.loads(listed.stdout)["conflicts"]
    assert conflict["name"] == "debye_huckel" and len(conflict["providers"]) == 2
    used = ck("validate", _config(tmp_path), env=env)  # the base config uses debye_huckel
    assert used.returncode == 2
    assert "two potential plugins named 'debye_huckel'" in used.stderr and "collide" in used.stderr
    other = _config(tmp_path, "other.yaml", potential={"kind": "derjaguin", "kappa": 2.0})
    assert ck("validate", other, env=env).returncode == 0
