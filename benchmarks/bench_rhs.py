"""Speed of one right-hand-side evaluation of a full-SD run, fused path against the unfused one.

Both paths compute the same Instant for fcc2, phi = 0.33, kappa = 2, full SD (lubrication
cutoff 4, Ewald tolerance 1e-8), in this process:

* fused (what runs use): ``Scene.instant`` — one compiled call for R_TE (Ewald mobility,
  inverse, lubrication, torque-free reduction) and the eq. 12-17 algebra in numba;
* unfused (the baseline, colloidkit <= 852f939): the Ewald mobility, numpy's inverse, the
  lubrication kernel and the torque-free kernel as separate calls, the algebra in numpy.

    python benchmarks/bench_rhs.py [--rate 0.01]
"""

from __future__ import annotations

import argparse

import numpy as np
from bench_resistance import per_call  # same timing loop; run from benchmarks/

from colloidkit.config import parse_config
from colloidkit.engine.runner import build_scene
from colloidkit.geometry.tensors import BASIS, VEC5
from colloidkit.model.scene import Instant, shear_viscosity
from colloidkit_builtin.hydrodynamics import stokesian_kernels as kern
from colloidkit_builtin.hydrodynamics.ewald import grand_mobility
from colloidkit_builtin.hydrodynamics.stokesian import lubrication_tables

SCENE = {
    "lattice": {"kind": "fcc2", "phi": 0.33},
    "potential": {"kind": "debye_huckel", "kappa": 2.0},
    "hydrodynamics": {"kind": "stokesian", "lubrication_cutoff": 4.0, "ewald_tol": 1e-8},
    "constraint": {"kind": "base"},
    "flow": {"mode": "rate", "shear_rate": 0.01},
}
_SHEAR = np.zeros((3, 3))
_SHEAR[0, 1] = 1.0
_SHEAR_VEC5 = VEC5 @ (0.5 * (_SHEAR + _SHEAR.T)).ravel()


def unfused_resistance(cell: np.ndarray) -> np.ndarray:
    pos = np.zeros((1, 3))
    grand = np.linalg.inv(grand_mobility(cell, pos, tol=1e-8))
    corr, _ = kern.lubrication_correction(cell, pos, 4.0, *lubrication_tables())
    return kern.stress_resistance(grand + corr, abs(float(np.linalg.det(cell))))


def unfused_instant(scene, lattice: np.ndarray) -> Instant:
    energy, nxf = scene.potential.energy_and_stress(lattice)
    r5 = unfused_resistance(lattice)
    exf = np.einsum("k,kij->ij", np.linalg.solve(r5, VEC5 @ nxf.ravel()), BASIS)
    relax = scene.constraint.relaxation(exf)
    relax_vec = VEC5 @ (0.5 * (relax + relax.T)).ravel()
    rate = scene.control
    g = rate * _SHEAR + relax
    e_vec = rate * _SHEAR_VEC5 + relax_vec
    t_vec = r5 @ e_vec
    hyd = np.einsum("k,kij->ij", t_vec, BASIS)
    e = 0.5 * (g + g.T)
    dissipation = float(t_vec @ e_vec)
    energy_rate = -float(np.sum(nxf * e))
    stress = hyd - nxf
    quadratures = [rate, stress[0, 0], stress[1, 1], stress[2, 2], stress[0, 1], stress[0, 2],
                   stress[1, 2], hyd[0, 1], -nxf[0, 1], dissipation + energy_rate, dissipation]
    state_rate = np.concatenate([(g @ lattice).ravel(), quadratures])
    return Instant(rate, g, stress, hyd, nxf, energy, dissipation + energy_rate,
                   dissipation, energy_rate, state_rate)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rate", type=float, default=0.01)
    args = ap.parse_args()
    scene, _ = build_scene(parse_config({**SCENE, "flow": {"mode": "rate",
                                                           "shear_rate": args.rate}}))
    x = parse_config(SCENE).lattice.initial_basis(perturbed=False)
    fused, slow = scene.instant(x), unfused_instant(scene, x)
    diff = max(np.abs(fused.stress - slow.stress).max() / np.abs(slow.stress).max(),
               abs(shear_viscosity(scene.resistance(x)) - shear_viscosity(unfused_resistance(x)))
               / shear_viscosity(unfused_resistance(x)))
    t_res_fused = per_call(lambda: scene.resistance(x))
    t_res_slow = per_call(lambda: unfused_resistance(x))
    t_fused = per_call(lambda: scene.instant(x))
    t_slow = per_call(lambda: unfused_instant(scene, x))
    print(f"fcc2 phi=0.33 kappa=2 full SD, rate {args.rate:g}; max relative difference {diff:.1e}")
    print(f"  R_TE      fused {t_res_fused * 1e6:7.1f} us   unfused {t_res_slow * 1e6:7.1f} us   "
          f"speed-up {t_res_slow / t_res_fused:.2f}x")
    print(f"  instant   fused {t_fused * 1e6:7.1f} us   unfused {t_slow * 1e6:7.1f} us   "
          f"speed-up {t_slow / t_fused:.2f}x")


if __name__ == "__main__":
    main()
