"""No module over 500 lines and no function over 80 lines in the package and its plugins.

Every ``.py`` file under ``colloidkit/`` and ``plugins/`` counts, except files inside a ``tests/``
folder. A module's length is its number of lines; a function's (methods and nested functions
included) runs from its ``def`` line to its last line, decorators excluded.

A generated table is exempt from both limits only if its first line is exactly
``# colloidkit: generated table`` (the marker states that a script writes the file and no one
edits it by hand).
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 80
GENERATED_MARKER = "# colloidkit: generated table"


def _sources(root: Path) -> list[Path]:
    files = []
    for top in ("colloidkit", "plugins"):
        for path in sorted((root / top).rglob("*.py")):
            if "tests" not in path.relative_to(root).parts[:-1]:
                files.append(path)
    return files


def _offenders(root: Path) -> list[str]:
    """``file:line what: n lines`` for every module and function over its limit."""
    found = []
    for path in _sources(root):
        text = path.read_text()
        lines = text.splitlines()
        if lines and lines[0] == GENERATED_MARKER:
            continue
        rel = path.relative_to(root)
        if len(lines) > MAX_MODULE_LINES:
            found.append(f"{rel}:1 module: {len(lines)} lines")
        for node in ast.walk(ast.parse(text, filename=str(path))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                if length > MAX_FUNCTION_LINES:
                    found.append(f"{rel}:{node.lineno} {node.name}: {length} lines")
    return found


def test_the_check_finds_long_modules_and_functions(tmp_path):
    body = "def f():\n" + "    x = 1\n" * MAX_FUNCTION_LINES
    (tmp_path / "colloidkit").mkdir()
    (tmp_path / "colloidkit" / "ok.py").write_text(body.replace("    x = 1\n", "", 1))
    (tmp_path / "colloidkit" / "long_function.py").write_text("\n" + body)
    (tmp_path / "plugins" / "p" / "tests").mkdir(parents=True)
    (tmp_path / "plugins" / "p" / "long_module.py").write_text("x = 1\n" * 501)
    (tmp_path / "plugins" / "p" / "tests" / "test_p.py").write_text("x = 1\n" * 501)
    (tmp_path / "plugins" / "p" / "table.py").write_text(GENERATED_MARKER + "\n" + "x = 1\n" * 600)
    assert _offenders(tmp_path) == [
        f"colloidkit/long_function.py:2 f: {MAX_FUNCTION_LINES + 1} lines",
        "plugins/p/long_module.py:1 module: 501 lines",
    ]


def test_no_module_or_function_is_too_long():
    names = {p.relative_to(ROOT).as_posix() for p in _sources(ROOT)}
    assert "plugins/colloidkit_builtin/hydrodynamics/_ewald_kernels.py" in names
    offenders = _offenders(ROOT)
    assert not offenders, (
        f"over {MAX_MODULE_LINES} lines per module or {MAX_FUNCTION_LINES} per function:\n"
        + "\n".join(offenders)
    )
