"""The run store: one run of a config, its summary and its run directory, as one step.

Every run that leaves files goes through here: the ``run`` command (``run_to_dir``), each point
of a sweep and the studies' own runs (``run_point``). The directory is written as a whole by
``colloidkit.io.files.write_run`` (summary.json, timeseries.h5 when ``output.timeseries``,
config.resolved.yaml; swapped in atomically), so it holds one finished run or none.

The two differ only in what a run that fails (``RunFailed``) leaves:

- ``run_to_dir``: the time series so far in ``timeseries.partial.h5``; ``FailedRun`` raised.
- ``run_point``: a summary ``{"failed": <reason>, "config_hash": ...}``, so that the point counts
  as done (a resumed sweep does not compute it again); any other exception a model raises is
  re-raised as ``RunRaised`` with nothing written (a rerun tries the point again).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from colloidkit.config import Config
from colloidkit.io.files import OutputError, read_summary, write_failed_run, write_run


class FailedRun(RuntimeError):
    """A run that could not finish. ``partial``: its time series so far, written in its run
    directory, or None when even that could not be written (the message says why)."""

    def __init__(self, message: str, partial: Path | None) -> None:
        super().__init__(message)
        self.partial = partial


class RunRaised(RuntimeError):
    """A run that raised something other than ``RunFailed`` (a plugin model may raise anything);
    the message is ``<exception type>: <message>``, nothing was written."""


def _write(out: Path, config: Config, summary: dict[str, Any],
           series: dict[str, np.ndarray] | None) -> None:
    write_run(out, summary, series if config.output.timeseries else None, config.resolved(),
              config.hash())


def run_to_dir(config: Config, out: Path,
               progress: Callable[[int, int], None] | None = None) -> dict[str, Any]:
    """Run ``config`` and replace ``out`` by its run directory; return the summary.

    ``progress(cycles_done, max_cycles)`` as in ``colloidkit.engine.runner.run``. A failed run
    replaces ``out`` by the directory of its partial time series and raises FailedRun; outputs
    that cannot be written raise OutputError (the previous ``out`` unchanged).
    """
    from colloidkit.engine.runner import RunFailed, run

    try:
        result = run(config, progress=progress)
    except RunFailed as exc:
        try:
            partial = write_failed_run(out, exc.series, config.resolved(), config.hash())
        except OutputError as err:
            raise FailedRun(f"{exc}; {err}", None) from None
        raise FailedRun(f"{exc}; time series so far saved to {partial}", partial) from None
    _write(out, config, result.summary, result.series)
    return result.summary


def run_point(config: Config, out: Path, lattice0: np.ndarray | None = None,
              extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """The summary of the run of ``config`` stored in ``out``: read back when ``out`` holds a
    finished run, else computed (from ``lattice0`` when given) and written there.

    The summary written carries ``final_lattice`` (columns x1, x2, x3, units of a) and then the
    keys of ``extra``; a run that fails is stored as ``{"failed": ..., "config_hash": ...}`` plus
    ``extra``. RunRaised for any other exception of the run (nothing written); OutputError when
    the directory cannot be written.
    """
    from colloidkit.engine.runner import RunFailed, run

    stored = read_summary(out)
    if stored is not None:
        return stored
    series = None
    try:
        result = run(config, lattice0=lattice0)
    except RunFailed as exc:
        summary = {"failed": str(exc), "config_hash": config.hash()}
    except Exception as exc:  # noqa: BLE001 - a model may raise anything; the caller decides
        raise RunRaised(f"{type(exc).__name__}: {exc}") from exc
    else:
        summary = result.summary
        summary["final_lattice"] = result.final_lattice.tolist()
        series = result.series
    summary.update(extra or {})
    _write(out, config, summary, series)
    return summary
