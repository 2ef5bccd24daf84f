"""The scene of ``colloidkit beyond``, what each mode computes, and how its runs are stored.

Units: stress 3 eps psi^2/a^2, rates 3 eps psi^2/(eta_s a^2), viscosity eta_s, angles in degrees.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from colloidkit.config import parse_config
from colloidkit.io.files import write_text

STOKESIAN = {"kind": "stokesian", "lubrication_cutoff": 4.0, "ewald_tol": 1e-8}
#: About three rates a decade from 3e-4 to 1, denser (ratio 1.25) over 1e-3 - 5e-3, where this
#: model's fcc2 anomaly lies (below the paper's 3.3e-3 - 5.5e-3, docs/beyond.md).
FULL_RATES = (3e-4, 6e-4, 1e-3, 1.25e-3, 1.6e-3, 2e-3, 2.5e-3, 3.2e-3, 4e-3, 5e-3, 7e-3, 1e-2,
              2e-2, 5e-2, 0.1, 0.2, 0.5, 1.0)
FCC1, FCC2 = 0.0, 30.0
#: Shear-rate factor above which consecutive controlled-stress runs count as a jump.
JUMP_FACTOR = 3.0
#: The controlled-stress sweeps reach this multiple of the static yield stress.
STRESS_TOP = 4.0
#: |rate| floor of a lattice at rest (its rate is below the runner's rest threshold).
REST_RATE = 1e-12


@dataclass(frozen=True)
class Settings:
    """What one mode computes (angles in degrees)."""

    angles: tuple[float, ...]
    rates: tuple[float, ...]
    hydrodynamics: dict[str, Any]
    run: dict[str, Any]
    integrator: dict[str, Any]
    stress_points: int
    refine_extrema: bool
    bisect_steps: int
    yield_rel_tol: float
    mc_samples: int


#: Every 10 degrees, every 5 within 10 of +-30 and 27.5, 29 on both sides (the anomaly is at
#: +-30 only on the 5-degree grid). Runs at general angles average over nominal cycles and go to
#: run.max_cycles, which makes them the costly ones.
FULL_ANGLES = (-30.0, -29.0, -27.5, -25.0, -20.0, -10.0, 0.0, 10.0, 20.0, 25.0, 27.5, 29.0, 30.0)
FULL = Settings(FULL_ANGLES, FULL_RATES, STOKESIAN,
                {"max_cycles": 150}, {"kind": "auto", "rtol": 1e-7, "atol": 1e-10}, 16, True, 8,
                2e-3, 100)
QUICK = Settings((-30.0, 0.0, 30.0), (1e-3, 1.5e-3, 3e-3, 0.1), {"kind": "far_field"},
                 {"max_cycles": 12, "cycles": 2, "steady_tol": 1e-2},
                 {"kind": "auto", "rtol": 1e-6, "atol": 1e-9}, 5, False, 0, 2e-2, 10)


def settings_for(quick: bool, hydrodynamics: str | None = None) -> Settings:
    """FULL or QUICK, optionally with another hydrodynamics kind (stokesian gets STOKESIAN)."""
    s = QUICK if quick else FULL
    if hydrodynamics is None:
        return s
    hydro = STOKESIAN if hydrodynamics == "stokesian" else {"kind": hydrodynamics}
    return dataclasses.replace(s, hydrodynamics=hydro)


def scene(s: Settings, theta: float, **flow: float) -> dict[str, Any]:
    """Config mapping of the fcc111 scene at ``theta`` with flow ``shear_rate=`` or
    ``shear_stress=``."""
    mode = "rate" if "shear_rate" in flow else "stress"
    return {
        "lattice": {"kind": "fcc111", "phi": 0.33, "perturbation": 1e-3, "seed": 1,
                    "shear_angle": float(theta)},
        "potential": {"kind": "debye_huckel", "kappa": 2.0},
        "hydrodynamics": copy.deepcopy(s.hydrodynamics),
        "constraint": {"kind": "base"},
        "flow": {"mode": mode, **{k: float(v) for k, v in flow.items()}},
        "integrator": dict(s.integrator),
        "run": dict(s.run),
        "output": {"timeseries": False},
    }


def sweep(out: Path, name: str, base: dict, axes: dict, workers: int | None,
          continuation: str = "none") -> list[dict]:
    """Run the sweep ``out/<name>`` (its file in ``out/sweeps``, resumable); its results."""
    from colloidkit.workflows.sweep import run_sweep

    path = out / "sweeps" / f"{name}.yaml"
    data = {"base": base, "axes": axes, "out": f"../{name}", "continuation": continuation}
    write_text(path, yaml.safe_dump(data))
    _, results = run_sweep(path, workers=workers, progress=False)
    return results


def usable(summary: dict) -> bool:
    """Whether a run flowed at a positive stress with a viscosity (steady or not)."""
    return ("failed" not in summary and summary.get("flowing", False)
            and summary.get("viscosity") is not None and (summary.get("shear_stress") or 0) > 0)


def sigma(summary: dict, key: str) -> float:
    """One-sigma uncertainty of ``key`` in a run's summary; 0 where none is stated."""
    value = (summary.get("uncertainty") or {}).get(key)
    return float(value) if value is not None else 0.0


def cached_run(cache: Path, scene_data: dict, lattice0: list | None = None) -> dict:
    """Run a scene (from ``lattice0`` if given) once, stored in ``cache``; later calls read its
    summary back (``colloidkit.workflows.run_store.run_point``)."""
    from colloidkit.workflows.run_store import run_point

    config = parse_config(scene_data)
    tag = config.hash() + ("" if lattice0 is None else json.dumps(lattice0))
    rdir = cache / hashlib.sha256(tag.encode()).hexdigest()[:16]
    return run_point(config, rdir, None if lattice0 is None else np.array(lattice0))
