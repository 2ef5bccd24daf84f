"""Oriented lattices fcc111 and bcc110 (lattice.shear_angle): geometry, symmetry, periods, runs."""

import math

import numpy as np
import pytest

from colloidkit.config import ConfigError, parse_config
from colloidkit.engine.runner import run
from colloidkit.geometry import lattice as lat
from colloidkit.geometry.tensors import rotation_about_e2

PHI = 0.33
MIRROR_E3 = np.diag([1.0, 1.0, -1.0])
#: angle between the two <111> rows of a bcc (110) layer, degrees
BCC_ROWS = math.degrees(math.acos(1.0 / 3.0))
ANGLES = [0.0, 7.5, 10.0, 23.0, 30.0, 41.0, 90.0, -17.0]


def same_lattice(a: np.ndarray, b: np.ndarray) -> bool:
    """True when the columns of a and b span the same point set (unimodular integer change)."""
    coords = np.linalg.solve(a, b)
    return bool(np.allclose(coords, np.round(coords), atol=1e-9)
                and round(abs(np.linalg.det(np.round(coords)))) == 1)


def test_fcc111_at_0_and_30_degrees_is_fcc1_and_fcc2():
    assert np.array_equal(lat.build("fcc111", PHI, 0.0), lat.build("fcc1", PHI))
    assert same_lattice(lat.build("fcc111", PHI, 30.0), lat.build("fcc2", PHI))
    assert not same_lattice(lat.build("fcc111", PHI, -30.0), lat.build("fcc2", PHI))


@pytest.mark.parametrize("theta", ANGLES)
def test_fcc111_symmetry_is_120_periodic_with_mirror_about_30(theta):
    x = lat.build("fcc111", PHI, theta)
    assert same_lattice(lat.build("fcc111", PHI, theta + 120.0), x)
    assert same_lattice(lat.build("fcc111", PHI, 60.0 - theta), MIRROR_E3 @ x)
    # +60 turns the net onto itself but reverses the ABC stacking: the same lattice turned 180
    # degrees about e2, i.e. sheared the other way, which is a different scene
    plus60 = lat.build("fcc111", PHI, theta + 60.0)
    assert same_lattice(plus60, rotation_about_e2(math.pi) @ x)
    assert not same_lattice(plus60, x)


@pytest.mark.parametrize("theta", ANGLES)
def test_bcc110_symmetry_is_180_periodic_with_mirror_between_the_rows(theta):
    x = lat.build("bcc110", PHI, theta)
    assert same_lattice(lat.build("bcc110", PHI, theta + 180.0), x)
    assert not same_lattice(lat.build("bcc110", PHI, theta + 90.0), x)
    assert same_lattice(lat.build("bcc110", PHI, BCC_ROWS - theta), MIRROR_E3 @ x)
    assert not same_lattice(lat.build("bcc110", PHI, -theta), MIRROR_E3 @ x)


def test_bcc110_at_0_degrees_is_the_papers_bcc():
    assert np.array_equal(lat.build("bcc110", PHI, 0.0), lat.build("bcc", PHI))


@pytest.mark.parametrize("kind, base", [("fcc111", "fcc1"), ("bcc110", "bcc")])
@pytest.mark.parametrize("theta", ANGLES)
def test_rotation_keeps_volume_fraction_neighbours_and_layers(kind, base, theta):
    x, x0 = lat.build(kind, PHI, theta), lat.build(base, PHI)
    assert lat.volume_fraction(x) == pytest.approx(PHI, rel=1e-13)
    assert np.linalg.det(x) > 0
    d = lat.nearest_neighbour_distance(x0)
    assert lat.nearest_neighbour_distance(x) == pytest.approx(d, rel=1e-12)
    assert x[:, 0] == pytest.approx(d * np.array([math.cos(math.radians(theta)), 0.0,
                                                  math.sin(math.radians(theta))]))
    frame = lat.layer_frame(x)
    assert frame is not None
    in_plane, x3 = frame
    assert np.all(in_plane[1] == 0.0)
    assert x3[1] == pytest.approx(x0[1, 2], rel=1e-12)


@pytest.mark.parametrize("kind, theta, period", [
    ("fcc111", 0.0, math.sqrt(1.5)), ("fcc111", 30.0, 3 / math.sqrt(2)),
    ("fcc111", 90.0, 3 / math.sqrt(2)), ("bcc110", 0.0, math.sqrt(1.5)),
    ("bcc", 0.0, math.sqrt(1.5)), ("fcc2", 0.0, 3 / math.sqrt(2))])
def test_exact_averaging_period_is_the_strain_period(kind, theta, period):
    x = lat.build(kind, PHI, theta)
    assert lat.averaging_period(x) == (pytest.approx(period, rel=1e-12), True)
    assert lat.strain_period(x) == pytest.approx(period, rel=1e-12)


@pytest.mark.parametrize("kind", ["fcc111", "bcc110"])
def test_general_angle_has_a_nominal_period_of_the_row_closest_to_e1(kind):
    x = lat.build(kind, PHI, 10.0)
    assert lat.strain_period(x) is None
    d, h = lat.nearest_neighbour_distance(x), lat.layer_frame(x)[1][1]
    assert lat.averaging_period(x) == (pytest.approx(d * math.cos(math.radians(10.0)) / h), False)


def test_long_exact_period_is_replaced_by_a_nominal_one():
    # e1 along 2 x1 + x2 of the (111) net: exact after a vector of sqrt(7) d, nominal beyond 4 d
    theta = math.degrees(math.atan2(math.sqrt(3) / 2, 2.5))
    x = lat.build("fcc111", PHI, theta)
    d, h = lat.nearest_neighbour_distance(x), lat.layer_frame(x)[1][1]
    assert lat.averaging_period(x) == (pytest.approx(math.sqrt(7) * d / h), True)
    assert lat.averaging_period(x, max_length=2.0)[1] is False


def test_lattice_without_layers_has_no_averaging_period():
    c, s = math.cos(0.3), math.sin(0.3)
    tilted = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]) @ lat.build("fcc1", PHI)
    assert lat.averaging_period(tilted) is None


def test_build_rejects_an_angle_for_other_kinds_and_non_finite_angles():
    with pytest.raises(lat.LatticeError, match="only for kinds fcc111, bcc110"):
        lat.build("fcc2", PHI, 10.0)
    with pytest.raises(lat.LatticeError, match="finite"):
        lat.build("fcc111", PHI, math.inf)


@pytest.mark.parametrize("section, match", [
    ({"kind": "fcc2", "phi": PHI, "shear_angle": 10.0},
     r"lattice: 'shear_angle' is only for kinds fcc111, bcc110, not 'fcc2'"),
    ({"kind": "basis", "vectors": (3 * np.eye(3)).tolist(), "shear_angle": 5.0}, "only for kinds"),
    ({"kind": "fcc111", "phi": PHI, "shear_angle": math.nan}, "lattice.shear_angle: .*finite"),
    ({"kind": "bcc110", "phi": PHI, "shear_angle": -math.inf}, "lattice.shear_angle: .*finite"),
    ({"kind": "fcc111", "phi": PHI, "shear_angle": "ten"}, "lattice.shear_angle"),
])
def test_config_rejects_bad_shear_angles(base_config, builtin_registry, section, match):
    base_config["lattice"] = section
    with pytest.raises(ConfigError, match=match):
        parse_config(base_config, builtin_registry)


def test_config_builds_the_rotated_lattice_and_keeps_old_hashes(base_config, builtin_registry):
    plain = parse_config(base_config, builtin_registry)
    base_config["lattice"]["shear_angle"] = 0.0
    assert parse_config(base_config, builtin_registry).hash() == plain.hash()
    assert "shear_angle" not in plain.resolved()["lattice"]
    base_config["lattice"].update(kind="fcc111", shear_angle=12.5, perturbation=0.0)
    cfg = parse_config(base_config, builtin_registry)
    assert cfg.resolved()["lattice"]["shear_angle"] == 12.5
    assert np.array_equal(cfg.lattice.initial_basis(), lat.build("fcc111", 0.33, 12.5))


def _dilute(base_config, lattice: dict, max_cycles: int) -> dict:
    base_config["lattice"].update(lattice)
    base_config["hydrodynamics"] = {"kind": "dilute"}
    base_config["flow"] = {"mode": "rate", "shear_rate": 0.1}
    base_config["run"] = {"max_cycles": max_cycles}
    return base_config


def test_general_angle_runs_on_its_nominal_period(base_config, builtin_registry):
    cfg = parse_config(_dilute(base_config, {"kind": "fcc111", "shear_angle": 10.0}, 40),
                       builtin_registry)
    s = run(cfg, reg=builtin_registry).summary
    assert math.isfinite(s["shear_stress"]) and s["shear_stress"] > 0
    assert s["period_exact"] is False
    assert s["strain_period"] == pytest.approx(lat.averaging_period(cfg.lattice.initial_basis())[0])


def test_fcc111_at_30_degrees_runs_exactly_like_fcc2(base_config, builtin_registry):
    fcc2 = parse_config(_dilute(base_config, {"kind": "fcc2"}, 6), builtin_registry)
    turned = parse_config(_dilute(base_config, {"kind": "fcc111", "shear_angle": 30.0}, 6),
                          builtin_registry)
    a, b = run(fcc2, reg=builtin_registry).summary, run(turned, reg=builtin_registry).summary
    assert a["period_exact"] is b["period_exact"] is True
    assert b["shear_stress"] == pytest.approx(a["shear_stress"], rel=1e-6)


def test_mirror_angles_give_the_same_shear_stress(base_config, builtin_registry):
    stress = []
    for theta in (10.0, 50.0):
        lattice = {"kind": "fcc111", "shear_angle": theta, "perturbation": 0.0}
        cfg = parse_config(_dilute(base_config, lattice, 40), builtin_registry)
        stress.append(run(cfg, reg=builtin_registry).summary["shear_stress"])
    assert stress[1] == pytest.approx(stress[0], rel=1e-5)
