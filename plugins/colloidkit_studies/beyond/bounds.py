"""Polycrystal bounds from the orientation map: equal-rate (Voigt) and equal-stress (Reuss)
curves of a random in-plane orientation, their viscosity jumps with Monte-Carlo one-sigma
errors, and the fcc2 fraction of an fcc1/fcc2 mixture whose jump equals a target
(``colloidkit_studies.polycrystal`` does the arithmetic).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from colloidkit_studies import polycrystal as pc
from colloidkit_studies.beyond.orientations import Orientation
from colloidkit_studies.beyond.scene import FCC1, FCC2


def _perturbed(grains: list[pc.Grain], sigmas: list[np.ndarray],
               rng: np.random.Generator) -> list[pc.Grain]:
    return [pc.Grain.from_samples(g.rates, g.stresses + s * rng.standard_normal(s.size), g.label)
            for g, s in zip(grains, sigmas, strict=True)]


def _mc_sigma(fn: Callable[[list[pc.Grain]], float | None], grains: list[pc.Grain],
              sigmas: list[np.ndarray], samples: int) -> float | None:
    """One-sigma spread of ``fn`` over grains resampled with their runs' stress uncertainties."""
    rng = np.random.default_rng(7)
    values = [fn(_perturbed(grains, sigmas, rng)) for _ in range(samples)]
    values = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.std(values, ddof=1)) if len(values) > 1 else None


def _ratio(jump: pc.Jump | None) -> float | None:
    return None if jump is None else jump.ratio


def _jump_dict(jump: pc.Jump | None, sigma: float | None) -> dict[str, Any] | None:
    if jump is None:
        return None
    return {"tau1": jump.tau1, "rate1": jump.rate1, "eta1": jump.eta1, "tau2": jump.tau2,
            "rate2": jump.rate2, "eta2": jump.eta2, "jump": jump.ratio, "jump_sigma": sigma,
            "resolved": jump.resolved}


def _ordering(cmp: pc.BoundComparison, mask: np.ndarray) -> dict[str, Any]:
    """How often eta_R <= eta_V holds on the comparable points selected by ``mask``."""
    use = mask & np.isfinite(cmp.voigt_viscosity)
    ratio = cmp.reuss_viscosity[use] / cmp.voigt_viscosity[use]
    return {"points": int(use.sum()), "reuss_le_voigt": int(cmp.reuss_le_voigt[use].sum()),
            "max_ratio_reuss_over_voigt": float(ratio.max()) if ratio.size else None}


def polycrystal(orients: list[Orientation], target: float, samples: int,
                fcc2_grid: Orientation | None = None) -> dict[str, Any]:
    """Voigt and Reuss curves and jumps of a random orientation; fcc1/fcc2 mixture fractions
    (also with ``fcc2_grid``, the fcc2 curve without its refinement runs, when given)."""
    use = [o for o in orients if o.rates.size >= 2]
    grains = [o.grain for o in use]
    sigmas = [o.sigmas for o in use]
    weights = pc.orientation_weights([o.theta for o in use])
    rates = np.unique(np.concatenate([o.rates for o in use]))
    stress_matrix = np.vstack([g.stress(rates) for g in grains])
    tau_v = pc.voigt(stress_matrix, weights)
    sig_v = np.sqrt((weights[:, None] ** 2 * np.vstack(
        [np.interp(rates, o.rates, o.sigmas) for o in use]) ** 2).sum(axis=0))
    lo = max(float(g.stresses.min()) for g in grains)
    hi = min(float(g.stresses.max()) for g in grains)
    out: dict[str, Any] = {
        "angles": [o.theta for o in use], "weights": weights.tolist(),
        "voigt": {"rates": rates.tolist(), "stress": tau_v.tolist(), "stress_sigma": sig_v.tolist(),
                  "viscosity": (tau_v / rates).tolist()},
    }
    vj = pc.voigt_jump(grains, weights)
    rj = pc.reuss_jump(grains, weights)
    out["voigt_jump"] = _jump_dict(vj, _mc_sigma(
        lambda gs: _ratio(pc.voigt_jump(gs, weights)), grains, sigmas, samples) if vj else None)
    out["reuss_jump"] = _jump_dict(rj, _mc_sigma(
        lambda gs: _ratio(pc.reuss_jump(gs, weights)), grains, sigmas, samples) if rj else None)
    checks = []
    if hi > lo:
        stresses = np.geomspace(lo, hi, 300)
        curves = {}
        for sweep in ("up", "down"):
            curve = curves[sweep] = pc.reuss(grains, weights, stresses, sweep)
            cmp = pc.reuss_vs_voigt(grains, weights, curve)
            out[f"reuss_{sweep}"] = {"stress": stresses.tolist(), "rate": curve.rates.tolist(),
                                     "viscosity": curve.viscosities.tolist(),
                                     "extrapolated": curve.extrapolated.tolist()}
            checks.append({"sweep": sweep, **_ordering(cmp, np.ones(cmp.rates.shape, bool)),
                           "single_valued": _ordering(cmp, cmp.single_valued)})
        both = ~curves["up"].extrapolated & ~curves["down"].extrapolated
        ratio = np.where(both, curves["up"].viscosities / curves["down"].viscosities, np.nan)
        if np.isfinite(ratio).any():
            k = int(np.nanargmax(ratio))
            out["reuss_branch_ratio"] = {"max": float(ratio[k]), "stress": float(stresses[k])}
    out["reuss_stress_range"] = [lo, hi]
    out["reuss_vs_voigt"] = checks
    by_theta = {o.theta: o for o in use}
    if FCC1 in by_theta and FCC2 in by_theta:
        out["mixture"] = mixture(by_theta[FCC1], by_theta[FCC2], target, samples)
        if fcc2_grid is not None and fcc2_grid.rates.size != by_theta[FCC2].rates.size:
            out["mixture_grid_only"] = mixture(by_theta[FCC1], fcc2_grid, target, 0)
    return out


def mixture(fcc1: Orientation, fcc2: Orientation, target: float,
            samples: int) -> dict[str, Any]:
    """fcc2 fraction of an fcc1/fcc2 mixture whose jump is ``target``, under both bounds, and the
    paper's recipe (target / fcc2's own jump); ``samples`` > 1: Monte-Carlo one sigma."""
    g1, g2 = fcc1.grain, fcc2.grain
    out: dict[str, Any] = {}
    for bound in ("voigt", "reuss"):
        res = pc.mixture_fraction(g1, g2, target, bound)

        def fraction(gs: list[pc.Grain], b: str = bound) -> float | None:
            return pc.mixture_fraction(gs[0], gs[1], target, b).fraction

        sigma = (_mc_sigma(fraction, [g1, g2], [fcc1.sigmas, fcc2.sigmas], samples // 4)
                 if res.fraction is not None and samples >= 8 else None)
        out[bound] = {"target": target, "fraction": res.fraction, "fraction_sigma": sigma,
                      "reason": res.reason, "jump_range": list(res.ratio_range),
                      "monotonic": res.monotonic, "jump": _jump_dict(res.jump, None)}
    j2 = g2.jump()
    out["paper_recipe"] = {"fraction": target / j2.ratio if j2 else None, "fcc2_jump":
                           j2.ratio if j2 else None,
                           "note": "the paper's estimate: experimental jump / simulated fcc2 jump"}
    return out
