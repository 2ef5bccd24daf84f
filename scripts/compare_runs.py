"""Compare the summaries of two sets of run directories, key by key, exactly.

    python scripts/compare_runs.py BEFORE AFTER

BEFORE and AFTER each hold run directories (``colloidkit run ... --out BEFORE/<name>``); every
run in BEFORE is compared with the run of the same name in AFTER. Timing keys (any key with
"time" in its name: wall, CPU and compile time) are skipped, every other value must be equal
(floats bit for bit). Prints each difference as ``run: key.path before after`` and exits 1 if
there is any, so a refactoring that claims "summaries unchanged" can be checked by anyone:

    for c in configs/*.yaml; do colloidkit run $c --out before/$(basename $c .yaml); done
    # ... change the code ...
    for c in configs/*.yaml; do colloidkit run $c --out after/$(basename $c .yaml); done
    python scripts/compare_runs.py before after
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any


def differences(before: Any, after: Any, path: str = "") -> list[str]:
    """``path: before after`` for every leaf that differs (keys naming a time skipped)."""
    if isinstance(before, dict) and isinstance(after, dict):
        out = []
        for key in sorted(set(before) | set(after)):
            if "time" in key:
                continue
            if key not in before or key not in after:
                out.append(f"{path}{key}: only in {'before' if key in before else 'after'}")
                continue
            out.extend(differences(before[key], after[key], f"{path}{key}."))
        return out
    if isinstance(before, list) and isinstance(after, list):
        if len(before) != len(after):
            return [f"{path.rstrip('.')}: {len(before)} entries, then {len(after)}"]
        return [d for i, (b, a) in enumerate(zip(before, after, strict=True))
                for d in differences(b, a, f"{path}{i}.")]
    return [] if before == after else [f"{path.rstrip('.')}: {before!r} {after!r}"]


def compare(before_dir: Path, after_dir: Path) -> list[str]:
    """Differences of every run in ``before_dir`` against its namesake in ``after_dir``."""
    out = []
    runs = sorted(p for p in before_dir.iterdir() if (p / "summary.json").is_file())
    if not runs:
        raise SystemExit(f"{before_dir}: no run directories with a summary.json")
    for run in runs:
        other = after_dir / run.name / "summary.json"
        if not other.is_file():
            out.append(f"{run.name}: no summary in {after_dir}")
            continue
        old = json.loads((run / "summary.json").read_text())
        new = json.loads(other.read_text())
        out.extend(f"{run.name}: {d}" for d in differences(old, new))
    return out


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    found = compare(Path(argv[0]), Path(argv[1]))
    for line in found:
        print(line)
    print(f"{len(found)} difference(s)")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
