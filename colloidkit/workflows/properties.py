"""Static properties of a configured lattice (no time integration) and the static yield stress."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numba
import numpy as np

from colloidkit.analysis.statics import HESSIAN_GENERATORS, relaxed_hessian
from colloidkit.config import Config
from colloidkit.core.interfaces import Potential
from colloidkit.core.registry import Registry
from colloidkit.geometry import lattice as lat
from colloidkit.model.scene import shear_viscosity

BASIS_LAYOUT_DOC = ("rows are the vectors x1, x2, x3 (units a), as lattice.vectors takes them; "
                    "the lattice matrix X has them as columns")
RESISTANCE_BASIS_DOC = (
    "orthonormal symmetric-traceless basis: B0=(e1e2+e2e1)/sqrt2, B1=(e1e3+e3e1)/sqrt2, "
    "B2=(e2e3+e3e2)/sqrt2, B3=(e1e1-e2e2)/sqrt2, B4=(e1e1+e2e2-2e3e3)/sqrt6; T = R.E, solvent = 2I"
)


class ModelError(ValueError):
    """A model that fails, or gives NaN or inf, at the configured initial lattice."""


def _model(section: str, config: Config) -> str:
    """``potential 'debye_huckel' (kappa=2.0)``: a section's kind and parameters, for messages."""
    spec = getattr(config, section)
    params = ", ".join(f"{k}={v}" for k, v in spec.params.model_dump(mode="json").items())
    return f"{section} {spec.kind!r}" + (f" ({params})" if params else "")


def _finite(value) -> bool:
    """Whether every number in ``value`` (a float, an array or a tuple of them) is finite."""
    if isinstance(value, tuple):
        return all(_finite(v) for v in value)
    return bool(np.all(np.isfinite(np.asarray(value, dtype=float))))


def check_models(config: Config, reg: Registry | None = None) -> None:
    """ModelError naming the model when the potential (energy, stress) or the
    hydrodynamics (resistance) fail, or give NaN or inf, at the initial lattice: what a run
    would meet at its first step, found before it starts. With several particles per cell
    (``lattice.particle_count`` > 1) the models are asked what such a run asks them:
    ``particle_forces`` and ``particle_motion`` (zero forces, zero strain) at the initial
    particles."""
    from colloidkit.engine.runner import build_components

    try:
        potential, hydro, _, _ = build_components(config, reg)
    except Exception as exc:  # noqa: BLE001 - a plugin's constructor may raise anything
        raise ModelError(f"a model cannot be built: {type(exc).__name__}: {exc}") from None
    if config.lattice.particle_count == 1:
        x = config.lattice.initial_basis()
        checks = {"potential": lambda: potential.energy_and_stress(x),
                  "hydrodynamics": lambda: hydro.resistance(x)}
    else:
        cell, r = config.lattice.initial_particles()
        checks = {"potential": lambda: potential.particle_forces(cell, r),
                  "hydrodynamics": lambda: hydro.particle_motion(cell, r, np.zeros_like(r),
                                                                 np.zeros(5))}
    for section, evaluate in checks.items():
        try:
            value = evaluate()
        except Exception as exc:  # noqa: BLE001 - a plugin may raise anything
            raise ModelError(f"{_model(section, config)} fails at the initial lattice: "
                             f"{type(exc).__name__}: {exc}") from None
        if not _finite(value):
            raise ModelError(f"{_model(section, config)} gives NaN or inf at the initial "
                             "lattice")


#: Shear steps (strain) of the finite-difference G0 of a potential that is not a
#: ``PairPotential``: Richardson-extrapolated central differences of -n<xF>_12 at h and h/2.
MODULUS_STEP = 1e-3


@numba.njit(cache=True)
def _modulus_sum(pair, x: np.ndarray, positions: np.ndarray, r_cut: float) -> float:
    """G0 = (4 pi/3)/vol sum_i sum_(j,n) [(u'' - u'/r) (d1 d2)^2 / r^2 + (u'/r) d2^2] over
    every ordered pair and image d = r_j + X n - r_i, 0 < |d| < r_cut (eq. 18 term by term)."""
    n = positions.shape[0]
    inv = np.linalg.inv(x)
    reach = np.empty(3)
    for k in range(3):
        reach[k] = r_cut * math.sqrt(inv[k, 0] ** 2 + inv[k, 1] ** 2 + inv[k, 2] ** 2)
    f = (inv @ positions.T).T
    rc2 = r_cut * r_cut
    total = 0.0
    for i in range(n):
        for j in range(i, n):
            g = f[j] - f[i]
            g -= np.floor(g + 0.5)
            acc = 0.0
            lo = np.ceil(-g - reach)
            hi = np.floor(-g + reach)
            for n0 in range(int(lo[0]), int(hi[0]) + 1):
                for n1 in range(int(lo[1]), int(hi[1]) + 1):
                    for n2 in range(int(lo[2]), int(hi[2]) + 1):
                        s0, s1, s2 = g[0] + n0, g[1] + n1, g[2] + n2
                        d0 = x[0, 0] * s0 + x[0, 1] * s1 + x[0, 2] * s2
                        d1 = x[1, 0] * s0 + x[1, 1] * s1 + x[1, 2] * s2
                        d2 = x[2, 0] * s0 + x[2, 1] * s1 + x[2, 2] * s2
                        r2 = d0 * d0 + d1 * d1 + d2 * d2
                        if r2 >= rc2 or r2 == 0.0:
                            continue
                        _, du, d2u = pair(math.sqrt(r2))
                        fr = -du / math.sqrt(r2)
                        p = d0 * d1
                        acc += (d2u + fr) * p * p / r2 - fr * d1 * d1
            total += acc if i == j else 2.0 * acc
    return lat.SPHERE_VOLUME / abs(np.linalg.det(x)) * total


def affine_modulus(potential: Potential, cell: np.ndarray, positions: np.ndarray) -> float:
    """G0 = d^2 V / d gamma^2 at gamma = 0 of N particles at ``positions`` (N, 3) [a] in the
    periodic ``cell`` (columns) [a], under the affine simple shear (I + gamma e1 e2^T) of cell
    and positions together (nothing relaxed; units 3 eps psi^2 / a^2).

    A ``PairPotential``: exact, the second derivative of every pair term (eq. 18,
    CONVENTIONS.md) summed over all ordered pairs and images within the G0 cutoff of the cell
    at tolerance / N (``lattice_sums.cutoff_radius`` with_modulus, the scheme by which
    ``particle_sums`` holds V and n<xF> to the tolerance for N particles). For one particle at
    the origin the terms and the radius are those of ``potential.modulus(cell)`` (they differ
    by round-off, measured <= 7e-15 relative; a 2x2x2 supercell's G0 is the primitive
    cell's to 2.3e-12). Any other potential: G0 = -d n<xF>_12 / d gamma
    (V' = -n<xF>_12 at every strain, the volume fixed), central differences of
    ``particle_forces`` at h = ``MODULUS_STEP`` and h/2, Richardson-extrapolated: error
    O(h^4 V^(6)) plus the stress's truncation error amplified by ~1/h (bounded by ~1e-7
    relative at the default tolerance 1e-10, whose true error is far smaller: measured
    1.8e-12 against the exact sum at fcc2 2x2x2, kappa 2).
    """
    from colloidkit.geometry.lattice_sums import PairPotential, cutoff_radius

    x = np.ascontiguousarray(cell, dtype=np.float64)
    r = np.ascontiguousarray(np.atleast_2d(positions), dtype=np.float64)
    if isinstance(potential, PairPotential):
        pair, log_pair, kappa, log_tol, coef, r_min = potential.sum_arguments()
        r_cut = cutoff_radius(x, True, pair, log_pair, kappa, log_tol - math.log(len(r)),
                              coef, r_min)
        return float(_modulus_sum(pair, x, r, r_cut))

    def slope(h: float) -> float:
        s12 = []
        for gamma in (h, -h):
            shear = np.eye(3)
            shear[0, 1] = gamma
            s12.append(potential.particle_forces(shear @ x, r @ shear.T)[2][0, 1])
        return -(s12[0] - s12[1]) / (2.0 * h)

    coarse, fine = slope(MODULUS_STEP), slope(0.5 * MODULUS_STEP)
    return float(fine + (fine - coarse) / 3.0)


def _one_particle_statics(potential, hydro, x: np.ndarray) -> dict:
    """The N = 1 statics of the lattice X, each from the model's own lattice method."""
    hess_eigs = np.linalg.eigvalsh(relaxed_hessian(potential, x))
    return {"phi": lat.volume_fraction(x), "G0": potential.modulus(x),
            "energy": potential.energy(x), "electrostatic_stress": potential.stress(x).tolist(),
            "resistance": hydro.resistance(x), "nearest": lat.nearest_neighbour_distance(x),
            "generators": list(HESSIAN_GENERATORS),
            "hessian_min": float(hess_eigs[0]), "stable": bool(hess_eigs[0] > 0.0)}


def _particle_statics(potential, hydro, cell: np.ndarray, r: np.ndarray) -> dict:
    """The statics of N > 1 particles in the periodic cell: V, n<xF> from ``particle_forces``,
    G0 affine (``affine_modulus``), R_TE of the fixed array (``high_frequency_resistance``);
    no relaxed Hessian (its generators relax the cell of one particle, not N of them)."""
    from colloidkit.analysis.sedimentation import high_frequency_resistance
    from colloidkit.geometry.lattice_kernels import closest_distance

    energy, _, stress = potential.particle_forces(cell, r)
    vol = abs(float(np.linalg.det(cell)))
    return {"phi": len(r) * lat.SPHERE_VOLUME / vol, "G0": affine_modulus(potential, cell, r),
            "energy": float(energy), "electrostatic_stress": np.asarray(stress).tolist(),
            "resistance": high_frequency_resistance(hydro, cell, r),
            "nearest": float(closest_distance(np.ascontiguousarray(cell, dtype=np.float64),
                                              np.ascontiguousarray(r, dtype=np.float64))),
            "generators": None, "hessian_min": None, "stable": None}


def static_properties(config: Config, reg: Registry | None = None) -> dict:
    """phi, G0, V, n<xF>, R_TE (5x5), the high-frequency viscosity and the sedimentation drag
    K = F/(6 pi eta a U) of the initial lattice (``analysis.sedimentation``: the unkicked
    supercell and all its particles, equal forces along e1, e2, e3, U relative to zero volume
    flux; ``drag_coefficient`` their mean, None for a model without ``particle_motion``).

    ``particles_per_cell`` is N = ``lattice.particle_count``. With one particle every value
    comes from the models' lattice methods (``modulus``, ``energy``, ``stress``,
    ``resistance``) on the unkicked basis. With N > 1 they describe the unkicked supercell and
    its N particles (``lattice.initial_particles(perturbed=False)``): phi = N (4 pi/3)/vol, V
    and n<xF> from ``particle_forces``, G0 = d^2V/dgamma^2 under affine simple shear of cell
    and particles together (``affine_modulus``), R_TE from ``particle_motion``
    (``analysis.sedimentation.high_frequency_resistance``), the nearest-neighbour distance
    the closest centre distance of any two particles or images; ``relaxed_hessian_*`` and
    ``mechanically_stable`` are None (the relaxed Hessian relaxes the shape of a one-particle
    cell, with the particles' own relaxations not in it). ``basis``, ``strain_period`` and
    ``averaging_cycle`` are those of the unreplicated cell (``initial_basis``), whose cycle
    runs use at any N.
    """
    from colloidkit.analysis.sedimentation import drag_coefficients
    from colloidkit.engine.runner import averaging_cycle, build_components

    potential, hydro, _, _ = build_components(config, reg)
    x = config.lattice.initial_basis(perturbed=False)
    cycle = averaging_cycle(config, lat.lll_reduce(x)[0])
    n = config.lattice.particle_count
    particles = config.lattice.initial_particles(perturbed=False)
    stat = (_one_particle_statics(potential, hydro, x) if n == 1
            else _particle_statics(potential, hydro, *particles))
    r5 = stat["resistance"]
    try:
        drag = drag_coefficients(hydro, *particles).tolist()
    except NotImplementedError:
        drag = None
    return {
        "lattice": config.lattice.kind,
        "phi": stat["phi"],
        "basis": x.T.tolist(),
        "basis_layout": BASIS_LAYOUT_DOC,
        "G0": stat["G0"],
        "energy": stat["energy"],
        "electrostatic_stress": stat["electrostatic_stress"],
        "resistance": r5.tolist(),
        "resistance_basis": RESISTANCE_BASIS_DOC,
        "viscosity_high_frequency": shear_viscosity(r5),
        "drag_coefficient": None if drag is None else float(np.mean(drag)),
        "drag_coefficients": drag,
        "strain_period": lat.strain_period(x),
        "averaging_cycle": None if cycle is None else cycle[0],
        "averaging_cycle_exact": None if cycle is None else cycle[1],
        "nearest_neighbour_distance": stat["nearest"],
        "relaxed_hessian_generators": stat["generators"],
        "relaxed_hessian_min_eigenvalue": stat["hessian_min"],
        "mechanically_stable": stat["stable"],
        "particles_per_cell": n,
    }


@dataclass(frozen=True)
class YieldStress:
    """Bracket [flows_below, flows_above] of the static yield stress, and how it was found."""

    yield_stress: float
    lower: float
    upper: float
    rel_tol: float
    runs: int


def yield_stress(config: Config, rel_tol: float = 2e-3, kick: float = 1e-3,
                 reg: Registry | None = None, progress=None) -> YieldStress:
    """Static yield stress by bisection on controlled-stress runs (flow / no flow).

    Each trial starts from the config's lattice with x3 kicked by ``kick`` along e3, so that a
    symmetric state cannot fake stability, and runs until it comes to rest or has sheared
    through two lattice periods. The answer is the bracket midpoint; the bracket is narrower
    than ``rel_tol`` times it. Trials only decide flow or rest (whether a stable rest state
    exists), never a time average, so an ``auto`` integrator's implicit phase keeps the
    config's own tolerance (``stiff_tolerance_factor`` 1): near tau_sy the flow is slow and
    stiff, and the tightened phase would cost ~10x for the same verdict.
    """
    from colloidkit.engine.runner import integrate

    if config.lattice.particle_count > 1:
        raise ValueError(f"the static yield stress is found by controlled-stress runs, which "
                         f"{config.lattice.particle_count} particles per cell (lattice.cells, "
                         "lattice.positions) do not have")
    x0 = config.lattice.initial_basis()
    x0[2, 2] += kick
    runs = 0
    integrator = config.integrator
    if "stiff_tolerance_factor" in type(integrator.params).model_fields:
        integrator = integrator.model_copy(update={"params": integrator.params.model_copy(
            update={"stiff_tolerance_factor": 1.0})})

    def flows(tau: float) -> bool:
        nonlocal runs
        runs += 1
        trial = config.model_copy(update={
            "flow": config.flow.model_copy(update={"mode": "stress", "shear_stress": tau,
                                                   "shear_rate": None}),
            "run": config.run.model_copy(update={"max_cycles": 2}),
            "integrator": integrator,
        })
        res = integrate(trial, lattice0=x0, reg=reg)
        if progress is not None:
            progress(tau, res.summary["flowing"])
        return bool(res.summary["flowing"])

    from colloidkit.engine.runner import build_components

    g0 = build_components(config, reg)[0].modulus(config.lattice.initial_basis(perturbed=False))
    lower, upper = 0.0, 0.05 * abs(g0)
    while not flows(upper):
        lower, upper = upper, 2.0 * upper
    while upper - lower > rel_tol * 0.5 * (upper + lower):
        mid = 0.5 * (lower + upper)
        if flows(mid):
            upper = mid
        else:
            lower = mid
    return YieldStress(0.5 * (lower + upper), lower, upper, rel_tol, runs)


def as_dict(result: YieldStress) -> dict:
    return dataclasses.asdict(result)


__all__ = ["static_properties", "affine_modulus", "yield_stress", "YieldStress", "as_dict",
           "check_models", "ModelError"]
