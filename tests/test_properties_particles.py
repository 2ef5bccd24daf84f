"""Static properties of several particles per cell (``lattice.cells``, ``lattice.positions``):
a crystal described by a supercell or a conventional cell has the statics of its primitive cell.
"""

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from colloidkit.analysis.sedimentation import high_frequency_resistance
from colloidkit.cli import cli
from colloidkit.config import parse_config
from colloidkit.core.interfaces import Potential
from colloidkit.geometry import lattice as lat
from colloidkit.geometry import supercell as sc
from colloidkit.workflows.properties import affine_modulus, static_properties
from colloidkit_builtin.electrostatics.debye_huckel import DebyeHuckel
from colloidkit_builtin.hydrodynamics.dilute import Dilute
from colloidkit_builtin.hydrodynamics.stokesian import FarField, Stokesian

ROOT = Path(__file__).resolve().parents[1]
FAR = FarField(FarField.Params(ewald_tol=1e-12))
FULL = Stokesian(Stokesian.Params(ewald_tol=1e-12))
DH = DebyeHuckel(DebyeHuckel.Params(kappa=2.0))
ONE = np.zeros((1, 3))
BCC = [[0.0, 0.0, 0.0], [0.5, 0.5, 0.5]]
FCC = [[0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]]


def _rel(a, b) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("model", [FAR, FULL, Dilute()], ids=["far_field", "stokesian", "dilute"])
def test_high_frequency_resistance_of_a_supercell_is_the_primitive_cells(model):
    """R_TE from the stresslets of 8 fixed particles of a 2x2x2 fcc2 cell, and of one at the
    origin, against the model's lattice R_TE (measured 1.5e-13 and 1e-17 with ewald_tol 1e-12)."""
    x = lat.build("fcc2", 0.33)
    r1 = model.resistance(x)
    assert _rel(high_frequency_resistance(model, x, ONE), r1) <= 1e-12
    assert _rel(high_frequency_resistance(model, *sc.replicate(x, ONE, (2, 2, 2))), r1) <= 1e-10


@pytest.mark.parametrize("kind", ["fcc2", "fcc1", "bcc", "sc"])
def test_affine_modulus_of_one_particle_is_the_lattice_modulus(kind):
    """The same pair terms and radius as ``modulus`` (measured <= 7e-15)."""
    x = lat.build(kind, 0.33)
    assert affine_modulus(DH, x, ONE) == pytest.approx(DH.modulus(x), rel=1e-8, abs=0)
    assert abs(affine_modulus(DH, x, ONE) / DH.modulus(x) - 1.0) <= 1e-12


@pytest.mark.parametrize("kind", ["fcc2", "fcc1", "bcc", "sc"])
@pytest.mark.parametrize("cells", [(2, 2, 2), (1, 2, 3)])
def test_affine_modulus_of_a_supercell_is_the_primitive_cells(kind, cells):
    """G0 is intensive: n1 n2 n3 copies of the cell under the same affine shear (measured
    <= 2.3e-12, the lattice sums' true truncation error at tolerance 1e-10)."""
    x = lat.build(kind, 0.33)
    assert affine_modulus(DH, *sc.replicate(x, ONE, cells)) == pytest.approx(
        DH.modulus(x), rel=1e-10, abs=0)


@pytest.mark.parametrize("kind, positions", [("bcc_cubic", BCC), ("fcc_cubic", FCC)])
def test_conventional_cubic_cells_have_the_modulus_of_the_primitive_cell(
        base_config, builtin_registry, kind, positions):
    """The cube with 2 (bcc) or 4 (fcc) particles, configured through lattice.positions, and
    the primitive cell of the same orientation: G0, V, n<xF>, phi agree."""
    base_config["constraint"] = {"kind": "free"}
    base_config["lattice"] = {"kind": kind, "phi": 0.33}
    one = static_properties(parse_config(base_config, builtin_registry), builtin_registry)
    base_config["lattice"] = {"kind": "basis", "phi": 0.33, "positions": positions,
                              "vectors": np.eye(3).tolist()}
    many = static_properties(parse_config(base_config, builtin_registry), builtin_registry)
    assert many["particles_per_cell"] == len(positions) and one["particles_per_cell"] == 1
    assert many["phi"] == pytest.approx(0.33, rel=1e-14)
    assert many["G0"] == pytest.approx(one["G0"], rel=1e-10)
    assert many["energy"] == pytest.approx(one["energy"], rel=1e-10)
    assert _rel(many["electrostatic_stress"], one["electrostatic_stress"]) <= 1e-10
    assert many["nearest_neighbour_distance"] == pytest.approx(
        one["nearest_neighbour_distance"], rel=1e-13)


class _NotAPairPotential(Potential):
    """Debye-Hueckel seen only through the Potential interface (no pair function)."""

    name = "not_a_pair"

    def energy(self, lattice):
        return DH.energy(lattice)

    def stress(self, lattice):
        return DH.stress(lattice)

    def modulus(self, lattice):
        return DH.modulus(lattice)

    def particle_forces(self, cell, positions):
        return DH.particle_forces(cell, positions)


def test_modulus_of_a_potential_without_pair_function_by_finite_differences():
    """Richardson-extrapolated central differences of n<xF>_12 (measured 1.8e-12 at fcc2 2x2x2)."""
    x = lat.build("fcc2", 0.33)
    g0 = affine_modulus(_NotAPairPotential(), *sc.replicate(x, ONE, (2, 2, 2)))
    assert g0 == pytest.approx(DH.modulus(x), rel=1e-8)


def test_supercell_statics_of_dilute_hydrodynamics(base_config, builtin_registry):
    """Dilute: R_TE = 2 (1 + 5 phi / 2) I from the stresslets, whatever N."""
    base_config["constraint"] = {"kind": "free"}
    base_config["lattice"]["cells"] = [1, 2, 2]
    props = static_properties(parse_config(base_config, builtin_registry), builtin_registry)
    assert props["particles_per_cell"] == 4
    assert _rel(props["resistance"], 2.0 * (1.0 + 2.5 * 0.33) * np.eye(5)) <= 1e-14
    assert props["viscosity_high_frequency"] == pytest.approx(1.0 + 2.5 * 0.33, rel=1e-14)
    assert props["relaxed_hessian_min_eigenvalue"] is None
    assert props["mechanically_stable"] is None and props["relaxed_hessian_generators"] is None


def test_properties_command_reports_the_particles_of_a_supercell():
    config = str(ROOT / "configs" / "fcc2_dilute.yaml")
    runner = CliRunner()
    one = runner.invoke(cli, ["properties", config, "--json"])
    many = runner.invoke(cli, ["properties", config, "--json", "--set", "lattice.cells=[2,2,2]",
                               "--set", "constraint.kind=free"])
    assert one.exit_code == 0, one.output
    assert many.exit_code == 0, many.output
    one, many = json.loads(one.output), json.loads(many.output)
    assert one["particles_per_cell"] == 1 and many["particles_per_cell"] == 8
    assert one["mechanically_stable"] is True and many["mechanically_stable"] is None
    assert many["relaxed_hessian_min_eigenvalue"] is None
    assert many["G0"] == pytest.approx(one["G0"], rel=1e-10)
    assert many["viscosity_high_frequency"] == pytest.approx(one["viscosity_high_frequency"],
                                                             rel=1e-14)
    assert many["basis"] == one["basis"] and many["averaging_cycle"] == one["averaging_cycle"]


def test_yield_stress_of_a_supercell_is_refused_with_a_message():
    config = str(ROOT / "configs" / "fcc2_dilute.yaml")
    result = CliRunner().invoke(cli, ["properties", config, "--yield-stress", "--set",
                                      "lattice.cells=[1,1,2]", "--set", "constraint.kind=free"])
    assert result.exit_code == 2
    assert "--yield-stress" in result.output and "lattice.cells" in result.output
