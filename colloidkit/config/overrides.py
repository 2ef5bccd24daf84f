"""Settings applied to loaded config data: dotted ``KEY=VALUE`` overrides, and switches of a
plugin's kind (or the flow mode) that drop the parameters the new choice does not take."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import yaml

from colloidkit.config.reading import StrictLoader, check_plain
from colloidkit.config.sections import PLUGIN_SECTIONS, ConfigError
from colloidkit.core.registry import PluginError, Registry, registry


def parse_override(item: str) -> tuple[list[str], Any]:
    """``a.b.c=VALUE`` -> (['a','b','c'], yaml-parsed VALUE)."""
    if "=" not in item:
        raise ConfigError(f"--set {item!r}: expected KEY=VALUE, e.g. lattice.phi=0.2")
    key, _, value = item.partition("=")
    path = [p for p in key.strip().split(".") if p]
    if not path:
        raise ConfigError(f"--set {item!r}: empty key")
    try:
        parsed = yaml.load(value, Loader=StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        raise ConfigError(f"--set {key}: value is not valid YAML: {exc}") from None
    check_plain(parsed, f"--set {key.strip()}")
    return path, parsed


@dataclass(frozen=True)
class DroppedKeys:
    """Parameters removed from a plugin section because its newly set kind does not take them."""

    switch: str  # the dotted switch key: hydrodynamics.kind, flow.mode, ...
    kind: str
    keys: tuple[str, ...]

    def notice(self) -> str:
        """The one-line message shown on stderr."""
        return (f"note: {self.switch}={self.kind} does not take "
                f"{', '.join(self.keys)}; dropped from the config")


def stderr_notice(dropped: DroppedKeys) -> None:
    """Print a DroppedKeys notice on stderr (the default of ``apply_settings``)."""
    print(dropped.notice(), file=sys.stderr)


#: The switch key of each section whose parameters depend on it: the plugin sections' kind and
#: the flow mode (each mode takes its own control).
SWITCH_KEYS = {**{section: "kind" for section in PLUGIN_SECTIONS}, "flow": "mode"}
FLOW_CONTROLS = {"rate": "shear_rate", "stress": "shear_stress"}


def accepted_keys(section: str, choice: Any, reg: Registry | None = None) -> set[str] | None:
    """Keys a section takes when its switch key (SWITCH_KEYS) is ``choice``; None if unknown."""
    if section == "flow":
        control = FLOW_CONTROLS.get(str(choice))
        return None if control is None else {"mode", control}
    try:
        return set((reg or registry()).get(PLUGIN_SECTIONS[section], str(choice)).Params
                   .model_fields) | {"kind"}
    except PluginError:
        return None


def switch_kind(section: str, data: dict[str, Any], kind: Any, keep: set[str] = frozenset(),
                reg: Registry | None = None) -> tuple[dict[str, Any], DroppedKeys | None]:
    """Section ``data`` with its switch key (``kind``, or ``mode`` for flow) set to ``kind``,
    keeping only the parameters that choice accepts.

    Keys in ``keep`` (set explicitly next to the kind) are never dropped, so a key the new kind
    rejects there is still an error. An unknown kind drops nothing: validation reports it.
    """
    switch = SWITCH_KEYS[section]
    out = {**data, switch: kind}
    accepted = accepted_keys(section, kind, reg)
    if accepted is None:
        return out, None
    dropped = tuple(k for k in out if k not in accepted and k not in keep)
    for k in dropped:
        del out[k]
    return out, DroppedKeys(f"{section}.{switch}", str(kind), dropped) if dropped else None


def _set_path(out: dict[str, Any], dotted: str, value: Any) -> list[str]:
    """Set ``out[a][b]... = value`` for ``dotted`` = 'a.b...' in place; return the path."""
    path = [p for p in dotted.split(".") if p]
    if not path:
        raise ConfigError(f"{dotted!r}: empty key")
    node = out
    for p in path[:-1]:
        nxt = node.setdefault(p, {})
        if not isinstance(nxt, dict):
            raise ConfigError(f"{dotted}: {p} is not a section")
        node = nxt
    node[path[-1]] = value
    return path


def apply_settings(data: dict[str, Any], settings: dict[str, Any], reg: Registry | None = None,
                   notify: Callable[[DroppedKeys], None] | None = stderr_notice
                   ) -> dict[str, Any]:
    """Return a copy of ``data`` with each dotted key (``lattice.phi``) set to its value, in
    order. Values are used as given (already parsed).

    Setting a plugin section's kind (``hydrodynamics.kind``) switches the model: parameters of
    the old kind that the new one does not accept are dropped (``switch_kind``) and ``notify``
    is called with what was dropped; parameters set in the same ``settings`` are kept. Setting
    ``flow.mode`` likewise drops the other mode's control (``shear_rate`` or ``shear_stress``).
    """
    return _apply(data, list(settings.items()), reg, notify)


def _apply(data: dict[str, Any], pairs: list[tuple[str, Any]], reg: Registry | None,
           notify: Callable[[DroppedKeys], None] | None) -> dict[str, Any]:
    """``apply_settings`` on (dotted key, value) pairs, set in order."""
    out = json.loads(json.dumps(data))
    paths = [_set_path(out, dotted, value) for dotted, value in pairs]
    for path in paths:
        if len(path) != 2 or SWITCH_KEYS.get(path[0]) != path[1]:
            continue
        section = out[path[0]]
        if not isinstance(section, dict):
            continue
        keep = {p[1] for p in paths if len(p) == 2 and p[0] == path[0]}
        out[path[0]], dropped = switch_kind(path[0], section, section[path[1]], keep, reg)
        if dropped is not None and notify is not None:
            notify(dropped)
    return out


def apply_overrides(data: dict[str, Any], overrides: list[str], reg: Registry | None = None,
                    notify: Callable[[DroppedKeys], None] | None = stderr_notice
                    ) -> dict[str, Any]:
    """Return a copy of ``data`` with each ``KEY=VALUE`` override (VALUE as YAML) applied, as
    one ``apply_settings`` call (a kind switch keeps the keys set beside it)."""
    pairs = []
    for item in overrides:
        path, value = parse_override(item)
        pairs.append((".".join(path), value))
    return _apply(data, pairs, reg, notify)
