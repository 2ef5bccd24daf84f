"""The Simulation: ``runner.integrate`` is one Simulation run, and numba compilation during a
run is announced once and reported as ``compile_time_s``, outside ``wall_time_s``."""

from __future__ import annotations

import io
import json
import subprocess
import sys
import time

import numba
import numpy as np
from numba.core import event

from colloidkit.config import parse_config
from colloidkit.core.interfaces import Monitor
from colloidkit.engine.compilation import NOTICE, CompileListener
from colloidkit.engine.runner import integrate
from colloidkit.engine.simulation import Simulation

QUICK = {"flow": {"mode": "rate", "shear_rate": 0.5}, "run": {"max_cycles": 3}}
TIMING = ("wall_time_s", "compile_time_s")


def test_integrate_is_a_simulation_run(base_config, builtin_registry):
    config = parse_config({**base_config, **QUICK}, builtin_registry)
    a = integrate(config, reg=builtin_registry)
    b = Simulation(config, builtin_registry).run()
    assert {k: v for k, v in a.summary.items() if k not in TIMING} == {
        k: v for k, v in b.summary.items() if k not in TIMING}
    assert np.array_equal(a.series["X"], b.series["X"])


class CompilesAtStart(Monitor):
    """Compiles a kernel nobody compiled before when the run starts."""

    name = "compiles_at_start"

    def start(self, run) -> None:
        @numba.njit(cache=False)
        def fresh(x):
            return np.sum(np.sin(x) ** 2)

        fresh(np.ones(3))


def test_compile_time_is_reported_apart_from_wall_time(base_config, builtin_registry):
    config = parse_config({**base_config, **QUICK}, builtin_registry)
    integrate(config, reg=builtin_registry)  # everything the run itself needs is compiled now
    t0 = time.perf_counter()
    s = Simulation(config, builtin_registry, monitors=[CompilesAtStart()]).run().summary
    elapsed = time.perf_counter() - t0
    assert s["compile_time_s"] > 0.0
    assert s["wall_time_s"] + s["compile_time_s"] <= elapsed
    assert s["wall_time_s"] + s["compile_time_s"] > elapsed - 0.1
    again = Simulation(config, builtin_registry).run().summary
    assert again["compile_time_s"] == 0.0  # nothing left to compile in this process


def test_compile_listener_announces_once_and_counts_nested_compiles_once():
    stream = io.StringIO()
    listener = CompileListener(stream)

    @numba.njit(cache=False)
    def inner(x):
        return 2.0 * x

    @numba.njit(cache=False)
    def outer(x):
        return inner(x) + 1.0

    @numba.njit(cache=False)
    def other(x):
        return x - 1.0

    with event.install_listener("numba:compile", listener):
        outer(1.0)  # compiles outer, and inner within it
        first = listener.seconds
        other(1.0)
        other(2.0)  # compiled already
    assert stream.getvalue() == NOTICE + "\n"
    names = [k.rsplit(".", 1)[-1] for k in listener.kernels]
    assert names == ["outer", "inner", "other"]
    assert 0.0 < first < listener.seconds


_CACHED_KERNEL = """
import numba

@numba.njit(cache=True)
def cached(x):
    return x * x + 1.0
"""

_CALL_IT = """
import json, sys
sys.path.insert(0, sys.argv[1])
from colloidkit.engine.compilation import install
listener = install()
import kernel_module
kernel_module.cached(3.0)
print(json.dumps(listener.kernels))
"""


def test_a_kernel_loaded_from_the_disk_cache_is_not_a_compilation(tmp_path):
    (tmp_path / "kernel_module.py").write_text(_CACHED_KERNEL)
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PATH": "/usr/bin:/bin"}

    def compiled() -> tuple[list[str], str]:
        res = subprocess.run([sys.executable, "-c", _CALL_IT, str(tmp_path)], env=env,
                             capture_output=True, text=True, check=True, timeout=120)
        return json.loads(res.stdout), res.stderr

    kernels, err = compiled()
    assert kernels == ["kernel_module.cached"] and NOTICE in err
    kernels, err = compiled()
    assert kernels == [] and NOTICE not in err
