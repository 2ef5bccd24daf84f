"""Speed of one ``energy_and_stress`` (Debye-Hueckel, fcc2, phi = 0.33): numba vs numpy.

Both evaluate the same lattice sum with the same cutoff in the same run; the numpy baseline is
a straightforward vectorised sum over the integer box |n_i| <= r_cut |row i of X^-1|. The cold
time (first call in a fresh interpreter) is measured twice in subprocesses: with an empty numba
cache directory (compilation) and then with that directory filled (cache load).

    python benchmarks/bench_electrostatics.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import timeit

import numpy as np

from colloidkit.geometry.lattice import build, lll_reduce
from colloidkit_builtin.electrostatics.debye_huckel import DebyeHuckel

PHI = 0.33
KAPPAS = (1.0, 2.0, 16.0)

_COLD = """
import time
t0 = time.perf_counter()
from colloidkit.geometry.lattice import build
from colloidkit_builtin.electrostatics.debye_huckel import DebyeHuckel
pot = DebyeHuckel(DebyeHuckel.Params(kappa=2.0))
t1 = time.perf_counter()
pot.energy_and_stress(build("fcc2", 0.33))
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def numpy_energy_and_stress(kappa: float, x: np.ndarray, r_cut: float) -> tuple[float, np.ndarray]:
    """V and n<xF> by brute force over the integer box (the baseline)."""
    m = np.floor(r_cut * np.linalg.norm(np.linalg.inv(x), axis=1)).astype(int)
    axes = [np.arange(-k, k + 1) for k in m]
    n = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    y = n @ x.T
    r2 = np.einsum("ij,ij->i", y, y)
    keep = (r2 > 0.0) & (r2 < r_cut * r_cut)
    y, r = y[keep], np.sqrt(r2[keep])
    e = np.exp(-kappa * (r - 2.0))
    phi = 4.0 * np.pi / 3.0 / abs(np.linalg.det(x))
    f = e * (kappa + 1.0 / r) / r**2
    return phi * np.sum(e / r), phi * np.einsum("i,ij,ik->jk", f, y, y)


def best_of(fn, number: int, repeat: int = 5) -> float:
    """Seconds per call, best of ``repeat`` batches of ``number`` calls."""
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def cold_start() -> None:
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for label in ("compile", "cache load"):
            out = subprocess.run(
                [sys.executable, "-c", _COLD], env=env, check=True, capture_output=True, text=True
            ).stdout.split()
            print(
                f"cold first call ({label:10s}): {float(out[1]) * 1e3:8.1f} ms"
                f"   (imports + construction {float(out[0]) * 1e3:.0f} ms)"
            )


def main() -> None:
    x, _ = lll_reduce(build("fcc2", PHI))
    print(f"fcc2 phi={PHI}, LLL-reduced basis, tolerance 1e-12")
    print(
        f"{'kappa':>6} {'r_cut':>7} {'numba us':>10} {'numpy us':>10} {'ratio':>7} "
        f"{'max rel diff':>13}"
    )
    for kappa in KAPPAS:
        pot = DebyeHuckel(DebyeHuckel.Params(kappa=kappa))
        r_cut = pot.cutoff(x)
        v_nb, s_nb = pot.energy_and_stress(x)
        v_np, s_np = numpy_energy_and_stress(kappa, x, r_cut)
        diff = max(abs(v_nb - v_np) / v_np, np.abs(s_nb - s_np).max() / np.abs(s_np).max())
        t_nb = best_of(lambda pot=pot: pot.energy_and_stress(x), number=200)
        t_np = best_of(lambda k=kappa, rc=r_cut: numpy_energy_and_stress(k, x, rc), number=5)
        print(
            f"{kappa:6.1f} {r_cut:7.2f} {t_nb * 1e6:10.1f} {t_np * 1e6:10.1f} "
            f"{t_np / t_nb:7.1f} {diff:13.1e}"
        )
    cold_start()


if __name__ == "__main__":
    main()
