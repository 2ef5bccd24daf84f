"""Wall time of whole runs against the speed targets: fcc2 full SD, phi = 0.33, kappa = 2.

Runs ``configs/fcc2_full.yaml`` at shear rates 0.01 (target <= 10 s) and 1e-4 (target <= 60 s)
to steady state on one core with the bundled settings, and a baseline measured in the same
invocation: by default the stiff phase the default integrator used before RKC (Radau at
1e-3 x rtol; at 0.01 the run never turns stiff, so both take the same steps), or the overrides
given to ``--baseline``.

    python benchmarks/bench_runs.py [--rates 0.01 1e-4] [--no-baseline] [--set KEY=VALUE ...]
        [--baseline KEY=VALUE ...]

``--set`` overrides apply to both the measured runs and the baseline, ``--baseline`` ones to
the baseline after them; e.g. ``--set output.timeseries=false --baseline
output.timeseries=true`` measures what recording the time series costs.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from colloidkit.config import load_config  # noqa: E402
from colloidkit.engine.runner import integrate  # noqa: E402

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "fcc2_full.yaml"
TARGETS = {0.01: 10.0, 1e-4: 60.0}
BASELINE = ["integrator.stiff_method=radau"]


def timed(rate: float, extra: list[str]) -> tuple[float, dict]:
    config = load_config(CONFIG, [f"flow.shear_rate={rate}", *extra])
    t0 = time.perf_counter()
    summary = integrate(config).summary
    return time.perf_counter() - t0, summary


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rates", type=float, nargs="+", default=[0.01, 1e-4])
    ap.add_argument("--no-baseline", action="store_true")
    ap.add_argument("--set", dest="overrides", nargs="+", default=[], metavar="KEY=VALUE")
    ap.add_argument("--baseline", nargs="+", default=BASELINE, metavar="KEY=VALUE")
    args = ap.parse_args()
    timed(1.0, [])  # compile / load the kernel caches outside the timings
    for rate in args.rates:
        wall, s = timed(rate, args.overrides)
        target = TARGETS.get(rate)
        line = (f"rate {rate:g}: {wall:6.1f} s (target {target:g} s), tau = "
                f"{s['shear_stress']:.6g} over {s['cycles']} cycles, {s['rhs_evals']} evals, "
                f"{s['stop_reason']}")
        if not args.no_baseline:
            base_wall, b = timed(rate, [*args.overrides, *args.baseline])
            line += (f"\n    baseline ({' '.join(args.baseline)}): {base_wall:6.1f} s, tau = "
                     f"{b['shear_stress']:.6g} over {b['cycles']} cycles"
                     f"; speed-up {base_wall / wall:.2f}x")
        print(line, flush=True)


if __name__ == "__main__":
    main()
