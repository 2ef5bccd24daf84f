"""A scene builds and computes only what it uses: a dilute run never imports Stokesian code."""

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


def test_dilute_run_never_imports_stokesian_kernels():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                         timeout=300, check=True)
    modules = set(json.loads(out.stdout.strip().splitlines()[-1]))
    for heavy in ("colloidkit_builtin.hydrodynamics.ewald",
                  "colloidkit_builtin.hydrodynamics._ewald_kernels",
                  "colloidkit_builtin.hydrodynamics.stokesian_kernels",
                  "colloidkit_builtin.hydrodynamics.twosphere.table",
                  "scipy.integrate"):
        assert heavy not in modules, heavy
    assert "colloidkit_builtin.electrostatics.kernels" in modules
