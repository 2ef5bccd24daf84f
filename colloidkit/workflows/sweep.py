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

Parts: ``sweep_plan`` (the sweep file and its points), ``sweep_pool`` (points run in workers,
each stored by ``run_store.run_point``), ``sweep_table`` (the directory's owner and
results.csv); this module runs them and handles the signals. Every public name of the parts is
importable from here.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from colloidkit.io.files import read_summary
from colloidkit.workflows.sweep_plan import (
    SWEEP_FILE_KEYS,
    SWEEP_KEYS,
    RunSpec,
    SweepError,
    axis_labels,
    axis_values,
    plan,
    point_dir,
    slowest_first,
)
from colloidkit.workflows.sweep_pool import (
    PARENT_POLL_S,
    failed_point,
    local_pool,
    point_lock,
    run_chain,
    warm_kernels,
)
from colloidkit.workflows.sweep_table import DEFINITION_FILE, claim, sweep_lock, write_table

__all__ = [
    "DEFINITION_FILE", "PARENT_POLL_S", "SWEEP_FILE_KEYS", "SWEEP_KEYS", "RunSpec", "SweepError",
    "SweepInterrupted", "axis_labels", "axis_values", "claim", "local_pool", "plan",
    "point_lock", "run_chain", "run_sweep", "slowest_first", "sweep_lock", "warm_kernels",
    "write_table",
]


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
    return [spec.result(read_summary(point_dir(out, spec.key)) or failed_point(spec, reason))
            for spec in chain]


def _on_disk(chains: list[list[RunSpec]], out: Path) -> list[dict[str, Any]]:
    """Results of every point of the sweep that is finished on disk."""
    return [spec.result(summary) for chain in chains for spec in chain
            if (summary := read_summary(point_dir(out, spec.key))) is not None]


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
