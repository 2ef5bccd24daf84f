"""Speed of one R_TE evaluation (Ewald far field + lubrication + torque-free reduction).

The hot path of every full-SD run: fcc2, N = 1, phi = 0.33, one call per right-hand side.
The numba path (what runs use) is timed against a straightforward numpy version of the same
computation in the same process; both give the same matrix to round-off.

    python benchmarks/bench_resistance.py [--phi 0.33] [--cutoff 4.0] [--tol 1e-8]
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

from colloidkit.geometry import lattice as lat
from colloidkit_builtin.hydrodynamics import ewald
from colloidkit_builtin.hydrodynamics.stokesian import (
    Stokesian,
    far_field_pair_table,
    stress_resistance_numpy,
)
from colloidkit_builtin.hydrodynamics.twosphere.assemble import pair_resistance_matrix
from colloidkit_builtin.hydrodynamics.twosphere.table import table_arrays


def _spline(coef: np.ndarray, x0: float, inv_h: float, x: np.ndarray) -> np.ndarray:
    u = (x - x0) * inv_h
    i = np.minimum(u.astype(int), coef.shape[0] - 1)
    d = ((u - i) / inv_h)[:, None]
    c = coef[i]
    return ((c[:, 0] * d + c[:, 1]) * d + c[:, 2]) * d + c[:, 3]


def exact_scalars_numpy(s: np.ndarray) -> np.ndarray:
    """The table's interpolation in plain numpy (table region only)."""
    x0, inv_dx, coef, lub, contact, _afar, s_max = table_arrays()
    assert np.all(s < s_max)
    xi = s - 2.0
    x = np.log(xi)
    u = (x - x0) * inv_dx
    i = np.minimum(u.astype(int), coef.shape[0] - 1)
    d = ((u - i) / inv_dx)[:, None]
    c = coef[i]
    g = c[:, 0] + d * (c[:, 1] + d * (c[:, 2] + d * c[:, 3]))
    lg = -x[:, None]
    xi_ = xi[:, None]
    return g + np.exp(-xi_) * (lub[0] / xi_ + lub[1] * lg + lub[2] * xi_ * lg)


def resistance_numpy(cell: np.ndarray, cutoff: float, tol: float) -> np.ndarray:
    """R_TE for one particle per cell, every step in numpy."""
    grand = np.linalg.inv(ewald.grand_mobility_numpy(cell, np.zeros((1, 3)), tol=tol))
    span = range(-4, 5)
    ints = np.array([n for n in itertools.product(span, span, span) if any(n)], dtype=float)
    vecs = ints @ cell.T
    r = np.linalg.norm(vecs, axis=1)
    vecs, r = vecs[r < cutoff], r[r < cutoff]
    s0, inv_h, ff_coef = far_field_pair_table()
    delta = exact_scalars_numpy(r) - _spline(ff_coef, s0, inv_h, r)
    for v, dsc in zip(vecs, delta, strict=True):
        block = pair_resistance_matrix(v, dsc)
        grand += block[:11, :11] + block[:11, 11:]
    return stress_resistance_numpy(grand, abs(np.linalg.det(cell)))


def per_call(fn, seconds: float = 0.5) -> float:
    fn()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        fn()
        n += 1
    return (time.perf_counter() - t0) / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--phi", type=float, default=0.33)
    ap.add_argument("--cutoff", type=float, default=4.0)
    ap.add_argument("--tol", type=float, default=1e-8)
    args = ap.parse_args()
    cell = lat.build("fcc2", args.phi)
    model = Stokesian(Stokesian.Params(ewald_tol=args.tol, lubrication_cutoff=args.cutoff))
    t0 = time.perf_counter()
    fast = model.resistance(cell)
    cold = time.perf_counter() - t0
    slow = resistance_numpy(cell, args.cutoff, args.tol)
    t_fast = per_call(lambda: model.resistance(cell))
    t_slow = per_call(lambda: resistance_numpy(cell, args.cutoff, args.tol), seconds=2.0)
    print(f"fcc2 phi={args.phi} cutoff={args.cutoff} ewald_tol={args.tol:g}")
    print(f"  max |numba - numpy| / max|R| = {np.abs(fast - slow).max() / np.abs(slow).max():.2e}")
    print(f"  first call (compile or cache load): {cold * 1e3:.1f} ms")
    print(f"  numba R_TE: {t_fast * 1e6:8.1f} us/call")
    print(f"  numpy R_TE: {t_slow * 1e6:8.1f} us/call")
    print(f"  speed-up numba/numpy: {t_slow / t_fast:.1f}x   (target: numba <= 100 us)")


if __name__ == "__main__":
    main()
