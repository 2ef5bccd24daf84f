"""Run configuration: YAML -> validated, resolved pydantic models.

Sections: lattice, potential, hydrodynamics, constraint, flow, integrator, run, output.
Plugin sections (potential, hydrodynamics, constraint, integrator) are chosen by ``kind:`` and
validated by that plugin's own ``Params`` model; a section left out, or given without ``kind:``,
gets the one installed plugin of its kind that declares ``default = True``. Unknown keys are
errors naming the closest valid key; an unknown kind lists the installed ones. YAML is read with
``yaml.safe_load``'s loader only, as UTF-8, and a key given twice in one mapping is an error;
values must be plain data (mappings with string keys, lists, strings, numbers, booleans, null):
a YAML date or ``!!binary`` value is an error naming the field.

Modules: ``sections`` (the models and ``Config``), ``reading`` (YAML and its checks),
``overrides`` (``--set`` and kind switches), ``validation`` (``parse_config``, ``load_config``),
``schema`` (``json_schema``), ``components`` (``build_components``). Every public name is
importable from ``colloidkit.config``.
"""

from colloidkit.config.components import COMPONENT_SECTIONS, build_components
from colloidkit.config.overrides import (
    FLOW_CONTROLS,
    SWITCH_KEYS,
    DroppedKeys,
    accepted_keys,
    apply_overrides,
    apply_settings,
    parse_override,
    stderr_notice,
    switch_kind,
)
from colloidkit.config.reading import (
    PLAIN_TYPES,
    DuplicateKeyError,
    StrictLoader,
    check_plain,
    read_yaml,
)
from colloidkit.config.schema import json_schema
from colloidkit.config.sections import (
    ALL_SECTIONS,
    PLUGIN_SECTIONS,
    REQUIRED_SECTIONS,
    SECTION_MODELS,
    Config,
    ConfigError,
    FlowConfig,
    LatticeConfig,
    OutputConfig,
    PluginSection,
    RunConfig,
    default_claimants,
    default_kind,
    required_sections,
)
from colloidkit.config.validation import (
    MIN_CYCLE_FRACTION,
    load_config,
    parse_config,
    resolve_section,
)

__all__ = [
    "ALL_SECTIONS", "COMPONENT_SECTIONS", "build_components", "FLOW_CONTROLS",
    "MIN_CYCLE_FRACTION", "PLAIN_TYPES", "PLUGIN_SECTIONS",
    "REQUIRED_SECTIONS", "SECTION_MODELS", "SWITCH_KEYS", "Config", "ConfigError", "DroppedKeys",
    "DuplicateKeyError", "FlowConfig", "LatticeConfig", "OutputConfig", "PluginSection",
    "RunConfig", "StrictLoader", "accepted_keys", "apply_overrides", "apply_settings",
    "check_plain", "default_claimants", "default_kind", "json_schema", "load_config",
    "parse_config", "parse_override", "read_yaml", "required_sections", "resolve_section",
    "stderr_notice", "switch_kind",
]
