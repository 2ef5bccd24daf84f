"""Allowed lattice motions (paper eq. 13 and the variants of Sec. III C).

G = shear_rate e1 e2^T + relaxation(E^xF). The relaxation places components of the
electrostatic rate of strain E^xF (eq. 12) into G:

- ``base``: G11, G22, G33 = E^xF_11, E^xF_22, E^xF_33 and G32 = E^xF_23 (G23 = 0), eq. 13 literally.
- ``no_normal``: only G32 = E^xF_23 (layers cannot separate or breathe).
- ``rotating_layers``: base plus G13 = E^xF_13 and G31 = E^xF_31 (layers rotate about e2).
- ``free``: nothing (affine cell); the particles of a multi-particle cell move on their own.

Every variant is traceless (E^xF is) and leaves row 2 of G zero except G22, so layers normal to
e2 stay layers.

``sliding`` chooses how the lateral relaxation enters (a modelling choice, not a fit):
``literal`` (default, CONVENTIONS.md) puts E^xF_23 into G32 with G23 = 0, so the lattice's rate
of strain has E_23 = E^xF_23 / 2 and the walls carry a lateral stress; ``stress_free`` puts
2 E^xF_23 into G32, so E_23 = E^xF_23 and, with an isotropic resistance, the external stress
S_23 vanishes — the layers slide freely, as the normal components already do (S_11 etc.).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from colloidkit.core.interfaces import Constraint, Params


class ConstraintParams(Params):
    """How the lateral sliding G32 follows the electrostatic rate of strain."""

    sliding: Literal["literal", "stress_free"] = Field(
        "literal", description="literal: G32 = E^xF_23 (eq. 13); stress_free: G32 = 2 E^xF_23")


def _lateral(params: ConstraintParams) -> float:
    return 2.0 if params.sliding == "stress_free" else 1.0


class Base(Constraint):
    """Eq. 13: normal relaxations plus lateral sliding G32."""

    name = "base"
    Params = ConstraintParams
    default = True

    def relaxation(self, exf: np.ndarray) -> np.ndarray:
        g = np.zeros((3, 3))
        g[0, 0], g[1, 1], g[2, 2] = exf[0, 0], exf[1, 1], exf[2, 2]
        g[2, 1] = _lateral(self.params) * exf[1, 2]
        return g


class NoNormal(Constraint):
    """Only lateral sliding G32 = E^xF_23; the restricted ensemble of Sec. III C."""

    name = "no_normal"
    Params = ConstraintParams

    def relaxation(self, exf: np.ndarray) -> np.ndarray:
        g = np.zeros((3, 3))
        g[2, 1] = _lateral(self.params) * exf[1, 2]
        return g


class RotatingLayers(Constraint):
    """Base plus G13 = E^xF_13, G31 = E^xF_31: layers may rotate about the gradient axis."""

    name = "rotating_layers"
    Params = ConstraintParams

    def relaxation(self, exf: np.ndarray) -> np.ndarray:
        g = Base.relaxation(self, exf)
        g[0, 2] = exf[0, 2]
        g[2, 0] = exf[2, 0]
        return g


class Free(Constraint):
    """The cell follows the imposed shear affinely (G = shear_rate e1 e2^T) and relaxes nothing:
    with several particles per cell (``lattice.cells``, ``lattice.positions``) the particles
    themselves move, each as its forces and the N-body hydrodynamics make it; with one, the
    lattice deforms affinely. The other constraints stand in for walls and grain boundaries that
    let a one-particle lattice relax as a whole; ``free`` leaves that to the particles."""

    name = "free"

    def relaxation(self, exf: np.ndarray) -> np.ndarray:
        return np.zeros((3, 3))
