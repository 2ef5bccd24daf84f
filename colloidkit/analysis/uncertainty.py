"""The error budget of a run's averages: cycle spread, integration, truncated sums.

- ``cycle_spread``: standard error of the block averages at steady state (analysis.steady_state).
- ``integration``: |A(tol) - A(tol/10)| from a rerun at tolerances reduced tenfold, when
  ``run.error_estimate`` is true (an upper estimate of the error of A(tol)); absent otherwise.
- ``ensemble``: with ``run.ensemble: N``, the standard error of the mean over N runs started
  from different symmetry-breaking kicks; the summary's averages are then the ensemble means.
- ``truncation``: the lattice-sum tail bound of the potential (its own rigorous bound, relative)
  plus the parameters each component declares in ``truncation_tolerances`` (relative, e.g. an
  Ewald tolerance), applied to each average's magnitude.

``uncertainty`` in summary.json is the root-sum-square of the components present;
``uncertainty_components`` keeps them apart.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from colloidkit.model.summary import SUMMARY_KEYS

if TYPE_CHECKING:
    import numpy as np

    from colloidkit.core.interfaces import Hydrodynamics, Potential

#: Summary keys that are stresses or viscosities (truncation errors apply to them).
STRESS_LIKE = ("shear_stress", "viscosity", "viscosity_hydrodynamic", "viscosity_electrostatic",
               "N1", "N2", "work_rate", "dissipation_rate")


def truncation_budget(summary: dict, potential: Potential, hydrodynamics: Hydrodynamics,
                      lattice: np.ndarray) -> dict[str, float]:
    """Relative truncation bounds of the potential's lattice sum and of the tolerances the
    components declare (``truncation_tolerances``), applied to each stress-like average."""
    rel = 0.0
    bound = getattr(potential, "truncation_error", None)
    if bound is not None:
        rel += float(bound(lattice).stress_rel)
    for component in (potential, hydrodynamics):
        rel += sum(float(getattr(component.params, name))
                   for name in component.truncation_tolerances)
    return {k: abs(summary[k]) * rel if k in STRESS_LIKE and summary.get(k) is not None else 0.0
            for k in SUMMARY_KEYS}


def integration_budget(summary: dict, reference: dict) -> dict[str, float]:
    """|A - A_ref| for every summary key both runs have."""
    out = {}
    for k in SUMMARY_KEYS:
        a, b = summary.get(k), reference.get(k)
        out[k] = abs(a - b) if a is not None and b is not None else None
    return out


def combine(components: dict[str, dict[str, float | None]]) -> dict[str, float | None]:
    """Root-sum-square of the components, key by key (None if the spread is unknown)."""
    total: dict[str, float | None] = {}
    for k in SUMMARY_KEYS:
        parts = [c.get(k) for c in components.values()]
        total[k] = None if parts[0] is None else math.sqrt(sum(p * p for p in parts
                                                                if p is not None))
    return total


def ensemble_budget(summary: dict, members: list[dict]) -> dict[str, float | None]:
    """Replace the averages in ``summary`` by the mean over the flowing ``members`` and return
    the standard error of that mean, key by key."""
    import numpy as np

    out: dict[str, float | None] = {}
    for k in SUMMARY_KEYS:
        values = [m[k] for m in members if m.get("flowing") and m.get(k) is not None]
        if len(values) < 2:
            out[k] = None
            continue
        x = np.array(values, dtype=float)
        summary[k] = float(x.mean())
        out[k] = float(x.std(ddof=1) / np.sqrt(len(x)))
    return out
