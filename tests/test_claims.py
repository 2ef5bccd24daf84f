"""Every accuracy claim the tests enforce (``colloidkit.claims``) is printed where it says, so a
document and its test cannot drift apart."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import claims
import pytest

ROOT = Path(__file__).resolve().parents[1]
CLAIMS = {name: value for name, value in vars(claims).items()
          if isinstance(value, claims.Claim)}


def _words(text: str) -> str:
    return re.sub(r"\s+", " ", text).strip()


@pytest.mark.parametrize("name", sorted(CLAIMS))
def test_claim_is_printed_in_its_document(name):
    claim = CLAIMS[name]
    assert _words(claim.text) in _words((ROOT / claim.doc).read_text(encoding="utf-8")), (
        f"{name}: {claim.doc} no longer says {claim.text!r}; update tests/claims.py "
        "and the document together")


@pytest.mark.parametrize("name", sorted(CLAIMS))
def test_claimed_number_is_the_one_in_the_text(name):
    claim = CLAIMS[name]
    numbers = [float(m) for m in re.findall(r"\d+(?:\.\d+)?(?:e-?\d+)?", claim.text)]
    percents = [float(m) / 100 for m in re.findall(r"(\d+(?:\.\d+)?)%", claim.text)]
    assert any(v == pytest.approx(claim.claimed, rel=1e-12) for v in numbers + percents)


def test_a_bound_looser_than_a_decade_over_its_claim_is_refused():
    with pytest.raises(ValueError, match="small margin"):
        dataclasses.replace(claims.YIELD_STRESS, bound=1e-2)
