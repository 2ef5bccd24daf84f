"""`colloidkit export`: the particles of a run with several per cell, as extended XYZ and GSD,
read back; the one-particle export is what it was."""

import itertools
import re
import subprocess
import sys

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from colloidkit.cli import cli
from colloidkit.io.export import export_gsd, export_xyz, hoomd_frame, wrapped_fractions

RUN = ["configs/fcc2_dilute.yaml", "--set", "flow.shear_rate=1", "--set", "run.max_cycles=2",
       "--quiet"]
PARTICLES = ["--set", "constraint.kind=free", "--set", "lattice.cells=[1,2,1]"]


def _run(out, *extra):
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    subprocess.run([sys.executable, "-c", "from colloidkit.cli import main; main()", "run",
                    *RUN, *extra, "--out", str(out)], cwd=root, check=True, capture_output=True,
                   timeout=600)
    return out


@pytest.fixture(scope="module")
def particle_run(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("runs") / "n2", *PARTICLES)


@pytest.fixture(scope="module")
def lattice_run(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("runs") / "n1")


def _series(run_dir, every):
    with h5py.File(run_dir / "timeseries.h5", "r") as h5:
        return {k: h5[k][::every] for k in ("X", "t", "strain", "positions") if k in h5}


def read_xyz(path):
    """Frames of an extended-XYZ file: (cell (columns), time, strain, positions (N, 3))."""
    lines = path.read_text().splitlines()
    frames, i = [], 0
    while i < len(lines):
        n, header, atoms = int(lines[i]), lines[i + 1], lines[i + 2:i + 2 + int(lines[i])]
        cell = np.array(re.search(r'Lattice="([^"]*)"', header)[1].split(), dtype=float)
        time, strain = (float(re.search(rf"\b{key}=(\S+)", header)[1])
                        for key in ("time", "strain"))
        assert 'pbc="T T T"' in header and all(a.split()[0] == "C" for a in atoms)
        pos = np.array([a.split()[1:] for a in atoms], dtype=float).reshape(n, 3)
        frames.append((cell.reshape(3, 3).T, time, strain, pos))
        i += 2 + n
    return frames


def test_xyz_of_a_particle_run_holds_the_particles_wrapped_into_each_frames_cell(particle_run):
    path = export_xyz(particle_run, every=7)
    stored = _series(particle_run, 7)
    frames = read_xyz(path)
    assert len(frames) == len(stored["t"]) > 2
    for (cell, t, g, pos), x, t0, g0, r in zip(frames, stored["X"], stored["t"],
                                               stored["strain"], stored["positions"],
                                               strict=True):
        assert np.allclose(cell, x, rtol=1e-9, atol=1e-9)  # 10 significant digits
        assert t == pytest.approx(t0, rel=1e-9, abs=1e-12)
        assert g == pytest.approx(g0, rel=1e-9, abs=1e-12)
        assert pos.shape == r.shape == (2, 3)
        f = np.linalg.solve(x, pos.T).T
        assert f.min() >= -1e-8 and f.max() < 1.0 + 1e-8  # inside the cell
        shift = f - np.linalg.solve(x, r.T).T  # the stored particle, moved by cell vectors
        assert np.abs(shift - np.round(shift)).max() <= 1e-8


def test_xyz_block_repeats_the_wrapped_cell(particle_run):
    frames = read_xyz(export_xyz(particle_run, block=2, every=40))
    stored = _series(particle_run, 40)
    for (cell, _, _, pos), x, r in zip(frames, stored["X"], stored["positions"], strict=True):
        assert np.allclose(cell, 2 * x, rtol=1e-9, atol=1e-9) and pos.shape == (16, 3)
        inside = wrapped_fractions(x, r) @ x.T
        copies = np.array(list(itertools.product(range(2), repeat=3)), dtype=float) @ x.T
        assert np.abs(pos - (copies[:, None] + inside[None]).reshape(-1, 3)).max() <= 1e-7


def test_ase_reads_the_particle_xyz(particle_run):
    ase_io = pytest.importorskip("ase.io")
    path = export_xyz(particle_run, every=7)
    stored = _series(particle_run, 7)
    atoms = ase_io.read(str(path), index=":")
    assert len(atoms) == len(stored["t"])
    for frame, x in zip(atoms, stored["X"], strict=True):
        assert np.allclose(np.array(frame.cell).T, x, atol=1e-8)
        assert len(frame) == 2 and frame.info["strain"] >= 0


def test_gsd_holds_the_cell_and_positions_in_hoomds_rotated_frame(particle_run):
    hoomd = pytest.importorskip("gsd.hoomd")
    path = export_gsd(particle_run, every=7)
    stored = _series(particle_run, 7)
    with hoomd.open(str(path), mode="r") as trajectory:
        assert len(trajectory) == len(stored["t"])
        for k, frame in enumerate(trajectory):
            x, r = stored["X"][k], stored["positions"][k]
            lx, ly, lz, xy, xz, yz = (float(v) for v in frame.configuration.box)
            box = np.array([[lx, xy * ly, xz * lz], [0.0, ly, yz * lz], [0.0, 0.0, lz]])
            q = np.asarray(frame.log["colloidkit/rotation"], dtype=float).reshape(3, 3)
            assert np.abs(q.T @ q - np.eye(3)).max() <= 1e-14 and np.linalg.det(q) > 0
            assert np.abs(q @ box - x).max() <= 1e-6  # the cell, float32 box
            local = np.asarray(frame.particles.position, dtype=float)
            assert np.abs(np.linalg.solve(box, local.T)).max() <= 0.5  # inside HOOMD's box
            lab = (local + box.sum(axis=1) / 2) @ q.T
            assert np.abs(lab - wrapped_fractions(x, r) @ x.T).max() <= 1e-6
            assert frame.configuration.step == 7 * k
            assert float(frame.log["colloidkit/time"][0]) == stored["t"][k]
            assert float(frame.log["colloidkit/strain"][0]) == stored["strain"][k]
            assert frame.particles.N == 2 and frame.particles.types == ["C"]
            assert np.all(frame.particles.diameter == 2.0)


def test_hoomd_frame_of_a_skewed_cell_is_upper_triangular_and_a_rotation():
    rng = np.random.default_rng(3)
    x = np.array([[3.0, 1.2, -0.7], [0.4, 2.5, 0.9], [-0.3, 0.6, 2.8]])
    r = rng.uniform(-5, 5, size=(6, 3))
    box, local, q = hoomd_frame(x, r)
    upper = np.array([[box[0], box[3] * box[1], box[4] * box[2]],
                      [0.0, box[1], box[5] * box[2]], [0.0, 0.0, box[2]]])
    assert np.abs(q @ upper - x).max() <= 1e-13 and min(box[:3]) > 0
    assert np.abs(np.linalg.solve(upper, local.T)).max() < 0.5
    back = (local + upper.sum(axis=1) / 2) @ q.T
    f = np.linalg.solve(x, (back - r).T)
    assert np.abs(f - np.round(f)).max() <= 1e-12


def test_gsd_without_the_package_fails_naming_the_extra(particle_run, monkeypatch):
    monkeypatch.setitem(sys.modules, "gsd", None)
    monkeypatch.setitem(sys.modules, "gsd.hoomd", None)
    out = CliRunner().invoke(cli, ["export", str(particle_run), "--format", "gsd"])
    assert out.exit_code == 2
    assert "pip install colloidkit[gsd]" in out.output
    assert not list(particle_run.glob(".trajectory.gsd.*"))  # no partial file left


def test_export_command_writes_both_formats(particle_run):
    pytest.importorskip("gsd.hoomd")
    runner = CliRunner()
    for fmt in ("xyz", "gsd"):
        out = runner.invoke(cli, ["export", str(particle_run), "--format", fmt])
        assert out.exit_code == 0, out.output
        assert (particle_run / f"trajectory.{fmt}").stat().st_size > 0


def _xyz_of_the_lattice_before_particles(lattices, times, strains, block):
    """The one-particle export as it was written before runs with several particles existed."""
    ints = np.array(list(itertools.product(range(block), repeat=3)), dtype=float)
    out = []
    for x, t, g in zip(lattices, times, strains, strict=True):
        pos = ints @ x.T
        cell = " ".join(f"{v:.10g}" for v in (block * x).T.ravel())
        out.append(f"{len(pos)}\n"
                   f'Lattice="{cell}" Properties=species:S:1:pos:R:3 time={t:.10g} '
                   f"strain={g:.10g} pbc=\"T T T\"\n")
        out.extend(f"C {p[0]:.8f} {p[1]:.8f} {p[2]:.8f}\n" for p in pos)
    return "".join(out)


@pytest.mark.parametrize("args, block, every", [([], 3, 10), (["--block", "2", "--every", "3"],
                                                              2, 3)])
def test_one_particle_export_is_unchanged(lattice_run, args, block, every):
    out = CliRunner().invoke(cli, ["export", str(lattice_run), *args])
    assert out.exit_code == 0, out.output
    stored = _series(lattice_run, every)
    assert "positions" not in stored
    expected = _xyz_of_the_lattice_before_particles(stored["X"], stored["t"], stored["strain"],
                                                    block)
    assert (lattice_run / "trajectory.xyz").read_text() == expected
