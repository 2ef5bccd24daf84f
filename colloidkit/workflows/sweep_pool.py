"""Running sweep points: chains of runs on a pool of worker processes.

Each point is computed under an exclusive lock (``out/.locks/<key>.lock``) and stored by
``colloidkit.workflows.run_store.run_point``; a finished point is read back, never recomputed.
Workers are spawned with numba on one thread and exit when the sweep process ends.
"""

from __future__ import annotations

import fcntl
import os
import select
import signal
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from colloidkit.config import parse_config
from colloidkit.io.files import read_summary
from colloidkit.workflows.run_store import RunRaised, run_point
from colloidkit.workflows.sweep_plan import RunSpec, SweepError, point_dir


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


def failed_point(spec: RunSpec, reason: str) -> dict[str, Any]:
    """The summary of a point that raised: recorded in the table, not written to disk (a rerun
    tries it again)."""
    return {"failed": reason, "sweep_key": spec.key, "start_from": spec.start_from}


def _compute(spec: RunSpec, rdir: Path, lattice0: np.ndarray | None) -> dict[str, Any]:
    """Run one point into its directory (``run_store.run_point``); a point that raised is
    recorded as failed, not written."""
    start = lattice0 if spec.start_from is not None else None
    try:
        return run_point(parse_config(spec.config), rdir, start,
                         {"sweep_key": spec.key, "start_from": spec.start_from})
    except RunRaised as exc:  # the sweep goes on
        return failed_point(spec, str(exc))


def run_chain(chain: list[RunSpec], out: str) -> list[dict[str, Any]]:
    """Run one chain in order (in a worker). Finished runs are read back, not recomputed; each
    point is computed under its point_lock."""
    results = []
    lattice0 = None
    for spec in chain:
        rdir = point_dir(Path(out), spec.key)
        summary = read_summary(rdir)
        if summary is None:
            with point_lock(Path(out), spec.key):
                summary = _compute(spec, rdir, lattice0)
        lattice0 = np.array(summary["final_lattice"]) if "final_lattice" in summary else None
        results.append(spec.result(summary))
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
