"""Plant single, plausible physics bugs one at a time and check that the test suite catches each.

    python scripts/mutation_check.py                 # every mutation, its own tests
    python scripts/mutation_check.py --only rte_stress_rate block_spread

Each mutation replaces one exact snippet in a copy of this checkout's committed tree (a
temporary ``git worktree`` of HEAD, so the working tree is never touched; the file is restored
before the next mutation) and runs the test files named with it; a mutation is *caught* when
they fail. Prints one line per mutation and the score (caught / planted); exit status 1 if any
survives. The score is recorded in docs/accuracy.md ("Tests that catch planted bugs").
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutation:
    name: str
    path: str
    old: str
    new: str
    tests: tuple[str, ...]


MUTATIONS = (
    Mutation("rte_stress_rate", "colloidkit/model/flow_kernels.py",
             "rate = (control - (s12 * t_relax[0] - nxf[0, 1])) / (s12 * t_shear[0])",
             "rate = (control + nxf[0, 1]) / (s12 * t_shear[0])",
             ("tests/test_yield_stress.py", "tests/test_simulation.py")),
    Mutation("block_spread", "colloidkit/analysis/steady_state.py",
             "spread = float(x.std(ddof=1) / np.sqrt(len(x))) if len(x) > 1 else 0.0",
             "spread = float(x.std(ddof=1) / len(x)) if len(x) > 1 else 0.0",
             ("tests/test_steady_state.py",)),
    Mutation("energy_balance_sign", "colloidkit/analysis/steady_state.py",
             "residual = dW - dPhi - d_energy", "residual = dW - dPhi + d_energy",
             ("tests/test_rheology.py", "tests/test_extreme_cases.py")),
    Mutation("second_normal_difference", "colloidkit/analysis/steady_state.py",
             '"N2": dq[_I["S22"]] - dq[_I["S33"]],', '"N2": dq[_I["S33"]] - dq[_I["S22"]],',
             ("tests/test_steady_state.py", "tests/test_rheology.py")),
    Mutation("debye_huckel_force", "plugins/colloidkit_builtin/electrostatics/debye_huckel.py",
             "return u, -u * (kappa + inv), u *", "return u, -u * kappa, u *",
             ("tests/electrostatics",)),
    Mutation("einstein_coefficient", "plugins/colloidkit_builtin/hydrodynamics/dilute.py",
             "return 2.0 * (1.0 + 2.5 * volume_fraction(lattice)) * np.eye(5)",
             "return 2.0 * (1.0 + 2.0 * volume_fraction(lattice)) * np.eye(5)",
             ("tests/hydrodynamics", "tests/test_extreme_cases.py")),
    Mutation("tangent_commutator", "colloidkit/analysis/floquet.py",
             "a[:, k] = coordinates(basis, dg + g0 @ b - b @ g0)",
             "a[:, k] = coordinates(basis, dg)",
             ("tests/test_orbit_stability.py",)),
    Mutation("noise_scaling", "colloidkit/engine/noise.py",
             "size = self.level * math.sqrt(intervals * self.interval)",
             "size = self.level * intervals * self.interval",
             ("tests/test_noise.py",)),
    Mutation("transient_tail", "colloidkit/analysis/steady_state.py",
             "return {k: mu / (1.0 - mu) * float(", "return {k: mu * float(",
             ("tests/test_steady_state.py",)),
)


def plant(tree: Path, m: Mutation) -> str:
    """Apply ``m`` in ``tree``; return the file's original text."""
    path = tree / m.path
    text = path.read_text()
    if text.count(m.old) != 1:
        raise SystemExit(f"{m.name}: the snippet is not found exactly once in {m.path}; "
                         "update scripts/mutation_check.py")
    path.write_text(text.replace(m.old, m.new))
    return text


def caught(tree: Path, m: Mutation) -> bool:
    """Run the mutation's tests in ``tree``; True if they fail."""
    env = dict(os.environ, PYTHONPATH=f"{tree}{os.pathsep}{tree / 'plugins'}",
               NUMBA_CACHE_DIR=str(tree / ".numba_cache"))
    result = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
                             *m.tests], cwd=tree, env=env, capture_output=True, text=True)
    return result.returncode != 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", help="mutation names (default: all)")
    args = parser.parse_args()
    chosen = [m for m in MUTATIONS if not args.only or m.name in args.only]
    survived = []
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "tree"  # one copy for all: its numba cache outlives each mutation
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(tree), "HEAD"],
                       cwd=ROOT, check=True)
        try:
            files = sorted({t for m in chosen for t in m.tests})
            if caught(tree, Mutation("none", "", "", "", tuple(files))):
                raise SystemExit("the unmutated tree fails these tests; fix that first")
            for m in chosen:
                original = plant(tree, m)
                try:
                    ok = caught(tree, m)
                finally:
                    (tree / m.path).write_text(original)
                print(f"{'caught  ' if ok else 'SURVIVED'} {m.name}: {m.path}", flush=True)
                if not ok:
                    survived.append(m.name)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT,
                           check=True)
    print(f"score: {len(chosen) - len(survived)} / {len(chosen)} caught"
          + (f"; survived: {', '.join(survived)}" if survived else ""))
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
