"""docs/writing_plugins.md: its complete small plugin, copied into files as the page says, passes
its own tests (the conformance suite included), registers through its hooks and runs; its
potential is only a pair function and a parameter class, and runs in the compiled state rate."""

import ast
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

PAGE = Path(__file__).resolve().parents[1] / "docs" / "writing_plugins.md"
FILES = ("pyproject.toml", "my_models/__init__.py", "my_models/potential.py",
         "my_models/hydrodynamics.py", "my_models/plugin.py", "tests/test_my_models.py",
         "try_my_models.py")


def doc_files(text: str) -> dict[str, str]:
    """Code blocks whose first line is ``# file: PATH``, as {PATH: the block}."""
    blocks = re.findall(r"```(?:python|toml)\n# file: (\S+)\n(.*?)```", text, flags=re.S)
    return {path: body for path, body in blocks}


@pytest.fixture(scope="module")
def plugin_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("docs")
    for path, body in doc_files(PAGE.read_text()).items():
        (root / path).parent.mkdir(parents=True, exist_ok=True)
        (root / path).write_text(body)
    return root / "my-models"


def _python(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(cwd)}
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=300)


def test_the_page_gives_every_file_of_the_plugin(plugin_dir):
    assert sorted(str(p.relative_to(plugin_dir)) for p in plugin_dir.rglob("*") if p.is_file()) \
        == sorted(FILES)
    assert "..." not in (plugin_dir / "my_models" / "potential.py").read_text()


def test_the_entry_point_names_the_hook_module(plugin_dir):
    project = tomllib.loads((plugin_dir / "pyproject.toml").read_text())["project"]
    target = project["entry-points"]["colloidkit"]["my_models"]
    assert (plugin_dir / (target.replace(".", "/") + ".py")).exists()


def test_the_plugins_own_tests_pass_including_the_conformance_suite(plugin_dir):
    done = _python(["-m", "pytest", "-q", "-p", "no:cacheprovider", "tests"], plugin_dir)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "5 passed" in done.stdout


def test_the_hooks_register_both_models(plugin_dir):
    code = ("import my_models.plugin as m; from colloidkit.core.registry import build_registry; "
            "r = build_registry({'my-models:my_models': m}); "
            "print(r.names('potential'), r.names('hydrodynamics'), r.broken)")
    done = _python(["-c", code], plugin_dir)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "['exp_repulsion'] ['einstein'] {}"


def test_the_script_runs_both_models_without_installing(plugin_dir):
    done = _python(["try_my_models.py"], plugin_dir)
    assert done.returncode == 0, done.stderr
    viscosity = float(re.match(r"viscosity (\S+) ±", done.stdout).group(1))
    # dilute hydrodynamics: 1 + 5 phi / 2 = 1.75 plus a small electrostatic part
    assert 1.75 < viscosity < 1.8


def test_the_potential_is_a_pair_function_and_a_parameter_class(plugin_dir):
    """No lattice sum, cutoff or derivative is written: the module holds one jitted pair
    function, the Params class and a PairPotential naming them."""
    tree = ast.parse((plugin_dir / "my_models" / "potential.py").read_text())
    functions = [n.name for n in tree.body if isinstance(n, ast.FunctionDef)]
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    assert functions == ["exp_pair"]
    assert set(classes) == {"ExpRepulsionParams", "ExpRepulsion"}
    methods = {n.name for n in classes["ExpRepulsion"].body if isinstance(n, ast.FunctionDef)}
    assert methods == {"pair_parameters", "tail_bound"}


COMPILED = """
import numpy as np
from colloidkit.core.registry import build_registry
from colloidkit.config import parse_config
from colloidkit.engine.runner import build_scene
import colloidkit_builtin.constraints.plugin as c, colloidkit_builtin.hydrodynamics.plugin as h
import colloidkit_builtin.electrostatics.plugin as e, colloidkit.integrators.plugin as i
import my_models.plugin as m
reg = build_registry({"c": c, "h": h, "e": e, "i": i, "my-models:my_models": m})
config = parse_config({
    "lattice": {"kind": "fcc2", "phi": 0.33, "perturbation": 1e-3, "seed": 1},
    "potential": {"kind": "exp_repulsion", "kappa": 2.0},
    "hydrodynamics": {"kind": "far_field"},
    "flow": {"mode": "rate", "shear_rate": 0.01},
}, reg)
scene, _ = build_scene(config, reg)
x = (np.eye(3) + 0.2 * np.eye(3, k=1)) @ config.lattice.initial_basis()
y = np.concatenate([x.ravel(), np.zeros(11)])
print(scene.compiled is not None, np.array_equal(scene.compiled.rate(y),
                                                 scene.instant(x).state_rate))
"""


def test_the_documented_potential_runs_in_the_compiled_state_rate(plugin_dir):
    done = _python(["-c", COMPILED], plugin_dir)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["True", "True"]
