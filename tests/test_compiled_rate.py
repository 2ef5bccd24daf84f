"""The compiled state rate (``colloidkit.core.compiled``, built in: ``hydrodynamics.fused``) gives
bit for bit what the component-by-component path gives, the integrators' stage sweeps over it
are the Python recurrences, and the steppers that sweep their stages in it take exactly the
same steps."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from colloidkit.config import parse_config
from colloidkit.engine.runner import build_scene
from colloidkit.integrators.rk import CashKarpStepper, add_combination, runge_kutta_stages
from colloidkit.integrators.rkc import (
    RKCStepper,
    chebyshev_coefficients,
    chebyshev_stage,
    chebyshev_sweep,
)
from colloidkit_builtin.hydrodynamics.stokesian import OverlapError

SCENE = {
    "lattice": {"kind": "fcc2", "phi": 0.33, "perturbation": 1e-3, "seed": 1},
    "potential": {"kind": "debye_huckel", "kappa": 2.0},
    "hydrodynamics": {"kind": "stokesian"},
    "constraint": {"kind": "base"},
    "flow": {"mode": "rate", "shear_rate": 0.01},
}


def scene_for(registry, **sections):
    data = copy.deepcopy(SCENE)
    data.update(sections)
    config = parse_config(data, registry)
    scene, _ = build_scene(config, registry)
    x = config.lattice.initial_basis()
    return scene, np.concatenate([x.ravel(), np.linspace(0.0, 1.0, 11)])


def sheared(y: np.ndarray, gamma: float) -> np.ndarray:
    """y with its lattice sheared by gamma along e1 (a generic, non-symmetric state)."""
    out = y.copy()
    out[:9] = ((np.eye(3) + gamma * np.outer([1, 0, 0], [0, 1, 0])) @ y[:9].reshape(3, 3)).ravel()
    return out


def python_rate(scene, y):
    return scene.instant(y[:9].reshape(3, 3)).state_rate


CASES = [
    {},
    {"hydrodynamics": {"kind": "far_field", "ewald_tol": 1e-6}},
    {"hydrodynamics": {"kind": "stokesian", "lubrication_cutoff": 3.0}},
    {"potential": {"kind": "derjaguin", "kappa": 7.6}, "lattice": {"kind": "bcc", "phi": 0.2}},
    {"constraint": {"kind": "no_normal"}},
    {"constraint": {"kind": "rotating_layers"}},
    {"flow": {"mode": "stress", "shear_stress": 0.05}},
]


@pytest.mark.parametrize("sections", CASES)
def test_rkc_sweep_is_the_python_recurrence_bit_for_bit(builtin_registry, sections):
    scene, y = scene_for(builtin_registry, **sections)
    assert scene.compiled is not None
    y = sheared(y, 0.3)
    f0 = python_rate(scene, y)
    s, h = 6, 2.5
    mu, nu, mu_t, gamma_t, _ = chebyshev_coefficients(s)
    assert np.array_equal(scene.compiled.rate(y), f0)
    compiled = chebyshev_sweep(scene.compiled.rate, y, f0, h, mu, nu, mu_t, gamma_t, s)
    prev2, prev = y, y + mu_t[1] * h * f0  # RKCStepper._trial's recurrence, in Python
    for j in range(2, s + 1):
        prev2, prev = prev, chebyshev_stage(y, prev, prev2, python_rate(scene, prev), f0,
                                            mu[j], nu[j], mu_t[j] * h, gamma_t[j] * h)
    assert np.array_equal(compiled, prev)


@pytest.mark.parametrize("sections", CASES[:3])
def test_runge_kutta_stages_are_the_python_stages_bit_for_bit(builtin_registry, sections):
    scene, y = scene_for(builtin_registry, **sections)
    y = sheared(y, -0.2)
    A, n = CashKarpStepper.A, CashKarpStepper.n_stages
    K = np.zeros((n, y.size))
    K[0] = python_rate(scene, y)
    reference = K.copy()
    h = 0.7
    runge_kutta_stages(scene.compiled.rate, y, h, A, K, n)
    for j in range(1, n):
        reference[j] = python_rate(scene, add_combination(y, h, A[j], reference, j))
    assert np.array_equal(K, reference)


def run_steps(scene, y, stepper_class, compiled: bool, steps: int):
    def rhs(_t, yy):
        return python_rate(scene, yy)

    stepper = stepper_class(rhs, 0.0, y, 1e6, compiled=scene.compiled if compiled else None)
    for _ in range(steps):
        stepper.step()
    return stepper


@pytest.mark.parametrize("stepper_class", [RKCStepper, CashKarpStepper])
def test_steppers_take_identical_steps_with_and_without_it(builtin_registry, stepper_class):
    scene, y = scene_for(builtin_registry, flow={"mode": "rate", "shear_rate": 1e-3})
    fast = run_steps(scene, y, stepper_class, True, 12)
    slow = run_steps(scene, y, stepper_class, False, 12)
    assert fast.t == slow.t
    assert np.array_equal(fast.y, slow.y)
    assert fast.nfev == slow.nfev
    assert 0 < scene.compiled.evaluations < fast.nfev  # stages there, the rest in Python


@pytest.mark.parametrize("hydrodynamics", ["far_field", "stokesian"])
def test_compiled_stress_mode_rate_meets_the_imposed_stress(builtin_registry, hydrodynamics):
    """The compiled state rate on its own (not against the components, which share its flow
    kernel): in stress mode at a sheared, relaxing lattice its S12 rate is the imposed stress,
    and its shear rate is the one at which a controlled-rate scene gives that stress."""
    tau = 0.05
    scene, y = scene_for(builtin_registry, hydrodynamics={"kind": hydrodynamics},
                         flow={"mode": "stress", "shear_stress": tau})
    assert scene.compiled is not None
    y = sheared(y, 0.3)
    dy = scene.compiled.rate(y)
    assert abs(dy[13] - tau) <= 1e-12 * tau  # QUADRATURES: strain = dy[9], S12 = dy[13]
    rate_scene, _ = scene_for(builtin_registry, hydrodynamics={"kind": hydrodynamics},
                              flow={"mode": "rate", "shear_rate": float(dy[9])})
    assert rate_scene.compiled is not None
    back = rate_scene.compiled.rate(y)
    assert abs(back[13] - tau) <= 1e-12 * tau
    np.testing.assert_allclose(back[:9], dy[:9], rtol=1e-12, atol=1e-15)


def test_a_subclass_overriding_what_a_kernel_computes_keeps_the_component_path(
        builtin_registry):
    assert scene_for(builtin_registry, hydrodynamics={"kind": "dilute"})[0].compiled is None
    from colloidkit_builtin.electrostatics.debye_huckel import DebyeHuckel
    from colloidkit_builtin.hydrodynamics.stokesian import Stokesian

    class Shifted(DebyeHuckel):
        """A subclass that changes the stress: must not be compiled as Debye-Hueckel."""

        def energy_and_stress(self, lattice):
            v, s = super().energy_and_stress(lattice)
            return v, 2.0 * s

    class Thicker(Stokesian):
        """A subclass that changes R_TE: must not be compiled as Stokesian."""

        def resistance(self, lattice):
            return 1.5 * super().resistance(lattice)

    scene, _ = scene_for(builtin_registry)
    hook = builtin_registry.compiled_rate
    basis = scene.relaxation_basis
    assert hook(Shifted(scene.potential.params), scene.hydrodynamics, basis, False, 0.01) is None
    assert hook(scene.potential, Thicker(scene.hydrodynamics.params), basis, False, 0.01) is None
    assert hook(scene.potential, scene.hydrodynamics, basis, False, 0.01) is not None


def test_any_pair_potential_with_the_builtin_hydrodynamics_is_compiled(builtin_registry):
    """The fused rate composes declared kernels, not known classes: a pair potential defined
    here (Debye-Hueckel at twice the amplitude) is compiled and agrees with its components."""
    import math

    import numba

    from colloidkit.geometry.lattice_sums import PairPotential, TailBound
    from colloidkit_builtin.electrostatics.debye_huckel import DebyeHuckel

    @numba.njit(cache=True)
    def doubled(r, p):
        u = 2.0 * math.exp(-p[0] * (r - 2.0)) / r
        return u, -u * (p[0] + 1.0 / r), u * (p[0] ** 2 + 2.0 * p[0] / r + 2.0 / r ** 2)

    class Doubled(PairPotential):
        name = "doubled"
        pair = doubled
        Params = DebyeHuckel.Params

        def pair_parameters(self):
            return (self.params.kappa,)

        def tail_bound(self):
            k = self.params.kappa
            return TailBound(k, (2.0, 0, 0, 0), (2.0, 2 * k, 0, 0), (3.5, 3.5 * k, 0.5 * k * k, 0))

    scene, y = scene_for(builtin_registry, hydrodynamics={"kind": "far_field"})
    pot = Doubled(DebyeHuckel.Params(kappa=2.0))
    compiled = builtin_registry.compiled_rate(pot, scene.hydrodynamics, scene.relaxation_basis,
                                              False, 0.01)
    assert compiled is not None
    scene.potential = pot
    y = sheared(y, 0.2)
    assert np.array_equal(compiled.rate(y), python_rate(scene, y))


def test_a_nonlinear_constraint_keeps_the_component_path(builtin_registry):
    from colloidkit.model.scene import linear_relaxation_basis
    from colloidkit_builtin.constraints.allowed_motions import Base

    class Squared(Base):
        def relaxation(self, exf):
            return super().relaxation(exf) * (1.0 + exf[0, 0])

    assert linear_relaxation_basis(Squared(Base.Params())) is None
    assert linear_relaxation_basis(Base(Base.Params())) is not None


def test_contact_in_a_compiled_stage_raises_the_overlap_error(builtin_registry):
    scene, y = scene_for(builtin_registry)
    squeezed = y.copy()
    squeezed[:9] *= 0.7  # nearest neighbours closer than 2a
    K = np.zeros((6, y.size))
    with pytest.raises(OverlapError, match="overlap"):
        runge_kutta_stages(scene.compiled.rate, squeezed, 0.0, CashKarpStepper.A, K, 6)


PAIR_MODULE = '''
import math
import numba
from colloidkit.core.compiled import kernel

@numba.njit(cache=True)
def decay(r, p):
    return math.exp(-p[0] * r)

def scaled(c):
    @numba.njit(cache=True)
    def f(r, p):
        return c * decay(r, p)
    return kernel(f)
'''

CALLER = '''
import json, numpy as np, numba
from colloidkit.core.compiled import KernelSpec, kernel
import pairs

@numba.njit(cache=True)
def total(spec, n):
    s = 0.0
    for i in range(n):
        s += spec(0.1 * i)
    return s

spec = KernelSpec(pairs.decay, np.array([2.0]))
value = total(spec, 10)
print(json.dumps({"ident": kernel(pairs.decay).ident, "value": value,
                  "hits": sum(total.stats.cache_hits.values()),
                  "closures": [pairs.scaled(2.0).ident, pairs.scaled(3.0).ident]}))
'''


def test_kernels_keep_their_callers_in_the_disk_cache_and_change_with_their_source(tmp_path):
    """A compiled caller taking a kernel is loaded from numba's cache by the next process; an
    edit of the kernel's source file gives it a new identity, so the caller compiles afresh
    instead of running old code; closures capturing different values are different kernels."""
    import json
    import os
    import subprocess
    import sys

    (tmp_path / "pairs.py").write_text(PAIR_MODULE)
    (tmp_path / "caller.py").write_text(CALLER)
    env = {**os.environ, "PYTHONPATH": f"{tmp_path}{os.pathsep}{os.environ.get('PYTHONPATH', '')}",
           "NUMBA_CACHE_DIR": str(tmp_path / "cache")}

    def once() -> dict:
        done = subprocess.run([sys.executable, str(tmp_path / "caller.py")], env=env,
                              capture_output=True, text=True, timeout=300, check=True)
        return json.loads(done.stdout.strip().splitlines()[-1])

    first, second = once(), once()
    assert first["ident"] == second["ident"] and first["value"] == second["value"]
    assert first["hits"] == 0 and second["hits"] == 1
    assert first["closures"][0] != first["closures"][1]
    (tmp_path / "pairs.py").write_text(PAIR_MODULE.replace("-p[0] * r", "-2.0 * p[0] * r"))
    edited = once()
    assert edited["ident"] != first["ident"] and edited["hits"] == 0
    assert edited["value"] != first["value"]
