"""Run outputs: summary.json, timeseries.h5, config.resolved.yaml — written atomically.

Every file carries the colloidkit version and the config hash. A file is written to a temporary
name in the same directory and renamed into place, so an interrupted run never leaves a
half-written file. Existing outputs are never overwritten unless asked (``force``).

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

import json
import math
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from colloidkit import __version__
from colloidkit import lattice as lat

OUTPUT_FILES = ("summary.json", "timeseries.h5", "config.resolved.yaml")
_UMASK = os.umask(0)
os.umask(_UMASK)


class OutputError(RuntimeError):
    """Output directory unusable (exists without --force, not writable, ...)."""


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


def write_json(path: Path, data: dict) -> None:
    write_text(path, json.dumps(_jsonable(data), indent=2, sort_keys=False) + "\n")


#: A run refuses to start with less free space than this in its output directory (bytes).
MIN_FREE_BYTES = 20_000_000


def prepare_output_dir(out: Path, force: bool) -> None:
    """Check before a run starts that ``out`` can take the outputs (exists-without-force,
    writable, at least MIN_FREE_BYTES free)."""
    existing = [f for f in OUTPUT_FILES if (out / f).exists()]
    if existing and not force:
        raise OutputError(f"{out} already holds {', '.join(existing)}; use --force to overwrite")
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out, prefix=".probe."):
            pass
    except OSError as exc:
        raise OutputError(f"cannot write to {out}: {exc.strerror or exc}") from None
    free = shutil.disk_usage(out).free
    if free < MIN_FREE_BYTES:
        raise OutputError(f"not enough free space in {out}: {free / 1e6:.1f} MB free, "
                          f"a run needs at least {MIN_FREE_BYTES / 1e6:.0f} MB")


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
    import h5py

    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as h5:
            h5.attrs["colloidkit_version"] = __version__
            h5.attrs["config_hash"] = config_hash
            h5.attrs["config"] = config_yaml
            for name, data in series.items():
                h5.create_dataset(name, data=data, compression="gzip" if data.size > 4096 else None)
            if "X" in series:
                h5.create_dataset("x3_cell", data=x3_in_cell(series["X"]))


def config_yaml(resolved: dict, config_hash: str) -> str:
    header = f"# colloidkit {__version__}; config_hash {config_hash}\n"
    return header + yaml.safe_dump(resolved, sort_keys=False)


def write_run(out: Path, summary: dict, series: dict[str, np.ndarray] | None,
              resolved: dict, config_hash: str) -> None:
    """Write all outputs of one run into ``out`` (the summary last: it marks completion)."""
    text = config_yaml(resolved, config_hash)
    write_text(out / "config.resolved.yaml", text)
    if series is not None:
        write_timeseries(out / "timeseries.h5", series, text, config_hash)
    write_json(out / "summary.json", summary)
