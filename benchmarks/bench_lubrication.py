"""Speed of the lubrication correction sum R2B - R2B_inf, against the previous algorithm.

The previous kernel (colloidkit <= f692818, re-implemented here as the baseline) visits every
image in a bounding box with one layer of margin, both n and -n of a particle's own images,
and assembles the full 22x22 two-sphere matrix for each pair. The current
``stokesian_kernels.lubrication_correction`` visits only images inside the cutoff sphere, one
of each pair n, -n (inversion parity), and fills one 11x11 block for them. Both are timed in
this process on the fcc2 lattice at rest and sheared (strain 0.3), N = 1 and N = 2.

    python benchmarks/bench_lubrication.py [--phi 0.33] [--cutoff 4.0]
"""

from __future__ import annotations

import argparse

import numba
import numpy as np
from bench_resistance import per_call  # same timing loop; run from benchmarks/

from colloidkit.geometry import lattice as lat
from colloidkit_builtin.hydrodynamics.stokesian import lubrication_tables
from colloidkit_builtin.hydrodynamics.stokesian_kernels import (
    far_field_scalars_into,
    lubrication_correction,
)
from colloidkit_builtin.hydrodynamics.twosphere.assemble import pair_resistance_matrix_nb
from colloidkit_builtin.hydrodynamics.twosphere.table import interpolate_scalars_into


@numba.njit(cache=True)
def previous_lubrication_correction(cell, positions, s_cut, x0, inv_dx, coef, lub, contact,
                                    afar, s_max, ff_s0, ff_inv_h, ff_coef):
    """The previous algorithm: every image of a padded box, full 22x22 pair matrices."""
    n = positions.shape[0]
    out = np.zeros((11 * n, 11 * n))
    inv = np.linalg.inv(cell)
    bounds = np.empty(3, dtype=np.int64)
    for i in range(3):
        bounds[i] = int(np.ceil(s_cut * np.sqrt(inv[i, 0] ** 2 + inv[i, 1] ** 2
                                                + inv[i, 2] ** 2))) + 1
    exact = np.empty(22)
    far = np.empty(22)
    rvec = np.empty(3)
    for a in range(n):
        for b in range(n):
            for i in range(-bounds[0], bounds[0] + 1):
                for j in range(-bounds[1], bounds[1] + 1):
                    for k in range(-bounds[2], bounds[2] + 1):
                        if a == b and i == 0 and j == 0 and k == 0:
                            continue
                        for c in range(3):
                            rvec[c] = (positions[b, c] - positions[a, c] + cell[c, 0] * i
                                       + cell[c, 1] * j + cell[c, 2] * k)
                        r = np.sqrt(rvec[0] ** 2 + rvec[1] ** 2 + rvec[2] ** 2)
                        if r >= s_cut:
                            continue
                        interpolate_scalars_into(r, exact, x0, inv_dx, coef, lub, contact, afar,
                                                 s_max)
                        far_field_scalars_into(r, far, ff_s0, ff_inv_h, ff_coef)
                        for m in range(22):
                            exact[m] -= far[m]
                        block = pair_resistance_matrix_nb(rvec, exact)
                        for p in range(11):
                            for q in range(11):
                                out[11 * a + p, 11 * a + q] += block[p, q]
                                out[11 * a + p, 11 * b + q] += block[p, 11 + q]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--phi", type=float, default=0.33)
    ap.add_argument("--cutoff", type=float, default=4.0)
    args = ap.parse_args()
    tables = lubrication_tables()
    rest = lat.build("fcc2", args.phi)
    shear = np.eye(3)
    shear[0, 1] = 0.3
    cases = {"N=1 at rest": (rest, np.zeros((1, 3))),
             "N=1 strain 0.3": (shear @ rest, np.zeros((1, 3)))}
    half = lat.build("fcc2", args.phi / 2)
    cases["N=2 at rest"] = (half, np.array([[0.0, 0.0, 0.0], half @ [0.5, 0.5, 0.5]]))
    print(f"fcc2 phi={args.phi} lubrication cutoff {args.cutoff}")
    for name, (cell, pos) in cases.items():
        cell, pos = np.ascontiguousarray(cell), np.ascontiguousarray(pos)
        new = lubrication_correction(cell, pos, args.cutoff, *tables)[0]
        old = previous_lubrication_correction(cell, pos, args.cutoff, *tables)
        diff = np.abs(new - old).max() / np.abs(old).max()
        t_new = 1e6 * per_call(
            lambda c=cell, p=pos: lubrication_correction(c, p, args.cutoff, *tables))
        t_old = 1e6 * per_call(
            lambda c=cell, p=pos: previous_lubrication_correction(c, p, args.cutoff, *tables))
        print(f"  {name:15s} current {t_new:7.1f} us   previous {t_old:7.1f} us   "
              f"speed-up {t_old / t_new:.2f}x   max rel diff {diff:.1e}")


if __name__ == "__main__":
    main()
