"""Accuracy claims printed in the documentation, and the bound the tests enforce for each.

One place for every number a document claims and a test checks: a test asserts
``measured <= claim.bound`` (the claimed accuracy plus a small stated margin, never more), and
``tests/test_claims.py`` checks that each claim is still printed, word for word, where
``doc`` says. Changing a claim means changing it here and in the document together.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Claim:
    doc: str  # the document stating it, relative to the repository root
    text: str  # the words that state it (whitespace-insensitive)
    claimed: float  # the accuracy claimed there
    bound: float  # what the tests assert: claimed plus the margin in ``margin``
    margin: str  # why the bound is not the claimed number itself

    def __post_init__(self) -> None:
        if not 0.0 < self.claimed <= self.bound <= 10.0 * self.claimed:  # at most a decade
            raise ValueError(f"{self.text!r}: the bound must be the claim plus a small margin")


#: Ewald splitting independence of the grand mobility, fcc1 at phi = 0.33, one particle
#: (measured 3.1e-13; relative to sqrt(M0_ii M0_jj)).
EWALD_SPLITTING = Claim("README.md", "Ewald splitting independence (3e-13)", 3e-13, 1e-12,
                        "round-off of the tol = 1e-13 sums varies with the xi set")
#: The same for the triclinic three-particle cell (measured 1.7e-15).
EWALD_SPLITTING_TRICLINIC = Claim(
    "docs/ewald.md", "Triclinic N = 3 cell, ξ ∈ {0.15 … 0.45}: 1.7e-15.", 1.7e-15, 1e-14,
    "a few ulps of the largest entry")
#: R_TE of primitive and conventional cells (measured 1.41e-13 fcc, 7.4e-14 bcc, relative to
#: the largest entry); the same bound holds the fcc1/fcc2 30-degree rotation (measured 1.3e-15).
PRIMITIVE_CONVENTIONAL = Claim("README.md", "primitive vs conventional cells (≤ 1.4e-13)",
                               1.4e-13, 5e-13, "round-off of the Ewald sums at ewald_tol 1e-12")
#: Hydrodynamics-free static yield stresses against CONVENTIONS.md's quasi-static values
#: (measured <= 0.058% at rel_tol 2e-3, whose bracket half-width is 0.1%).
YIELD_STRESS = Claim("README.md", "static yield stresses (20 rows, ≤ 0.06%)", 6e-4, 1e-3,
                     "the bisection's bracket half-width at rel_tol 2e-3")
#: High-shear viscosity of full SD against Table II's eta_inf.
ETA_INF = Claim("README.md", "High-shear viscosity of full SD within 2% of Table II", 0.02,
                0.02, "none")
