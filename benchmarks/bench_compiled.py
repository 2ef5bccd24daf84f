"""Speed of whole runs with the compiled stage sweeps (``colloidkit.core.compiled``) against the
component-by-component right-hand side, in the same process.

fcc2 full SD, phi = 0.33, kappa = 2 (``configs/fcc2_full.yaml``), a fixed number of cycles at
each shear rate (1e-4: RKC while stiff, Cash-Karp through the slips; 0.01: Cash-Karp only).
The two paths take bit-identical steps, which is checked: same evaluation count, same stress.
Runs alternate (component, compiled, component, compiled) so that drifts of the machine's
speed hit both; the best of each pair is reported.

    python benchmarks/bench_compiled.py [--cycles 3] [--rates 1e-4 0.01]
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from colloidkit.config import load_config  # noqa: E402
from colloidkit.engine.runner import build_scene  # noqa: E402
from colloidkit.engine.simulation import Simulation  # noqa: E402

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "fcc2_full.yaml"


def run(rate: float, cycles: int, compiled: bool) -> dict:
    config = load_config(CONFIG, [f"flow.shear_rate={rate}", f"run.max_cycles={cycles}",
                                  "run.steady_tol=1e-14"])
    scene, integrator = build_scene(config)
    if not compiled:
        scene.compiled = None
    return Simulation(config, scene=scene, integrator=integrator).run().summary


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=3)
    ap.add_argument("--rates", type=float, nargs="+", default=[1e-4, 0.01])
    args = ap.parse_args()
    run(1.0, 1, True)  # load the kernel caches outside the timings
    run(1.0, 1, False)
    for rate in args.rates:
        best = {False: None, True: None}
        for compiled in (False, True, False, True):
            s = run(rate, args.cycles, compiled)
            if best[compiled] is None or s["wall_time_s"] < best[compiled]["wall_time_s"]:
                best[compiled] = s
        slow, fast = best[False], best[True]
        same = (slow["rhs_evals"] == fast["rhs_evals"]
                and slow["shear_stress"] == fast["shear_stress"])
        print(f"rate {rate:g}, {args.cycles} cycles, {fast['rhs_evals']} evaluations: "
              f"components {slow['wall_time_s']:.2f} s "
              f"({1e6 * slow['wall_time_s'] / slow['rhs_evals']:.0f} us each), compiled "
              f"{fast['wall_time_s']:.2f} s ({1e6 * fast['wall_time_s'] / fast['rhs_evals']:.0f}"
              f" us each): {slow['wall_time_s'] / fast['wall_time_s']:.2f}x; "
              f"identical results: {same}", flush=True)


if __name__ == "__main__":
    main()
