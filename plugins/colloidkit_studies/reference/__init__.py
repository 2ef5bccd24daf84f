"""The seed paper's numbers as data (for tests and reports; never used as results)."""

from __future__ import annotations

import functools
from importlib import resources

import yaml


@functools.cache
def paper_tables() -> dict:
    """Gray & Bonnecaze (1998) Tables I-V and text values, from ``paper_tables.yaml``."""
    text = resources.files(__package__).joinpath("paper_tables.yaml").read_text()
    return yaml.safe_load(text)


def table_ii_row(lattice: str, phi: float, kappa: float) -> dict:
    """The Table II row for a lattice, volume fraction and kappa."""
    for row in paper_tables()["table_II"]:
        if row["lattice"] == lattice and row["phi"] == phi and row["kappa"] == kappa:
            return row
    raise KeyError(f"no Table II row for {lattice} phi={phi} kappa={kappa}")
