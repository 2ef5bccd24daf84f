"""How `colloidkit properties` labels its output: the basis layout."""

import json
from pathlib import Path

import numpy as np
from click.testing import CliRunner

from colloidkit.cli import cli
from colloidkit.config import parse_config
from colloidkit.workflows.properties import static_properties

ROOT = Path(__file__).resolve().parents[1]

VECTORS = [[0.5, 0.0, 2.9], [3.0, 0.0, 0.2], [1.2, 2.6, 0.4]]


def test_basis_rows_are_the_vectors_lattice_vectors_takes(base_config, builtin_registry):
    base_config["lattice"] = {"kind": "basis", "vectors": VECTORS}
    config = parse_config(base_config, builtin_registry)
    props = static_properties(config, builtin_registry)
    assert props["basis"] == VECTORS
    assert props["basis_layout"].startswith("rows are the vectors x1, x2, x3")
    assert np.array_equal(np.array(props["basis"]).T, config.lattice.initial_basis(False))


def test_properties_json_states_the_basis_layout():
    config = str(ROOT / "configs" / "fcc2_dilute.yaml")
    out = CliRunner().invoke(cli, ["properties", config, "--json"])
    assert out.exit_code == 0, out.output
    props = json.loads(out.output)
    assert "as lattice.vectors takes them" in props["basis_layout"]
    assert len(props["basis"]) == 3
