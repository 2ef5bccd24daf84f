"""Wall time of one fcc2 controlled-rate sweep with 1 and with 2 local workers (speed-up).

Scene: fcc2, phi = 0.33, kappa = 2, full Stokesian dynamics, base constraint, the integrator
settings of ``colloidkit reproduce`` (``BASE_SCENE``), 30 rates geomspace(5e-3, 1) — each run
takes a few seconds, the costly ones (lowest rates) first. Each worker count runs the same
sweep from scratch into its own temporary directory (kernels compiled and cached before the
clock starts). The load average is printed too: other jobs on the machine slow both timings.

    python benchmarks/bench_sweep.py [--points 30] [--low 5e-3] [--high 1.0] [--workers 1 2]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import yaml

from colloidkit.workflows.sweep import plan, run_sweep, warm_kernels
from colloidkit_studies.reproduce import BASE_SCENE


def time_sweep(points: int, low: float, high: float, workers: int, root: Path) -> float:
    """Wall time (s) of the sweep with ``workers`` local processes, from scratch in ``root``."""
    path = root / f"sweep_{workers}.yaml"
    path.write_text(yaml.safe_dump({
        "base": BASE_SCENE, "out": f"out_{workers}",
        "axes": {"flow.shear_rate": {"log": [low, high], "num": points}}}))
    start = time.perf_counter()
    _, results = run_sweep(path, workers=workers, progress=False)
    wall = time.perf_counter() - start
    failed = sum("failed" in r["summary"] for r in results)
    run_total = sum(r["summary"].get("wall_time_s", 0.0) for r in results)
    print(f"workers={workers}: wall {wall:7.1f} s for {len(results)} runs ({failed} failed); "
          f"summed run time {run_total:.1f} s; load average {os.getloadavg()[0]:.2f}")
    return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=30)
    parser.add_argument("--low", type=float, default=5e-3)
    parser.add_argument("--high", type=float, default=1.0)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        root = Path(tmp)
        probe = root / "probe.yaml"
        probe.write_text(yaml.safe_dump({"base": BASE_SCENE,
                                         "axes": {"flow.shear_rate": [args.low]}}))
        warm_kernels(plan(probe)[0])
        print(f"fcc2 full SD, {args.points} rates {args.low:g}..{args.high:g}, "
              f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} before")
        walls = {w: time_sweep(args.points, args.low, args.high, w, root) for w in args.workers}
    base = walls[args.workers[0]]
    for w, wall in walls.items():
        print(f"speed-up with {w} worker(s) over {args.workers[0]}: {base / wall:.2f}")


if __name__ == "__main__":
    main()
