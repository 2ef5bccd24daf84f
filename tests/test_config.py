"""Config parsing: every invalid input is a ConfigError naming its field; overrides; hashing."""

import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from colloidkit.config import (
    ConfigError,
    apply_overrides,
    apply_settings,
    json_schema,
    load_config,
    parse_config,
    read_yaml,
)


def test_valid_config_resolves_with_defaults(base_config, builtin_registry):
    cfg = parse_config(base_config, builtin_registry)
    resolved = cfg.resolved()
    assert resolved["potential"]["kappa"] == 2.0
    assert resolved["hydrodynamics"] == {"kind": "dilute"}
    assert resolved["run"]["cycles"] >= 1
    assert len(cfg.hash()) == 16


def test_hash_ignores_output_but_not_physics(base_config, builtin_registry):
    a = parse_config(base_config, builtin_registry).hash()
    base_config["output"] = {"dir": "elsewhere"}
    assert parse_config(base_config, builtin_registry).hash() == a
    base_config["potential"]["kappa"] = 2.5
    assert parse_config(base_config, builtin_registry).hash() != a


@pytest.mark.parametrize("mutate, field, text", [
    (lambda c: c["lattice"].update(phy=0.3), "lattice.phy", "did you mean 'phi'"),
    (lambda c: c["potential"].update(kapa=1.0), "potential.kapa", "did you mean 'kappa'"),
    (lambda c: c.update(lattise={}), "lattise", "did you mean 'lattice'"),
    (lambda c: c["potential"].update(kind="coulomb"), "potential.kind", "installed: "),
    (lambda c: c["hydrodynamics"].update(kind="nope"), "hydrodynamics.kind", "dilute"),
    (lambda c: c["potential"].update(kappa=0.0), "potential.kappa", ""),
    (lambda c: c["potential"].update(kappa=-1.0), "potential.kappa", ""),
    (lambda c: c["potential"].update(kappa=math.nan), "potential.kappa", "finite"),
    (lambda c: c["flow"].update(shear_rate=math.inf), "flow.shear_rate", "finite"),
    (lambda c: c["lattice"].update(phi="high"), "lattice.phi", ""),
    (lambda c: c["lattice"].update(phi=0.8), "lattice", "largest phi"),
    (lambda c: c["lattice"].update(kind="hcp"), "lattice.kind", ""),
    (lambda c: c["flow"].update(mode="rate", shear_rate=None), "flow", "needs 'shear_rate'"),
    (lambda c: c["flow"].update(mode="stress"), "flow", "needs 'shear_stress'"),
    (lambda c: c["flow"].update(shear_rate=-0.1), "flow.shear_rate", ""),
    (lambda c: c["integrator"].update(rtol=0.0), "integrator.rtol", ""),
    (lambda c: c.pop("potential"), "potential", "missing"),
    (lambda c: c["lattice"].update(kind="basis"), "lattice", "needs 'vectors"),
])
def test_invalid_config_names_the_field(base_config, builtin_registry, mutate, field, text):
    mutate(base_config)
    with pytest.raises(ConfigError) as err:
        parse_config(base_config, builtin_registry)
    assert str(err.value).startswith(field)
    assert text in str(err.value)


def test_basis_lattice_is_rescaled_to_phi(base_config, builtin_registry):
    base_config["lattice"] = {"kind": "basis", "vectors": [[3, 0, 0], [0, 3, 0], [0, 0, 3]],
                              "phi": 0.2}
    cfg = parse_config(base_config, builtin_registry)
    from colloidkit.geometry.lattice import volume_fraction

    assert volume_fraction(cfg.lattice.initial_basis()) == pytest.approx(0.2)


def test_overrides_are_parsed_as_yaml(base_config):
    out = apply_overrides(base_config, ["lattice.phi=0.2", "potential.kappa=4",
                                        "lattice.vectors=[[1,0,0],[0,2,0],[0,0,3]]",
                                        "run.error_estimate=true"])
    assert out["lattice"]["phi"] == 0.2 and out["potential"]["kappa"] == 4
    assert out["lattice"]["vectors"] == [[1, 0, 0], [0, 2, 0], [0, 0, 3]]
    assert out["run"]["error_estimate"] is True
    assert base_config["lattice"]["phi"] == 0.33  # the input is not modified
    with pytest.raises(ConfigError, match="KEY=VALUE"):
        apply_overrides(base_config, ["lattice.phi"])


def test_malformed_yaml_is_a_config_error(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("lattice: {kind: fcc2, phi: [0.3\n")
    with pytest.raises(ConfigError, match="malformed YAML"):
        read_yaml(p)
    p.write_text("!!python/object/apply:os.system ['echo unsafe']\n")
    with pytest.raises(ConfigError, match="malformed YAML"):
        read_yaml(p)  # safe_load refuses arbitrary tags


def test_schema_lists_every_installed_plugin(builtin_registry):
    schema = json_schema(builtin_registry)
    kinds = {v["properties"]["kind"]["const"] for v in schema["properties"]["potential"]["oneOf"]}
    assert {"debye_huckel", "derjaguin"} <= kinds
    assert schema["additionalProperties"] is False


@settings(max_examples=100, deadline=None)
@given(st.dictionaries(st.sampled_from(["phi", "kind", "perturbation", "seed", "vectors", "bogus"]),
                       st.one_of(st.floats(allow_nan=True), st.integers(), st.text(max_size=5),
                                 st.none()), max_size=4))
def test_random_lattice_sections_never_crash_unexpectedly(builtin_registry, section):
    data = {"lattice": section, "potential": {"kind": "debye_huckel", "kappa": 2.0},
            "flow": {"mode": "rate", "shear_rate": 0.01}}
    try:
        parse_config(data, builtin_registry)
    except ConfigError as exc:
        assert str(exc).split(":")[0].startswith("lattice")


def test_yaml_roundtrip_of_resolved_config(base_config, builtin_registry):
    cfg = parse_config(base_config, builtin_registry)
    again = parse_config(yaml.safe_load(yaml.safe_dump(cfg.resolved())), builtin_registry)
    assert again.hash() == cfg.hash()


# ------------------------------------------------------------------ switching a model kind ---

FULL = Path(__file__).resolve().parents[1] / "configs" / "fcc2_full.yaml"
README = Path(__file__).resolve().parents[1] / "README.md"


def _readme_switches() -> list[tuple[str, str]]:
    """(dotted key, value) of every ablation switch the README's 'Ablations' paragraph names."""
    text = " ".join(README.read_text().split())
    paragraph = text[text.index("Ablations are one word"):].split(". ")[0]
    found = re.findall(r"`([a-z_]+\.[a-z_]+)` \(([^)]*)\)", paragraph)
    return [(key, value) for key, values in found for value in re.findall(r"`(\w+)`", values)]


def test_readme_names_the_ablation_switches():
    keys = {k for k, _ in _readme_switches()}
    assert {"hydrodynamics.kind", "constraint.kind", "flow.mode", "integrator.kind"} <= keys
    assert ("hydrodynamics.kind", "dilute") in _readme_switches()


@pytest.mark.parametrize("key, value", _readme_switches())
def test_every_readme_ablation_switch_validates_on_the_main_config(key, value, builtin_registry):
    overrides = [f"{key}={value}"]
    if (key, value) == ("flow.mode", "stress"):  # a stress-controlled run needs its stress
        overrides.append("flow.shear_stress=0.02")
    cfg = load_config(FULL, overrides, builtin_registry)
    section, field = key.split(".")
    assert getattr(getattr(cfg, section), field) == value


def test_switching_kind_drops_the_parameters_the_new_kind_rejects(capsys, builtin_registry):
    data = apply_overrides(read_yaml(FULL), ["hydrodynamics.kind=dilute"], builtin_registry)
    assert data["hydrodynamics"] == {"kind": "dilute"}
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["note: hydrodynamics.kind=dilute does not take ewald_tol, lubrication_cutoff;"
                   " dropped from the config"]
    data = apply_overrides(read_yaml(FULL), ["hydrodynamics.kind=far_field"], builtin_registry)
    assert data["hydrodynamics"] == {"kind": "far_field", "ewald_tol": 1e-8}  # accepted: kept
    assert "lubrication_cutoff" in capsys.readouterr().err


def test_a_key_set_beside_the_kind_is_kept_and_still_an_error(builtin_registry):
    with pytest.raises(ConfigError, match="hydrodynamics.ewald_tol: unknown key; this model "
                                          "takes no parameters"):
        load_config(FULL, ["hydrodynamics.kind=dilute", "hydrodynamics.ewald_tol=1e-6"],
                    builtin_registry)


def test_switching_to_an_unknown_kind_drops_nothing_and_lists_the_installed(builtin_registry):
    notes = []
    data = apply_settings(read_yaml(FULL), {"hydrodynamics.kind": "stokesain"}, builtin_registry,
                          notes.append)
    assert notes == [] and data["hydrodynamics"]["lubrication_cutoff"] == 4.0
    with pytest.raises(ConfigError, match="installed: dilute, far_field, stokesian"):
        parse_config(data, builtin_registry)


def test_switching_flow_mode_drops_the_other_control(builtin_registry):
    notes = []
    data = apply_settings(read_yaml(FULL), {"flow.mode": "stress", "flow.shear_stress": 0.02},
                          builtin_registry, notes.append)
    assert data["flow"] == {"mode": "stress", "shear_stress": 0.02}
    assert [n.keys for n in notes] == [("shear_rate",)]


def _with_plugin(hook: str, *classes):
    """The built-in registry plus a third-party module whose ``hook`` returns ``classes``."""
    import importlib
    import types

    from conftest import BUILTIN_MODULES

    from colloidkit.core.hookspecs import hookimpl
    from colloidkit.core.registry import build_registry

    @hookimpl(specname=hook)
    def register():
        return list(classes)

    module = types.ModuleType("third_party")
    module.register = register
    modules = {k: importlib.import_module(v) for k, v in BUILTIN_MODULES.items()}
    return build_registry({**modules, "third:party": module})


def _default_hydrodynamics():
    from colloidkit.core.interfaces import Hydrodynamics

    class Mine(Hydrodynamics):
        name = "mine"
        default = True

        def resistance(self, lattice):
            raise NotImplementedError

    return Mine


def test_left_out_plugin_sections_get_the_kind_that_declares_itself_default(base_config,
                                                                             builtin_registry):
    for section in ("hydrodynamics", "constraint", "integrator"):
        del base_config[section]
    resolved = parse_config(base_config, builtin_registry).resolved()
    for section in ("hydrodynamics", "constraint", "integrator"):
        kind = resolved[section]["kind"]
        assert builtin_registry.get(section, kind).default
        assert [n for n in builtin_registry.names(section)
                if builtin_registry.get(section, n).default] == [kind]
    assert not any(builtin_registry.get("potential", n).default
                   for n in builtin_registry.names("potential"))


def test_two_default_claimants_make_the_kind_required_and_are_named(base_config):
    reg = _with_plugin("colloidkit_register_hydrodynamics", _default_hydrodynamics())
    del base_config["hydrodynamics"]
    with pytest.raises(ConfigError) as err:
        parse_config(base_config, reg)
    message = str(err.value)
    assert message.startswith("hydrodynamics.kind: required")
    assert "'dilute' (from colloidkit:hydrodynamics)" in message
    assert "'mine' (from third:party)" in message
    base_config["hydrodynamics"] = {"kind": "dilute"}
    assert parse_config(base_config, reg).hydrodynamics.kind == "dilute"
    schema = json_schema(reg)
    assert "hydrodynamics" in schema["required"]
    assert "default" not in schema["properties"]["hydrodynamics"]


def test_a_plugin_section_without_a_default_is_required(base_config, builtin_registry):
    del base_config["potential"]
    with pytest.raises(ConfigError, match=r"^potential: required section is missing; "
                                          r"installed kinds: debye_huckel, derjaguin"):
        parse_config(base_config, builtin_registry)
    base_config["potential"] = {"kappa": 2.0}
    with pytest.raises(ConfigError, match=r"^potential\.kind: required; installed kinds: "):
        parse_config(base_config, builtin_registry)


def test_a_third_party_default_potential_makes_the_potential_section_optional(base_config):
    from colloidkit.core.interfaces import Potential

    class Flat(Potential):
        name = "flat"
        default = True

        def energy(self, lattice):
            return 0.0

        def stress(self, lattice):
            return np.zeros((3, 3))

        def modulus(self, lattice):
            return 0.0

    reg = _with_plugin("colloidkit_register_potentials", Flat)
    del base_config["potential"]
    assert parse_config(base_config, reg).potential.kind == "flat"
    assert json_schema(reg)["required"] == ["lattice", "flow"]


def test_schema_gives_each_default_kind_and_requires_the_sections_without_one(builtin_registry):
    schema = json_schema(builtin_registry)
    assert schema["required"] == ["lattice", "potential", "flow"]
    assert "default" not in schema["properties"]["potential"]
    for section in ("hydrodynamics", "constraint", "integrator"):
        sub = schema["properties"][section]
        default = sub["default"]["kind"]
        assert builtin_registry.get(section, default).default
        for variant in sub["oneOf"]:
            kind = variant["properties"]["kind"]
            assert ("kind" not in variant.get("required", [])) == (kind["const"] == default)
            assert kind.get("default") == (default if kind["const"] == default else None)
