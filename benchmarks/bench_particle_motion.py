"""Time per call of ``particle_motion`` (N torque-free spheres, forces and strain given) against
the R_TE call on the same cell, for far_field and stokesian, N = 1, 4, 32, 108.

Cells: the fcc primitive cell (N = 1) and m x m x m copies of the conventional cubic fcc cell
(N = 4 m^3), phi = 0.33, every particle displaced by a seeded random 0.05 a (a generic
configuration, same cost as the perfect crystal). One BLAS thread (one core). Also shown: the
two parts both calls share, the Ewald grand mobility and the lubrication sum, so the remainder
is the linear algebra (R_TE: an 11N inverse and a Schur complement; particle_motion: a 5N
factorisation and a 6N solve, no 11N inverse).

    python benchmarks/bench_particle_motion.py [--phi 0.33] [--tol 1e-8] [--seconds 0.5]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402

import numpy as np  # noqa: E402
import timing  # noqa: E402

from colloidkit.geometry import lattice as lat  # noqa: E402
from colloidkit_builtin.hydrodynamics.ewald import grand_mobility  # noqa: E402
from colloidkit_builtin.hydrodynamics.stokesian import (  # noqa: E402
    FarField,
    Stokesian,
    lubrication_tables,
    resistance_te,
)
from colloidkit_builtin.hydrodynamics.stokesian_kernels import lubrication_correction  # noqa: E402

FCC_BASIS = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])


def scene(n: int, phi: float) -> tuple[np.ndarray, np.ndarray]:
    """(cell, positions) of N = 1 or 4 m^3 fcc particles, each moved by a seeded 0.05 a."""
    if n == 1:
        return lat.build("fcc1", phi), np.zeros((1, 3))
    m = round((n // 4) ** (1 / 3))
    side = (4 * 4 * np.pi / 3 / phi) ** (1 / 3)
    copies = np.array([(i, j, k) for i in range(m) for j in range(m) for k in range(m)])
    pos = side * (copies[:, None, :] + FCC_BASIS[None, :, :]).reshape(-1, 3)
    pos += 0.05 * np.random.default_rng(n).standard_normal(pos.shape)
    return m * side * np.eye(3), pos


def per_call(fn, seconds: float) -> float:
    """Median seconds per call over at least 3 calls and about ``seconds`` (``timing``)."""
    return timing.per_call(fn, seconds, min_calls=3)


def calls(far: FarField, full: Stokesian, cell: np.ndarray, pos: np.ndarray, tol: float
          ) -> list:
    """The timed calls of one row: Ewald M, lubrication sum, then R_TE and particle_motion of
    far_field and of stokesian (seeded random forces, simple-shear strain)."""
    forces = np.random.default_rng(0).standard_normal(pos.shape)
    strain = np.array([0.0, 1.0, 0.0, 0.0, 0.0])
    cut = full.params.lubrication_cutoff
    return [
        lambda: grand_mobility(cell, pos, tol),
        lambda: lubrication_correction(cell, pos, cut, *lubrication_tables()),
        lambda: resistance_te(cell, pos, ewald_tol=tol, lubrication_cutoff=None),
        lambda: far.particle_motion(cell, pos, forces, strain),
        lambda: resistance_te(cell, pos, ewald_tol=tol, lubrication_cutoff=cut),
        lambda: full.particle_motion(cell, pos, forces, strain),
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--phi", type=float, default=0.33)
    ap.add_argument("--tol", type=float, default=1e-8)
    ap.add_argument("--seconds", type=float, default=0.5)
    args = ap.parse_args()
    far = FarField(FarField.Params(ewald_tol=args.tol))
    full = Stokesian(Stokesian.Params(ewald_tol=args.tol))
    print(f"fcc phi={args.phi} ewald_tol={args.tol:g}, ms per call (median)")
    print("   N | ewald M | lub sum | FF R_TE | FF motion | SD R_TE | SD motion")
    for n in (1, 4, 32, 108):
        cell, pos = scene(n, args.phi)
        ms = [per_call(fn, args.seconds) * 1e3 for fn in calls(far, full, cell, pos, args.tol)]
        print(f"{n:4d} | " + " | ".join(f"{t:7.3f}" for t in ms))


if __name__ == "__main__":
    main()
