"""Export a run's trajectory for particle viewers (OVITO, ASE, VMD, HOOMD tools): extended XYZ
or GSD.

One particle per cell (no ``positions`` dataset in timeseries.h5): each XYZ frame is a finite
n x n x n block of the lattice (n1 x1 + n2 x2 + n3 x3, 0 <= n_i < n), with the block's cell in
the ``Lattice`` header (columns n x1, n x2, n x3) and the time and strain in the comment line.

Several particles per cell (a ``positions`` dataset, (T, N, 3) Cartesian): each frame holds the
N particles wrapped into that frame's cell X (fractional coordinates in [0, 1)), ``Lattice``
the cell's columns, time and strain in the comment; a block n > 1 repeats the wrapped cell
n x n x n times (cell n X), copy by copy.

Positions in units of the sphere radius a; species ``C`` (colloid). GSD (``export_gsd``, needs
the optional package ``gsd``: ``pip install colloidkit[gsd]``) holds the same particles in
HOOMD's convention (``hoomd_frame``).
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from colloidkit.geometry.supercell import wrapped_fractions
from colloidkit.io.files import atomic_path, check_run_files

#: Particle diameter written to GSD files [a]: spheres of radius 1.
DIAMETER = 2.0
GSD_INSTALL = "pip install colloidkit[gsd]"


class MissingDependency(RuntimeError):
    """An optional package an export format needs is not installed (the message says how to
    install it)."""


def xyz_frames(lattices: np.ndarray, times: np.ndarray, strains: np.ndarray, block: int
               ) -> str:
    """Extended-XYZ text for the stored lattices (shape (n, 3, 3), columns = basis)."""
    ints = np.array(list(itertools.product(range(block), repeat=3)), dtype=float)
    out = []
    for x, t, g in zip(lattices, times, strains, strict=True):
        pos = ints @ x.T
        cell = " ".join(f"{v:.10g}" for v in (block * x).T.ravel())
        out.append(f"{len(pos)}\n"
                   f'Lattice="{cell}" Properties=species:S:1:pos:R:3 time={t:.10g} '
                   f"strain={g:.10g} pbc=\"T T T\"\n")
        out.extend(f"C {p[0]:.8f} {p[1]:.8f} {p[2]:.8f}\n" for p in pos)
    return "".join(out)


def block_of_particles(cell: np.ndarray, positions: np.ndarray, block: int = 1
                       ) -> tuple[np.ndarray, np.ndarray]:
    """(block cell n X, positions (n^3 N, 3)): the particles wrapped into the cell, repeated
    over the n x n x n block (copy m outer, particle inner; n = ``block``)."""
    x = np.asarray(cell, dtype=float)
    inside = wrapped_fractions(x, positions)
    ints = np.array(list(itertools.product(range(block), repeat=3)), dtype=float)
    frac = (ints[:, None, :] + inside[None, :, :]).reshape(-1, 3)
    return block * x, frac @ x.T


def particle_xyz_frames(cells: np.ndarray, positions: np.ndarray, times: np.ndarray,
                        strains: np.ndarray, block: int = 1) -> str:
    """Extended-XYZ text of the stored particles (cells (T, 3, 3), columns the cell vectors;
    positions (T, N, 3) Cartesian), each frame wrapped into its cell (``block_of_particles``)."""
    out = []
    for x, r, t, g in zip(cells, positions, times, strains, strict=True):
        big, pos = block_of_particles(x, r, block)
        cell = " ".join(f"{v:.10g}" for v in big.T.ravel())
        out.append(f"{len(pos)}\n"
                   f'Lattice="{cell}" Properties=species:S:1:pos:R:3 time={t:.10g} '
                   f"strain={g:.10g} pbc=\"T T T\"\n")
        out.extend(f"C {p[0]:.8f} {p[1]:.8f} {p[2]:.8f}\n" for p in pos)
    return "".join(out)


def hoomd_frame(cell: np.ndarray, positions: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(box, positions, rotation) of a periodic cell in HOOMD's convention.

    HOOMD's box vectors are a1 = (Lx, 0, 0), a2 = (xy Ly, Ly, 0), a3 = (xz Lz, yz Lz, Lz): the
    columns of an upper-triangular matrix, and particles lie in the box centred on the
    origin, fractional coordinates in [-1/2, 1/2). A cell X (columns, right-handed) is rotated
    there by its QR decomposition X = Q R (Q a proper rotation, R upper triangular with a
    positive diagonal): box = (R11, R22, R33, R12/R22, R13/R33, R23/R33) and the positions are
    Q^T r - (a1 + a2 + a3)/2 for r wrapped into the cell. ``rotation`` is Q; lab-frame
    positions are r = Q (p + (a1 + a2 + a3)/2) (modulo the cell), the cell X = Q R.
    """
    x = np.asarray(cell, dtype=float)
    if np.linalg.det(x) <= 0.0:
        raise ValueError("hoomd_frame: the cell must be right-handed (det > 0)")
    q, r = np.linalg.qr(x)
    signs = np.sign(np.diag(r))
    q, r = q * signs, signs[:, None] * r  # positive diagonal: det Q = det X / det R > 0
    box = np.array([r[0, 0], r[1, 1], r[2, 2], r[0, 1] / r[1, 1], r[0, 2] / r[2, 2],
                    r[1, 2] / r[2, 2]])
    frac = wrapped_fractions(x, positions) - 0.5
    return box, frac @ r.T, q


def _gsd_module():
    try:
        import gsd.hoomd
    except ImportError:
        raise MissingDependency("GSD export needs the package gsd, which is not installed: "
                                f"{GSD_INSTALL}") from None
    return gsd.hoomd


def write_gsd(path: Path, cells: np.ndarray, positions: np.ndarray, times: np.ndarray,
              strains: np.ndarray, steps: np.ndarray, block: int = 1) -> None:
    """A GSD trajectory (``gsd.hoomd``) of the stored particles, one frame per row: the block
    of wrapped particles (``block_of_particles``) in HOOMD's frame (``hoomd_frame``), type
    ``C``, diameter 2; configuration.step the row's index in timeseries.h5, and in the frame's
    log ``colloidkit/time``, ``colloidkit/strain`` and ``colloidkit/rotation`` (Q, row-major
    3x3, lab = Q hoomd). MissingDependency without gsd."""
    hoomd = _gsd_module()
    with hoomd.open(str(path), mode="w") as trajectory:
        for x, r, t, g, step in zip(cells, positions, times, strains, steps, strict=True):
            big, pos = block_of_particles(x, r, block)
            box, local, rotation = hoomd_frame(big, pos)
            frame = hoomd.Frame()
            frame.configuration.step = int(step)
            frame.configuration.dimensions = 3
            frame.configuration.box = box
            frame.particles.N = len(local)
            frame.particles.types = ["C"]
            frame.particles.typeid = np.zeros(len(local), dtype=np.uint32)
            frame.particles.position = local.astype(np.float32)
            frame.particles.diameter = np.full(len(local), DIAMETER, dtype=np.float32)
            frame.log["colloidkit/time"] = np.array([t], dtype=np.float64)
            frame.log["colloidkit/strain"] = np.array([g], dtype=np.float64)
            frame.log["colloidkit/rotation"] = rotation.ravel()
            trajectory.append(frame)


def _read_series(run_dir: Path, every: int) -> dict[str, np.ndarray]:
    """X, t, strain, the row indices and (when stored) positions of every ``every``-th row."""
    import h5py

    check_run_files(run_dir)
    with h5py.File(run_dir / "timeseries.h5", "r") as h5:
        sl = slice(None, None, every)
        out = {"X": h5["X"][sl], "t": h5["t"][sl], "strain": h5["strain"][sl]}
        out["steps"] = np.arange(h5["t"].shape[0])[sl]
        if "positions" in h5:
            out["positions"] = h5["positions"][sl]
    return out


def _check_stride(block: int | None, every: int) -> None:
    if (block is not None and block < 1) or every < 1:
        raise ValueError(f"block and every must be >= 1, got block={block}, every={every}")


def export_xyz(run_dir: Path, out: Path | None = None, block: int | None = None,
               every: int = 10) -> Path:
    """Write ``run_dir/trajectory.xyz`` (every ``every``-th stored step) and return its path:
    the lattice's block (``block`` default 3) for one particle per cell, the particles
    (``block`` default 1, the cell itself) for a run with a ``positions`` dataset.
    InconsistentRun when the run's files are from different runs; ValueError for a block or
    stride below 1."""
    _check_stride(block, every)
    series = _read_series(run_dir, every)
    if "positions" in series:
        text = particle_xyz_frames(series["X"], series["positions"], series["t"],
                                   series["strain"], 1 if block is None else block)
    else:
        text = xyz_frames(series["X"], series["t"], series["strain"],
                          3 if block is None else block)
    path = out or run_dir / "trajectory.xyz"
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return path


def export_gsd(run_dir: Path, out: Path | None = None, block: int | None = None,
               every: int = 10) -> Path:
    """Write ``run_dir/trajectory.gsd`` (every ``every``-th stored step; ``write_gsd``) and
    return its path: the particles of a ``positions`` run (``block`` default 1), or for one
    particle per cell the lattice's block (default 3; the particle at the origin of each
    cell). MissingDependency without gsd (checked first); InconsistentRun, ValueError as
    ``export_xyz``."""
    _gsd_module()
    _check_stride(block, every)
    series = _read_series(run_dir, every)
    positions = series.get("positions")
    if positions is None:
        positions = np.zeros((len(series["t"]), 1, 3))
        block = 3 if block is None else block
    path = out or run_dir / "trajectory.gsd"
    with atomic_path(path) as tmp:
        write_gsd(tmp, series["X"], positions, series["t"], series["strain"], series["steps"],
                  1 if block is None else block)
    return path


__all__ = ["DIAMETER", "GSD_INSTALL", "MissingDependency", "block_of_particles", "export_gsd",
           "export_xyz", "hoomd_frame", "particle_xyz_frames", "wrapped_fractions", "write_gsd",
           "xyz_frames"]
