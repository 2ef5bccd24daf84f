"""Exact two-sphere resistance scalars: lubrication limits, far field, table accuracy, and the
22x22 pair resistance matrix (symmetry, positivity, agreement with an independent far-field
multipole calculation)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import zeta

from colloidkit.geometry.tensors import BASIS
from colloidkit_builtin.hydrodynamics.twosphere import (
    SCALAR_NAMES,
    asymptotic_scalars,
    pair_resistance_matrix,
    pair_resistance_matrix_nb,
    resistance_scalars,
    sphere_one_blocks_nb,
    table_metadata,
)
from colloidkit_builtin.hydrodynamics.twosphere import series as ser
from colloidkit_builtin.hydrodynamics.twosphere.asymptotic import CONTACT_CONSTANTS, LUBRICATION
from colloidkit_builtin.hydrodynamics.twosphere.table import TABLE_FILE, load_table

IX = {name: i for i, name in enumerate(SCALAR_NAMES)}
EXPECTED_NAMES = (
    "XA11 XA12 YA11 YA12 YB11 YB12 XC11 XC12 YC11 YC12 XG11 XG12 YG11 YG12 YH11 YH12 "
    "XM11 XM12 YM11 YM12 ZM11 ZM12"
).split()

# Bounds the shipped table must meet (the generator reports the measured figures).
CONVERGENCE_BOUND = 1e-4  # max |F_K - F_K/2| / max(|F|, 1) over the grid
INTERPOLATION_BOUND = 1e-8  # interpolated vs direct series, relative to max(|F|, 1)


@pytest.fixture(scope="module")
def remainder() -> np.ndarray:
    """Remainder coefficients of the shipped series (order in the table metadata)."""
    return ser.remainder_coefficients(load_table()["a"])


def direct(s: np.ndarray, r: np.ndarray) -> np.ndarray:
    return ser.series_scalars(np.asarray(s, dtype=float), r)


# --- table file --------------------------------------------------------------------------------


def test_scalar_names_in_kim_karrila_order():
    assert list(SCALAR_NAMES) == EXPECTED_NAMES
    assert table_metadata()["scalar_names"] == EXPECTED_NAMES


def test_table_file_is_small_and_reports_convergence_below_bound():
    assert TABLE_FILE.exists()
    assert TABLE_FILE.stat().st_size < 1_000_000
    meta = table_metadata()
    assert meta["series_order"] >= 300
    assert meta["convergence_order_compared"] == meta["series_order"] // 2
    assert meta["convergence_max_rel_change"] < CONVERGENCE_BOUND
    assert meta["convergence_max_rel_change_xi_ge_0.1"] < 1e-6
    assert meta["interpolation_max_rel_error"] < INTERPOLATION_BOUND
    assert "generator_version" in meta


def test_stored_coefficients_are_the_recurrence_coefficients():
    a = load_table()["a"]
    a40 = ser.t_coefficients(40)
    np.testing.assert_allclose(a[:, :41], a40, rtol=1e-12, atol=1e-14)


def test_isolated_sphere_limit():
    f = resistance_scalars(np.array([1e6]))[0]
    ones = [IX[n] for n in ("XA11", "YA11", "XC11", "YC11", "XM11", "YM11", "ZM11")]
    np.testing.assert_allclose(f[ones], 1.0, atol=1e-11)
    rest = [i for i in range(22) if i not in ones]
    assert np.max(np.abs(f[rest])) < 2e-6  # slowest: X^A_12 = -3/(2s)


# --- near contact ------------------------------------------------------------------------------


def test_leading_lubrication_terms_exact():
    """XA11 ~ 1/(4 xi) + (9/40) ln(1/xi), XM11 ~ (3/20)/xi + (27/200) ln(1/xi), etc.

    Fit F(xi) = c1/xi + c2 ln(1/xi) + c0 + c3 xi ln(1/xi) + c4 xi to the tabulated (series)
    values for 1e-6 <= xi <= 3e-3 and compare c1, c2, c3 with the exact rationals.
    """
    xi = (2.0 + np.logspace(-6, np.log10(3e-3), 60)) - 2.0
    f = resistance_scalars(2.0 + xi)
    lg = -np.log(xi)
    design = np.stack([1 / xi, lg, np.ones_like(xi), xi * lg, xi], axis=1)
    w = 1.0 / np.maximum(np.abs(f), 1.0)  # relative weighting
    for i, name in enumerate(SCALAR_NAMES):
        c, *_ = np.linalg.lstsq(design * w[:, i, None], f[:, i] * w[:, i], rcond=None)
        h1, h2, h3 = LUBRICATION[i]
        assert abs(c[0] - h1) < 1e-8, name
        assert abs(c[1] - h2) < 2e-5, name
        assert abs(c[3] - h3) < 2e-3, name
    # ratio form of the leading term
    x = 1e-6
    assert abs(x * resistance_scalars(2 + x)[0, IX["XA11"]] - 0.25) < 5e-6
    assert abs(x * resistance_scalars(2 + x)[0, IX["XM11"]] - 0.15) < 5e-6


def test_series_and_near_contact_form_agree_across_crossover(remainder):
    """The resummed series tends to the asymptotic form, difference O(xi) (no xi ln xi left)."""
    xi = (2.0 + np.array([1e-6, 1e-5, 1e-4, 1e-3, 1e-2])) - 2.0
    diff = np.abs(direct(2.0 + xi, remainder) - asymptotic_scalars(2.0 + xi)).max(axis=1)
    assert np.all(diff < 0.5 * xi + 1e-9)
    crossover = table_metadata()["crossover_xi"]
    d0 = np.abs(direct([2.0 + crossover], remainder) - asymptotic_scalars(2.0 + crossover))
    assert d0.max() < 1e-6


def test_xc_matches_jeffery_bispherical_sum():
    """X^C_11 = sinh³α Σ_odd csch³(nα), X^C_12 = -sinh³α Σ_even csch³(nα), cosh α = s/2."""
    s = np.array([2.001, 2.01, 2.1, 2.5, 3.0, 6.0])
    alpha = np.arccosh(s / 2.0)
    n = np.arange(1, 20001)[:, None]
    q = np.exp(-2.0 * alpha)  # sinh α / sinh nα = e^{-(n-1)α} (1 - q) / (1 - q^n)
    terms = (np.exp(-(n - 1) * alpha) * (1.0 - q) / (1.0 - q**n)) ** 3
    x11 = terms[0::2].sum(axis=0)
    x12 = -terms[1::2].sum(axis=0)
    f = resistance_scalars(s)
    np.testing.assert_allclose(f[:, IX["XC11"]], x11, atol=2e-5)
    np.testing.assert_allclose(f[:, IX["XC12"]], x12, atol=2e-5)
    # contact values: 7ζ(3)/8 and -ζ(3)/8
    f0 = asymptotic_scalars(2.0 + 1e-9)[0]
    assert abs(f0[IX["XC11"]] - 7 * zeta(3) / 8) < 2e-5
    assert abs(f0[IX["XC12"]] + zeta(3) / 8) < 2e-5


# --- far field ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "terms", "next_power"),
    [
        ("XA11", {2: 9 / 4, 4: 93 / 16}, 6),
        ("XA12", {1: -3 / 2, 3: -19 / 8}, 5),
        ("YA11", {2: 9 / 16}, 4),
        ("YA12", {1: -3 / 4, 3: -59 / 64}, 5),
        ("YB12", {2: 3 / 2}, 4),
        ("XC12", {3: -1.0}, 9),
        ("XC11", {6: 1.0, 8: 3.0}, 10),
        ("XG12", {2: -15 / 4}, 4),
        ("YC12", {3: 1 / 2}, 5),
        ("YH12", {3: 5 / 4}, 5),
        ("XM12", {3: 5.0}, 5),
        ("YM12", {3: -5 / 2}, 5),
        ("ZM12", {5: -2.0}, 7),
    ],
)
def test_far_field_expansion(name, terms, next_power):
    """Leading large-s terms (J&O f_k; X^A_12 = -3/(2s) is the Stokeslet, X^G_12 = -15/(4s²)
    the Faxén stresslet of a Stokeslet, X^C_12 = -1/s³ the rotlet)."""
    const = 1.0 if name in ("XA11", "YA11", "XC11") else 0.0
    for s in (30.0, 60.0):
        f = resistance_scalars(np.array([s]))[0, IX[name]]
        approx = const + sum(c / s**p for p, c in terms.items())
        assert abs(f - approx) < 100.0 / s**next_power, (name, s)


# Independent reference: Townsend & Wilson's mid-field values (different method, a Fortran
# twin-multipole code; Pecnut/stokesian-dynamics, find_resistance_scalars/
# scalars_general_resistance_midfield.txt, lambda = 1, s' = 4), same normalisation.
MIDFIELD_S4 = {
    "XA11": 1.16947014, "XA12": -0.427211856, "YA11": 1.04330302, "YA12": -0.204476858,
    "YB11": -0.02033142, "YB12": 0.0981522764, "XC11": 1.00029641, "XC12": -0.0156306964,
    "YC11": 1.00422573, "YC12": 0.00845802368, "XG11": 0.110027539, "XG12": -0.25539183,
    "YG11": 0.00356419012, "YG12": -0.0084855028, "YH11": -0.000331239739,
    "YH12": 0.0197006133, "XM11": 1.02060263, "XM12": 0.0742487908, "YM11": 1.00253634,
    "YM12": -0.0313561598, "ZM11": 1.00005024, "ZM12": -0.00195304646,
}


def test_matches_independent_midfield_values():
    f = resistance_scalars(np.array([4.0]))[0]
    for name, ref in MIDFIELD_S4.items():
        assert abs(f[IX[name]] - ref) < 2e-9 + 1e-7 * abs(ref), name


# --- table interpolation -----------------------------------------------------------------------


def test_interpolation_matches_direct_series_off_grid(remainder):
    rng = np.random.default_rng(7)
    xi = np.exp(rng.uniform(np.log(1.1e-6), np.log(17.9), 400))
    s = 2.0 + xi
    ref = direct(s, remainder)
    got = resistance_scalars(s)
    err = np.abs(got - ref) / np.maximum(np.abs(ref), 1.0)
    assert err.max() < INTERPOLATION_BOUND
    # the singular parts cancel exactly in the combinations that stay finite at contact
    comb_ref = ref[:, IX["XA11"]] + ref[:, IX["XA12"]]
    comb = got[:, IX["XA11"]] + got[:, IX["XA12"]]
    assert np.max(np.abs(comb - comb_ref)) < 1e-8


def test_contact_constants_literal_matches_table():
    np.testing.assert_allclose(CONTACT_CONSTANTS, load_table()["contact"], atol=1e-9)


def test_below_grid_uses_near_contact_form_and_above_uses_series(remainder):
    s = np.array([2.0 + 1e-8, 2.0 + 1e-7])
    np.testing.assert_allclose(resistance_scalars(s), asymptotic_scalars(s), rtol=1e-12, atol=1e-9)
    s = np.array([20.5, 35.0])
    np.testing.assert_allclose(resistance_scalars(s), direct(s, remainder), atol=1e-15)


def test_overlap_raises():
    with pytest.raises(ValueError):
        resistance_scalars(np.array([2.0]))
    with pytest.raises(ValueError):
        resistance_scalars(np.array([1.5, 3.0]))


# --- the pair resistance matrix ----------------------------------------------------------------


def _random_unit(rng: np.random.Generator) -> np.ndarray:
    d = rng.normal(size=3)
    return d / np.linalg.norm(d)


def test_pair_matrix_symmetric_positive_definite_from_near_contact_to_far():
    rng = np.random.default_rng(3)
    s_values = np.concatenate([2.0 + np.logspace(-4, np.log10(18.0), 60), [20.0]])
    for s in s_values:
        d = _random_unit(rng)
        r = pair_resistance_matrix(s * d)
        assert np.max(np.abs(r - r.T)) < 1e-12 * np.max(np.abs(r))
        assert np.linalg.eigvalsh(r).min() > 0.0, s


def test_numba_assembler_equals_reference():
    rng = np.random.default_rng(5)
    for s in (2.0005, 2.3, 4.0, 19.0, 45.0):
        rvec = s * _random_unit(rng)
        sc = resistance_scalars(np.array([s]))[0]
        np.testing.assert_allclose(
            pair_resistance_matrix_nb(rvec, sc), pair_resistance_matrix(rvec, sc),
            rtol=1e-12, atol=1e-12,
        )


def test_sphere_one_blocks_are_rows_of_the_pair_matrix():
    rng = np.random.default_rng(8)
    for s in (2.001, 2.7, 6.0):
        rvec = s * _random_unit(rng)
        sc = resistance_scalars(np.array([s]))[0]
        full = pair_resistance_matrix(rvec, sc)
        r11, r12 = sphere_one_blocks_nb(rvec, sc, False)
        np.testing.assert_allclose(r11, full[:11, :11], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(r12, full[:11, 11:], rtol=1e-12, atol=1e-12)
        both, zero = sphere_one_blocks_nb(rvec, sc, True)
        np.testing.assert_allclose(both, full[:11, :11] + full[:11, 11:], rtol=1e-12,
                                   atol=1e-12)
        assert not zero.any()


def test_pair_matrix_tends_to_single_sphere_blocks():
    r = pair_resistance_matrix(np.array([0.0, 0.0, 1e5]))
    single = np.diag([6 * np.pi] * 3 + [8 * np.pi] * 3 + [20 * np.pi / 3] * 5)
    np.testing.assert_allclose(r[:11, :11], single, atol=1e-8)
    np.testing.assert_allclose(r[11:, 11:], single, atol=1e-8)
    assert np.max(np.abs(r[:11, 11:])) < 1e-3  # Stokeslet coupling 6π·3/(2s)


def test_rigid_pair_motion_has_no_lubrication_singularity():
    """A rigidly rotating or translating pair has bounded dissipation as the gap closes, while
    squeezing motion diverges like 1/xi: checks that A, B, C singular parts are consistent."""
    d = np.array([0.48, -0.6, 0.64])
    om = np.array([0.3, -0.2, 0.9])
    diss_rigid, diss_squeeze = [], []
    for xi in (1e-3, 1e-5):
        s = 2.0 + xi
        r = pair_resistance_matrix(s * d)
        x1, x2 = -0.5 * s * d, 0.5 * s * d
        v = np.concatenate([np.cross(om, x1), om, np.zeros(5), np.cross(om, x2), om, np.zeros(5)])
        diss_rigid.append(v @ r @ v)
        sq = np.concatenate([d, np.zeros(8), -d, np.zeros(8)])
        diss_squeeze.append(sq @ r @ sq)
    assert abs(diss_rigid[1] - diss_rigid[0]) < 1e-2 * diss_rigid[0]
    assert diss_squeeze[1] / diss_squeeze[0] > 50.0


def _far_field_mobility(rvec: np.ndarray) -> np.ndarray:
    """Independent two-sphere FTS mobility (v = M f) from Stokes multipoles + Faxén laws.

    Each sphere's disturbance is the Stokeslet with its a²/6 ∇² term, the rotlet and the
    stresslet; the other sphere responds through U = (1 + ∇²/6)u, Ω = ½∇×u, E = sym ∇u
    (derivatives by central differences).  Exact to O(s^-3) in the couplings.
    """

    def field(y: np.ndarray, force: np.ndarray, torque: np.ndarray, st: np.ndarray) -> np.ndarray:
        r = np.linalg.norm(y)
        oseen = np.eye(3) / r + np.outer(y, y) / r**3
        lap = 2.0 * (np.eye(3) / r**3 - 3.0 * np.outer(y, y) / r**5)
        u = (oseen + lap / 6.0) @ force / (8 * np.pi)
        u += np.cross(torque, y) / (8 * np.pi * r**3)
        u += -3.0 / (8 * np.pi) * (y @ st @ y) * y / r**5
        return u

    pos = [np.zeros(3), np.asarray(rvec, dtype=float)]
    mob = np.zeros((22, 22))
    h, h2 = 1e-3, 1e-2
    for b in range(2):
        a = 1 - b
        for c in range(11):
            fv = np.zeros(11)
            fv[c] = 1.0
            force, torque = fv[:3], fv[3:6]
            st = -np.einsum("k,kij->ij", fv[6:], BASIS)  # f holds -S
            col = 11 * b + c
            mob[11 * b : 11 * b + 3, col] += force / (6 * np.pi)
            mob[11 * b + 3 : 11 * b + 6, col] += torque / (8 * np.pi)
            mob[11 * b + 6 : 11 * b + 11, col] += fv[6:] * 3 / (20 * np.pi)
            xa = pos[a]

            def u(x, b=b, force=force, torque=torque, st=st):
                return field(x - pos[b], force, torque, st)

            grad = np.zeros((3, 3))
            lap = -6.0 * u(xa)
            for j in range(3):
                e = np.zeros(3)
                e[j] = h
                grad[:, j] = (u(xa + e) - u(xa - e)) / (2 * h)
                e[j] = h2
                lap += u(xa + e) + u(xa - e)
            lap /= h2**2
            omega = 0.5 * np.array(
                [grad[2, 1] - grad[1, 2], grad[0, 2] - grad[2, 0], grad[1, 0] - grad[0, 1]]
            )
            strain = 0.5 * (grad + grad.T)
            mob[11 * a : 11 * a + 3, col] += u(xa) + lap / 6.0
            mob[11 * a + 3 : 11 * a + 6, col] += omega
            mob[11 * a + 6 : 11 * a + 11, col] += np.einsum("kij,ij->k", BASIS, strain)
    return mob


@pytest.mark.parametrize("s", [20.0, 40.0])
def test_pair_matrix_matches_independent_far_field_multipoles(s):
    """Every block, sign and transpose (B̃, G̃, H̃) against inverted Faxén mobility: the
    difference must be O(s^-4), while the couplings themselves are O(s^-1..s^-3)."""
    d = np.array([0.36, -0.48, 0.8])
    r_exact = pair_resistance_matrix(s * d)
    r_far = np.linalg.inv(_far_field_mobility(s * d))
    assert np.max(np.abs(r_exact - r_far)) < 40.0 / s**4
    assert np.max(np.abs(r_exact[:11, 11:])) > 10.0 / s  # the test has teeth
