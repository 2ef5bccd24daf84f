"""What the studies of ``colloidkit reproduce`` produce: comparison rows beside the paper's,
figures, flow curves inside sweeps and their critical values.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass
class Comparison:
    """One computed number set beside the paper's."""

    name: str
    computed: float | None
    paper: float | None
    uncertainty: float | None = None
    note: str = ""
    section: str = ""

    @property
    def rel_diff(self) -> float | None:
        if self.computed is None or not self.paper:
            return None
        return self.computed / self.paper - 1.0


@dataclass
class Figure:
    """One figure of the report: what it reproduces and where its PNG is."""

    label: str
    path: Path


@dataclass
class Report:
    rows: list[Comparison] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    tables: list[str] = field(default_factory=list)
    cpu_seconds: float = 0.0
    section: str = ""
    #: (study, wall seconds of this invocation) in the order run
    study_seconds: list[tuple[str, float]] = field(default_factory=list)

    def add(self, *args: Any, **kw: Any) -> None:
        self.rows.append(Comparison(*args, **kw, section=self.section))

    def extend(self, other: Report) -> None:
        """Append another study's rows, tables and figures (their sections kept)."""
        self.rows += other.rows
        self.tables += other.tables
        self.figures += other.figures


@dataclass
class Curve:
    """One flow curve inside a sweep: fixed dotted settings, flow mode and controlled values."""

    settings: dict[str, Any]
    mode: str
    controls: list[float]
    refine: bool = False
    results: list[dict] = field(default_factory=list)

    def matches(self, values: dict[str, Any]) -> bool:
        return values.get("flow.mode") == self.mode and all(
            values.get(k) == v for k, v in self.settings.items())


@dataclass(frozen=True)
class Critical:
    """Critical values of one controlled-rate curve (stresses, rates, viscosities).

    fcc2: the stress maximum (tau1, rate1) and the minimum after it (tau2, rate2); bcc, fcc1:
    start and end of shear thinning. ``*_halfwidth`` bound the rate (half the bracket of
    neighbouring grid points); ``*_sigma`` are the runs' one-sigma stress uncertainties.
    """

    tau1: float | None = None
    rate1: float | None = None
    tau2: float | None = None
    rate2: float | None = None
    eta_inf: float | None = None
    eta0: float | None = None
    rate1_halfwidth: float | None = None
    rate2_halfwidth: float | None = None
    tau1_sigma: float | None = None
    tau2_sigma: float | None = None
    note: str = ""


def critical_rows(report: Report, tag: str, c: Critical, row: dict, how: str) -> None:
    """tau1*, rate1*, tau2*, rate2* of one row beside Table II."""
    if c.tau1 is None:
        report.add(f"tau1* {tag}", None, row["tau1"], None, c.note)
        return
    for i in ("1", "2"):
        report.add(f"tau{i}* {tag}", getattr(c, f"tau{i}"), row[f"tau{i}"],
                   getattr(c, f"tau{i}_sigma"), f"{how}; {c.note}")
        report.add(f"rate{i}* {tag}", getattr(c, f"rate{i}"), row[f"rate{i}"],
                   getattr(c, f"rate{i}_halfwidth"),
                   how + ("; ± half the bracket of grid neighbours"
                          if getattr(c, f"rate{i}_halfwidth") is not None else ""))
