"""Long-time mean stress of one scene: a fixed number of cycles, block means, cost.

    python scripts/long_run_means.py configs/fcc2_full.yaml --set flow.shear_rate=1e-4 \
        [--set integrator.rtol=1e-7 ...] [--cycles 240] [--start 40] [--block 20] [--json F]

Integrates ``--cycles`` whole cycles (``run.steady_tol`` 1e-12, so the steady test never
stops it) and prints the mean of the ``--block``-cycle block means of the shear stress from
cycle ``--start`` on, their standard error, the departures from symmetric paths that grew
out of round-off (``roundoff_seeded_departures``, counted over the run's second half),
evaluations per cycle and wall time. ``--json`` also writes these with the per-cycle means.
docs/accuracy.md ("Slips seeded by round-off") was measured with it.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from colloidkit.analysis.steady_state import window_averages
from colloidkit.config import load_config
from colloidkit.engine.runner import integrate


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config")
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    metavar="KEY=VALUE")
    ap.add_argument("--cycles", type=int, default=240)
    ap.add_argument("--start", type=int, default=40, help="first cycle of the first block")
    ap.add_argument("--block", type=int, default=20, help="cycles per block")
    ap.add_argument("--json", help="also write the results here")
    args = ap.parse_args()
    if args.start + 2 * args.block > args.cycles:
        ap.error("need at least two blocks between --start and --cycles")
    config = load_config(args.config, [*args.overrides, f"run.max_cycles={args.cycles}",
                                       "run.steady_tol=1e-12", "output.timeseries=false"])
    wall0 = time.perf_counter()
    result = integrate(config)
    b = result.boundaries
    starts = range(args.start, len(b) - args.block, args.block)
    blocks = np.array([window_averages(b[i], b[i + args.block])["shear_stress"]
                       for i in starts])
    ncycles = len(b) - 1
    out = {
        "overrides": args.overrides,
        "cycles": ncycles,
        "blocks": len(blocks),
        "shear_stress": float(blocks.mean()),
        "standard_error": float(blocks.std(ddof=1) / np.sqrt(len(blocks))),
        "roundoff_seeded_departures": result.summary["roundoff_seeded_departures"],
        "evaluations_per_cycle": result.summary["rhs_evals"] / ncycles,
        "wall_time_s": time.perf_counter() - wall0,
    }
    print(json.dumps(out))
    if args.json:
        per_cycle = [window_averages(b[i], b[i + 1])["shear_stress"] for i in range(ncycles)]
        with open(args.json, "w") as fh:
            json.dump({**out, "per_cycle": per_cycle}, fh)


if __name__ == "__main__":
    main()
