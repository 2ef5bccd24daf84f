"""README's status section says what the recorded reproduction says.

The numbers README prints about the fcc2 anomaly come from the full reproduction
(``colloidkit reproduce``, 35 min), whose every row is recorded in ``docs/reproduction.json``.
The reproduction is too long for every landing; what is checked on every landing is that README
prints those rows to the digits it shows, so a republished reproduction that moves a number fails
here until README moves with it. The physics behind the rows is checked by the default and slow
tests (yield stresses, eta_inf, orbit stability) and by the reproduction itself.
"""

from __future__ import annotations

import json
import re
from decimal import ROUND_HALF_EVEN, Decimal
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
RECORD = json.loads((ROOT / "docs" / "reproduction.json").read_text())
ROWS = {row["name"]: row for row in RECORD["rows"]}
NUMBER = r"(\d+(?:\.\d+)?)"


def _status() -> str:
    start = README.index("## Status of the validation")
    end = README.find("\n## ", start + 1)
    return " ".join(README[start:end if end > 0 else None].split())


STATUS = _status()


def _prints(value: float, printed: str) -> bool:
    """Whether ``value`` rounds to ``printed`` at the digits printed."""
    return Decimal(repr(value)).quantize(Decimal(printed), ROUND_HALF_EVEN) == Decimal(printed)


ANOMALY = re.compile(
    rf"τ1\* = {NUMBER} ± {NUMBER} at γ̇ = {NUMBER} and τ2\* = {NUMBER} ± {NUMBER} at {NUMBER}, "
    rf"against {NUMBER} at {NUMBER} and {NUMBER} at {NUMBER}")


def _anomaly() -> dict[str, str]:
    match = ANOMALY.search(STATUS)
    assert match, "README's status no longer states the fcc2 extrema in the checked form"
    names = ("tau1", "tau1_err", "rate1", "tau2", "tau2_err", "rate2",
             "tau1_paper", "rate1_paper", "tau2_paper", "rate2_paper")
    return dict(zip(names, match.groups(), strict=True))


@pytest.mark.parametrize("which", ["1", "2"])
def test_readme_prints_the_recorded_fcc2_extrema(which):
    printed = _anomaly()
    tau, rate = ROWS[f"tau{which}* fcc2 0.33/2"], ROWS[f"rate{which}* fcc2 0.33/2"]
    assert _prints(tau["computed"], printed[f"tau{which}"])
    assert _prints(tau["uncertainty"], printed[f"tau{which}_err"])
    assert _prints(rate["computed"], printed[f"rate{which}"])
    assert Decimal(printed[f"tau{which}_paper"]) == Decimal(str(tau["paper"]))
    assert Decimal(printed[f"rate{which}_paper"]) == Decimal(str(rate["paper"]))


def test_readme_prints_the_recorded_dilute_curve_as_monotonic():
    assert "with dilute hydrodynamics the curve is monotonic" in STATUS
    assert ROWS["Fig. 11 dilute: anomaly present"]["computed"] == 0.0


def test_readme_prints_the_recorded_reproduction_time():
    match = re.search(r"`colloidkit reproduce`, takes (\d+) min on 2 cores", STATUS)
    assert match, "README's status no longer states the reproduction's wall time"
    assert int(match.group(1)) == round(RECORD["wall_time_s"] / 60.0)
    assert not RECORD["quick"], "README quotes a quick reproduction as the full one"


def test_readme_counts_the_table_ii_rows_the_record_holds():
    count = int(re.search(r"all (\d+) G0 of Table II", STATUS).group(1))
    recorded = [n for n in ROWS if n.startswith("G0 ")]
    assert count == len(recorded)
    assert all(abs(ROWS[n]["rel_diff"]) < 5e-3 for n in recorded)  # within print precision


def test_the_check_fails_on_a_number_the_record_does_not_hold():
    assert _prints(0.04668, "0.0467") and not _prints(0.04668, "0.0466")
    assert not _prints(0.0154, "0.0154" + "1")
