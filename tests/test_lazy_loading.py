"""A scene builds and computes only what it uses: a dilute run never imports Stokesian code, and
a far-field run neither builds the lubrication tables nor compiles the lubrication kernels."""

import json
import subprocess
import sys

SCRIPT = r"""
import json, sys
from colloidkit.config import parse_config
from colloidkit.engine.runner import integrate
cfg = parse_config({
    "lattice": {"kind": "fcc1", "phi": 0.3},
    "potential": {"kind": "debye_huckel", "kappa": 2.0},
    "hydrodynamics": {"kind": "dilute"},
    "flow": {"mode": "rate", "shear_rate": 1.0},
    "integrator": {"kind": "cash_karp"},
})
integrate(cfg)
print(json.dumps(sorted(m for m in sys.modules if m.startswith(("colloidkit", "scipy.integrate")))))
"""

FAR_FIELD = r"""
import json, sys
from colloidkit.config import parse_config
from colloidkit.engine.runner import build_scene
from colloidkit_builtin.hydrodynamics import stokesian, stokesian_kernels as kern
cfg = parse_config({
    "lattice": {"kind": "fcc2", "phi": 0.33},
    "potential": {"kind": "debye_huckel", "kappa": 2.0},
    "hydrodynamics": {"kind": "far_field"},
    "flow": {"mode": "rate", "shear_rate": 0.01},
})
scene, _ = build_scene(cfg)  # evaluates the compiled state rate once, to check it
assert scene.compiled is not None
print(json.dumps({
    "tables": stokesian.lubrication_tables.cache_info().misses,
    "compiled": [f.__name__ for f in (kern.stokesian_resistance_te, kern.lubrication_correction)
                 if f.signatures],
}))
"""


def _last_json(script: str):
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=600, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_dilute_run_never_imports_stokesian_kernels():
    modules = set(_last_json(SCRIPT))
    for heavy in ("colloidkit_builtin.hydrodynamics.ewald",
                  "colloidkit_builtin.hydrodynamics._ewald_kernels",
                  "colloidkit_builtin.hydrodynamics.stokesian_kernels",
                  "colloidkit_builtin.hydrodynamics.twosphere.table",
                  "scipy.integrate"):
        assert heavy not in modules, heavy
    assert "colloidkit.geometry.lattice_sums" in modules


def test_far_field_scene_builds_no_lubrication_tables_and_compiles_no_lubrication_kernel():
    seen = _last_json(FAR_FIELD)
    assert seen["tables"] == 0
    assert seen["compiled"] == []
