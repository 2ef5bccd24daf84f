"""Export a run's lattice trajectory for particle viewers (OVITO, ASE, VMD): extended XYZ.

Each frame is a finite n x n x n block of the lattice (n1 x1 + n2 x2 + n3 x3, 0 <= n_i < n),
with the block's cell in the ``Lattice`` header (columns n x1, n x2, n x3) and the time and
strain in the comment line. Positions in units of the sphere radius a; species ``C`` (colloid).
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from colloidkit.io.files import atomic_path, check_run_files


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


def export_xyz(run_dir: Path, out: Path | None = None, block: int = 3, every: int = 10) -> Path:
    """Write ``run_dir/trajectory.xyz`` (every ``every``-th stored step) and return its path.
    InconsistentRun when the run's files are from different runs; ValueError for a block or
    stride below 1."""
    import h5py

    if block < 1 or every < 1:
        raise ValueError(f"block and every must be >= 1, got block={block}, every={every}")
    check_run_files(run_dir)

    with h5py.File(run_dir / "timeseries.h5", "r") as h5:
        sl = slice(None, None, every)
        text = xyz_frames(h5["X"][sl], h5["t"][sl], h5["strain"][sl], block)
    path = out or run_dir / "trajectory.xyz"
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return path
