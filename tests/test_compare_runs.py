"""scripts/compare_runs.py, the check behind "every bundled summary identical": it reports every
changed value bit for bit and nothing but timing keys is exempt."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "compare_runs.py"
spec = importlib.util.spec_from_file_location("compare_runs", SCRIPT)
compare_runs = importlib.util.module_from_spec(spec)
spec.loader.exec_module(compare_runs)


def _runs(root: Path, summary: dict) -> Path:
    (root / "scene").mkdir(parents=True)
    (root / "scene" / "summary.json").write_text(json.dumps(summary))
    return root


def test_a_last_bit_change_is_a_difference_and_timings_are_not(tmp_path):
    before = {"shear_stress": 0.1, "uncertainty": {"N1": [1.0, 2.0]}, "wall_time_s": 3.0}
    after = {"shear_stress": 0.1 + 2**-56, "uncertainty": {"N1": [1.0, 2.0]},
             "wall_time_s": 9.0, "compile_time_s": 1.0}
    found = compare_runs.compare(_runs(tmp_path / "a", before), _runs(tmp_path / "b", after))
    assert found == ["scene: shear_stress: 0.1 0.10000000000000002"]


def test_identical_runs_have_no_difference(tmp_path):
    summary = {"shear_stress": 0.1, "flags": ["x"], "steady": True}
    assert compare_runs.main([str(_runs(tmp_path / "a", summary)),
                              str(_runs(tmp_path / "b", summary))]) == 0


def test_a_missing_key_or_run_is_a_difference(tmp_path):
    a = _runs(tmp_path / "a", {"steady": True, "regime": "steady"})
    b = _runs(tmp_path / "b", {"steady": True})
    assert compare_runs.compare(a, b) == ["scene: regime: only in before"]
    (tmp_path / "c").mkdir()
    assert compare_runs.compare(a, tmp_path / "c") == [f"scene: no summary in {tmp_path / 'c'}"]
