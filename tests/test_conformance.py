"""The conformance suite (``colloidkit.conformance``) passes on every built-in plugin
and on the example third-party plugin, and catches what it claims to catch."""

from __future__ import annotations

import numpy as np
import pytest

from colloidkit import conformance as testing
from colloidkit.core.interfaces import Constraint, Hydrodynamics, Potential
from colloidkit.geometry.lattice import build

#: Tight cutoffs: a truncated sum jumps by ~tolerance x V when a point crosses r_cut, and the
#: finite differences divide that by h^2.
FD_TOLERANCE = 1e-15
#: What each built-in constraint claims to set, G_ij = E^xF_kl (docs/conventions_reference.md);
#: G32 is scaled by the ``sliding`` option.
CONSTRAINT_CLAIMS = {
    "base": {(0, 0): (0, 0), (1, 1): (1, 1), (2, 2): (2, 2), (2, 1): (1, 2)},
    "no_normal": {(2, 1): (1, 2)},
    "rotating_layers": {(0, 0): (0, 0), (1, 1): (1, 1), (2, 2): (2, 2), (2, 1): (1, 2),
                        (0, 2): (0, 2), (2, 0): (2, 0)},
}


def _built(registry, kind: str, name: str, **params):
    return registry.get(kind, name).from_dict(params)


@pytest.mark.parametrize("name", ["debye_huckel", "derjaguin"])
@pytest.mark.parametrize("kappa", [1.0, 2.0, 7.6])
def test_builtin_potentials_conform(builtin_registry, name, kappa):
    testing.check_potential(_built(builtin_registry, "potential", name, kappa=kappa,
                                   tolerance=FD_TOLERANCE))


def test_every_builtin_potential_is_covered(builtin_registry):
    assert builtin_registry.names("potential") == ["debye_huckel", "derjaguin"]
    assert set(builtin_registry.names("constraint")) == {*CONSTRAINT_CLAIMS, "free"}
    assert builtin_registry.names("hydrodynamics") == ["dilute", "far_field", "stokesian"]


@pytest.mark.parametrize("name", ["dilute", "far_field", "stokesian"])
def test_builtin_hydrodynamics_conform(builtin_registry, name):
    testing.check_hydrodynamics(_built(builtin_registry, "hydrodynamics", name))


@pytest.mark.parametrize("name", ["far_field", "stokesian"])
def test_builtin_hydrodynamics_conform_at_high_phi(builtin_registry, name):
    hydro = _built(builtin_registry, "hydrodynamics", name)
    testing.check_hydrodynamics(hydro, testing.standard_lattices(phi=0.5))


@pytest.mark.parametrize("sliding, lateral", [("literal", 1.0), ("stress_free", 2.0)])
@pytest.mark.parametrize("name", sorted(CONSTRAINT_CLAIMS))
def test_builtin_constraints_conform_and_set_what_they_claim(builtin_registry, name, sliding,
                                                             lateral):
    claims = {**CONSTRAINT_CLAIMS[name], (2, 1): (1, 2, lateral)}
    testing.check_constraint(_built(builtin_registry, "constraint", name, sliding=sliding), claims)


def test_the_free_constraint_conforms_and_relaxes_nothing(builtin_registry):
    testing.check_constraint(_built(builtin_registry, "constraint", "free"), {})


@pytest.mark.parametrize("hamaker", [0.0, 0.3])
def test_example_dlvo_plugin_conforms(hamaker):
    dlvo = pytest.importorskip("colloidkit_dlvo.potential")
    testing.check_potential(dlvo.DLVO(dlvo.DLVO.Params(kappa=2.0, hamaker=hamaker,
                                                       tolerance=FD_TOLERANCE)))


def test_fcc1_rotated_by_minus_30_degrees_about_e2_is_fcc2_in_the_same_basis():
    x1, x2 = build("fcc1", 0.3), build("fcc2", 0.3)
    np.testing.assert_allclose(testing.FCC1_TO_FCC2 @ x1, x2, atol=1e-12)


# ---- the suite catches broken components ------------------------------------------------


class _WrongSignStress(Potential):
    """V correct, n<xF> with the wrong sign: a classic sign error."""

    name = "wrong_sign"

    def __init__(self, inner: Potential) -> None:
        super().__init__(inner.params)
        self.inner = inner

    def energy(self, lattice):
        return self.inner.energy(lattice)

    def stress(self, lattice):
        return -self.inner.stress(lattice)

    def modulus(self, lattice):
        return self.inner.modulus(lattice)


class _DoubledModulus(_WrongSignStress):
    """G0 computed for the symmetric-tensor component (twice the affine-shear value)."""

    name = "doubled_modulus"

    def stress(self, lattice):
        return self.inner.stress(lattice)

    def modulus(self, lattice):
        return 2.0 * self.inner.modulus(lattice)


def test_suite_catches_a_wrong_sign_stress_and_a_doubled_modulus(builtin_registry):
    dh = _built(builtin_registry, "potential", "debye_huckel", kappa=2.0, tolerance=FD_TOLERANCE)
    x = testing.standard_lattices()["fcc2-generic"]
    with pytest.raises(AssertionError, match="dV/d eps"):
        testing.check_stress_is_energy_derivative(_WrongSignStress(dh), x)
    with pytest.raises(AssertionError, match="G0 vs d2V"):
        testing.check_modulus(_DoubledModulus(dh), x)


class _Anisotropic(Hydrodynamics):
    """A resistance fixed in the lab frame: symmetric, >= 2 I, but not rotation covariant."""

    name = "anisotropic"
    constant = True

    def resistance(self, lattice):
        return np.diag([2.0, 3.0, 4.0, 5.0, 6.0])


def test_suite_catches_a_resistance_that_does_not_rotate():
    with pytest.raises(AssertionError, match="Q.R"):
        testing.check_fcc_rotation_hydrodynamics(_Anisotropic())


class _SlidesLayersApart(Constraint):
    """Sets G23, which would tilt the layers out of the planes normal to e2."""

    name = "slides_apart"

    def relaxation(self, exf):
        g = np.zeros((3, 3))
        g[1, 2] = exf[1, 2]
        return g


class _ChangesVolume(Constraint):
    name = "changes_volume"

    def relaxation(self, exf):
        return np.diag([exf[0, 0], 0.0, 0.0])


@pytest.mark.parametrize("cls, message", [(_SlidesLayersApart, "layers"),
                                          (_ChangesVolume, "volume")])
def test_suite_catches_constraints_breaking_layers_or_volume(cls, message):
    with pytest.raises(AssertionError, match=message):
        testing.check_constraint(cls())


def test_suite_catches_a_constraint_setting_more_than_it_claims(builtin_registry):
    rotating = _built(builtin_registry, "constraint", "rotating_layers")
    with pytest.raises(AssertionError, match="claimed"):
        testing.check_constraint(rotating, CONSTRAINT_CLAIMS["base"])
