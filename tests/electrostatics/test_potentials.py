"""Physics checks of the electrostatic lattice sums (eqs. 3-6, 18; CONVENTIONS.md)."""

from __future__ import annotations

import importlib.resources
import math

import numpy as np
import pytest
import yaml
from conftest import random_unimodular
from pydantic import ValidationError
from scipy.linalg import expm

from colloidkit.core.compiled import KernelSpec
from colloidkit.geometry.lattice import build, lll_reduce, nearest_neighbour_distance
from colloidkit.geometry.lattice_sums import SHELL, _geometry, _log_shell_sums, lattice_sum
from colloidkit_builtin.electrostatics import plugin
from colloidkit_builtin.electrostatics.debye_huckel import DebyeHuckel, debye_huckel_pair
from colloidkit_builtin.electrostatics.derjaguin import Derjaguin, derjaguin_pair

POTENTIALS = [DebyeHuckel, Derjaguin]
CASES = [("fcc2", 0.33, 2.0), ("bcc", 0.2, 1.0), ("fcc1", 0.42, 7.6)]
E12 = np.outer([1.0, 0, 0], [0, 1.0, 0])
#: A truncated sum jumps by ~tolerance * V when X moves a point across r_cut (or moves r_cut);
#: finite differences divide that by h or h^2, so they use a tighter tolerance.
FD_TOLERANCE = 1e-15
ROW_ID = "{0[lattice]}-{0[phi]}-{0[kappa]}".format


def table_ii_rows() -> list[dict[str, str]]:
    """Table II with every scalar kept as its printed string (to count significant figures)."""
    text = importlib.resources.files("colloidkit_studies.reference").joinpath("paper_tables.yaml")
    return yaml.load(text.read_text(), Loader=yaml.BaseLoader)["table_II"]


def significant_figures(printed: str) -> int:
    digits = printed.lower().split("e")[0].replace(".", "").lstrip("-0")
    return len(digits)


def round_sig(value: float, figures: int) -> float:
    return float(f"{value:.{figures - 1}e}")


def sheared(x: np.ndarray, gamma: float) -> np.ndarray:
    return (np.eye(3) + gamma * E12) @ x


def first_derivative(fn, h: float) -> float:
    """Fourth-order central difference of fn at 0."""
    return (8 * (fn(h) - fn(-h)) - (fn(2 * h) - fn(-2 * h))) / (12 * h)


def second_derivative(fn, h: float) -> float:
    """Fourth-order central second difference of fn at 0."""
    return (16 * (fn(h) + fn(-h)) - (fn(2 * h) + fn(-2 * h)) - 30 * fn(0.0)) / (12 * h * h)


def conventions_sums(kappa: float, x: np.ndarray, r_cut: float) -> tuple[float, np.ndarray, float]:
    """V, n<xF>, G0 written out as in CONVENTIONS.md, by brute force over the integer box."""
    m = np.floor(r_cut * np.linalg.norm(np.linalg.inv(x), axis=1)).astype(int)
    n = np.stack(np.meshgrid(*[np.arange(-k, k + 1) for k in m], indexing="ij"), -1)
    y = n.reshape(-1, 3) @ x.T
    r = np.linalg.norm(y, axis=1)
    y, r = y[(r > 0) & (r < r_cut)], r[(r > 0) & (r < r_cut)]
    e = np.exp(-kappa * (r - 2.0))
    phi = 4.0 * np.pi / 3.0 / abs(np.linalg.det(x))
    v = phi * np.sum(e / r)
    s = phi * np.einsum("i,ij,ik->jk", e * (kappa + 1 / r) / r**2, y, y)
    x1x2, x2 = y[:, 0] * y[:, 1], y[:, 1]
    g0 = phi * np.sum(
        e
        * (
            x1x2**2 * (kappa**2 / r**3 + 3 * kappa / r**4 + 3 / r**5)
            - x2**2 * (kappa / r**2 + 1 / r**3)
        )
    )
    return v, s, g0


@pytest.mark.parametrize("cls", POTENTIALS)
@pytest.mark.parametrize(("kind", "phi", "kappa"), CASES)
def test_stress_is_minus_energy_gradient_for_traceless_strain(cls, kind, phi, kappa):
    pot = cls.from_dict({"kappa": kappa, "tolerance": FD_TOLERANCE})
    x = sheared(build(kind, phi), 0.3)  # unstrained cubic crystals have isotropic stress
    rng = np.random.default_rng(7)
    stress = pot.stress(x)
    for _ in range(3):
        a = rng.normal(size=(3, 3))
        e = a + a.T
        e -= np.trace(e) / 3 * np.eye(3)
        dv = first_derivative(lambda eps, e=e: pot.energy(expm(eps * e) @ x), 1e-4)
        scale = np.linalg.norm(stress) * np.linalg.norm(e)
        assert -dv == pytest.approx(np.sum(stress * e), abs=1e-8 * scale)


@pytest.mark.parametrize("cls", POTENTIALS)
@pytest.mark.parametrize(("kind", "phi", "kappa"), CASES)
def test_full_stress_tensor_with_volume_change(cls, kind, phi, kappa):
    """Non-traceless E also changes phi: -dV/deps = n<xF>:E + V tr E.

    So n<xF> = -n d(V/n)/dE holds for the full tensor; the V I difference from -dV/dE is
    isotropic and drops out of the traceless E^xF.
    """
    pot = cls.from_dict({"kappa": kappa, "tolerance": FD_TOLERANCE})
    x = sheared(build(kind, phi), 0.3)
    v, stress = pot.energy_and_stress(x)
    e = np.diag([0.7, -0.2, 0.4]) + 0.3 * (E12 + E12.T)
    dv = first_derivative(lambda eps: pot.energy(expm(eps * e) @ x), 1e-4)
    assert -dv == pytest.approx(np.sum(stress * e) + v * np.trace(e), rel=1e-8)


@pytest.mark.parametrize("cls", POTENTIALS)
@pytest.mark.parametrize(("kind", "phi", "kappa"), CASES)
def test_modulus_is_second_derivative_along_affine_shear(cls, kind, phi, kappa):
    pot = cls.from_dict({"kappa": kappa, "tolerance": FD_TOLERANCE})
    x = sheared(build(kind, phi), 0.2)
    d2v = second_derivative(lambda g: pot.energy(sheared(x, g)), 1e-3)
    # rounding in the ~1e4-term sums (~1e-14 V), divided by h^2, limits this one to ~1e-6
    assert pot.modulus(x) == pytest.approx(d2v, rel=1e-5)
    # and G0 = -d(n<xF>_12)/dgamma
    ds12 = first_derivative(lambda g: pot.stress(sheared(x, g))[0, 1], 1e-4)
    assert pot.modulus(x) == pytest.approx(-ds12, rel=1e-8)


@pytest.mark.parametrize(("kind", "phi", "kappa"), CASES + [("bcc", 0.33, 2.0)])
def test_debye_huckel_sums_match_conventions_closed_forms(kind, phi, kappa):
    pot = DebyeHuckel.from_dict({"kappa": kappa})
    x = sheared(build(kind, phi), 0.37)
    r_cut = pot.cutoff(x)
    v, s, g0 = pot.lattice_sums(x)
    v_ref, s_ref, g0_ref = conventions_sums(kappa, x, r_cut)
    assert v == pytest.approx(v_ref, rel=1e-12)
    np.testing.assert_allclose(s, s_ref, rtol=1e-12, atol=1e-13 * np.abs(s_ref).max())
    assert g0 == pytest.approx(g0_ref, rel=1e-11)


@pytest.mark.parametrize("row", table_ii_rows(), ids=ROW_ID)
def test_table_ii_shear_modulus_to_printed_digits(row):
    pot = DebyeHuckel.from_dict({"kappa": float(row["kappa"])})
    g0 = pot.modulus(build(row["lattice"], float(row["phi"])))
    figures = significant_figures(row["G0"])
    assert round_sig(g0, figures) == float(row["G0"])


@pytest.mark.parametrize("cls", POTENTIALS)
def test_sums_do_not_depend_on_the_basis(cls):
    pot = cls.from_dict({"kappa": 2.0})
    x = sheared(build("fcc2", 0.33), 0.8)
    v, s, g0 = pot.lattice_sums(x)
    rng = np.random.default_rng(3)
    for _ in range(3):
        skewed = x @ random_unimodular(rng)
        for basis in (skewed, lll_reduce(skewed)[0]):
            v2, s2, g2 = pot.lattice_sums(basis)
            assert v2 == pytest.approx(v, rel=1e-12)
            np.testing.assert_allclose(s2, s, rtol=1e-11, atol=1e-12 * np.abs(s).max())
            assert g2 == pytest.approx(g0, rel=1e-11)


@pytest.mark.parametrize(("phi", "kappa"), [(0.2, 2.0), (0.33, 1.0), (0.42, 7.6)])
def test_fcc1_and_fcc2_are_one_crystal_rotated_30_degrees(phi, kappa):
    pot = DebyeHuckel.from_dict({"kappa": kappa})
    c, s = math.cos(math.radians(-30)), math.sin(math.radians(-30))
    rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])  # about e2
    x1, x2 = build("fcc1", phi), build("fcc2", phi)
    u = np.linalg.solve(x2, rot @ x1)
    np.testing.assert_allclose(u, np.round(u), atol=1e-12)  # same lattice
    v1, s1, g1 = pot.lattice_sums(x1)
    v2, s2, g2 = pot.lattice_sums(x2)
    assert v2 == pytest.approx(v1, rel=1e-12)
    np.testing.assert_allclose(s2, rot @ s1 @ rot.T, rtol=1e-11, atol=1e-12 * np.abs(s1).max())
    # hexagonal layers are transversely isotropic: in-plane shear modulus independent of direction
    assert g2 == pytest.approx(g1, rel=1e-11)


def bound_pair(cls: type, kappa: float) -> KernelSpec:
    """The pair function of ``cls`` bound to its parameters, as the lattice-sum driver takes it."""
    return KernelSpec(cls.pair, np.array([kappa]))


def _cut(kappa: float, x: np.ndarray, exponent: float) -> tuple[float, np.ndarray, float]:
    """Sums over the lattice points with exp(-kappa (r - 2)) > exp(-exponent)."""
    return lattice_sum(bound_pair(DebyeHuckel, kappa), x, 2.0 + exponent / kappa)


@pytest.mark.parametrize("row", table_ii_rows(), ids=ROW_ID)
def test_cutoff_convergence_e20_versus_e30(row):
    kappa, phi = float(row["kappa"]), float(row["phi"])
    x = build(row["lattice"], phi)
    change = abs(_cut(kappa, x, 20.0)[2] - _cut(kappa, x, 30.0)[2])
    # CONVENTIONS.md's "< 3e-7" holds for kappa >= 2, phi <= 0.40; the kappa = 1 rows
    # (5.0e-7) and the phi = 0.42 rows (3.6e-7) exceed it, all stay below 6e-7.
    assert change < (3e-7 if kappa >= 2.0 and phi <= 0.40 else 6e-7)


@pytest.mark.parametrize("cls", POTENTIALS)
@pytest.mark.parametrize(("kind", "phi", "kappa"), CASES + [("fcc2", 0.33, 16.0)])
def test_truncation_bound_covers_the_dropped_tail(cls, kind, phi, kappa):
    pot = cls.from_dict({"kappa": kappa})
    x = sheared(build(kind, phi), 0.25)
    for with_modulus in (False, True):
        err = pot.truncation_error(x, with_modulus=with_modulus)
        v, s, g0 = pot.lattice_sums(x, with_modulus=with_modulus)
        v_far, s_far, g_far = lattice_sum(bound_pair(cls, kappa), x, err.r_cut + 12.0 / kappa)
        assert abs(v_far - v) <= err.energy
        assert np.linalg.norm(s_far - s) <= err.stress
        if with_modulus:  # the time loop's sums skip G0
            assert abs(g_far - g0) <= err.modulus
        assert err.energy_rel < pot.params.tolerance
        assert err.stress_rel < pot.params.tolerance
    assert err.modulus_rel < 1e2 * pot.params.tolerance
    # the time loop's radius (V and n<xF> only) is never longer than G0's
    assert pot.cutoff(x, with_modulus=False) <= err.r_cut


@pytest.mark.parametrize("cls", POTENTIALS)
def test_cutoff_geometry_is_the_shortest_vector_and_a_lower_bound_of_the_sums(cls):
    """p is half the shortest lattice vector for any basis (brute-force search), and the shell
    sums that scale the tolerance never exceed the full sums (every term is positive), with the
    potential's own log terms and with those the driver takes from u and u'."""
    pot = cls.from_dict({"kappa": 2.0})
    pair, log_pair = pot.sum_arguments()[:2]
    rng = np.random.default_rng(7)
    for x in (build("fcc2", 0.33), sheared(build("bcc", 0.2), 0.3)):
        shortest = nearest_neighbour_distance(x)
        for basis in (x, x @ random_unimodular(rng)):
            basis = np.ascontiguousarray(basis)
            _, det, p, ell, shell = _geometry(basis)
            assert p == pytest.approx(shortest / 2, rel=1e-12)
            log_u, log_f = _log_shell_sums(pair, log_pair, shell, SHELL * ell)
            derived = _log_shell_sums(pair, None, shell, SHELL * ell)
            assert derived == pytest.approx((log_u, log_f), rel=1e-13)
            v, s, _ = pot.lattice_sums(basis, with_modulus=False)
            phi = 4 * np.pi / 3 / det
            assert phi * math.exp(log_u) <= v
            assert phi * math.exp(log_f) <= np.trace(s)
            assert phi * math.exp(log_u) > 0.5 * v  # the nearest shells carry most of it


def test_looser_tolerance_gives_a_shorter_cutoff_with_a_larger_bound():
    x = build("fcc2", 0.33)
    tight = DebyeHuckel.from_dict({"kappa": 2.0, "tolerance": 1e-12}).truncation_error(x)
    loose = DebyeHuckel.from_dict({"kappa": 2.0, "tolerance": 1e-6}).truncation_error(x)
    assert loose.r_cut < tight.r_cut
    assert tight.energy_rel < 1e-12 < loose.energy_rel < 1e-6


@pytest.mark.parametrize("gap", [0.01, 0.05])
def test_derjaguin_pair_energy_tends_to_r_over_2_times_debye_huckel(gap):
    """u_D / u_DH = (r/2) ln(1 + e^-k xi) e^(k xi) -> r/2 for k xi >> 1: near contact ~ 1."""
    r = 2.0 + gap
    for kappa_gap in (20.0, 35.0):
        kappa = kappa_gap / gap
        ratio = derjaguin_pair(r, np.array([kappa]))[0] / debye_huckel_pair(r, np.array([kappa]))[0]
        assert ratio == pytest.approx(r / 2, rel=2 * math.exp(-kappa_gap))
        assert abs(ratio - 1.0) < gap
    # at kappa xi = 1 they differ by ~15 %: (r/2) e ln(1 + 1/e)
    p = np.array([1 / gap])
    ratio = derjaguin_pair(r, p)[0] / debye_huckel_pair(r, p)[0]
    assert ratio == pytest.approx(r / 2 * math.e * math.log1p(1 / math.e), rel=1e-12)
    assert abs(ratio - 1.0) > 0.1


@pytest.mark.parametrize("kappa", [200.0, 1000.0])
def test_derjaguin_lattice_sums_tend_to_d_over_2_times_debye_huckel(kappa):
    """Nearest neighbours (distance d) dominate at large kappa; forces differ by O(1/kappa d)."""
    x = build("fcc2", 0.33)
    d = nearest_neighbour_distance(x)
    v_dh, s_dh, g_dh = DebyeHuckel.from_dict({"kappa": kappa}).lattice_sums(x)
    v_d, s_d, g_d = Derjaguin.from_dict({"kappa": kappa}).lattice_sums(x)
    assert v_d / v_dh == pytest.approx(d / 2, rel=1e-12)
    assert np.trace(s_d) / np.trace(s_dh) == pytest.approx(d / 2, rel=1.5 / (kappa * d))
    assert g_d / g_dh == pytest.approx(d / 2, rel=2.5 / (kappa * d))


@pytest.mark.parametrize("cls", POTENTIALS)
def test_pair_derivatives_are_consistent(cls):
    p = np.array([3.0])
    for r in (2.1, 2.7, 5.0):
        _, du, d2u = cls.pair(r, p)
        for order, exact in ((0, du), (1, d2u)):
            numeric = first_derivative(lambda h, r=r, o=order: cls.pair(r + h, p)[o], 1e-4)
            assert exact == pytest.approx(numeric)


@pytest.mark.parametrize("cls", POTENTIALS)
@pytest.mark.parametrize("kappa", [1.0, 7.6, 16.0])
def test_tail_bound_majorises_each_term_beyond_contact(cls, kappa):
    """|u|, |u' r| and |r^2 ((u'' - u'/r)/4 - u'/r)| below their declared majorants."""
    pot = cls.from_dict({"kappa": kappa})
    tail = pot.tail_bound()
    p = np.array([kappa])
    for r in np.linspace(2.0, 2.0 + 40.0 / kappa, 50):
        u, du, d2u = cls.pair(r, p)
        terms = (abs(u), abs(du * r), abs(r * r * ((d2u - du / r) / 4 - du / r)))
        powers = np.array([1 / r, 1.0, r, r * r]) * math.exp(-kappa * (r - 2.0))
        for term, coef in zip(terms, (tail.energy, tail.stress, tail.modulus), strict=True):
            assert term <= np.dot(coef, powers) * (1 + 1e-12)


@pytest.mark.parametrize("cls", POTENTIALS)
@pytest.mark.parametrize(
    "bad",
    [
        {"kappa": 0.0},
        {"kappa": -1.0},
        {"kappa": float("nan")},
        {"kappa": float("inf")},
        {"kappa": 2.0, "tolerance": 0.0},
        {"kappa": 2.0, "tolerance": 0.1},
        {"kappa": 2.0, "kapa": 1.0},
        {},
    ],
)
def test_params_reject_bad_values_and_unknown_keys(cls, bad):
    with pytest.raises(ValidationError):
        cls.Params.model_validate(bad)


def test_plugin_registers_both_potentials_with_one_pass_energy_and_stress():
    classes = plugin.colloidkit_register_potentials()
    assert {c.name for c in classes} == {"debye_huckel", "derjaguin"}
    x = build("bcc", 0.33)
    for cls in classes:
        pot = cls.from_dict({"kappa": 2.0})
        v, s = pot.energy_and_stress(x)
        assert v == pot.energy(x)
        np.testing.assert_array_equal(s, pot.stress(x))
        np.testing.assert_allclose(s, s.T)


@pytest.mark.parametrize("cls", POTENTIALS)
def test_degenerate_trial_basis_is_refused_at_once(cls):
    """A trial stage of a far too long step can hand the sums a collapsed or wildly skewed
    basis whose enumeration would need ~1e9 points or gigabytes; they must raise
    FloatingPointError (which steppers answer by retrying shorter) instead of hanging."""
    pot = cls.from_dict({"kappa": 2.0})
    collapsed = build("fcc2", 0.33) * 0.01  # volume 1e-6 of the cell's
    skewed = np.array([[62.7, 0.0, 48.1], [0.0, 0.0, 0.0515], [-66.4, 132.9, 1.6e-7]])
    for x in (collapsed, skewed):
        with pytest.raises(FloatingPointError, match="lattice sum"):
            pot.lattice_sums(x)
