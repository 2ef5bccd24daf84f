"""Speed of the two-sphere resistance-table lookup inside compiled loops.

The lubrication kernel calls ``interpolate_scalars_into`` (writes into a buffer) once per pair;
``interpolate_scalars`` (allocates its result) is the convenience form. Both are timed per call
in one compiled loop over separations from near contact to the far field, against the same loop
calling the allocating form as the baseline, in this process. (This replaces a timed unit test.)

    python benchmarks/bench_twosphere.py [--calls 200000]
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

from colloidkit_builtin.hydrodynamics.twosphere import (
    interpolate_scalars,
    interpolate_scalars_into,
    table_arrays,
)


@numba.njit(cache=True)
def allocating_loop(n, x0, inv_dx, coef, lub, contact, afar, s_max):
    acc = 0.0
    for k in range(n):
        s = 2.0 + 1e-5 + (k % 997) * 0.0171
        acc += interpolate_scalars(s, x0, inv_dx, coef, lub, contact, afar, s_max)[0]
    return acc


@numba.njit(cache=True)
def buffered_loop(n, x0, inv_dx, coef, lub, contact, afar, s_max):
    acc = 0.0
    out = np.empty(22)
    for k in range(n):
        s = 2.0 + 1e-5 + (k % 997) * 0.0171
        interpolate_scalars_into(s, out, x0, inv_dx, coef, lub, contact, afar, s_max)
        acc += out[0]
    return acc


def per_call_us(loop, calls: int, arrays: tuple) -> tuple[float, float]:
    loop(10, *arrays)  # compile or load the cache outside the timing
    t0 = time.perf_counter()
    value = loop(calls, *arrays)
    return 1e6 * (time.perf_counter() - t0) / calls, value


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=200_000)
    args = ap.parse_args()
    arrays = table_arrays()
    t_alloc, v_alloc = per_call_us(allocating_loop, args.calls, arrays)
    t_buf, v_buf = per_call_us(buffered_loop, args.calls, arrays)
    print(f"two-sphere table, {args.calls} lookups over s = 2 + 1e-5 ... 19")
    print(f"  interpolate_scalars (allocates)   {t_alloc:6.3f} us per call")
    print(f"  interpolate_scalars_into (buffer) {t_buf:6.3f} us per call   "
          f"speed-up {t_alloc / t_buf:.2f}x   same sums: {v_alloc == v_buf}")


if __name__ == "__main__":
    main()
