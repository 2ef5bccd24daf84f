"""docs/config_reference.md is exactly what scripts/make_config_reference.py generates now."""

from __future__ import annotations

import importlib.util
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "make_config_reference.py"


def _script():
    spec = importlib.util.spec_from_file_location("make_config_reference", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_committed_config_reference_is_up_to_date():
    script = _script()
    expected = script.render(script.json_schema(script.builtin_registry()))
    assert script.PAGE.read_text() == expected, (
        "docs/config_reference.md is stale: run python scripts/make_config_reference.py")


def test_reference_lists_every_builtin_kind_and_every_section():
    script = _script()
    text = script.PAGE.read_text()
    reg = script.builtin_registry()
    for section, kind in script.PLUGIN_SECTIONS.items():
        for name in reg.names(kind):
            assert f"### `{section}: {{kind: {name}}}`" in text
    for section in ("lattice", "flow", "run", "output"):
        assert f"## `{section}`" in text


def test_reference_gives_every_sweep_file_key_and_a_valid_example(tmp_path):
    import yaml

    from colloidkit.workflows.sweep import SWEEP_FILE_KEYS, plan

    script = _script()
    text = script.PAGE.read_text()
    section = text[text.index("## Sweep files"):]
    for key in SWEEP_FILE_KEYS:
        assert f"| `{key}` |" in section
    example = yaml.safe_load(section.split("```yaml")[1].split("```")[0])
    assert set(example) <= set(SWEEP_FILE_KEYS)
    example["base"] = str(SCRIPT.parents[1] / "configs" / "fcc2_full.yaml")
    (tmp_path / "sweep.yaml").write_text(yaml.safe_dump(example))
    chains, _ = plan(tmp_path / "sweep.yaml")
    assert sum(len(c) for c in chains) == 6
