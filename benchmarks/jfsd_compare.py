"""colloidkit's particle_motion beside jfsd (JAX Fast Stokesian Dynamics, PyPI ``jfsd``) on the
same static configuration: velocities, stresslets and cost per step.

Two steps, two environments (jfsd pins jax 0.4.17 and numpy < 2; it must not go into the main
environment):

    # 1. main environment: colloidkit's numbers -> an .npz
    python benchmarks/jfsd_compare.py reference --out /tmp/ck_ref.npz
    # 2. jfsd's own venv (python -m venv /tmp/jfsd_venv; pip install jfsd jaxlib==0.4.18
    #    "numpy<2" "ml-dtypes<0.5": plain ``pip install jfsd`` backtracks through every jaxlib,
    #    jax 0.4.17's own jaxlib is not on the index); jfsd reads its resistance tables from
    #    ./files/ResTable*.npy, which only its sdist ships (pip download jfsd==0.2.2 --no-binary
    #    :all:), so --files names that folder and the script runs jfsd from its parent
    /tmp/jfsd_venv/bin/python benchmarks/jfsd_compare.py jfsd --ref /tmp/ck_ref.npz \
        --files /tmp/jfsd_sdist/jfsd-0.2.2/files

Configuration: a cubic periodic box, side L, N = 32 (the 2x2x2 conventional fcc supercell),
phi = 0.33 (nearest neighbours at 2.62 a); "perfect" and "perturbed" (every particle moved by a
seeded Gaussian of rms 0.1 a per component). Two load cases, solved separately because the two
codes scale them differently: (F) seeded random forces (mean removed: both codes omit k = 0, a net
force per cell is balanced by a mean pressure gradient), no flow; (E) simple shear
u_inf = (y, 0, 0) (rate 1), no forces. Torque-free spheres in both.

Compared: colloidkit ``stokesian`` (far field + lubrication R2B - R2B_inf, r < 4 a) with jfsd
``hydrodynamic_interaction_flag = 2`` (SD: far field + lubrication, r < 3.99 a); colloidkit's
U = M_UF F (the force block of its Ewald grand mobility, no stresslet constraint) with jfsd's
``flag = 1`` (RPY). Units (found in jfsd's sources and checked by the fitted scale printed): a = 1,
and the isolated-sphere mobility is 1 (jfsd's m_self -> 1/a as xi -> 0), i.e. viscosity
1/(6 pi); colloidkit has viscosity 1. So U_ck = U_jfsd / (6 pi) under forces, U_ck = U_jfsd under
shear; S_ck = S_jfsd under forces, S_ck = 6 pi S_jfsd under shear. jfsd's stresslet 5-vector is
(Sxx, Sxy, Sxz, Syz, Syy); colloidkit's is on the orthonormal BASIS, converted to 3x3 here.

What jfsd is (from its sources, 0.2.2): Fiore & Swan's fast SD: the far-field grand mobility
(F, T, S; RPY level with the stresslet) applied matrix-free, wave space by spectral Ewald
(Lindbo & Tornberg Gaussian spreading on an FFT grid), real space minimum image only (it refuses
r_cut = sqrt(-ln tol)/xi > L/2, so small boxes need a large xi), lubrication from tabulated
two-sphere resistance functions for r < 3.99 a, solved by GMRES (tol 1e-5, restart 25) with a
sparse near-field preconditioner (CG, tol 1e-3); float32 unless jax_enable_x64; Brownian motion
optional (here T = 0). What it does not do, that colloidkit needs: no screened-Coulomb /
electrostatic lattice sums (pair forces are a high-exponent LJ, Asakura-Oosawa and a hard-sphere
step, all short-ranged with a cutoff); no controlled stress (shear rate only, steady or
oscillatory); no general triclinic cell (an orthorhombic box with a Lees-Edwards xy tilt only);
no N = 1 hydrodynamics in open boundaries; its resistance tables ship only in the sdist and are
read from ./files relative to the working directory.

Measured (2-core shared container, a background job on both cores; jfsd 0.2.2 with jax/jaxlib
0.4.18, xi 1.1, tol 1e-6; colloidkit ewald_tol 1e-8, lubrication cutoff 4):

* RPY (jfsd flag 1) vs colloidkit M_UF F: scale 18.8485 (6 pi = 18.8496), max deviation
  4.5e-4 of max |U|; 1.8e-4 at jfsd tol 1e-8, xi 1.2, float64: jfsd's Ewald error, colloidkit's
  is below 1e-8 (Hasimoto to round-off). float32 vs float64 changes nothing at this level.
* SD, forces: U scale 19.09-19.11 (1.3 % above 6 pi), deviation 3e-3; S scale 1.0075, 0.9-1.7e-2;
  Omega scale -21.3 (sign flipped, 13 % larger), deviation 3-5e-2.
* SD, shear: perturbed U scale 1.02, 7-9e-3; S scale 0.0529 (1/(6 pi) = 0.0531), 1.5e-4
  (perfect) / 0.9-1.2e-3 (perturbed); the perfect crystal has U = Omega = 0 by symmetry in
  colloidkit, jfsd gives max 1.4e-4 / 1.0e-4.
* A pair at 5 a pushed by +-x: periodic L = 40, jfsd U_1x 0.84566 = colloidkit 0.84566, but
  Omega_z -0.03290 against colloidkit +0.02978; in open boundaries jfsd gives +0.0300 (the rotlet
  sign). jfsd's periodic rotation-force coupling has the wrong sign (and its magnitude is off);
  through the torque-free constraint that also moves its SD velocities, which may be most of the
  1.3 % scale difference above.
* Cost per step at N = 32 on CPU (one XLA thread requested): jfsd SD 0.8-1.6 s/step with forces
  only, 2-4 s/step with shear (the box tilt rebuilds grid and closures every step); RPY
  0.14-0.25 s/step; colloidkit particle_motion 20-28 ms (far_field, stokesian). jfsd is built for
  GPUs and N >> 1000; at N = 32 on one core it is 30-200x slower than the dense path.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np
import timing

PHI = 0.33
FCC = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
SIXPI = 6.0 * math.pi
PAIR_BOX = 40.0


def configurations(m: int = 2, rms: float = 0.1, seed: int = 7) -> tuple[float, dict]:
    """(L, {name: positions (N, 3) in [0, L)}) of the m x m x m conventional fcc supercell."""
    n = 4 * m ** 3
    side = (n * 4.0 * math.pi / 3.0 / PHI) ** (1.0 / 3.0)
    copies = np.array([(i, j, k) for i in range(m) for j in range(m) for k in range(m)])
    perfect = side / m * (copies[:, None, :] + FCC[None, :, :]).reshape(-1, 3)
    perfect += side / (4 * m)  # off the box faces
    kick = rms * np.random.default_rng(seed).standard_normal(perfect.shape)
    return side, {"perfect": perfect % side, "perturbed": (perfect + kick) % side}


def per_call(fn, seconds: float = 1.0) -> float:
    """Median seconds per call over at least 5 calls and about ``seconds`` (``timing``)."""
    return timing.per_call(fn, seconds)


# ----------------------------------------------------------------------------- colloidkit side

def reference(out: str) -> None:
    """colloidkit's velocities and stresslets for every configuration and load case -> .npz."""
    for var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    from colloidkit.geometry.tensors import BASIS, VEC5
    from colloidkit_builtin.hydrodynamics.ewald import grand_mobility
    from colloidkit_builtin.hydrodynamics.stokesian import FarField, Stokesian

    side, confs = configurations()
    cell = side * np.eye(3)
    n = next(iter(confs.values())).shape[0]
    forces = np.random.default_rng(3).standard_normal((n, 3))
    forces -= forces.mean(axis=0)
    shear = np.zeros((3, 3))
    shear[0, 1] = 1.0
    e_shear = VEC5 @ (0.5 * (shear + shear.T)).ravel()
    models = {"stokesian": Stokesian(Stokesian.Params(ewald_tol=1e-8)),
              "far_field": FarField(FarField.Params(ewald_tol=1e-8))}
    data = {"side": side, "forces": forces, "shear_rate": 1.0}
    for name, pos in confs.items():
        data[f"{name}_positions"] = pos
        for model, hyd in models.items():
            for case, (f, e) in {"F": (forces, np.zeros(5)),
                                 "E": (np.zeros_like(forces), e_shear)}.items():
                u, om, s = hyd.particle_motion(cell, pos, f, e)
                data[f"{name}_{model}_{case}_U"] = u
                data[f"{name}_{model}_{case}_Omega"] = om
                data[f"{name}_{model}_{case}_S"] = np.einsum("nk,kij->nij", s, BASIS)
            data[f"{name}_{model}_ms"] = 1e3 * per_call(
                lambda hyd=hyd, pos=pos: hyd.particle_motion(cell, pos, forces, e_shear))
        mob = grand_mobility(cell, pos, 1e-8)
        uidx = np.array([11 * a + k for a in range(n) for k in range(3)])
        data[f"{name}_muf_F_U"] = (mob[np.ix_(uidx, uidx)] @ forces.ravel()).reshape(n, 3)
    # a pair in a large periodic box (sign check of the rotational coupling), jfsd units
    pair = np.array([[0.0, 0.0, 0.0], [0.0, 5.0, 0.0]])
    push = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    u, om, _ = models["stokesian"].particle_motion(PAIR_BOX * np.eye(3), pair, push, np.zeros(5))
    data["pair_U"], data["pair_Omega"] = SIXPI * u, SIXPI * om
    np.savez(out, **data)
    print(f"wrote {out}: N = {n}, L = {side:.4f} a, phi = {PHI}; colloidkit ms per "
          "particle_motion (forces + shear, one thread): " + ", ".join(
              f"{k[:-3]} {float(v):.2f}" for k, v in data.items() if k.endswith("_ms")))


# ----------------------------------------------------------------------------------- jfsd side

def run_jfsd(pos_centred, side, flag, forces, shear_rate, xi, tol, steps):
    """(velocities (N, 6), stresslets (N, 5) or None, seconds) of ``steps`` jfsd steps at T = 0
    from positions in [-L/2, L/2)^3; the returned motion is that of the first step."""
    from jfsd import main as jmain

    n = pos_centred.shape[0]
    args = dict(
        num_steps=steps, writing_period=1, time_step=1e-6, lx=side, ly=side, lz=side,
        num_particles=n, max_strain=0.5, temperature=0.0, particle_radius=1.0, ewald_xi=xi,
        error_tolerance=tol, interaction_strength=0.0, buoyancy_flag=0, interaction_cutoff=0.0,
        positions=pos_centred, seed_rfd=0, seed_ffwave=0, seed_ffreal=0, seed_nf=0,
        shear_rate_0=shear_rate, shear_frequency=0.0, output=None, store_stresslet=flag == 2,
        store_velocity=1, store_orientation=0,
        constant_applied_forces=forces if np.any(forces) else np.array([0]),
        constant_applied_torques=np.array([0]), hydrodynamic_interaction_flag=flag,
        boundary_flag=0, thermal_test_flag=0, friction_coefficient=0.0, friction_range=0.0)
    t0 = time.perf_counter()
    _traj, stress, vel, _ = jmain.main(**args)
    return (np.asarray(vel[0]), None if stress is None else np.asarray(stress[0]),
            time.perf_counter() - t0)


def jfsd_to_3x3(s5: np.ndarray) -> np.ndarray:
    """jfsd stresslets (N, 5) = (Sxx, Sxy, Sxz, Syz, Syy) as symmetric traceless (N, 3, 3)."""
    xx, xy, xz, yz, yy = s5.T
    out = np.empty((s5.shape[0], 3, 3))
    out[:, 0, 0], out[:, 1, 1], out[:, 2, 2] = xx, yy, -xx - yy
    out[:, 0, 1] = out[:, 1, 0] = xy
    out[:, 0, 2] = out[:, 2, 0] = xz
    out[:, 1, 2] = out[:, 2, 1] = yz
    return out


def fitted(ref: np.ndarray, got: np.ndarray) -> str:
    """"c <scale> err <e>": least-squares c with got ~ c ref and max |got - c ref| / max |c ref|;
    when ref vanishes (a symmetric configuration), "ck 0, jfsd max <max |got|>"."""
    if np.max(np.abs(ref)) < 1e-10:
        return f"ck 0, jfsd max {np.max(np.abs(got)):.1e}"
    c = float(np.sum(ref * got) / np.sum(ref * ref))
    return f"c {c:8.4f} err {np.max(np.abs(got - c * ref)) / np.max(np.abs(c * ref)):.2e}"


def pair_sign_check(ref: dict, tol: float) -> None:
    """Spheres at 0 and (0, 5, 0), pushed by +-x: Omega in open boundaries (jfsd) and in a periodic
    cube of side 40 (jfsd and colloidkit, in jfsd's units). The rotlet gives Omega_2 = +z
    F / (8 pi mu r^2) = +0.03 (mu = 1/(6 pi)) for the push on sphere 1 alone."""
    from jfsd import main as jmain

    pos = np.array([[0.0, 0.0, 0.0], [0.0, 5.0, 0.0]])
    for boundary, label in ((1, "open"), (0, f"periodic L={PAIR_BOX:g}")):
        args = dict(
            num_steps=1, writing_period=1, time_step=1e-6, lx=PAIR_BOX, ly=PAIR_BOX,
            lz=PAIR_BOX, num_particles=2, max_strain=0.5, temperature=0.0, particle_radius=1.0,
            ewald_xi=0.5, error_tolerance=tol, interaction_strength=0.0, buoyancy_flag=0,
            interaction_cutoff=0.0, positions=pos, seed_rfd=0, seed_ffwave=0, seed_ffreal=0,
            seed_nf=0, shear_rate_0=0.0, shear_frequency=0.0, output=None, store_stresslet=0,
            store_velocity=1, store_orientation=0,
            constant_applied_forces=np.array([[1.0, 0, 0], [-1.0, 0, 0]]),
            constant_applied_torques=np.array([0]), hydrodynamic_interaction_flag=2,
            boundary_flag=boundary, thermal_test_flag=0, friction_coefficient=0.0,
            friction_range=0.0)
        vel = np.asarray(jmain.main(**args)[2][0])
        print(f"  pair, {label:14s}: jfsd U_1x {vel[0, 0]:.5f}  Omega_1z {vel[0, 5]:+.5f}  "
              f"Omega_2z {vel[1, 5]:+.5f}")
    print(f"  pair, periodic, colloidkit:  U_1x {ref['pair_U'][0, 0]:.5f}  Omega_1z "
          f"{ref['pair_Omega'][0, 2]:+.5f}  Omega_2z {ref['pair_Omega'][1, 2]:+.5f}")


def compare(ref_path: str, files: str, xi: float, tol: float, x64: bool) -> None:
    """Run jfsd on the reference's configurations and print the differences and costs."""
    os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false "
                                       "intra_op_parallelism_threads=1")
    ref = dict(np.load(ref_path))
    os.chdir(os.path.dirname(os.path.abspath(files)))  # jfsd loads files/ResTable*.npy
    import jax
    import jfsd  # noqa: F401
    from jfsd import main as _jmain  # noqa: F401  (its import switches x64 off)
    jax.config.update("jax_enable_x64", bool(x64))
    from importlib.metadata import version

    side = float(ref["side"])
    forces = ref["forces"]
    n = forces.shape[0]
    print(f"jfsd {version('jfsd')} (jax {jax.__version__}, {jax.devices()[0].platform}, "
          f"{'float64' if x64 else 'float32, jfsd default'}), ewald_xi {xi}, error_tolerance "
          f"{tol:g}; N = {n}, L = {side:.4f}, phi = {PHI}")
    print("scale c: jfsd ~ c * colloidkit by least squares (expected: F-case U 6 pi = 18.85, "
          "S 1; E-case U 1, S 1/(6 pi) = 0.0531); err: max |jfsd - c ck| / max |c ck|")
    for name in ("perfect", "perturbed"):
        pos = ref[f"{name}_positions"] - side / 2.0
        for flag, model in ((2, "stokesian"), (1, "muf")):
            for case in ("F", "E") if flag == 2 else ("F",):
                f = forces if case == "F" else np.zeros_like(forces)
                rate = 0.0 if case == "F" else float(ref["shear_rate"])
                vel, s5, _ = run_jfsd(pos, side, flag, f, rate, xi, tol, 1)
                u_ck = ref[f"{name}_{model}_{case}_U"]
                line = f"  {name:9s} {'SD' if flag == 2 else 'RPY':3s} case {case}: U " \
                       + fitted(u_ck, vel[:, :3])
                if flag == 2:
                    line += " | Omega " + fitted(ref[f"{name}_{model}_{case}_Omega"], vel[:, 3:])
                    if s5 is not None:
                        line += " | S " + fitted(ref[f"{name}_{model}_{case}_S"], jfsd_to_3x3(s5))
                print(line)
    pair_sign_check(ref, tol)
    # cost per step: the difference of 1 + k and 1 steps (jfsd jit-compiles inside main on
    # every call; the difference removes the compile and set-up)
    print("cost per step, ms (jfsd: (t(1 + k steps) - t(1 step)) / k, k = 10; the first call "
          "in a process also compiles):")
    pos = ref["perturbed_positions"] - side / 2.0
    for flag, label in ((2, "SD"), (1, "RPY")):
        for rate, what in ((0.0, "forces"), (1.0, "forces + shear")):
            k = 10
            run_jfsd(pos, side, flag, forces, rate, xi, tol, 1)  # compile this variant
            t1 = run_jfsd(pos, side, flag, forces, rate, xi, tol, 1)[2]
            tk = run_jfsd(pos, side, flag, forces, rate, xi, tol, 1 + k)[2]
            print(f"  jfsd {label} {what:14s}: {(tk - t1) / k * 1e3:8.1f} ms/step (a 1-step "
                  f"call {t1:.1f} s)")
    for key in sorted(k for k in ref if k.endswith("_ms")):
        print(f"  colloidkit {key[:-3]}: {float(ref[key]):8.2f} ms/particle_motion")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("reference", help="colloidkit's numbers (main environment)")
    r.add_argument("--out", default="/tmp/ck_ref.npz")
    j = sub.add_parser("jfsd", help="jfsd beside them (jfsd's venv)")
    j.add_argument("--ref", default="/tmp/ck_ref.npz")
    j.add_argument("--files", default="/tmp/jfsd_sdist/jfsd-0.2.2/files")
    j.add_argument("--xi", type=float, default=1.1)
    j.add_argument("--tol", type=float, default=1e-6)
    j.add_argument("--x64", action="store_true", help="double precision (jfsd: single)")
    args = ap.parse_args()
    if args.cmd == "reference":
        reference(args.out)
    else:
        compare(args.ref, args.files, args.xi, args.tol, args.x64)


if __name__ == "__main__":
    sys.exit(main())
