"""Run configuration: YAML -> validated, resolved pydantic models.

Sections: lattice, potential, hydrodynamics, constraint, flow, integrator, run, output.
Plugin sections (potential, hydrodynamics, constraint, integrator) are chosen by ``kind:`` and
validated by that plugin's own ``Params`` model. Unknown keys are errors naming the closest valid
key; an unknown kind lists the installed ones. YAML is read with ``yaml.safe_load``'s loader
only, as UTF-8, and a key given twice in one mapping is an error; values must be plain data
(mappings with string keys, lists, strings, numbers, booleans, null): a YAML date or ``!!binary``
value is an error naming the field.
"""

from __future__ import annotations

import datetime
import difflib
import hashlib
import json
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    ValidationError,
    field_validator,
    model_serializer,
    model_validator,
)

from colloidkit.core.registry import PluginError, Registry, registry
from colloidkit.geometry import lattice as lat

PLUGIN_SECTIONS = {
    "potential": "potential",
    "hydrodynamics": "hydrodynamics",
    "constraint": "constraint",
    "integrator": "integrator",
}
DEFAULT_KINDS = {"hydrodynamics": "dilute", "constraint": "base", "integrator": "auto"}


class ConfigError(ValueError):
    """An invalid configuration; the message names the offending field."""


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class LatticeConfig(_Section):
    """Initial lattice. Named kinds need ``phi``; ``basis`` takes three vectors x1, x2, x3."""

    kind: Literal["bcc", "fcc1", "fcc2", "sc", "bcc_cubic", "fcc_cubic", "fcc111", "bcc110",
                  "basis"] = Field(
        description="orientation (CONVENTIONS.md), 'fcc111'/'bcc110' (densest layers in the "
                    "sliding plane, turned by shear_angle) or 'basis' for explicit vectors")
    phi: float | None = Field(default=None, gt=0.0, lt=1.0,
                              description="volume fraction; rescales a 'basis' lattice")
    vectors: list[list[float]] | None = Field(
        default=None, description="kind 'basis': [x1, x2, x3], three 3-vectors (units a)")
    perturbation: float = Field(default=0.0, ge=0.0,
                                description="size of the symmetry-breaking kick to x3 (units a)")
    seed: int = Field(default=0, ge=0,
                      description="seed of the kick's direction in the e1-e3 plane (>= 0: "
                                  "numpy's generators take non-negative seeds only)")
    noise: float = Field(
        default=0.0, ge=0.0,
        description="symmetry-breaking noise during the run: random strains in the allowed "
                    "motions, of rms noise * sqrt(strain elapsed) per kick (Brownian scaling; "
                    "seeded by seed). 0: none, slips then grow out of round-off "
                    "(docs/accuracy.md, 'Slips seeded by round-off')")
    noise_interval: float = Field(
        default=0.005, gt=0.0, description="strain between noise kicks (with noise > 0)")
    shear_angle: float = Field(
        default=0.0, description="kinds fcc111, bcc110: angle (degrees) from a nearest-neighbour "
                                 "row of the layer to the flow direction e1; 0 is fcc1 or bcc, "
                                 "30 is fcc2 (docs/theory.md)")

    @field_validator("vectors")
    @classmethod
    def _three_vectors(cls, v: list[list[float]] | None) -> list[list[float]] | None:
        if v is None:
            return v
        if len(v) != 3 or any(len(row) != 3 for row in v):
            raise ValueError("vectors must be three 3-vectors [x1, x2, x3]")
        if not all(math.isfinite(c) for row in v for c in row):
            raise ValueError("vectors must be finite")
        if abs(np.linalg.det(np.array(v, dtype=float))) < 1e-12:
            raise ValueError("vectors are linearly dependent")
        return v

    @model_validator(mode="after")
    def _consistent(self) -> LatticeConfig:
        if self.kind == "basis":
            if self.vectors is None:
                raise ValueError("kind 'basis' needs 'vectors: [x1, x2, x3]'")
        else:
            if self.phi is None:
                raise ValueError(f"kind {self.kind!r} needs 'phi'")
            if self.vectors is not None:
                raise ValueError(f"'vectors' is only for kind 'basis', not {self.kind!r}")
        if self.shear_angle != 0.0 and self.kind not in lat.ORIENTED_KINDS:
            raise ValueError(f"'shear_angle' is only for kinds {', '.join(lat.ORIENTED_KINDS)}, "
                             f"not {self.kind!r}")
        x = self.initial_basis(perturbed=False)
        try:
            lat.check_no_overlap(x)
        except lat.LatticeError as exc:
            raise ValueError(str(exc)) from None
        return self

    @model_serializer(mode="wrap")
    def _dump(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        # the other kinds leave shear_angle out, so their config hashes predate the field
        out = handler(self)
        if self.kind not in lat.ORIENTED_KINDS:
            out.pop("shear_angle", None)
        return out

    def initial_basis(self, perturbed: bool = True) -> np.ndarray:
        """The starting lattice X (columns), scaled to phi, kicked when ``perturbed``."""
        if self.kind == "basis":
            x = np.array(self.vectors, dtype=float).T
            if np.linalg.det(x) < 0:
                raise ValueError("vectors must form a right-handed basis (det > 0)")
            if self.phi is not None:
                x = lat.scale_to_phi(x, self.phi)
        else:
            x = lat.build(self.kind, self.phi, self.shear_angle)
        return lat.perturb(x, self.perturbation, self.seed) if perturbed else x


class FlowConfig(_Section):
    """Controlled shear rate (``mode: rate``) or controlled shear stress (``mode: stress``)."""

    mode: Literal["rate", "stress"] = Field(description="controlled shear rate or stress")
    shear_rate: float | None = Field(default=None, gt=0.0,
                                     description="mode rate: G12, units 3 eps psi^2/(eta_s a^2)")
    shear_stress: float | None = Field(default=None, gt=0.0,
                                       description="mode stress: S12, units 3 eps psi^2 / a^2")

    @model_validator(mode="after")
    def _one_control(self) -> FlowConfig:
        need, other = ("shear_rate", "shear_stress") if self.mode == "rate" else (
            "shear_stress", "shear_rate")
        if getattr(self, need) is None:
            raise ValueError(f"mode {self.mode!r} needs '{need}'")
        if getattr(self, other) is not None:
            raise ValueError(f"mode {self.mode!r} takes '{need}', not '{other}'")
        return self


class RunConfig(_Section):
    """When to stop and what to average (strain measured in units of the lattice period)."""

    cycles: int = Field(default=3, ge=1, description="whole cycles averaged at steady state")
    max_cycles: int = Field(default=400, ge=1, description="give up (steady: false) after this")
    steady_tol: float = Field(default=1e-3, gt=0.0, description="relative cycle-to-cycle change")
    steady_keys: list[str] | None = Field(
        default=None, description="summary keys that must be steady (default: shear_stress "
        "at controlled rate or shear_rate at controlled stress, and N1, N2, which at high "
        "rates settle tens of cycles after the shear stress; docs/accuracy.md)")
    period: float | None = Field(
        default=None, gt=0.0,
        description="cycle length in strain (default: the lattice's own averaging cycle; "
                    "required for a lattice without layers normal to e2). At least "
                    "MIN_CYCLE_FRACTION = 0.01 of the lattice's own cycle (0.01 strain without "
                    "one): every integration step records each cycle boundary it crosses, so a "
                    "far shorter cycle would make a run that never ends while its memory grows")
    max_period_cycles: int = Field(default=32, ge=1,
                                   description="longest true period searched, in cycles")
    error_estimate: bool = Field(default=False,
                                 description="rerun at tenfold tighter tolerances")
    ensemble: int = Field(default=1, ge=1, le=64,
                          description="runs with lattice.seed, seed+1, ...; their spread is an "
                                      "uncertainty component (needs lattice.perturbation > 0 or "
                                      "lattice.noise > 0)")
    energy_balance_tol: float = Field(default=1e-3, gt=0.0,
                                      description="flag runs whose eq. 17 residual exceeds this")
    max_wall_time_s: float | None = Field(default=None, gt=0.0,
                                          description="stop (steady: false) after this long")
    symmetry_breaking: float = Field(
        default=1e-6, gt=0.0, lt=0.01,
        description="strain of the perturbation every steady orbit must survive: an orbit with "
                    "a Floquet multiplier above 1 is left by a kick of this size along its "
                    "unstable direction; one whose transient growth would carry it beyond 1% "
                    "strain is averaged under persistent noise of this level instead "
                    "(docs/accuracy.md, 'Steady means stable')")

    @field_validator("steady_keys")
    @classmethod
    def _known_keys(cls, keys: list[str] | None) -> list[str] | None:
        from colloidkit.model.summary import SUMMARY_KEYS

        if keys is not None:
            if not keys:
                raise ValueError("give at least one key, or leave steady_keys out")
            unknown = [k for k in keys if k not in SUMMARY_KEYS]
            if unknown:
                raise ValueError(f"unknown keys {unknown}; valid: {', '.join(SUMMARY_KEYS)}")
        return keys


class OutputConfig(_Section):
    """Where and what to write."""

    dir: str | None = Field(default=None, description="run directory (default runs/<name>-<hash>)")
    timeseries: bool = Field(default=True,
                             description="record and write timeseries.h5 (false: only the first "
                                         "and last state are kept, e.g. for a failed run)")
    every: int = Field(default=1, ge=1, description="store every k-th accepted step")


class PluginSection(BaseModel):
    """A plugin section after validation: the kind and that plugin's own parameters."""

    model_config = ConfigDict(frozen=True, arbitrary_types_allowed=True)
    kind: str
    params: Any

    def dump(self) -> dict[str, Any]:
        return {"kind": self.kind, **self.params.model_dump(mode="json")}


class Config(BaseModel):
    """A complete, validated run configuration."""

    model_config = ConfigDict(frozen=True, arbitrary_types_allowed=True)
    lattice: LatticeConfig
    potential: PluginSection
    hydrodynamics: PluginSection
    constraint: PluginSection
    flow: FlowConfig
    integrator: PluginSection
    run: RunConfig = RunConfig()
    output: OutputConfig = OutputConfig()

    def resolved(self) -> dict[str, Any]:
        """Every setting, defaults filled in, as plain data."""
        out: dict[str, Any] = {}
        for name in Config.model_fields:
            section = getattr(self, name)
            out[name] = section.dump() if isinstance(section, PluginSection) else \
                section.model_dump(mode="json", exclude_none=True)
        return out

    def hash(self) -> str:
        """Short SHA-256 of the physics and numerics (the output section is excluded)."""
        data = {k: v for k, v in self.resolved().items() if k != "output"}
        blob = json.dumps(data, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()[:16]


SECTION_MODELS: dict[str, type[BaseModel]] = {
    "lattice": LatticeConfig, "flow": FlowConfig, "run": RunConfig, "output": OutputConfig,
}
ALL_SECTIONS = ("lattice", "potential", "hydrodynamics", "constraint", "flow", "integrator",
                "run", "output")


def _suggest(word: str, options: list[str]) -> str:
    if not options:
        return "; this model takes no parameters"
    close = difflib.get_close_matches(word, options, n=1)
    return f"; did you mean {close[0]!r}?" if close else f"; valid keys: {', '.join(options)}"


def _format(section: str, exc: ValidationError, model: type[BaseModel]) -> str:
    msgs = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in (section, *err["loc"]))
        if err["type"] == "extra_forbidden":
            hint = _suggest(str(err["loc"][-1]), list(model.model_fields))
            msgs.append(f"{loc}: unknown key{hint}")
        else:
            msgs.append(f"{loc}: {err['msg'].removeprefix('Value error, ')}")
    return "; ".join(msgs)


def _plugin_section(section: str, data: Any, reg: Registry) -> PluginSection:
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{section}: expected a mapping, got {type(data).__name__}")
    data = dict(data)
    kind = data.pop("kind", DEFAULT_KINDS.get(section))
    if kind is None:
        raise ConfigError(f"{section}.kind: required; installed: {', '.join(reg.names(section))}")
    try:
        cls = reg.get(PLUGIN_SECTIONS[section], str(kind))
    except PluginError as exc:
        raise ConfigError(f"{section}.kind: {exc}") from None
    try:
        params = cls.Params.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(_format(section, exc, cls.Params)) from None
    return PluginSection(kind=str(kind), params=params)


def resolve_section(section: str, data: Any, reg: Registry | None = None) -> dict[str, Any]:
    """A plugin section validated and dumped: its kind and every parameter, defaults filled."""
    return _plugin_section(section, data, reg or registry()).dump()


def _check_finite(data: Any, path: str) -> None:
    if isinstance(data, float) and not math.isfinite(data):
        raise ConfigError(f"{path}: must be finite, got {data}")
    if isinstance(data, dict):
        for k, v in data.items():
            _check_finite(v, f"{path}.{k}" if path else str(k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            _check_finite(v, f"{path}[{i}]")


def parse_config(data: Any, reg: Registry | None = None) -> Config:
    """Validate a config mapping (already loaded from YAML) into a Config."""
    reg = reg or registry()
    if not isinstance(data, dict):
        raise ConfigError(f"config: expected a mapping of sections, got {type(data).__name__}")
    for key in data:
        if key not in ALL_SECTIONS:
            raise ConfigError(f"{key}: unknown section{_suggest(str(key), list(ALL_SECTIONS))}")
    for key in ("lattice", "potential", "flow"):
        if key not in data:
            raise ConfigError(f"{key}: required section is missing")
    _check_finite(data, "")
    sections: dict[str, Any] = {}
    for name in ALL_SECTIONS:
        raw = data.get(name)
        if name in PLUGIN_SECTIONS:
            sections[name] = _plugin_section(name, raw, reg)
            continue
        model = SECTION_MODELS[name]
        if raw is not None and not isinstance(raw, dict):
            raise ConfigError(f"{name}: expected a mapping, got {type(raw).__name__}")
        try:
            sections[name] = model.model_validate(raw or {})
        except ValidationError as exc:
            raise ConfigError(_format(name, exc, model)) from None
    lattice = sections["lattice"]
    if sections["run"].ensemble > 1 and lattice.perturbation == 0.0 and lattice.noise == 0.0:
        raise ConfigError("run.ensemble: members differ only by lattice.seed, which sets the "
                          "initial kick and the noise; with lattice.perturbation and "
                          "lattice.noise both 0 they are identical: set one > 0")
    _check_cycle(lattice, sections["run"])
    return Config(**sections)


#: ``run.period`` must be at least this fraction of the lattice's own averaging cycle (or of one
#: strain unit for a lattice without one); see the field's description.
MIN_CYCLE_FRACTION = 0.01


def _check_cycle(lattice: LatticeConfig, run: RunConfig) -> None:
    """Refuse an averaging cycle the runner cannot use: none at all (no layers normal to e2 and
    no run.period) or one shorter than MIN_CYCLE_FRACTION of the lattice's own."""
    try:
        natural = lat.averaging_period(lat.lll_reduce(lattice.initial_basis())[0])
    except ValueError as exc:
        raise ConfigError(f"lattice: {exc}") from None
    if run.period is None:
        if natural is None:
            raise ConfigError("run.period: the lattice has no layers normal to e2, so it has no "
                              "averaging cycle of its own: set run.period (a strain)")
        return
    floor = MIN_CYCLE_FRACTION * (natural[0] if natural is not None else 1.0)
    if run.period < floor:
        raise ConfigError(f"run.period: {run.period:g} is shorter than {floor:.3g} "
                          f"({MIN_CYCLE_FRACTION:g} of the lattice's own cycle): every "
                          "integration step would record a cycle boundary per period crossed, "
                          "and the run would not end")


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


class DuplicateKeyError(yaml.YAMLError):
    """A key given twice in one YAML mapping."""


class StrictLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a key given twice in one mapping (instead of silently
    keeping the last)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        """A mapping; DuplicateKeyError names a repeated key and both of its lines."""
        first: dict[Any, yaml.Mark] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                seen = first.setdefault(key, key_node.start_mark)
            except TypeError:  # unhashable: the base class reports it
                continue
            if seen is not key_node.start_mark:
                raise DuplicateKeyError(
                    f"duplicate key {key!r} at line {key_node.start_mark.line + 1} (first given "
                    f"at line {seen.line + 1})")
        return super().construct_mapping(node, deep)


StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                             lambda loader, node: loader.construct_mapping(node))

#: What a config value may be after YAML parsing.
PLAIN_TYPES = (str, int, float, bool, type(None))


def check_plain(data: Any, path: str = "") -> None:
    """ConfigError naming the first value that is not plain data (a YAML date, ``!!binary``
    bytes, ``!!set``, ...) or the first mapping key that is not a string."""
    where = path or "config"
    if isinstance(data, dict):
        for k, v in data.items():
            if not isinstance(k, str):
                raise ConfigError(f"{where}: key {k!r} is not a string (YAML reads yes/no/on/off "
                                  "as booleans and bare numbers as numbers: quote the key)")
            check_plain(v, f"{path}.{k}" if path else k)
    elif isinstance(data, list):
        for i, v in enumerate(data):
            check_plain(v, f"{where}[{i}]")
    elif isinstance(data, datetime.date):
        raise ConfigError(f"{where}: {data.isoformat()} is a YAML date, not a number or string "
                          "(quote it to give a string)")
    elif isinstance(data, bytes):
        raise ConfigError(f"{where}: a !!binary value is not accepted (give a number or string)")
    elif not isinstance(data, PLAIN_TYPES):
        raise ConfigError(f"{where}: a {type(data).__name__} value is not accepted (give a "
                          "mapping, list, string, number, boolean or null)")


def _decode(p: Path, raw: bytes) -> str:
    """The file's text as UTF-8; ConfigError naming the first undecodable byte."""
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        hint = " (it looks like UTF-16)" if raw[:2] in (b"\xff\xfe", b"\xfe\xff") else ""
        raise ConfigError(f"{p}: not UTF-8 text{hint}: byte 0x{raw[exc.start]:02x} at offset "
                          f"{exc.start}; save the file as UTF-8") from None


def read_yaml(path: str | Path) -> dict[str, Any]:
    """Load a UTF-8 YAML file with StrictLoader (safe, no duplicate keys) and check that it is
    plain data; every failure becomes a ConfigError naming the file."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read: {exc.strerror or exc}") from None
    text = _decode(p, raw)
    try:
        data = yaml.load(text, Loader=StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except DuplicateKeyError as exc:
        raise ConfigError(f"{p}: {exc}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{p}: malformed YAML: {exc}") from None
    except RecursionError:
        raise ConfigError(f"{p}: malformed YAML: nested too deeply") from None
    if data is None:
        raise ConfigError(f"{p}: empty config")
    try:
        check_plain(data)
    except ConfigError as exc:
        raise ConfigError(f"{p}: {exc}") from None
    return data


def load_config(path: str | Path, overrides: list[str] | None = None,
                reg: Registry | None = None) -> Config:
    """Read, override and validate a config file."""
    return parse_config(apply_overrides(read_yaml(path), overrides or [], reg), reg)


def json_schema(reg: Registry | None = None) -> dict[str, Any]:
    """JSON Schema of a config with every installed plugin's parameters."""
    reg = reg or registry()
    props: dict[str, Any] = {}
    for name in ALL_SECTIONS:
        if name in PLUGIN_SECTIONS:
            variants = []
            for kind_name in reg.names(PLUGIN_SECTIONS[name]):
                schema = reg.get(PLUGIN_SECTIONS[name], kind_name).Params.model_json_schema()
                schema.setdefault("properties", {})["kind"] = {"const": kind_name}
                schema["required"] = ["kind", *schema.get("required", [])]
                schema["additionalProperties"] = False
                schema["title"] = f"{name}:{kind_name}"
                variants.append(schema)
            props[name] = {"oneOf": variants}
        else:
            props[name] = SECTION_MODELS[name].model_json_schema()
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "colloidkit run configuration",
        "type": "object",
        "properties": props,
        "required": ["lattice", "potential", "flow"],
        "additionalProperties": False,
    }
