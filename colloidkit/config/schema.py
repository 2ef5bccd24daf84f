"""The JSON Schema of a run configuration (what ``colloidkit schema`` prints)."""

from __future__ import annotations

from typing import Any

from colloidkit.config.sections import ALL_SECTIONS, PLUGIN_SECTIONS, SECTION_MODELS
from colloidkit.core.registry import Registry, registry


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
