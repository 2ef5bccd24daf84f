"""Run outputs: summary.json, timeseries.h5, config.resolved.yaml — written atomically.

Every file carries the colloidkit version and the config hash. A file is written to a temporary
name in the same directory and renamed into place, so an interrupted run never leaves a
half-written file. A run directory changes as a whole or not at all: its files are written into
a new directory beside it, which is then swapped in (``staged_dir``), so a directory never holds
the files of two runs. Existing outputs are never replaced unless asked (``force``); readers
refuse a directory whose files carry different config hashes (``check_run_files``).

HDF5 layout of timeseries.h5 (readable with h5py alone): root attributes ``colloidkit_version``,
``config_hash``, ``config`` (resolved YAML); datasets, one row per stored step:
``t`` time, ``strain`` (integral of the shear rate), ``X`` (n,3,3) lattice basis (columns),
``S`` (n,3,3) bulk stress (eq. 8), ``shear_rate``, ``viscosity``, ``viscosity_hydrodynamic``,
``viscosity_electrostatic`` (eqs. 14-16), ``N1`` = S11-S22, ``N2`` = S22-S33, ``V`` stored energy,
``W`` work rate, ``Phi`` dissipation rate, ``dVdt``, ``energy_balance_residual`` = W-Phi-dV/dt
(eq. 17, zero to round-off), ``T12`` hydrodynamic and ``tau_el`` = -n<xF>_12 electrostatic shear
stress, ``x3_cell`` (n,3) the layer-above vector reduced into the base-plane cell around the
reference particle (NaN when the lattice is not layered normal to e2).
"""

from __future__ import annotations

import ctypes
import errno
import json
import math
import os
import shutil
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from colloidkit import __version__
from colloidkit.geometry import lattice as lat

OUTPUT_FILES = ("summary.json", "timeseries.h5", "config.resolved.yaml")
#: Everything a run directory may hold: its outputs and what is made from them. A run replaces
#: its directory as a whole, so a directory holding anything else is refused, never emptied.
RUN_ARTIFACTS = (*OUTPUT_FILES, "timeseries.partial.h5", "trajectory.xyz", "figures")
_UMASK = os.umask(0)
os.umask(_UMASK)


class OutputError(RuntimeError):
    """Output directory unusable (exists without --force, not writable, ...)."""


class InconsistentRun(ValueError):
    """A run directory whose files carry different config hashes (from different runs)."""


@contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; outputs get the usual permissions
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def write_text(path: Path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def jsonable(value: Any) -> Any:
    """``value`` as plain JSON data: arrays to lists, numpy scalars to Python, NaN/inf to None."""
    return _jsonable(value)


def write_json(path: Path, data: dict) -> None:
    write_text(path, json.dumps(_jsonable(data), indent=2, sort_keys=False) + "\n")


#: A run refuses to start with less free space than this in its output directory (bytes).
MIN_FREE_BYTES = 20_000_000


def _ours(name: str) -> bool:
    """Whether a directory entry is a run artifact or one of our hidden temporary files."""
    return name in RUN_ARTIFACTS or (name.startswith(".") and name.endswith(".tmp"))


def prepare_output_dir(out: Path, force: bool) -> None:
    """Check before a run starts that ``out`` can take the outputs: no outputs there without
    ``force``, nothing there but run artifacts (the directory is replaced as a whole), its
    parent writable (the new directory is made there) with at least MIN_FREE_BYTES free."""
    if out.exists() and not out.is_dir():
        raise OutputError(f"{out} is a file, not a directory")
    existing = [f for f in OUTPUT_FILES if (out / f).exists()]
    if existing and not force:
        raise OutputError(f"{out} already holds {', '.join(existing)}; use --force to overwrite")
    stray = sorted(p.name for p in out.iterdir() if not _ours(p.name)) if out.is_dir() else []
    if stray:
        raise OutputError(f"{out} holds {', '.join(stray[:5])}, which are not outputs of a run; "
                          "a run replaces its directory as a whole: choose another directory")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        os.rmdir(tempfile.mkdtemp(prefix=f".{out.name}.probe-", dir=out.parent))
    except OSError as exc:
        raise OutputError(f"cannot write to {out}: {exc.strerror or exc}") from None
    free = shutil.disk_usage(out.parent).free
    if free < MIN_FREE_BYTES:
        raise OutputError(f"not enough free space in {out}: {free / 1e6:.1f} MB free, "
                          f"a run needs at least {MIN_FREE_BYTES / 1e6:.0f} MB")


_STAGE_KINDS = ("new", "old")


def _stage_name(out: Path, kind: str) -> str:
    """Prefix of a staging directory beside ``out``: ``.<name>.<kind>-<pid>-``."""
    return f".{out.name}.{kind}-{os.getpid()}-"


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_stages(out: Path) -> None:
    """Remove staging directories beside ``out`` left by processes that no longer exist."""
    for kind in _STAGE_KINDS:
        for stage in out.parent.glob(f".{out.name}.{kind}-*-*"):
            pid = stage.name[len(f".{out.name}.{kind}-"):].split("-", 1)[0]
            if pid.isdigit() and not _pid_alive(int(pid)):
                shutil.rmtree(stage, ignore_errors=True)


#: renameat2 flag: swap two paths atomically (Linux >= 3.15).
_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap paths ``a`` and ``b`` (renameat2 RENAME_EXCHANGE); False where the
    platform or file system cannot."""
    if not sys.platform.startswith("linux"):
        return False
    fn = getattr(ctypes.CDLL(None, use_errno=True), "renameat2", None)
    if fn is None:
        return False
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _swap_in(stage: Path, out: Path) -> None:
    """Put the complete directory ``stage`` at ``out``; the previous ``out`` is removed."""
    try:
        os.rename(stage, out)  # atomic when out is absent or an empty directory
        return
    except OSError as exc:
        if exc.errno not in (errno.ENOTEMPTY, errno.EEXIST):
            raise
    if _exchange(stage, out):  # stage now holds the previous run
        shutil.rmtree(stage, ignore_errors=True)
        return
    old = Path(tempfile.mkdtemp(prefix=_stage_name(out, "old"), dir=out.parent))
    os.rename(out, old / "run")  # not atomic: between the renames out is briefly absent
    os.rename(stage, out)
    shutil.rmtree(old, ignore_errors=True)


@contextmanager
def staged_dir(out: Path) -> Iterator[Path]:
    """Yield a new empty directory beside ``out``; when the block succeeds it replaces ``out``
    as a whole (atomically on Linux), otherwise it is removed and ``out`` is untouched."""
    out.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_stages(out)
    stage = Path(tempfile.mkdtemp(prefix=_stage_name(out, "new"), dir=out.parent))
    try:
        os.chmod(stage, 0o777 & ~_UMASK)  # mkdtemp makes 0700
        yield stage
        _swap_in(stage, out)
    finally:
        if stage.exists():
            shutil.rmtree(stage, ignore_errors=True)


#: Rows per vectorised block of ``x3_in_cell``.
X3_BLOCK = 4096


def x3_in_cell(lattices: np.ndarray) -> np.ndarray:
    """x3 reduced into the base-plane cell for each stored lattice (NaN when unlayered).

    ``lattice.layer_frame_and_tie`` of one row gives the layer frame as integer combinations of that
    row's basis; the following rows reuse them (vectorised) while the frame's in-plane vectors
    stay flat (exactly, up to round-off, under every motion that keeps the layers) and
    Gauss-reduced, so that the cell search still finds the shortest in-plane part; then the
    frame is recomputed. Same values as ``layer_frame`` row by row, but at a near-tie (x3 on a cell
    edge) either of the two equally short representatives.
    """
    xs = np.asarray(lattices, dtype=float)
    out = np.full((len(xs), 3), np.nan)
    i = 0
    while i < len(xs):
        frame = lat.layer_frame_and_tie(xs[i])
        if frame is None:
            i += 1
            continue
        in_plane, x3, tie = frame
        coords = np.rint(np.linalg.solve(xs[i], np.column_stack([in_plane, x3])))
        block = np.einsum("kij,jl->kil", xs[i:i + X3_BLOCK], coords)
        scale = float(np.linalg.norm(in_plane, axis=0).min())
        a, b = block[:, :, 0], block[:, :, 1]
        flat = np.all(np.abs(block[:, 1, :2]) < 1e-9 * scale, axis=1)
        reduced = 2.0 * np.abs(np.einsum("ki,ki->k", a, b)) <= np.minimum(
            np.einsum("ki,ki->k", a, a), np.einsum("ki,ki->k", b, b))
        ok = flat & reduced & (block[:, 1, 2] > 0.0)
        m = len(ok) if ok.all() else max(int(np.argmin(ok)), 1)
        out[i:i + m] = lat.reduce_into_cell(block[:m, :, :2], block[:m, :, 2], tie)
        i += m
    return out


def write_timeseries(path: Path, series: dict[str, np.ndarray], config_yaml: str,
                     config_hash: str) -> None:
    """Write the time series as HDF5. The file is built in memory and written with plain
    file writes, so a full disk is an OSError like any other (HDF5 failing mid-write can leave
    its library state broken)."""
    import io as stdio

    import h5py

    image = stdio.BytesIO()
    with h5py.File(image, "w") as h5:
        h5.attrs["colloidkit_version"] = __version__
        h5.attrs["config_hash"] = config_hash
        h5.attrs["config"] = config_yaml
        for name, data in series.items():
            h5.create_dataset(name, data=data, compression="gzip" if data.size > 4096 else None)
        if "X" in series:
            h5.create_dataset("x3_cell", data=x3_in_cell(series["X"]))
    with atomic_path(path) as tmp:
        tmp.write_bytes(image.getbuffer())


def config_yaml(resolved: dict, config_hash: str) -> str:
    header = f"# colloidkit {__version__}; config_hash {config_hash}\n"
    return header + yaml.safe_dump(resolved, sort_keys=False)


def _write_failure(out: Path, existed: bool, exc: OSError) -> OutputError:
    """The OutputError of a run directory that could not be written."""
    kept = "the previous outputs there are unchanged" if existed else "nothing was written"
    return OutputError(f"cannot write the outputs to {out}: {exc.strerror or exc}; {kept}")


def write_run(out: Path, summary: dict, series: dict[str, np.ndarray] | None,
              resolved: dict, config_hash: str) -> None:
    """Write all outputs of one run into a new directory and swap it in for ``out``, which
    therefore changes as a whole or not at all. OutputError (naming ``out``) when they cannot
    be written, e.g. on a full disk; the previous outputs are then unchanged."""
    text = config_yaml(resolved, config_hash)
    existed = out.exists()
    try:
        with staged_dir(out) as stage:
            write_text(stage / "config.resolved.yaml", text)
            if series is not None:
                write_timeseries(stage / "timeseries.h5", series, text, config_hash)
            write_json(stage / "summary.json", summary)  # last: it marks completion
    except OSError as exc:
        raise _write_failure(out, existed, exc) from None


def write_failed_run(out: Path, series: dict[str, np.ndarray], resolved: dict,
                     config_hash: str) -> Path:
    """Replace ``out`` (as a whole) by the directory of a failed run: the time series so far in
    ``timeseries.partial.h5``, with its config; return that file's path."""
    text = config_yaml(resolved, config_hash)
    existed = out.exists()
    try:
        with staged_dir(out) as stage:
            write_timeseries(stage / "timeseries.partial.h5", series, text, config_hash)
    except OSError as exc:
        raise _write_failure(out, existed, exc) from None
    return out / "timeseries.partial.h5"


def read_summary(run_dir: Path) -> dict | None:
    """The summary.json of ``run_dir``; None when it has none (no finished run there)."""
    path = run_dir / "summary.json"
    return json.loads(path.read_text()) if path.exists() else None


def _yaml_hash(path: Path) -> str | None:
    """The config hash in config.resolved.yaml's header line, if any."""
    with open(path, encoding="utf-8", errors="replace") as fh:
        head = fh.readline()
    _, _, rest = head.partition("config_hash ")
    return rest.split()[0] if rest.split() else None


def _h5_hash(path: Path) -> str | None:
    import h5py

    with h5py.File(path, "r") as h5:
        value = h5.attrs.get("config_hash")
    return value.decode() if isinstance(value, bytes) else value


def check_run_files(run_dir: Path) -> None:
    """InconsistentRun when summary.json, timeseries.h5 and config.resolved.yaml (those that
    exist) carry different config hashes: they are from different runs."""
    readers = {"summary.json": lambda p: json.loads(p.read_text()).get("config_hash"),
               "timeseries.h5": _h5_hash, "config.resolved.yaml": _yaml_hash}
    hashes = {}
    for name, read in readers.items():
        if (run_dir / name).exists():
            try:
                hashes[name] = read(run_dir / name)
            except (OSError, ValueError) as exc:
                raise InconsistentRun(f"{run_dir / name}: unreadable: {exc}") from None
    known = {n: h for n, h in hashes.items() if h}
    if len(set(known.values())) > 1:
        listed = ", ".join(f"{n} has config {h}" for n, h in known.items())
        raise InconsistentRun(f"{run_dir}: its files are from different runs ({listed}); rerun "
                              "it with --force")
