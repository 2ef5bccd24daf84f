"""Structure of N-particle cells: S(k) Bragg peaks of a perfect supercell, S ~ 1 for random
positions, layers normal to e2, zero non-affine displacement of an affine trajectory, Steinhardt
q4, q6 and hexatic |psi6| of perfect crystals (freud), and the figures of a small run."""

import math

import numpy as np
import pytest
from click.testing import CliRunner

from colloidkit.analysis import structure as st
from colloidkit.cli import cli
from colloidkit.geometry import lattice as lat
from colloidkit.geometry import supercell as sc

PHI = 0.33


def _supercell(kind, cells, phi=PHI):
    prim = lat.build(kind, phi)
    x, r = sc.replicate(prim, np.zeros((1, 3)), cells)
    return prim, x, r


def _affine_trajectory(x0, r0, strains):
    """Cells F X0 re-based by LLL and positions F r0 wrapped into them: an affine trajectory."""
    cells, pos = [], []
    for g in strains:
        f = np.eye(3)
        f[0, 1] = g
        x = lat.lll_reduce(f @ x0)[0]
        cells.append(x)
        pos.append(sc.wrap_into_cell(x, r0 @ f.T))
    return np.array(pos), np.array(cells), np.asarray(strains, float)


def test_perfect_supercell_bragg_peaks_are_the_primitive_reciprocal_lattice_with_s_equal_n():
    prim, x, r = _supercell("fcc2", (2, 3, 3))
    k, m = st.reciprocal_vectors(x, st.default_kmax(x, len(r)))
    assert np.allclose(k, 2 * math.pi * m @ np.linalg.inv(x), atol=1e-12)
    s = st.structure_factor(r, k)
    mp = k @ prim / (2 * math.pi)
    primitive = np.all(np.abs(mp - np.round(mp)) < 1e-9, axis=1)
    assert 20 < primitive.sum() < len(k)
    assert np.allclose(s[primitive], len(r), rtol=1e-12)
    assert np.max(s[~primitive]) < 1e-20 * len(r)


def test_random_positions_give_s_about_one():
    _, x, _ = _supercell("fcc2", (2, 2, 3))
    r = np.random.default_rng(0).random((500, 3)) @ x.T
    k, _ = st.reciprocal_vectors(x, 6.0)
    s = st.structure_factor(r, k)
    assert len(k) > 400
    assert abs(s.mean() - 1.0) < 4.0 / math.sqrt(len(k))  # S of a random k ~ Exp(1)


@pytest.mark.parametrize(("cells", "layers"), [((1, 3, 1), 1), ((1, 1, 3), 3), ((2, 3, 2), 2)])
def test_fcc2_supercell_layers_normal_to_e2(cells, layers):
    """fcc2's x1, x2 lie in the (111) layer and x3 steps one layer up: a [1,3,1] supercell is a
    single layer of 3 particles per period, [1,1,3] the three ABC layers."""
    prim, x, r = _supercell("fcc2", cells)
    h = prim[1, 2]
    found = st.identify_layers(lat.lll_reduce(x)[0], r)
    assert len(found.count) == layers
    assert found.count.sum() == len(r)
    assert found.period == pytest.approx(layers * h, rel=1e-12)
    assert np.allclose(found.height, h * np.arange(layers), atol=1e-9)


def test_affine_trajectory_has_zero_layer_displacement():
    _, x0, r0 = _supercell("fcc2", (2, 2, 3))
    strains = np.linspace(0.0, 7.0, 141)  # steps of 0.05, through several re-basings
    pos, cells, g = _affine_trajectory(x0, r0, strains)
    assert np.abs(np.diff(pos, axis=0)).max() > 1.0  # the wrapping does jump
    motion = st.layer_motion(pos, cells, g)
    assert len(motion.layers.count) == 3
    assert np.abs(motion.displacement).max() < 1e-9


def test_scattering_pattern_of_an_affine_crystal_keeps_its_vectors_reciprocal():
    _, x0, r0 = _supercell("fcc2", (2, 2, 3))
    pos, cells, g = _affine_trajectory(x0, r0, np.linspace(0.0, 2.0, 21))
    for plane in st.PLANES:
        pat = st.scattering_pattern(pos, cells, g, plane=plane)
        assert pat.frames == 21 and pat.count == len(r0)
        assert pat.S.max() == pytest.approx(len(r0), rel=1e-9)  # spots that never dim
    first = st.scattering_pattern(pos, cells, g, frames=[0])
    assert np.all((np.abs(first.S) < 1e-9) | (np.abs(first.S - len(r0)) < 1e-9))
    with pytest.raises(ValueError, match="plane"):
        st.scattering_pattern(pos, cells, g, plane="gradient-vorticity")


def test_steinhardt_of_perfect_fcc_and_bcc():
    """fcc (12 nearest): q6 = 0.5745, q4 = 0.1909. bcc: q6 = 0.5107, q4 = 0.0364 with the 14
    neighbours of the first two shells (8 + 6), the literature's bcc values (Mickel et al. 2013);
    with the 8 nearest only, q6 = 0.6285, q4 = 0.5092."""
    pytest.importorskip("freud")
    _, x, r = _supercell("fcc2", (2, 2, 3))
    x = lat.lll_reduce(x)[0]  # a triclinic, re-based cell
    assert np.allclose(st.steinhardt(x, r, 6, 12), 0.57452, atol=1e-4)
    assert np.allclose(st.steinhardt(x, r, 4, 12), 0.19094, atol=1e-4)
    _, xb, rb = _supercell("bcc", (2, 2, 2))
    assert np.allclose(st.steinhardt(xb, rb, 6, 14), 0.51069, atol=1e-4)
    assert np.allclose(st.steinhardt(xb, rb, 4, 14), 0.03637, atol=1e-4)
    assert np.allclose(st.steinhardt(xb, rb, 6, 8), 0.62854, atol=1e-4)
    assert np.allclose(st.steinhardt(xb, rb, 4, 8), 0.50918, atol=1e-4)


def test_hexatic_of_perfect_hexagonal_layers_is_one():
    pytest.importorskip("freud")
    _, x, r = _supercell("fcc2", (2, 3, 3))
    layers = st.identify_layers(x, r)
    assert np.allclose(st.hexatic(x, r, layers), 1.0, atol=1e-6)
    r2 = r + np.random.default_rng(1).normal(scale=0.3, size=r.shape)
    assert np.all(st.hexatic(x, r2, layers) < 0.99)


@pytest.fixture(scope="module")
def particle_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("structure") / "run"
    args = ["run", "configs/fcc2_dilute.yaml", "--set", "constraint.kind=free",
            "--set", "lattice.cells=[1,3,2]", "--set", "flow.shear_rate=0.01",
            "--set", "run.max_cycles=2", "--out", str(out)]
    result = CliRunner().invoke(cli, args)
    assert result.exit_code == 0, result.output
    return out


def test_structure_figures_are_written_for_a_particle_run(particle_run):
    result = CliRunner().invoke(cli, ["plot", str(particle_run)])
    assert result.exit_code == 0, result.output
    names = ["scattering_flow_vorticity", "scattering_flow_gradient", "layer_motion"]
    try:
        import freud  # noqa: F401
        names.append("bond_order")
    except ImportError:
        pass
    for name in names:
        assert (particle_run / "figures" / f"{name}.png").stat().st_size > 0
        assert (particle_run / "figures" / f"{name}.csv").read_text().count("\n") > 2
