"""Plugin discovery through pluggy: built-ins like third parties, duplicates, broken plugins."""

import types

import pytest

from colloidkit.core.hookspecs import hookimpl
from colloidkit.core.interfaces import Potential
from colloidkit.core.registry import PluginError, build_registry, registry


def test_builtin_models_come_from_entry_points():
    reg = registry()
    assert {"debye_huckel", "derjaguin"} <= set(reg.names("potential"))
    assert {"dilute"} <= set(reg.names("hydrodynamics"))
    assert {"base", "no_normal", "rotating_layers"} == set(reg.names("constraint")) & {
        "base", "no_normal", "rotating_layers"}
    assert "auto" in reg.names("integrator")
    provider = reg.models["potential"]["debye_huckel"].provider
    assert provider.startswith("colloidkit:")


def _plugin_module(name, cls_name="Dup"):
    class Dup(Potential):
        pass

    Dup.name = name
    Dup.__name__ = cls_name
    mod = types.ModuleType(f"fake_{cls_name}")

    @hookimpl
    def colloidkit_register_potentials():
        return [Dup]

    mod.colloidkit_register_potentials = colloidkit_register_potentials
    return mod


def test_two_plugins_with_the_same_name_make_only_that_name_unusable():
    reg = build_registry({"pkg_a:one": _plugin_module("same", "A"),
                          "pkg_b:two": _plugin_module("same", "B"),
                          "pkg_c:three": _plugin_module("other", "C")})
    with pytest.raises(PluginError) as err:
        reg.get("potential", "same")
    assert "pkg_a:one" in str(err.value) and "pkg_b:two" in str(err.value)
    assert reg.get("potential", "other").__name__ == "C"
    assert "same" not in reg.names("potential")


def test_plugin_raising_in_its_hook_is_broken_and_others_still_load():
    bad = types.ModuleType("bad")

    @hookimpl
    def colloidkit_register_potentials():
        raise RuntimeError("boom")

    bad.colloidkit_register_potentials = colloidkit_register_potentials
    reg = build_registry({"bad_pkg:bad": bad, "good_pkg:good": _plugin_module("fine", "G")})
    assert "boom" in reg.broken["bad_pkg:bad"]
    assert reg.names("potential") == ["fine"]


def test_registering_a_non_component_marks_its_plugin_broken_and_others_load():
    mod = types.ModuleType("wrong")

    @hookimpl
    def colloidkit_register_potentials():
        return [dict]

    mod.colloidkit_register_potentials = colloidkit_register_potentials
    reg = build_registry({"wrong_pkg:w": mod, "good_pkg:good": _plugin_module("fine", "G")})
    assert "not a Potential" in reg.broken["wrong_pkg:w"]
    assert reg.names("potential") == ["fine"]


def test_unknown_kind_lists_installed():
    with pytest.raises(PluginError, match="installed: .*debye_huckel"):
        registry().get("potential", "lennard_jones")
