"""The config schema (``stt/schemas/config.schema.yaml``), completed by the method registry,
and the node a dotted key points to: what [`stt.config.validate`][stt.config.validate] validates against and what
[`stt.config.overrides`][stt.config.overrides] checks an override's key and its per-axis broadcast with."""

from __future__ import annotations

import copy
import functools
from importlib import resources

import yaml

from .. import methods
from ..core.names import NAME_MAX, NAME_PATTERN
from ..tracking import systems

__all__ = ["schema", "schema_node"]


@functools.lru_cache(maxsize=1)
def _schema_text() -> str:
    return resources.files("stt").joinpath("schemas/config.schema.yaml").read_text()


def schema() -> dict:
    """The config schema, completed by the method registry (the module docstring)."""
    doc = copy.deepcopy(_parsed_schema())
    props = doc["properties"]
    for node in (props["run"], props["sweep"]["properties"]["name"], props["population"]["properties"]["name"]):
        node.update(pattern=NAME_PATTERN, maxLength=NAME_MAX)
    names = list(methods.names())
    doc["properties"]["methods"]["items"]["enum"] = names
    doc["properties"]["sweep"]["properties"]["methods"]["items"]["enum"] = names
    _complete_system(doc["properties"]["system"])
    synthesis = doc["properties"]["synthesis"]["properties"]
    for name, section in methods.section_schemas().items():
        synthesis.setdefault(name, copy.deepcopy(dict(section)))
    controllers = {name: copy.deepcopy(dict(methods.get_controller(name).section_schema)) for name in methods.controller_names()}
    doc["properties"]["controllers"] = {"description": "Options of the controller methods (stt.methods.CONTROLLERS).",
                                        "type": "object", "additionalProperties": False, "properties": controllers}
    return doc


def _complete_system(system: dict) -> None:
    """``system.model`` takes the installed models too, and ``system`` their own keys."""
    plugins = systems.plugin_models()
    system["properties"]["model"]["enum"] = list(systems.model_names())
    for builder in plugins.values():
        for key, node in dict(getattr(builder, "parameters", None) or {}).items():
            system["properties"].setdefault(key, copy.deepcopy(dict(node)))


@functools.lru_cache(maxsize=1)
def _parsed_schema() -> dict:
    # Parsed once per process: a population validates a thousand configs at start-up. Every
    # workflow job and every snakemake start parses it, so with libyaml where PyYAML has it
    # (its wheels do): 7 ms against 59 ms, the same document.
    return yaml.load(_schema_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


def _resolve(node: dict | None, root: dict) -> dict | None:
    while isinstance(node, dict) and "$ref" in node:
        node = root["definitions"][node["$ref"].rsplit("/", 1)[-1]]
    return node


def schema_node(parts) -> dict | None:
    """The JSON-Schema node a key points to (``None`` if the schema has no such key)."""
    root = schema()
    node: dict | None = root
    for p in parts:
        node = _resolve(node, root)
        if node is None:
            return None
        if isinstance(p, int):
            node = node.get("items")
        else:
            props = node.get("properties", {})
            if p in props:
                node = props[p]
            elif isinstance(node.get("additionalProperties"), dict):
                node = node["additionalProperties"]
            else:
                return None
    return _resolve(node, root)
