"""Cost of one right-hand-side evaluation (``ParticleScene.state_instant``) against N, split into
forces / Ewald mobility (real, reciprocal, self) / lubrication / solve, for dilute, far_field and
stokesian, against the N = 1 ``Scene.instant`` of the same config measured in the same run; and
an estimate of where a particle-mesh (PME/SPME) reciprocal sum would overtake the direct one.

Scene: ``configs/fcc2_full.yaml`` (fcc (111) layers, phi = 0.33, kappa = 2, ewald_tol 1e-8,
lubrication cutoff 4) with ``constraint.kind=free`` and ``lattice.cells`` = [2,1,2] (N = 4),
[2,4,4] (N = 32), [3,6,6] (N = 108): for each N the most compact supercell of the fcc2 primitive
cell (largest inscribed sphere after LLL reduction; all three have the same shape, thickness
0.707 V^(1/3)). The initial state y is the one ``Simulation`` makes (LLL-reduced cell, the
config's seeded 0.001 a kick of every particle). N = 1 is the one-particle ``Scene`` (base
constraint) of the unmodified config and also the N = 1 ``ParticleScene`` (cells [1,1,1],
constraint free), which calls particle_motion with N = 1.

One core: NUMBA_NUM_THREADS = OMP_NUM_THREADS = OPENBLAS_NUM_THREADS = MKL_NUM_THREADS = 1 are
set before numpy/numba load. Each number is the median of repeated calls (at least 5, about
``--seconds`` each) after a warm-up call (numba compilation / cache load excluded).

    python benchmarks/bench_particle_scaling.py [--seconds 0.5] [--json out.json]

Measured (2-core shared container; a background job kept both cores busy through both runs, so
absolute times moved by up to 1.5x between runs and a part can read above its whole; the
numbers are of the second run, the first in brackets):

* baseline Scene.instant (N = 1): dilute 0.028, far_field 0.050, stokesian 0.096 (0.058) ms.
* full SD (stokesian) per evaluation: N = 4 0.76, N = 32 27.4 (40.8), N = 108 321 (506) ms, i.e.
  290x (710x) and 3400x (8800x) the baseline; far_field 18.2 (33.7) and 222 (397) ms; dilute
  2.0 and 12.6 ms (the force sum alone).
* exponents over N = 4..108: total 1.8-2.0 (SD, far field), 1.06 (dilute); Ewald 2.07-2.16;
  solve 2.0-2.4 (its N^3 not yet dominant at 108); forces 1.3-1.5; lubrication 1.2.
* target SD at N = 32 <= 20 ms: NOT met (27-41 ms). Shares at N = 32: Ewald mobility 72-77 %
  (of it the real-space pair sum 75-85 %), solve 7-8 %, forces 6 %, lubrication 1-2 %.
* (these runs used the N = 1 splitting for every N; several particles per cell now use
  ewald.XI_FACTOR_MANY = 1.2, measured on quiet cores: full SD at N = 32 17.1-17.4 ms against
  21.4-22.4 ms, docs/many_particles.md)
* the splitting: at N > 1 the default xi = sqrt(pi)/V^(1/3) (tuned on N = 1) puts too much work
  in real space (125 images per pair at s_r(1e-8) = 5.4, against 77 half-space wave vectors);
  xi = 1.2-1.4 x default cut real + reciprocal by 13-45 % at N = 32 and 36 % at N = 108.
* PME: at the default xi both sums cost a constant per pair (images and wave vectors per pair do
  not grow with N), the same O(N^2) as the dense matrix they fill; a mesh can only make the
  reciprocal part of a matvec cheaper, and 11N matvecs (one per column) cost 100-500x the
  direct fill here, so inside the dense route PME never pays. Matrix-free (PME + Krylov, as
  jfsd) against dense Ewald + dense solve: modelled crossover N* ~ 100-300 with optimistic
  constants (20 iterations, 8^3 spreading, 1 GFLOP/s); jfsd's measured CPU cost at N = 32 is
  ~10x that model (benchmarks/jfsd_compare.py), which moves N* to ~500-1000. At N <= 108 the
  direct k-space sum is 15-25 % of the Ewald time and not the thing to replace.
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402

import numpy as np  # noqa: E402
from timing import per_call  # noqa: E402

from colloidkit.config import load_config  # noqa: E402
from colloidkit.core.registry import registry  # noqa: E402
from colloidkit.engine.assembly import build_components, build_scene  # noqa: E402
from colloidkit.engine.simulation import Simulation  # noqa: E402
from colloidkit.geometry import lattice as lat  # noqa: E402
from colloidkit.geometry.tensors import VEC5  # noqa: E402
from colloidkit.model.particle_scene import ParticleScene  # noqa: E402
from colloidkit.model.scene import NQ  # noqa: E402
from colloidkit_builtin.hydrodynamics import ewald  # noqa: E402
from colloidkit_builtin.hydrodynamics._ewald_kernels import ewald_mobility  # noqa: E402
from colloidkit_builtin.hydrodynamics._ewald_real import add_real_pairs  # noqa: E402
from colloidkit_builtin.hydrodynamics._ewald_recip import add_recip_pairs  # noqa: E402
from colloidkit_builtin.hydrodynamics._ewald_self import self_block  # noqa: E402
from colloidkit_builtin.hydrodynamics.particle_kernels import (  # noqa: E402
    corrected_solve,
    mobility_solve,
)
from colloidkit_builtin.hydrodynamics.stokesian_kernels import lubrication_correction  # noqa: E402

CONFIG = "configs/fcc2_full.yaml"
CELLS = {1: [1, 1, 1], 4: [2, 1, 2], 32: [2, 4, 4], 108: [3, 6, 6]}
MODELS = ("dilute", "far_field", "stokesian")
TARGET_MS = 20.0  # full SD at N = 32, one core


def particle_state(n: int, kind: str):
    """(scene, y, cell, positions) of the N-particle fcc2 supercell with hydrodynamics ``kind``."""
    cfg = load_config(CONFIG, ["constraint.kind=free", f"lattice.cells={CELLS[n]}",
                               f"hydrodynamics.kind={kind}"])
    if n == 1:  # build_scene makes the one-particle Scene: the N = 1 ParticleScene by hand
        potential, hyd = build_components(cfg, registry())[:2]
        scene = ParticleScene(potential, hyd, float(cfg.flow.shear_rate), 1)
        y = np.concatenate([lat.lll_reduce(cfg.lattice.initial_basis())[0].ravel(),
                            np.zeros(NQ), np.zeros(3)])
    else:
        sim = Simulation(cfg)
        scene, y = sim.scene, np.concatenate([sim.x0.ravel(), np.zeros(NQ), sim.r0])
    cell = np.ascontiguousarray(y[:9].reshape(3, 3))
    pos = np.ascontiguousarray(y[9 + NQ:].reshape(-1, 3))
    return scene, y, cell, pos


def one_particle_baseline(kind: str, seconds: float) -> float:
    """ms of ``Scene.instant`` of the one-particle fcc2 config (base constraint) with ``kind``."""
    cfg = load_config(CONFIG, [f"hydrodynamics.kind={kind}"])
    scene, _ = build_scene(cfg)
    x = cfg.lattice.initial_basis()
    return per_call(lambda: scene.instant(x), seconds) * 1e3


def ewald_pieces(cell, pos, tol, seconds, xi_factor=1.0):
    """ms of the self block, the real-space pair sum and the reciprocal pair sum at splitting
    xi = xi_factor sqrt(pi)/V^(1/3), and their image/wave-vector counts."""
    s_r, s_k = ewald._cutoff_scales(tol)
    vol = abs(np.linalg.det(cell))
    inv = np.linalg.inv(cell)
    xi = xi_factor * math.sqrt(math.pi) / vol ** (1.0 / 3.0)
    rc, kc = s_r / xi, 2.0 * xi * s_k
    basis, bsym = ewald._BASIS, ewald._BSYM
    nn = 11 * pos.shape[0]
    out = np.zeros((nn, nn))
    t_self = per_call(lambda: self_block(cell, inv, vol, xi, rc, kc, basis, bsym), seconds)
    if pos.shape[0] == 1:
        return {"self": t_self * 1e3, "real": 0.0, "recip": 0.0, "xi": xi, "rc": rc, "kc": kc}
    t_real = per_call(lambda: add_real_pairs(cell, inv, pos, xi, rc, basis, out), seconds)
    t_recip = per_call(lambda: add_recip_pairs(cell, inv, vol, pos, xi, kc, basis, out), seconds)
    # counts: real images per pair (a sphere of radius rc, n = N/V) and half-space k vectors
    n_real = 4.0 * math.pi / 3.0 * rc ** 3 / vol
    n_k = 0.5 * vol * kc ** 3 / (6.0 * math.pi ** 2)
    return {"self": t_self * 1e3, "real": t_real * 1e3, "recip": t_recip * 1e3, "xi": xi,
            "rc": rc, "kc": kc, "images_per_pair": n_real, "half_k_vectors": n_k}


def measure(n: int, kind: str, seconds: float) -> dict:
    """ms of the full evaluation and of its parts for N particles and hydrodynamics ``kind``."""
    scene, y, cell, pos = particle_state(n, kind)
    hyd = scene.hydrodynamics
    row = {"N": n, "model": kind, "cells": CELLS[n]}
    row["total"] = per_call(lambda: scene.state_instant(y), seconds) * 1e3
    forces = np.ascontiguousarray(scene.potential.particle_forces(cell, pos)[1])
    row["forces"] = per_call(lambda: scene.potential.particle_forces(cell, pos), seconds) * 1e3
    e_inf = np.ascontiguousarray(VEC5 @ (0.5 * float(scene.control) * np.array(
        [[0, 1, 0], [1, 0, 0], [0, 0, 0]], dtype=float)).ravel())
    row["hydro"] = per_call(lambda: hyd.particle_motion(cell, pos, forces, e_inf), seconds) * 1e3
    if kind == "dilute":
        row.update(ewald=0.0, lubrication=0.0, solve=0.0)
    else:
        fixed = hyd._fixed
        eargs = fixed[1:6]
        row["ewald"] = per_call(lambda: ewald_mobility(cell, pos, *eargs), seconds) * 1e3
        mob = ewald_mobility(cell, pos, *eargs)
        if kind == "stokesian":
            largs = fixed[6:]
            row["lubrication"] = per_call(lambda: lubrication_correction(cell, pos, *largs),
                                          seconds) * 1e3
            corr = lubrication_correction(cell, pos, *largs)[0]
            row["solve"] = per_call(lambda: corrected_solve(mob, corr, forces, e_inf),
                                    seconds) * 1e3
        else:
            row["lubrication"] = 0.0
            row["solve"] = per_call(lambda: mobility_solve(mob, forces, e_inf), seconds) * 1e3
    row["other"] = row["total"] - row["forces"] - row["ewald"] - row["lubrication"] - row["solve"]
    if kind == "far_field":  # the Ewald sum is the same in both models: split it once
        row["ewald_parts"] = ewald_pieces(cell, pos, ewald.DEFAULT_TOL, seconds)
    return row


def exponent(ns, ts) -> float:
    """Least-squares slope of log t against log N."""
    return float(np.polyfit(np.log(ns), np.log(ts), 1)[0])


def fft_seconds(k: int, seconds: float) -> float:
    """Seconds of one forward + one inverse real 3-D FFT of a k^3 grid (numpy.fft)."""
    grid = np.random.default_rng(0).standard_normal((k, k, k))
    axes = (0, 1, 2)
    return per_call(lambda: np.fft.irfftn(np.fft.rfftn(grid), s=grid.shape, axes=axes), seconds)


def pme_estimate(rows: list[dict], seconds: float) -> dict:
    """Where a particle-mesh reciprocal sum would overtake the direct k-space sum.

    Measured here: the direct reciprocal and real pair sums per pair (they are O(N^2) at the
    default xi ~ V^(-1/3): the number of wave vectors and of images per pair is then independent
    of N), the dense solves (fitted c N^3) and numpy's FFT. Modelled (stated assumptions):

    (a) Dense route (today): the 11N x 11N matrix is needed for the solves, and the direct
        k-space sum fills its reciprocal part at c_k N^2. A mesh cannot fill a dense matrix
        cheaper: a matrix column is one PME matvec, so 11N matvecs = O(N^2 log N) > c_k N^2.
        PME never pays while the solve is dense.
    (b) Matrix-free route (PME + iterative solver, as Fiore & Swan's PSE / jfsd): per RHS
        evaluation n_it matvecs, each a spread + FFT + Green's-function + iFFT + interpolate
        on a grid of ~ (grid_per_a * L)^3 points, with an O(N) real-space part (xi fixed in
        units of a, cutoff ~ rc_a). Crossover N* where that equals the dense route's
        measured ewald + solve time.
    """
    far = sorted((r for r in rows if r["model"] == "far_field" and r["N"] > 1),
                 key=lambda r: r["N"])
    full = sorted((r for r in rows if r["model"] == "stokesian" and r["N"] > 1),
                  key=lambda r: r["N"])
    ns = np.array([r["N"] for r in far], dtype=float)
    pairs = ns * (ns - 1) / 2
    recip = np.array([r["ewald_parts"]["recip"] for r in far]) * 1e-3
    real = np.array([r["ewald_parts"]["real"] for r in far]) * 1e-3
    c_k = float(np.median(recip / pairs))
    c_r = float(np.median(real / pairs))
    solve = np.array([r["solve"] for r in full]) * 1e-3
    c_s = float(solve[-1] / ns[-1] ** 3)  # the largest N: the O(N^3) factorisation dominates
    lub = np.array([r["lubrication"] for r in full]) * 1e-3
    c_l = float(lub[-1] / ns[-1])  # lubrication is O(N) at fixed cutoff
    # matrix-free model: 11 components per particle spread/interpolated with P^3 support,
    # P = 8 (SPME spline order / Gaussian support for ~1e-6..1e-8), 4 flops each way, ~1 GFLOP/s
    # effective for the scattered spread (numba, one core); grid points per a: 2 (spacing a/2);
    # 11 + 11 FFTs (one per generalised component in and out; a real PSE code would use 3 force
    # + 6 dipole components); n_it = 20 Krylov iterations per solve; real-space part with
    # rc ~ 4.5 a at xi ~ 1.2/a: ~ 4 pi/3 * 4.5^3 * n neighbours, ~ 400 flops each (the 11x11
    # kernel) per matvec at 1 GFLOP/s.
    density = 0.33 / (4.0 * math.pi / 3.0)
    p_support, n_comp, n_it, flops = 8, 11, 20, 1e9
    neigh = 4.0 * math.pi / 3.0 * 4.5 ** 3 * density
    fft_cache: dict[int, float] = {}

    def matrix_free(n: float) -> float:
        side = (n / density) ** (1.0 / 3.0)
        k = 1 << max(3, math.ceil(math.log2(2.0 * side)))  # power of 2 >= 2 points per a
        if k not in fft_cache:
            fft_cache[k] = fft_seconds(k, seconds) if k <= 256 else (
                fft_seconds(256, seconds) * (k / 256) ** 3 * math.log(k) / math.log(256))
        spread = 2 * n * n_comp * p_support ** 3 * 4 / flops
        real_part = n * neigh * 400 / flops
        return n_it * (spread + n_comp * fft_cache[k] + real_part)

    def dense(n: float) -> float:
        return (c_k + c_r) * n * (n - 1) / 2 + c_s * n ** 3

    grid = [32, 108, 256, 500, 1000, 2000, 4000, 8000, 16000]
    table = [{"N": n, "dense_ms": dense(n) * 1e3, "matrix_free_ms": matrix_free(n) * 1e3}
             for n in grid]
    cross = next((t["N"] for t in table if t["matrix_free_ms"] < t["dense_ms"]), None)
    # the reciprocal share alone: a mesh reciprocal sum replacing only the direct k-space sum
    # inside the dense route costs 11N matvecs (one per column)
    mesh_fill = [{"N": n, "direct_recip_ms": c_k * n * (n - 1) / 2 * 1e3,
                  "mesh_columns_ms": 11 * n * (matrix_free(n) / n_it) * 1e3} for n in grid[:4]]
    return {"c_recip_per_pair_us": c_k * 1e6, "c_real_per_pair_us": c_r * 1e6,
            "c_solve_per_N3_ns": c_s * 1e9, "c_lub_per_N_us": c_l * 1e6,
            "assumptions": {"spread_support": p_support, "components": n_comp,
                            "krylov_iterations": n_it, "grid_points_per_a": 2,
                            "effective_flops": flops, "real_neighbours": neigh},
            "fft_ms": {str(k): v * 1e3 for k, v in sorted(fft_cache.items())},
            "dense_vs_matrix_free": table, "crossover_N": cross,
            "mesh_filling_the_dense_matrix": mesh_fill}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=0.5)
    ap.add_argument("--json", default=None, help="also write every number to this file")
    args = ap.parse_args()
    base = {kind: one_particle_baseline(kind, args.seconds) for kind in MODELS}
    rows = [measure(n, kind, args.seconds) for kind in MODELS for n in CELLS]
    print(f"{CONFIG} constraint free, phi 0.33 kappa 2, ewald_tol 1e-8, lubrication cutoff 4; "
          "one thread; ms per RHS evaluation (median)")
    print("baseline: one-particle Scene.instant, N = 1: "
          + ", ".join(f"{k} {v:.4f} ms" for k, v in base.items()))
    print("model     |   N | cells   |    total | ratio/base |   forces |   motion |    ewald |"
          "      lub |    solve |    other")
    print("  (motion = the whole particle_motion call, = ewald + lub + solve + its wrapper; "
          "other = total - forces - ewald - lub - solve: state_instant's own work)")
    for r in rows:
        ratio = r["total"] / base[r["model"]]
        print(f"{r['model']:9s} | {r['N']:3d} | {''.join(map(str, r['cells'])):7s} | "
              f"{r['total']:8.3f} | {ratio:10.1f} | {r['forces']:8.3f} | {r['hydro']:8.3f} | "
              f"{r['ewald']:8.3f} | "
              f"{r['lubrication']:8.3f} | {r['solve']:8.3f} | {r['other']:8.3f}")
    print("fitted exponent of t ~ N^p, log-log least squares over N >= 4:")
    fits = {}
    for kind in MODELS:
        sel = [r for r in rows if r["model"] == kind and r["N"] >= 4]
        ns = [r["N"] for r in sel]
        fits[kind] = {part: exponent(ns, [max(r[part], 1e-9) for r in sel])
                      for part in ("total", "forces", "ewald", "lubrication", "solve")
                      if all(r[part] > 0 for r in sel)}
        print(f"  {kind:9s} " + "  ".join(f"{k} {v:.2f}" for k, v in fits[kind].items()))
    sd32 = next(r for r in rows if r["model"] == "stokesian" and r["N"] == 32)
    verdict = "MET" if sd32["total"] <= TARGET_MS else "NOT met"
    print(f"target full SD at N = 32 <= {TARGET_MS:g} ms on one core: {sd32['total']:.2f} ms, "
          f"{verdict}; shares: " + ", ".join(
              f"{p} {100 * sd32[p] / sd32['total']:.0f}%"
              for p in ("forces", "ewald", "lubrication", "solve", "other")))
    print("Ewald parts (far_field rows; the same sum serves stokesian), ms:")
    print("    N |    self |    real |   recip | xi [1/a] | rc [a] | images/pair | half k-vecs")
    for r in rows:
        if r["model"] != "far_field":
            continue
        p = r["ewald_parts"]
        print(f"  {r['N']:3d} | {p['self']:7.4f} | {p['real']:7.3f} | {p['recip']:7.3f} | "
              f"{p['xi']:8.4f} | {p['rc']:6.2f} | {p.get('images_per_pair', 0):11.1f} | "
              f"{p.get('half_k_vectors', 0):11.1f}")
    # the splitting: result independent of xi, work moves between the two sums
    print("xi scan (ewald_tol 1e-8; ms of the real and reciprocal pair sums and their sum):")
    scan = []
    for n in (32, 108):
        _, _, cell, pos = particle_state(n, "far_field")
        for f in (0.7, 1.0, 1.2, 1.4, 1.6, 2.0):
            p = ewald_pieces(cell, pos, ewald.DEFAULT_TOL, args.seconds, f)
            scan.append({"N": n, "xi_factor": f, **p})
            print(f"  N = {n:3d}, xi = {f:.1f} sqrt(pi)/V^(1/3): real {p['real']:8.3f}  recip "
                  f"{p['recip']:8.3f}  sum {p['real'] + p['recip']:8.3f}")
    est = pme_estimate(rows, args.seconds)
    print("PME / matrix-free estimate (basis: pme_estimate docstring):")
    print(f"  direct k-space sum {est['c_recip_per_pair_us']:.2f} us/pair, real-space "
          f"{est['c_real_per_pair_us']:.2f} us/pair (both O(N^2) at the default xi); dense "
          f"solve {est['c_solve_per_N3_ns']:.2f} ns x N^3; lubrication "
          f"{est['c_lub_per_N_us']:.1f} us x N")
    print("  (a) filling the dense matrix's reciprocal part with a mesh (11N matvec columns):")
    for t in est["mesh_filling_the_dense_matrix"]:
        print(f"      N = {t['N']:5d}: direct {t['direct_recip_ms']:9.2f} ms, mesh "
              f"{t['mesh_columns_ms']:9.2f} ms")
    print("  (b) dense Ewald + dense solve vs matrix-free PME + 20 Krylov matvecs, ms:")
    for t in est["dense_vs_matrix_free"]:
        print(f"      N = {t['N']:5d}: dense {t['dense_ms']:10.1f}  matrix-free "
              f"{t['matrix_free_ms']:10.1f}")
    print(f"  crossover N* ~ {est['crossover_N']} (order of magnitude: the matrix-free constants "
          "are modelled, not measured)")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"baseline_ms": base, "rows": rows, "fits": fits, "xi_scan": scan,
                       "pme_estimate": est}, fh, indent=1)


if __name__ == "__main__":
    main()
