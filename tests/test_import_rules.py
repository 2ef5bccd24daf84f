"""The layers show in the folders and imports only run downwards (``DESIGN.md``).

Every ``import`` of a colloidkit module, at module level or inside a function, is read from the
source with ``ast``; a module may import its own subpackage or a layer below its own. The
framework never imports a plugin package, and the built-in physics plugins import only the
framework's lower layers.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "colloidkit"

#: Layer of each part of the framework: a module may import only lower layers or its own part.
LAYERS = {
    "core": 0,
    "geometry": 1,
    "model": 2,
    "integrators": 2,
    "analysis": 3,
    "config": 3,
    "conformance": 3,
    "io": 3,
    "engine": 4,
    "workflows": 5,
    "plots": 6,
    "cli": 7,
    "__main__": 8,
}
#: Lower layers a part must not import although the order allows it: figures are drawn from files
#: on disk, never from a live engine.
FORBIDDEN = {"plots": {"engine"}}
#: What the built-in physics plugins may use of the framework.
PLUGIN_LAYERS = {"core", "geometry", "model"}
PLUGIN_PACKAGES = ("colloidkit_builtin", "colloidkit_studies", "colloidkit_dlvo")


def _part(module: str) -> str | None:
    """The layer name of ``colloidkit.<part>...``; None for the root package itself."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def _is_module(name: str) -> bool:
    path = ROOT.joinpath(*name.split("."))
    return path.is_dir() or path.with_suffix(".py").exists()


def imported_modules(path: Path, module: str) -> list[tuple[int, str]]:
    """(line, absolute module name) of every import in the file, at any depth."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.extend((node.lineno, alias.name) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                base = f"{anchor}.{base}" if base else anchor
            out.append((node.lineno, base))
            # ``from colloidkit import x`` imports the module colloidkit.x
            if base == "colloidkit":
                out.extend((node.lineno, f"colloidkit.{a.name}") for a in node.names
                           if _is_module(f"colloidkit.{a.name}"))
    return out


def _module_name(path: Path, base: Path) -> str:
    rel = path.relative_to(base).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def framework_modules() -> list[tuple[Path, str]]:
    return [(p, _module_name(p, ROOT)) for p in sorted(PACKAGE.rglob("*.py"))]


def test_every_framework_module_belongs_to_a_layer():
    loose = [m for _, m in framework_modules()
             if _part(m) is not None and _part(m) not in LAYERS]
    assert not loose, f"modules outside the layers of DESIGN.md: {loose}"


@pytest.mark.parametrize(("path", "module"), framework_modules(), ids=lambda v: str(v))
def test_imports_run_downwards(path, module):
    own = _part(module)
    bad = []
    for line, name in imported_modules(path, module):
        top = name.split(".")[0]
        if top in PLUGIN_PACKAGES:
            bad.append(f"line {line}: the framework imports the plugin {name}")
        if top != "colloidkit" or own is None:
            continue
        target = _part(name)
        if target is None or target == own:  # the root package holds only __version__
            continue
        if target in FORBIDDEN.get(own, ()):
            bad.append(f"line {line}: {own} must not import {name}")
        elif LAYERS[target] >= LAYERS[own]:
            bad.append(f"line {line}: {own} (layer {LAYERS[own]}) imports {name} "
                       f"(layer {LAYERS[target]})")
    assert not bad, f"{module}:\n" + "\n".join(bad)


def plugin_modules() -> list[tuple[Path, str]]:
    base = ROOT / "plugins" / "colloidkit_builtin"
    return [(p, _module_name(p, ROOT / "plugins")) for p in sorted(base.rglob("*.py"))]


@pytest.mark.parametrize(("path", "module"), plugin_modules(), ids=lambda v: str(v))
def test_builtin_plugins_use_only_the_lower_layers(path, module):
    bad = [f"line {line}: {name}" for line, name in imported_modules(path, module)
           if name.split(".")[0] == "colloidkit" and _part(name) not in PLUGIN_LAYERS]
    assert not bad, f"{module} imports framework layers above the model:\n" + "\n".join(bad)


def test_the_rule_reads_imports_inside_functions(tmp_path):
    source = tmp_path / "probe.py"
    source.write_text("def f():\n    from colloidkit.engine import runner\n")
    assert (2, "colloidkit.engine") in imported_modules(source, "colloidkit.core.probe")
