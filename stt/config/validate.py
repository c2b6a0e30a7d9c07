"""The config boundary: YAML in, a validated plain dict with defaults out.

Two layers, both run before any job starts:

1. the JSON Schema ``stt/schemas/config.schema.yaml`` (also at
   ``workflow/schemas/config.schema.yaml`` for Snakemake): types, ranges, unknown keys,
   defaults;
2. the semantic checks of building the [`Scenario`][stt.config.scenario.Scenario] (the task, the
   system model and its bounds, each method's options through the registry
   [`stt.methods`][stt.methods], the simulation options), which know e.g. that ``y(0)`` must lie in ``S``.

The schema is the one source of defaults. The registry completes it: the names allowed
in ``methods`` (and ``sweep.methods``) are the registered ones, and a registered method
that brings its own section schema gets ``synthesis.<name>``. Nothing here imports a
solver (docs/design.md section 12).

Every message starts with the dotted key that is wrong (``controller.K[0]: ...``).
"""

from __future__ import annotations

import copy
import math
import os
import re
from pathlib import Path
from typing import Any, Mapping

import jsonschema
import yaml

from .. import methods
from ..core.names import check_name, name_problem
from ..core.occupancy import MapError, map_obstacles
from ..io.inputs import InputError, read_text
from ..tracking.simulator import check_size
from .overrides import apply, parse_key
from .scenario import Scenario
from .schema import _parsed_schema, schema, schema_node

__all__ = ["ConfigError", "load_config", "validate_config", "schema", "key_path", "defaults", "check_claim_robustness"]


class ConfigError(ValueError):
    """An invalid config; the message names the key and the file."""


def defaults(key: str) -> dict:
    """The schema's defaults of the config section at the dotted ``key`` (``synthesis.proposed``)."""
    node = schema_node(parse_key(key))
    if node is None:
        raise ConfigError(f"{key}: not a section of the config schema")
    instance: dict = {}
    root = schema()
    _Validator({**node, "definitions": root["definitions"]}).validate(instance)
    return instance


def key_path(parts) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "<top level>"


def _with_defaults(validator_class):
    validate_properties = validator_class.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema_):
        if isinstance(instance, dict):
            for name, sub in properties.items():
                if "default" in sub and name not in instance:
                    instance[name] = copy.deepcopy(sub["default"])
        yield from validate_properties(validator, properties, instance, schema_)

    return jsonschema.validators.extend(validator_class, {"properties": set_defaults})


_Validator = _with_defaults(jsonschema.Draft7Validator)


def _non_finite(obj, parts=()):
    if isinstance(obj, float) and not math.isfinite(obj):
        return parts
    if isinstance(obj, dict):
        for k, v in obj.items():
            found = _non_finite(v, parts + (k,))
            if found is not None:
                return found
    if isinstance(obj, list):
        for i, v in enumerate(obj):
            found = _non_finite(v, parts + (i,))
            if found is not None:
                return found
    return None


#: Config keys whose value becomes a directory name (``stt.core.names``).
NAME_KEYS = ("run", "sweep.name", "population.name")
#: Run names that another output directory takes.
RESERVED_RUNS = {"sweeps": "the sweeps' outputs (results/sweeps/)", "populations": "the populations' outputs (results/populations/)"}


def _describe(error: jsonschema.ValidationError) -> str:
    where = key_path(error.absolute_path)
    if error.validator == "additionalProperties":
        extra = sorted(set(error.instance) - set(error.schema.get("properties", {})))
        name = key_path(list(error.absolute_path) + [extra[0]]) if extra else where
        return f"{name}: unknown key (allowed here: {', '.join(sorted(error.schema.get('properties', {})))})"
    if error.validator == "required":
        # The validator fills in defaults as it goes, so the instance may hold the key by now: the
        # message still names it ("'synthesis' is a required property").
        missing = [r for r in error.validator_value if r not in error.instance] or re.findall(r"^'([^']+)'", error.message)
        return f"{key_path(list(error.absolute_path) + missing[:1])}: required key is missing"
    if where in NAME_KEYS and name_problem(error.instance) is not None:
        return f"{where}: {name_problem(error.instance)}"
    if error.validator == "oneOf" and where.startswith("task.obstacles"):
        return (f"{where}: an obstacle needs either lower and upper (a box), A and b (a polytope) "
                "or center and radius (a disc)")
    if error.validator in ("oneOf", "anyOf") and error.context:
        return _alternative(error)
    return f"{where}: {error.message}"


def _form(branch: Mapping) -> str:
    """What a value of one alternative of a ``oneOf`` looks like ("a number", "a list of numbers")."""
    if "$ref" in branch:
        branch = _parsed_schema()["definitions"][branch["$ref"].rsplit("/", 1)[-1]]
    if "enum" in branch:
        values = ", ".join(repr(v) for v in branch["enum"])
        return values if len(branch["enum"]) == 1 else f"one of {values}"
    kind = branch.get("type")
    if kind == "array":
        items = branch.get("items", {})
        return f"a list of {_form(items).removeprefix('a ').removeprefix('an ')}s" if items else "a list"
    return {"number": "a number", "integer": "an integer", "string": "a string", "object": "a mapping"}.get(kind, "a value")


def _alternative(error: jsonschema.ValidationError) -> str:
    """A ``oneOf`` failure read as the form the value has and what is wrong with it, or the
    forms allowed when it has none of them."""
    where = key_path(error.absolute_path)
    forms = [_form(b) for b in error.validator_value]
    for i in range(len(forms)):
        subs = [e for e in error.context if e.relative_schema_path and e.relative_schema_path[0] == i]
        shape = any(e.validator in ("type", "enum") and not e.relative_path for e in subs)
        if subs and not shape:
            sub = subs[0]
            others = " or ".join(f for j, f in enumerate(forms) if j != i)
            return (f"{key_path(list(error.absolute_path) + list(sub.relative_path))}: {sub.message} "
                    f"({where} given as {forms[i]}; it may also be {others})")
    return f"{where}: {error.instance!r} is neither {' nor '.join(forms)}"


def validate_config(config: Mapping[str, Any], *, source: str = "config") -> dict:
    """Return a validated deep copy of ``config`` with defaults filled in.

    Raises [`ConfigError`][stt.config.validate.ConfigError] naming the first offending key.
    """
    cfg = copy.deepcopy(dict(config))
    if isinstance(cfg.get("run"), int) and not isinstance(cfg["run"], bool):
        cfg["run"] = str(cfg["run"])  # `--config run=123` arrives as a number
    bad = _non_finite(cfg)
    if bad is not None:
        raise ConfigError(f"{source}: {key_path(bad)}: must be a finite number (NaN and infinity are refused)")
    try:
        full = schema()
    except ValueError as exc:  # a method plugin that cannot be loaded (stt.methods.PluginError)
        raise ConfigError(str(exc)) from None
    errors = sorted(_Validator(full).iter_errors(cfg), key=lambda e: (len(list(e.absolute_path)), str(list(e.absolute_path))))
    if errors:
        raise ConfigError(f"{source}: {_describe(errors[0])}")
    _add_map(cfg, source)
    try:
        _semantic_checks(cfg)
    except ValueError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    return cfg


def _add_map(cfg: dict, source: str) -> None:
    """``task.map``'s boxes appended to ``task.obstacles``, the key dropped (validating twice adds nothing)."""

    task = cfg.get("task") or {}
    if "map" not in task:
        return
    try:
        boxes = map_obstacles(task.pop("map"), where="task.map")
    except MapError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    task["obstacles"] = list(task.get("obstacles") or []) + boxes


def check_claim_robustness(config: Mapping[str, Any]) -> None:
    """Each sample step of ``claim_robustness`` must fit in ``t_c`` (raises [`ConfigError`][stt.config.validate.ConfigError]);
    the workflow checks it before any job, for the claim-robustness study of every run."""
    t_c = float(config["task"]["t_c"])
    for i, dt in enumerate(config["claim_robustness"]["sample_dts"]):
        if dt > t_c:
            raise ConfigError(f"claim_robustness.sample_dts[{i}]: {dt} exceeds task.t_c = {t_c}")


def _semantic_checks(cfg: dict) -> None:

    check_name(cfg.get("run"), "run", reserved=RESERVED_RUNS)
    methods.check_comparison(cfg)
    if "sweep" in cfg and "population" in cfg:
        raise ValueError("sweep, population: a config builds either a sweep or a population; give their files in "
                         "two runs")
    scenario = Scenario.from_config(cfg)
    _run_checks(scenario)


def _run_checks(scenario) -> None:
    """What a user's run must satisfy beyond building its scenario (the robustness study's
    variants, built from a checked config, need not)."""

    check_size(scenario.task.t_c, scenario.simulation)
    for i, (d, b) in enumerate(zip(scenario.simulation.disturbance.sup_norm(), scenario.bounds.d_up)):
        if d > b + 1e-12:
            raise ValueError(
                f"simulation.disturbance: |d_{i + 1}| reaches {d:g} above system.d_up[{i}] = {b:g}, the bound "
                "the tube is synthesized for (Assumption 2); raise system.d_up or lower the disturbance"
            )


def read_mapping(path, *, empty_ok: bool = False) -> dict:
    """A YAML file that holds a mapping (an empty file is ``{}`` when ``empty_ok``), or
    [`ConfigError`][stt.config.validate.ConfigError] naming the path."""

    try:
        raw = yaml.safe_load(read_text(path, what="config file"))
    except InputError as exc:
        raise ConfigError(str(exc)) from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML ({exc})") from None
    if raw is None and empty_ok:
        return {}
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: the config must be a mapping at the top level")
    return _map_from(raw, Path(path))


def _map_from(raw: dict, path: Path) -> dict:
    """A relative ``task.map`` of the file ``path`` read from that file's directory (as a path
    relative to the working directory, so that the same layout gives the same config)."""
    task = raw.get("task")
    where = task.get("map") if isinstance(task, dict) else None
    if isinstance(where, str) and where and not Path(where).is_absolute():
        task["map"] = os.path.relpath(path.parent / where)
    return raw


def load_config(path, *, overrides: Mapping[str, Any] | None = None) -> dict:
    """Read a YAML config file, apply ``overrides`` (``{dotted key: value}``,
    [`stt.config.overrides.apply`][stt.config.overrides.apply]) and validate it."""
    p = Path(path)
    raw = read_mapping(p)
    if overrides:

        try:
            raw = apply(raw, overrides)
        except ValueError as exc:
            raise ConfigError(f"{p}: {exc}") from None
    return validate_config(raw, source=str(p))
