"""Plugin discovery: entry points in the group ``colloidkit`` -> pluggy -> kind -> {name: class}.

Built-in models are found exactly like third-party ones. A plugin that fails to import (even by
``sys.exit``), whose hook raises, or that registers a class of the wrong base or without a name
is recorded as broken with its error, and everything else still loads. Two classes registering
the same name for the same kind make that name unusable (asking for it names both providers);
every other name works.
"""

from __future__ import annotations

import functools
import importlib.metadata as md
import traceback
from dataclasses import dataclass, field

import pluggy

from colloidkit.core import hookspecs
from colloidkit.core.interfaces import (
    Component,
    Constraint,
    Hydrodynamics,
    Integrator,
    Monitor,
    Potential,
)

ENTRY_POINT_GROUP = "colloidkit"
KINDS: dict[str, tuple[str, type[Component] | type[Monitor]]] = {
    "potential": ("colloidkit_register_potentials", Potential),
    "hydrodynamics": ("colloidkit_register_hydrodynamics", Hydrodynamics),
    "constraint": ("colloidkit_register_constraints", Constraint),
    "integrator": ("colloidkit_register_integrators", Integrator),
    "monitor": ("colloidkit_register_monitors", Monitor),
}


class PluginError(RuntimeError):
    """A plugin is misdeclared (duplicate name, wrong base class) or unusable."""


@dataclass(frozen=True)
class Entry:
    """One registered model: its class and the distribution/entry point that provided it."""

    cls: type[Component] | type[Monitor]
    provider: str


@dataclass
class Registry:
    """All installed models, by kind and name, plus the plugins that failed to load."""

    models: dict[str, dict[str, Entry]] = field(default_factory=lambda: {k: {} for k in KINDS})
    broken: dict[str, str] = field(default_factory=dict)
    #: kind -> name -> the entries that claim it (two or more): such a name is not usable
    conflicts: dict[str, dict[str, list[Entry]]] = field(
        default_factory=lambda: {k: {} for k in KINDS})
    manager: pluggy.PluginManager | None = None

    def get(self, kind: str, name: str) -> type[Component] | type[Monitor]:
        claimants = self.conflicts.get(kind, {}).get(name)
        if claimants:
            raise PluginError(_conflict_message(kind, name, claimants))
        try:
            return self.models[kind][name].cls
        except KeyError:
            installed = ", ".join(sorted(self.models.get(kind, {}))) or "none"
            raise PluginError(
                f"unknown {kind} kind {name!r}; installed: {installed}{self.broken_note()}"
            ) from None

    def broken_note(self) -> str:
        """``; plugins that failed to load: provider (error), ...`` or '' when none did."""
        if not self.broken:
            return ""
        listed = "; ".join(f"{p} ({e.splitlines()[-1] if e else 'no error text'})"
                           for p, e in sorted(self.broken.items()))
        return f"; plugins that failed to load (see `colloidkit plugins`): {listed}"

    def compiled_rate(self, potential, hydrodynamics, relaxation_basis, stress_controlled: bool,
                      control: float):
        """The first plugin's ``colloidkit_compiled_rate`` for these components, or None."""
        if self.manager is None:
            return None
        return self.manager.hook.colloidkit_compiled_rate(
            potential=potential, hydrodynamics=hydrodynamics,
            relaxation_basis=relaxation_basis, stress_controlled=stress_controlled,
            control=control)

    def names(self, kind: str) -> list[str]:
        return sorted(self.models[kind])

    def monitors(self) -> list[type[Monitor]]:
        """The registered Monitor classes, by name: every run builds and asks each of them."""
        return [self.models["monitor"][name].cls for name in self.names("monitor")]

    def add(self, kind: str, cls: type, provider: str) -> None:
        """Register ``cls`` under its ``name``; PluginError if it is not a class of the kind's
        base or has no name. A second class under a taken name moves the name to
        ``conflicts``."""
        base = KINDS[kind][1]
        if not (isinstance(cls, type) and issubclass(cls, base)):
            raise PluginError(f"{provider} registered {cls!r} as a {kind}, not a {base.__name__}")
        name = getattr(cls, "name", None)
        if not isinstance(name, str) or not name:
            raise PluginError(f"{provider}: {cls.__name__} has no string attribute 'name'")
        entry = Entry(cls, provider)
        if name in self.conflicts[kind]:
            self.conflicts[kind][name].append(entry)
            return
        existing = self.models[kind].get(name)
        if existing is not None and existing.cls is not cls:
            self.conflicts[kind][name] = [self.models[kind].pop(name), entry]
            return
        self.models[kind][name] = entry


def _conflict_message(kind: str, name: str, claimants: list[Entry]) -> str:
    listed = " and ".join(f"{e.cls.__module__}.{e.cls.__name__} (from {e.provider})"
                          for e in claimants)
    return (f"two {kind} plugins named {name!r}: {listed}; uninstall or rename one to use "
            f"{name!r} (every other {kind} works)")


def _provider(ep: md.EntryPoint) -> str:
    dist = getattr(ep, "dist", None)
    return f"{dist.name if dist is not None else '?'}:{ep.name}"


def build_registry(modules: dict[str, object] | None = None) -> Registry:
    """Discover plugins. ``modules`` (provider -> module) replaces entry points, for tests."""
    pm = pluggy.PluginManager(hookspecs.PROJECT)
    pm.add_hookspecs(hookspecs)
    reg = Registry(manager=pm)
    if modules is None:
        modules = {}
        for ep in md.entry_points(group=ENTRY_POINT_GROUP):
            try:
                modules[_provider(ep)] = ep.load()
            except (Exception, SystemExit) as exc:  # noqa: BLE001 - any failure marks it broken
                reg.broken[_provider(ep)] = "".join(
                    traceback.format_exception_only(type(exc), exc)
                ).strip()
    for provider, module in modules.items():
        try:
            pm.register(module, name=provider)
        except Exception as exc:  # noqa: BLE001
            reg.broken[provider] = f"{type(exc).__name__}: {exc}"
    for kind, (hook_name, _) in KINDS.items():
        hook = getattr(pm.hook, hook_name)
        for impl in hook.get_hookimpls():
            provider = impl.plugin_name
            try:
                classes = impl.function()
            except (Exception, SystemExit) as exc:  # noqa: BLE001
                reg.broken[provider] = f"{hook_name} raised {type(exc).__name__}: {exc}"
                continue
            for cls in classes or []:
                try:
                    reg.add(kind, cls, provider)
                except PluginError as exc:
                    reg.broken[provider] = str(exc)
    return reg


@functools.cache
def registry() -> Registry:
    """The process-wide registry of installed plugins (discovered once)."""
    return build_registry()
