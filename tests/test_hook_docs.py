"""docs/hooks.md documents every hook of colloidkit.core.hookspecs with its exact signature."""

from __future__ import annotations

import inspect
import re
from pathlib import Path

from colloidkit.core import hookspecs

HOOKS_PAGE = Path(__file__).resolve().parents[1] / "docs" / "hooks.md"


def hook_signatures() -> dict[str, str]:
    """name -> 'name(param, ...)' for every hook specification in colloidkit.core.hookspecs."""
    out = {}
    for name, fn in inspect.getmembers(hookspecs, inspect.isfunction):
        if hasattr(fn, f"{hookspecs.PROJECT}_spec"):
            params = ", ".join(inspect.signature(fn).parameters)
            out[name] = f"{name}({params})"
    return out


def test_hookspecs_are_found():
    assert "colloidkit_register_potentials" in hook_signatures()


def test_every_hook_is_documented_with_its_exact_signature():
    text = HOOKS_PAGE.read_text()
    missing = [sig for sig in hook_signatures().values() if f"### `{sig}`" not in text]
    assert not missing, f"docs/hooks.md lacks a '### `signature`' heading for: {missing}"


def test_docs_do_not_describe_hooks_that_do_not_exist():
    documented = re.findall(r"^### `(colloidkit_\w+)\(", HOOKS_PAGE.read_text(), flags=re.M)
    assert sorted(documented) == sorted(hook_signatures())
