"""Shared fixtures. Tests build their registry from the built-in plugin modules only, so plugins
installed elsewhere on the machine cannot change the outcome."""

from __future__ import annotations

import copy
import importlib

import numpy as np
import pytest

from colloidkit.core.registry import build_registry

BUILTIN_MODULES = {
    "colloidkit:electrostatics": "colloidkit_builtin.electrostatics.plugin",
    "colloidkit:hydrodynamics": "colloidkit_builtin.hydrodynamics.plugin",
    "colloidkit:constraints": "colloidkit_builtin.constraints.plugin",
    "colloidkit:integrators": "colloidkit.integrators.plugin",
}

BASE_CONFIG = {
    "lattice": {"kind": "fcc2", "phi": 0.33, "perturbation": 1e-3, "seed": 1},
    "potential": {"kind": "debye_huckel", "kappa": 2.0},
    "hydrodynamics": {"kind": "dilute"},
    "constraint": {"kind": "base"},
    "flow": {"mode": "rate", "shear_rate": 0.05},
    "integrator": {"kind": "auto", "rtol": 1e-7, "atol": 1e-10},
}


@pytest.fixture(scope="session")
def builtin_registry():
    return build_registry({k: importlib.import_module(v) for k, v in BUILTIN_MODULES.items()})


@pytest.fixture
def base_config():
    return copy.deepcopy(BASE_CONFIG)


def random_unimodular(rng: np.random.Generator, steps: int = 6) -> np.ndarray:
    """An integer matrix of determinant +-1 (another basis of the same lattice: X @ U)."""
    u = np.eye(3, dtype=np.int64)
    for _ in range(steps):
        i, j = rng.choice(3, size=2, replace=False)
        elementary = np.eye(3, dtype=np.int64)
        elementary[i, j] = rng.choice([-2, -1, 1, 2])
        u = u @ elementary
    assert abs(round(np.linalg.det(u))) == 1
    return u
