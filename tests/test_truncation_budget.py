"""The truncation part of the error budget: the potential's tail bound plus every parameter a
component declares in ``truncation_tolerances``, relative, on the stress-like averages only."""

import numpy as np
import pytest
from pydantic import Field

from colloidkit.analysis.uncertainty import STRESS_LIKE, truncation_budget
from colloidkit.core.interfaces import Hydrodynamics, Params
from colloidkit.geometry import lattice as lat


class _LooseParams(Params):
    """A tolerance the budget must count and one it must not."""

    sum_tol: float = Field(1e-3, gt=0.0)
    other: float = Field(0.5)


class _Loose(Hydrodynamics):
    name = "loose"
    Params = _LooseParams
    truncation_tolerances = ("sum_tol",)

    def resistance(self, lattice):
        return 2.0 * np.eye(5)


def _summary():
    return {"shear_stress": -2.0, "viscosity": 4.0, "shear_rate": 0.5}


def test_declared_tolerances_add_to_the_potentials_tail_bound(builtin_registry):
    potential = builtin_registry.get("potential", "debye_huckel").from_dict({"kappa": 2.0})
    x = lat.build("fcc2", 0.33)
    tail = potential.truncation_error(x).stress_rel
    budget = truncation_budget(_summary(), potential, _Loose(), x)
    assert budget["shear_stress"] == pytest.approx(2.0 * (tail + 1e-3), rel=1e-14)
    assert budget["viscosity"] == pytest.approx(4.0 * (tail + 1e-3), rel=1e-14)
    assert "shear_rate" not in STRESS_LIKE and budget["shear_rate"] == 0.0


@pytest.mark.parametrize("kind, declared", [("dilute", ()), ("far_field", ("ewald_tol",)),
                                            ("stokesian", ("ewald_tol",))])
def test_builtin_hydrodynamics_declare_their_ewald_tolerance(builtin_registry, kind, declared):
    cls = builtin_registry.get("hydrodynamics", kind)
    assert cls.truncation_tolerances == declared
    assert set(declared) <= set(cls.Params.model_fields)
