"""Whole runs of this working tree against a baseline commit, both at the same time.

The VM's speed drifts by up to ~1.8x within minutes, so runs timed one after the other cannot
resolve a 10-30% change. Here the baseline (checked out into a temporary git worktree, with
its own numba cache) and the working tree run the same config at the same moment, one process
per core, ``--repeat`` times; each pair gives a ratio. Both first run one cycle to compile.

    python benchmarks/bench_commits.py BASELINE [--config configs/fcc2_full.yaml]
        [--set flow.shear_rate=1e-4 ...] [--repeat 2]

Prints wall time (summary ``wall_time_s``), evaluations and microseconds per evaluation of
each run, and the ratios baseline / this tree. Chaotic orbits (rate 1e-4) may take other
trajectories under other round-off: compare the time per evaluation there.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def start(tree: Path, config: Path, overrides: list[str], out: Path) -> subprocess.Popen:
    """``colloidkit run`` of ``config`` with the code of ``tree`` (core and plugins)."""
    env = dict(os.environ, PYTHONPATH=f"{tree}{os.pathsep}{tree / 'plugins'}",
               NUMBA_NUM_THREADS="1")
    sets = [a for o in overrides for a in ("--set", o)]
    return subprocess.Popen(
        ["python", "-m", "colloidkit", "run", str(config), *sets, "--out", str(out)],
        cwd=tree, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def run_pair(trees: dict[str, Path], config: Path, overrides: list[str], scratch: Path,
             tag: str) -> dict[str, dict]:
    procs = {name: start(tree, config, overrides, scratch / f"{name}_{tag}")
             for name, tree in trees.items()}
    out = {}
    for name, proc in procs.items():
        _, err = proc.communicate()
        if proc.returncode != 0:
            raise SystemExit(f"{name} run failed:\n{err}")
        out[name] = json.loads((scratch / f"{name}_{tag}" / "summary.json").read_text())
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("baseline", help="git commit to compare against")
    ap.add_argument("--config", type=Path, default=ROOT / "configs" / "fcc2_full.yaml")
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    metavar="KEY=VALUE")
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()
    config = args.config.resolve()
    with tempfile.TemporaryDirectory() as tmp:
        scratch = Path(tmp)
        base = scratch / "baseline"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(base), args.baseline],
                       cwd=ROOT, check=True)
        try:
            trees = {"baseline": base, "this": ROOT}
            run_pair(trees, config, [*args.overrides, "run.max_cycles=1"], scratch, "warm")
            for k in range(args.repeat):
                res = run_pair(trees, config, args.overrides, scratch, str(k))
                per = {n: s["wall_time_s"] / s["rhs_evals"] * 1e6 for n, s in res.items()}
                for n, s in res.items():
                    print(f"{n:8s} wall {s['wall_time_s']:7.2f} s  evals {s['rhs_evals']:8d}  "
                          f"{per[n]:6.1f} us/eval  cycles {s['cycles']}  "
                          f"tau {s['shear_stress']:.6g}  steady {s['steady']}")
                print(f"pair {k}: baseline/this wall "
                      f"{res['baseline']['wall_time_s'] / res['this']['wall_time_s']:.2f}x, "
                      f"per evaluation {per['baseline'] / per['this']:.2f}x")
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(base)], cwd=ROOT,
                           check=False)


if __name__ == "__main__":
    main()
