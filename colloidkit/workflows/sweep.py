"""Parameter sweeps: a base config plus axes, run in parallel, resumable, one tidy table.

Sweep file (YAML)::

    base: ../configs/fcc2_dilute.yaml      # a path (relative to this file) or an inline mapping
    set: {run.cycles: 3}                  # optional overrides applied to the base
    axes:                                 # any config field, dotted
      flow.shear_rate: {log: [1.0e-4, 1.0e-1], num: 12}   # or {linear: [a, b], num: n}
      lattice.kind: [fcc1, fcc2]                            # or an explicit list
    combine: product                      # or zip (all axes the same length)
    continuation: none                    # up | down: along `continuation_axis`, each run starts
    continuation_axis: flow.shear_rate    #   from the previous run's final lattice
    out: ../runs/my_sweep                 # default: runs/<sweep file stem>

Every key is described in ``SWEEP_FILE_KEYS`` (rendered in docs/config_reference.md). An axis
``hydrodynamics.kind`` (or any model kind, or ``flow.mode``) switches the model through
``config.apply_settings``: the base's parameters the new kind does not take are dropped, with one
note on stderr per distinct drop. results.csv labels a whole swept plugin section by its kind.

Each run is keyed by its config hash (plus, under continuation, the key of the run it starts
from) and written to ``out/runs/<key>/`` the moment it finishes, atomically. Re-running a sweep
skips finished runs, so a sweep killed at any moment resumes losing nothing. Runs execute on a
``concurrent.futures`` executor: a local process pool (one process per core, numba pinned to one
thread per worker) or a dask.distributed cluster's executor (``--scheduler``) — the same path.

Faults: a point is computed under an exclusive lock (``out/.locks/<key>.lock``), so no two
processes ever compute one point; local workers exit when the sweep process ends (however it
ends); SIGINT or SIGTERM stops the workers at once, and results.csv is written for the points
finished so far (``SweepInterrupted``). A point whose run raises is recorded as failed and the
table is still written. ``out/sweep.json`` records which sweep owns the directory: another sweep
file with other points is refused there.
"""

from __future__ import annotations

import csv
import fcntl
import hashlib
import io
import itertools
import json
import os
import select
import signal
import sys
import threading
import time
from collections.abc import Iterator
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from colloidkit.config import (
    PLUGIN_SECTIONS,
    ConfigError,
    apply_settings,
    parse_config,
    read_yaml,
    resolve_section,
)

#: Every key of a sweep file and what it does (docs/config_reference.md is made from this).
SWEEP_FILE_KEYS = {
    "base": "required. The config every run starts from: a path (relative to the sweep file) or "
            "an inline mapping",
    "set": "optional mapping of dotted config keys to values, applied to `base` before the "
           "axes (e.g. `{run.max_cycles: 50}`)",
    "axes": "required mapping of dotted config keys to values: a list, `{log: [a, b], num: n}` "
            "or `{linear: [a, b], num: n}`. A key may be a whole section (a list of mappings, "
            "labelled in results.csv by `<section>.kind` and the keys that differ). Setting a "
            "model kind (`hydrodynamics.kind`, `constraint.kind`, `potential.kind`, "
            "`integrator.kind`) or `flow.mode` drops the parameters the new choice does not "
            "take (one note on stderr)",
    "combine": "`product` (default: every combination, first axis outermost) or `zip` (axes of "
               "equal length, taken together)",
    "continuation": "`none` (default; independent runs), `up` or `down`: along "
                    "`continuation_axis`, each run starts from the previous run's final lattice",
    "continuation_axis": "the axis continued along (default: `flow.shear_rate` or "
                         "`flow.shear_stress`, whichever is swept)",
    "out": "output directory, relative to the sweep file (default `runs/<sweep file stem>`): "
           "`results.csv` (one row per run: swept columns, `key`, then every summary key) and "
           "`runs/<key>/` (each run's summary.json, timeseries.h5, config.resolved.yaml)",
}
SWEEP_KEYS = set(SWEEP_FILE_KEYS)


class SweepError(RuntimeError):
    """A sweep that cannot run (bad sweep file, directory locked by another sweep, ...)."""


class SweepInterrupted(SweepError):
    """A sweep stopped by a signal; ``table`` lists the ``finished`` of ``total`` points."""

    def __init__(self, signum: int, table: Path, finished: int, total: int) -> None:
        name = signal.Signals(signum).name
        super().__init__(f"stopped by {name}: {finished} of {total} runs finished, listed in "
                         f"{table}; run the sweep again to resume")
        self.signum, self.table, self.finished, self.total = signum, table, finished, total


class _Stop(BaseException):
    """Raised in the main thread by SIGINT/SIGTERM while a sweep runs (see _stop_on_signals)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: its swept values, full config data and key."""

    values: dict[str, Any]
    config: dict[str, Any]
    key: str
    start_from: str | None = None  # key of the run whose final lattice starts this one
    labels: dict[str, Any] | None = None  # table columns of the swept values (axis_labels)

    def columns(self) -> dict[str, Any]:
        """The swept values as results.csv columns."""
        return self.values if self.labels is None else self.labels


def axis_values(spec: Any, name: str) -> list[Any]:
    """An axis as a list: explicit list, {log: [a, b], num: n} or {linear: [a, b], num: n}."""
    if isinstance(spec, list):
        if not spec:
            raise ConfigError(f"axes.{name}: empty list")
        return spec
    if isinstance(spec, dict) and set(spec) in ({"log", "num"}, {"linear", "num"}):
        kind = "log" if "log" in spec else "linear"
        bounds, num = spec[kind], spec["num"]
        if not (isinstance(bounds, list) and len(bounds) == 2 and all(
                isinstance(b, int | float) and not isinstance(b, bool) for b in bounds)):
            raise ConfigError(f"axes.{name}.{kind}: expected two numbers [a, b], got {bounds!r}")
        if not isinstance(num, int) or isinstance(num, bool):
            raise ConfigError(f"axes.{name}.num: expected a whole number, got {num!r}")
        if num < 1:
            raise ConfigError(f"axes.{name}.num: must be >= 1")
        lo, hi = bounds
        if kind == "log":
            if lo <= 0 or hi <= 0:
                raise ConfigError(f"axes.{name}.log: bounds must be positive")
            return [float(v) for v in np.geomspace(lo, hi, num)]
        return [float(v) for v in np.linspace(lo, hi, num)]
    raise ConfigError(f"axes.{name}: expected a list or {{log|linear: [a, b], num: n}}")


def axis_labels(name: str, values: list[Any]) -> list[dict[str, Any]]:
    """results.csv columns of each value of an axis: ``{name: value}``, or, for an axis that
    sweeps a whole section (mappings), one ``name.key`` column per key that differs between the
    values, led by ``name.kind`` for a plugin section (so ``hydrodynamics: [{kind: dilute},
    ...]`` is labelled ``hydrodynamics.kind`` like the axis ``hydrodynamics.kind``)."""
    if not all(isinstance(v, dict) for v in values):
        return [{name: v} for v in values]
    if name in PLUGIN_SECTIONS:  # defaults filled, so {} and {kind: dilute} are the same
        values = [resolve_section(name, v) for v in values]
    keys = list(dict.fromkeys(k for v in values for k in v))
    # a key varies when the values that have it differ (a kind without it is left blank)
    varying = [k for k in keys
               if len({json.dumps(v[k], sort_keys=True) for v in values if k in v}) > 1]
    if name in PLUGIN_SECTIONS:
        varying = ["kind", *(k for k in varying if k != "kind")]
    shown = varying or keys
    return [{f"{name}.{k}": v.get(k) for k in shown} for v in values]


def _key(config_hash: str, start_from: str | None) -> str:
    if start_from is None:
        return config_hash
    return hashlib.sha256(f"{config_hash}<-{start_from}".encode()).hexdigest()[:16]


def plan(sweep_path: str | Path) -> tuple[list[list[RunSpec]], Path]:
    """Expand a sweep file into chains of runs (a chain runs in order; chains run in parallel)."""
    path = Path(sweep_path)
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: a sweep file is a mapping")
    unknown = set(data) - SWEEP_KEYS
    if unknown:
        raise ConfigError(f"{path}: unknown sweep keys {sorted(unknown)}; valid: "
                          f"{sorted(SWEEP_KEYS)}")
    base = data.get("base")
    if isinstance(base, str):
        base = read_yaml(path.parent / base)
    if not isinstance(base, dict):
        raise ConfigError(f"{path}: 'base' must be a config path or mapping")
    extra = data.get("set") or {}
    if not isinstance(extra, dict):
        raise ConfigError(f"{path}: 'set' must map dotted config keys to values")
    base = apply_settings(base, extra)
    axes = data.get("axes") or {}
    if not isinstance(axes, dict) or not axes:
        raise ConfigError(f"{path}: 'axes' must map config fields to values")
    names = list(axes)
    values = [axis_values(axes[n], n) for n in names]
    labels = [axis_labels(n, v) for n, v in zip(names, values, strict=True)]
    points = _combine([list(range(len(v))) for v in values], data.get("combine", "product"),
                      path)
    continuation = data.get("continuation", "none")
    if continuation not in ("none", "up", "down"):
        raise ConfigError(f"{path}: continuation must be none, up or down")
    chain_axis = data.get("continuation_axis") or next(
        (n for n in names if n in ("flow.shear_rate", "flow.shear_stress")), None)
    if continuation != "none" and chain_axis not in names:
        raise ConfigError(f"{path}: continuation needs continuation_axis among the axes")
    chains: dict[Any, list[tuple[dict[str, Any], dict[str, Any]]]] = {}
    for i, point in enumerate(points):
        vals = {n: values[a][j] for a, (n, j) in enumerate(zip(names, point, strict=True))}
        cols = {k: v for a, j in enumerate(point) for k, v in labels[a][j].items()}
        # independent runs are chains of one; under continuation a chain is one line along
        # the continuation axis with every other axis fixed
        group = i if continuation == "none" else tuple(
            (n, repr(v)) for n, v in vals.items() if n != chain_axis)
        chains.setdefault(group, []).append((vals, cols))
    notices: dict[str, None] = {}
    out_chains = []
    for members in chains.values():
        if continuation != "none":
            members.sort(key=lambda m: m[0][chain_axis], reverse=continuation == "down")
        previous = None
        chain = []
        for vals, cols in members:
            cfg_data = apply_settings(base, vals, notify=lambda d: notices.setdefault(d.notice()))
            config = _validated(cfg_data, vals, path)  # every run before any starts
            key = _key(config.hash(), previous)
            chain.append(RunSpec(vals, cfg_data, key, previous, cols))
            previous = key if continuation != "none" else None
        out_chains.append(chain)
    for notice in notices:
        print(f"{notice} (sweep {path.name})", file=sys.stderr)
    if "out" in data and not isinstance(data["out"], str):
        raise ConfigError(f"{path}: 'out' must be a directory path")
    out = Path(data["out"]) if "out" in data else Path("runs") / path.stem
    if "out" in data and not out.is_absolute():
        out = path.parent / out
    return out_chains, out


def _combine(indices: list[list[int]], combine: Any, path: Path) -> list[tuple[int, ...]]:
    """Points of the sweep as index tuples into each axis: ``product`` or ``zip``."""
    if combine == "product":
        return list(itertools.product(*indices))
    if combine == "zip":
        if len({len(v) for v in indices}) != 1:
            raise ConfigError(f"{path}: combine: zip needs axes of equal length")
        return list(zip(*indices, strict=True))
    raise ConfigError(f"{path}: combine must be 'product' or 'zip'")


def _validated(cfg_data: dict[str, Any], vals: dict[str, Any], path: Path):
    """The Config of one sweep point; a ConfigError names the point."""
    try:
        return parse_config(cfg_data)
    except ConfigError as exc:
        point = ", ".join(f"{n}={v}" for n, v in vals.items())
        raise ConfigError(f"{path}: sweep point {point}: {exc}") from None


def _run_dir(out: Path, key: str) -> Path:
    return out / "runs" / key


def slowest_first(chains: list[list[RunSpec]]) -> list[list[RunSpec]]:
    """Chains in submission order, the expected slowest first, so a pool's last runs are short.

    Controlled-stress chains lead (lowest stress, nearest the yield stress, first); then
    controlled-rate chains by sum(rate^-0.7), the growth of a run's evaluations as the rate
    falls (fcc2 full SD: 2.7e4 to steady state at 1e-2, 6.9e5 at 1e-4). Order only: results
    and resumption do not depend on it.
    """
    def rank(chain: list[RunSpec]) -> tuple[int, float]:
        flows = [spec.config.get("flow") or {} for spec in chain]
        if any(f.get("mode") == "stress" for f in flows):
            return 0, min(float(f.get("shear_stress") or 0.0) for f in flows)
        rates = [float(f.get("shear_rate") or 1.0) for f in flows]
        return 1, -sum(r ** -0.7 for r in rates)

    return sorted(chains, key=rank)


@contextmanager
def point_lock(out: Path, key: str) -> Iterator[None]:
    """Hold the exclusive lock of one sweep point (``out/.locks/<key>.lock``), waiting while
    another process holds it: no two processes ever compute one point."""
    locks = out / ".locks"
    locks.mkdir(parents=True, exist_ok=True)
    with open(locks / f"{key}.lock", "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _finished(rdir: Path) -> dict[str, Any] | None:
    """The summary of a finished run directory, or None."""
    path = rdir / "summary.json"
    return json.loads(path.read_text()) if path.exists() else None


def _failed(spec: RunSpec, reason: str) -> dict[str, Any]:
    """The summary of a point that raised: recorded in the table, not written to disk (a rerun
    tries it again)."""
    return {"failed": reason, "sweep_key": spec.key, "start_from": spec.start_from}


def _compute(spec: RunSpec, rdir: Path, lattice0: np.ndarray | None) -> dict[str, Any]:
    """Run one point and write its directory; a run that fails is recorded as failed."""
    from colloidkit.engine.runner import RunFailed, run
    from colloidkit.io.files import write_run

    config = parse_config(spec.config)
    start = lattice0 if spec.start_from is not None else None
    series = None
    try:
        res = run(config, lattice0=start)
        summary = res.summary
        summary["final_lattice"] = res.final_lattice.tolist()
        series = res.series if config.output.timeseries else None
    except RunFailed as exc:
        summary = {"failed": str(exc), "config_hash": config.hash()}
    except Exception as exc:  # noqa: BLE001 - a model may raise anything; the sweep goes on
        return _failed(spec, f"{type(exc).__name__}: {exc}")
    summary["sweep_key"] = spec.key
    summary["start_from"] = spec.start_from
    write_run(rdir, summary, series, config.resolved(), config.hash())
    return summary


def run_chain(chain: list[RunSpec], out: str) -> list[dict[str, Any]]:
    """Run one chain in order (in a worker). Finished runs are read back, not recomputed; each
    point is computed under its point_lock."""
    results = []
    lattice0 = None
    for spec in chain:
        rdir = _run_dir(Path(out), spec.key)
        summary = _finished(rdir)
        if summary is None:
            with point_lock(Path(out), spec.key):
                summary = _finished(rdir) or _compute(spec, rdir, lattice0)
        lattice0 = np.array(summary["final_lattice"]) if "final_lattice" in summary else None
        results.append({"values": spec.values, "columns": spec.columns(), "key": spec.key,
                        "summary": summary})
    return results


#: Seconds between checks that the sweep process is alive, where pidfd_open is missing.
PARENT_POLL_S = 0.5


def _watch_parent(parent: int) -> None:
    """Exit this worker at once when process ``parent`` (the sweep) has ended: a pidfd on it
    becomes readable then (Linux >= 5.3), else the parent pid changes (polled)."""
    try:
        fd = os.pidfd_open(parent)
    except (AttributeError, OSError):
        fd = None
    if os.getppid() != parent:  # ended before the pidfd was opened
        os._exit(1)
    if fd is not None:
        select.select([fd], [], [])
        os._exit(1)
    while os.getppid() == parent:
        time.sleep(PARENT_POLL_S)
    os._exit(1)


def _init_worker(parent: int | None = None) -> None:
    """Worker set-up: numba on one thread; SIGINT (a terminal's Ctrl-C reaches the whole process
    group) ends the worker at once; with ``parent``, a watchdog ends it with that process."""
    os.environ["NUMBA_NUM_THREADS"] = "1"
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    if parent is not None:
        threading.Thread(target=_watch_parent, args=(parent,), daemon=True,
                         name="colloidkit-parent-watchdog").start()


def local_pool(workers: int | None) -> ProcessPoolExecutor:
    """One process per core (or ``workers``), numba pinned to one thread each.

    Workers are *spawned*, not forked: a forked worker would inherit the sweep's lock file
    descriptor (flock locks follow the open file), keep the directory locked after its parent
    was killed, and could inherit numba/threading state that is unsafe across fork. Each worker
    exits when this process ends (``_watch_parent``), so none is ever left computing.
    """
    import multiprocessing

    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise SweepError(f"workers: must be a whole number >= 1, got {workers!r}")
    return ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1,
                               mp_context=multiprocessing.get_context("spawn"),
                               initializer=_init_worker, initargs=(os.getpid(),))


def warm_kernels(chains: list[list[RunSpec]]) -> None:
    """Compile (and cache on disk) the kernels of every distinct scene before fanning out."""
    from colloidkit.engine.runner import build_scene

    seen = set()
    for chain in chains:
        for spec in chain:
            config = parse_config(spec.config)
            sig = tuple(getattr(config, s).kind for s in ("potential", "hydrodynamics"))
            if sig in seen:
                continue
            seen.add(sig)
            try:
                scene, _ = build_scene(config)
                scene.instant(config.lattice.initial_basis())
            except Exception:  # noqa: BLE001, S112 - such points fail in their worker, recorded
                continue


@contextmanager
def sweep_lock(out: Path) -> Iterator[None]:
    """Exclusive lock on a sweep directory; a second sweep into it fails at once, clearly."""
    if out.exists() and not out.is_dir():
        raise SweepError(f"out: {out} is a file, not a directory")
    lock_path = out / ".sweep.lock"
    try:
        out.mkdir(parents=True, exist_ok=True)
        fh = open(lock_path, "a")  # noqa: SIM115 - closed by the with below
    except OSError as exc:
        raise SweepError(f"out: cannot write to {out}: {exc.strerror or exc}") from None
    with fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise SweepError(f"{out} is in use by another sweep (lock {lock_path})") from None
        fh.truncate(0)
        fh.write(f"{os.getpid()}\n")
        fh.flush()
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _flatten(prefix: str, value: Any, row: dict[str, Any]) -> None:
    if isinstance(value, dict):
        for k, v in value.items():
            _flatten(f"{prefix}.{k}" if prefix else k, v, row)
    elif not isinstance(value, list):
        row[prefix] = value


def write_table(out: Path, results: list[dict[str, Any]], axis_names: list[str]) -> Path:
    """The tidy table: one row per run, swept values first, then every summary key."""
    from colloidkit.io.files import write_text

    rows = []
    for r in results:
        columns = r.get("columns", r["values"])
        row = {name: columns.get(name) for name in axis_names}
        row["key"] = r["key"]
        _flatten("", {k: v for k, v in r["summary"].items() if k != "final_lattice"}, row)
        rows.append(row)
    columns = list(dict.fromkeys([*axis_names, "key", *(c for row in rows for c in row)]))
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns)
    writer.writeheader()
    writer.writerows(rows)
    path = out / "results.csv"
    write_text(path, buf.getvalue())
    return path


DEFINITION_FILE = "sweep.json"


def _table_keys(path: Path) -> set[str]:
    """The ``key`` column of an existing results.csv."""
    with open(path, newline="", encoding="utf-8") as fh:
        return {row.get("key") or "" for row in csv.DictReader(fh)}


def claim(out: Path, sweep_path: str | Path, chains: list[list[RunSpec]],
          axis_names: list[str]) -> None:
    """Record in ``out/sweep.json`` which sweep owns ``out``. SweepError when another sweep
    file, with other axes or points, owns it (its results.csv would be replaced): the same sweep
    file (edited, e.g. refined) or the same points under another name are accepted."""
    from colloidkit.io.files import write_json

    mine = {"sweep_file": str(Path(sweep_path).resolve()), "axes": axis_names,
            "keys": sorted(spec.key for chain in chains for spec in chain)}
    record = out / DEFINITION_FILE
    try:
        theirs = json.loads(record.read_text()) if record.exists() else None
        legacy = _table_keys(out / "results.csv") if theirs is None and (
            out / "results.csv").exists() else set()
    except (OSError, ValueError) as exc:
        raise SweepError(f"{out}: cannot read which sweep owns it: {exc}") from None
    if theirs is not None and theirs.get("sweep_file") != mine["sweep_file"] and (
            theirs.get("axes"), theirs.get("keys")) != (mine["axes"], mine["keys"]):
        raise SweepError(f"{out} holds the results of another sweep ({theirs.get('sweep_file')}, "
                         f"{len(theirs.get('keys') or [])} points); give this one another out:")
    if legacy - set(mine["keys"]):
        raise SweepError(f"{out}/results.csv lists runs this sweep does not have; give this one "
                         "another out:")
    write_json(record, mine)


@contextmanager
def _stop_on_signals() -> Iterator[None]:
    """Raise _Stop in the main thread on SIGINT or SIGTERM (only there: a sweep run from another
    thread keeps the process's handlers)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum: int, frame: Any) -> None:
        raise _Stop(signum)

    previous = {sig: signal.signal(sig, stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _hold_signals() -> None:
    """While a stopped sweep cleans up, a further SIGINT/SIGTERM is ignored (main thread)."""
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)


def _abandon(executor: Executor, futures: list) -> None:
    """Cancel what has not started and end a local pool's workers now (what they were
    computing is lost; every finished point is already on disk)."""
    for fut in futures:
        fut.cancel()
    procs = list((getattr(executor, "_processes", None) or {}).values())
    for proc in procs:
        proc.terminate()
    if isinstance(executor, ProcessPoolExecutor):
        executor.shutdown(wait=False, cancel_futures=True)
    else:
        executor.shutdown(wait=False)
    for proc in procs:
        proc.join()


def _chain_results(fut, chain: list[RunSpec], out: Path) -> list[dict[str, Any]]:
    """A finished chain's results; when its worker raised or died, its points read back from
    disk where finished, the others recorded as failed with the cause."""
    try:
        return fut.result()
    except Exception as exc:  # noqa: BLE001 - a crashed worker must not lose the table
        reason = f"{type(exc).__name__}: {exc}"
    return [{"values": spec.values, "columns": spec.columns(), "key": spec.key,
             "summary": _finished(_run_dir(out, spec.key)) or _failed(spec, reason)}
            for spec in chain]


def _on_disk(chains: list[list[RunSpec]], out: Path) -> list[dict[str, Any]]:
    """Results of every point of the sweep that is finished on disk."""
    return [{"values": spec.values, "columns": spec.columns(), "key": spec.key,
             "summary": summary}
            for chain in chains for spec in chain
            if (summary := _finished(_run_dir(out, spec.key))) is not None]


def _execute(chains: list[list[RunSpec]], out: Path, executor: Executor | None,
             workers: int | None, scheduler: str | None, bar_options: dict[str, Any]
             ) -> list[dict[str, Any]]:
    """Run every chain on ``executor`` (or an owned local pool / dask executor); on any
    exception, including _Stop, an owned executor's workers are ended before it propagates."""
    from tqdm import tqdm

    client = None
    owned = executor is None
    if owned and scheduler is not None:
        from distributed import Client

        client = Client(scheduler)
        executor = client.get_executor()
    elif owned:
        executor = local_pool(workers)
    futures: dict[Any, list[RunSpec]] = {}
    results: list[dict[str, Any]] = []
    try:
        with tqdm(total=sum(len(c) for c in chains), unit="run", **bar_options) as bar:
            for chain in slowest_first(chains):
                futures[executor.submit(run_chain, chain, str(out))] = chain
            for fut in as_completed(futures):
                done = _chain_results(fut, futures[fut], out)
                results.extend(done)
                bar.update(len(done))
        if owned:
            executor.shutdown(wait=True)
    except BaseException:
        if owned:
            _hold_signals()
            _abandon(executor, list(futures))
        else:
            for fut in futures:
                fut.cancel()
        raise
    finally:
        if client is not None:
            client.close()
    return results


def run_sweep(sweep_path: str | Path, workers: int | None = None, scheduler: str | None = None,
              progress: bool | None = None, executor: Executor | None = None
              ) -> tuple[Path, list[dict[str, Any]]]:
    """Plan, run in parallel (resuming), and tabulate a sweep. Returns (results.csv, results).

    ``executor``: run on this one (a ``local_pool`` shared by several sweeps, which may be
    submitted from several threads) and leave it open; otherwise a pool of ``workers`` local
    processes, or the dask cluster at ``scheduler``, is opened and closed here. SIGINT or
    SIGTERM (in the main thread) ends the workers, writes results.csv for the finished points
    and raises SweepInterrupted.
    """
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise SweepError(f"workers: must be a whole number >= 1, got {workers!r}")
    chains, out = plan(sweep_path)
    axis_names = list(dict.fromkeys(k for chain in chains for spec in chain
                                    for k in spec.columns()))
    order = {spec.key: i for i, spec in enumerate(s for c in chains for s in c)}
    bar = {"disable": None if progress is None else not progress, "desc": Path(sweep_path).stem}
    with sweep_lock(out):
        claim(out, sweep_path, chains, axis_names)
        with _stop_on_signals():
            try:
                warm_kernels(chains)
                results = _execute(chains, out, executor, workers, scheduler, bar)
            except _Stop as stop:
                _hold_signals()
                finished = _on_disk(chains, out)
                table = write_table(out, finished, axis_names)
                raise SweepInterrupted(stop.signum, table, len(finished), len(order)) from None
        results.sort(key=lambda r: order[r["key"]])
        return write_table(out, results, axis_names), results
