"""What a sweep directory records: its owner (``sweep.json``, a lock while a sweep runs) and
its tidy table (``results.csv``: one row per run, swept values first, then every summary key).
"""

from __future__ import annotations

import csv
import fcntl
import io
import json
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from colloidkit.workflows.sweep_plan import RunSpec, SweepError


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
