"""Static properties of a configured lattice (no time integration) and the static yield stress."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from colloidkit.analysis.statics import HESSIAN_GENERATORS, relaxed_hessian
from colloidkit.config import Config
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
    would meet at its first step, found before it starts."""
    from colloidkit.engine.runner import build_components

    x = config.lattice.initial_basis()
    try:
        potential, hydro, _, _ = build_components(config, reg)
    except Exception as exc:  # noqa: BLE001 - a plugin's constructor may raise anything
        raise ModelError(f"a model cannot be built: {type(exc).__name__}: {exc}") from None
    checks = {"potential": lambda: potential.energy_and_stress(x),
              "hydrodynamics": lambda: hydro.resistance(x)}
    for section, evaluate in checks.items():
        try:
            value = evaluate()
        except Exception as exc:  # noqa: BLE001 - a plugin may raise anything
            raise ModelError(f"{_model(section, config)} fails at the initial lattice: "
                             f"{type(exc).__name__}: {exc}") from None
        if not _finite(value):
            raise ModelError(f"{_model(section, config)} gives NaN or inf at the initial "
                             "lattice")


def static_properties(config: Config, reg: Registry | None = None) -> dict:
    """phi, G0, V, n<xF>, R_TE (5x5), the high-frequency viscosity and the sedimentation drag
    K = F/(6 pi eta a U) of the initial lattice (``analysis.sedimentation``: the unkicked
    supercell and all its particles, equal forces along e1, e2, e3, U relative to zero volume
    flux; ``drag_coefficient`` their mean, None for a model without ``particle_motion``)."""
    from colloidkit.analysis.sedimentation import drag_coefficients
    from colloidkit.engine.runner import averaging_cycle, build_components

    potential, hydro, _, _ = build_components(config, reg)
    x = config.lattice.initial_basis(perturbed=False)
    cycle = averaging_cycle(config, lat.lll_reduce(x)[0])
    r5 = hydro.resistance(x)
    try:
        drag = drag_coefficients(hydro, *config.lattice.initial_particles(perturbed=False)).tolist()
    except NotImplementedError:
        drag = None
    hess_eigs = np.linalg.eigvalsh(relaxed_hessian(potential, x))
    return {
        "lattice": config.lattice.kind,
        "phi": lat.volume_fraction(x),
        "basis": x.T.tolist(),
        "basis_layout": BASIS_LAYOUT_DOC,
        "G0": potential.modulus(x),
        "energy": potential.energy(x),
        "electrostatic_stress": potential.stress(x).tolist(),
        "resistance": r5.tolist(),
        "resistance_basis": RESISTANCE_BASIS_DOC,
        "viscosity_high_frequency": shear_viscosity(r5),
        "drag_coefficient": None if drag is None else float(np.mean(drag)),
        "drag_coefficients": drag,
        "strain_period": lat.strain_period(x),
        "averaging_cycle": None if cycle is None else cycle[0],
        "averaging_cycle_exact": None if cycle is None else cycle[1],
        "nearest_neighbour_distance": lat.nearest_neighbour_distance(x),
        "relaxed_hessian_generators": list(HESSIAN_GENERATORS),
        "relaxed_hessian_min_eigenvalue": float(hess_eigs[0]),
        "mechanically_stable": bool(hess_eigs[0] > 0.0),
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


__all__ = ["static_properties", "yield_stress", "YieldStress", "as_dict", "check_models",
           "ModelError"]
