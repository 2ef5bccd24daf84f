"""Speed of the periodic far-field grand mobility: numba kernel vs the pure-numpy baseline.

Hot path of a run: N = 1, fcc primitive cell at phi = 0.33, one call per ODE right-hand side.
Both versions are timed in the same process; the ratio is the figure of merit.

    python benchmarks/bench_ewald.py [--tol 1e-8] [--repeat 5]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from colloidkit.geometry import lattice as lat
from colloidkit_builtin.hydrodynamics import ewald as ew


def time_call(fn, min_time: float = 0.3, repeat: int = 5) -> float:
    """Best-of-``repeat`` mean time per call [s], each trial lasting at least ``min_time``."""
    fn()
    n = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        dt = time.perf_counter() - t0
        if dt >= min_time:
            break
        n *= 2
    best = dt / n
    for _ in range(repeat - 1):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tol", type=float, default=ew.DEFAULT_TOL)
    ap.add_argument("--phi", type=float, default=0.33)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()

    cell = lat.build("fcc1", args.phi)
    pos = np.zeros((1, 3))
    t0 = time.perf_counter()
    ew.grand_mobility(cell, pos, tol=args.tol)
    print(f"first numba call (compile or cache load): {time.perf_counter() - t0:.2f} s")

    ref = ew.grand_mobility(cell, pos, tol=1e-15)
    m_nb = ew.grand_mobility(cell, pos, tol=args.tol)
    m_np = ew.grand_mobility_numpy(cell, pos, tol=args.tol)
    scale = np.sqrt(np.outer(ew.SINGLE_DIAG, ew.SINGLE_DIAG))
    t_nb = time_call(lambda: ew.grand_mobility(cell, pos, tol=args.tol), repeat=args.repeat)
    t_np = time_call(lambda: ew.grand_mobility_numpy(cell, pos, tol=args.tol), repeat=args.repeat)
    par = ew.ewald_parameters(cell, args.tol)
    print(f"fcc primitive cell, N = 1, phi = {args.phi}, tol = {args.tol:.0e}  ({par})")
    print(
        f"  numba : {t_nb * 1e6:9.1f} us/call   error vs tol=1e-15: "
        f"{np.abs((m_nb - ref) / scale).max():.1e}"
    )
    print(
        f"  numpy : {t_np * 1e6:9.1f} us/call   |numba - numpy|: "
        f"{np.abs((m_nb - m_np) / scale).max():.1e}"
    )
    print(f"  ratio numpy/numba: {t_np / t_nb:.1f}x")
    print("numba us/call vs tol:")
    for tol in (1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14):
        t = time_call(lambda tol=tol: ew.grand_mobility(cell, pos, tol=tol), repeat=args.repeat)
        err = np.abs((ew.grand_mobility(cell, pos, tol=tol) - ref) / scale).max()
        print(f"  tol {tol:.0e}: {t * 1e6:7.1f} us   measured error {err:.1e}")


if __name__ == "__main__":
    main()
