"""Study configuration: loading, schema validation with clear messages, defaults.

The schema (``rtvcore/schemas/config.schema.yaml``, also used by the
Snakefile through ``snakemake.utils.validate``) is the single definition of
what a study may contain.  :func:`validate_config` reports the first
problem as ``config.<key path>: <what is wrong>; <what is allowed>``.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from .errors import ConfigError

SCHEMA_PATH = Path(__file__).parent / "schemas" / "config.schema.yaml"


def load_schema() -> dict:
    """The configuration JSON schema as a dict."""
    with open(SCHEMA_PATH) as f:
        return yaml.safe_load(f)


def _key(path) -> str:
    out = "config"
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else f".{p}"
    return out


def _best(error: jsonschema.ValidationError) -> jsonschema.ValidationError:
    """For oneOf/anyOf failures pick the most specific sub-error."""
    if error.context:
        deepest = max(error.context, key=lambda e: (len(e.absolute_path), -len(e.message)))
        if len(deepest.absolute_path) > len(error.absolute_path):
            return _best(deepest)
    return error


def format_error(error: jsonschema.ValidationError) -> str:
    """One line naming the key, the value and what is allowed."""
    e = _best(error)
    key = _key(e.absolute_path)
    v, val = e.validator, e.validator_value
    inst = e.instance
    shown = repr(inst) if not isinstance(inst, (dict, list)) or len(repr(inst)) < 80 else type(inst).__name__
    if v == "additionalProperties":
        allowed = sorted(e.schema.get("properties", {}))
        extra = sorted(set(inst) - set(allowed)) if isinstance(inst, dict) else []
        return (f"{key}: unknown key {', '.join(repr(x) for x in extra)}; allowed keys: "
                f"{', '.join(allowed)}")
    if v == "required":
        missing = e.message.split("'")[1] if "'" in e.message else e.message
        return f"{key}: missing required key '{missing}'"
    if v == "enum":
        return f"{key}: value {shown} is not allowed; allowed values: {', '.join(map(str, val))}"
    if v == "type":
        return f"{key}: value {shown} has the wrong type; expected {val}"
    if v in ("minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum"):
        op = {"minimum": ">=", "exclusiveMinimum": ">", "maximum": "<=", "exclusiveMaximum": "<"}[v]
        return f"{key}: value {shown} is out of range; allowed: {op} {val}"
    if v in ("minItems", "maxItems"):
        return f"{key}: {shown} has {len(inst)} items; allowed: {v[:3]} {val}"
    if v == "pattern":
        return f"{key}: value {shown} is not a valid name; allowed: letters, digits, _ . - ({val})"
    if v == "oneOf" and isinstance(inst, dict) and "floor" in e.schema.get("properties", {}):
        return f"{key}: give exactly one of 'floor' (a polygon) or 'pts' (a points file)"
    if v == "anyOf" and isinstance(inst, dict) and "apertures" in e.schema.get("properties", {}):
        return f"{key}: give 'modifiers' (glazing names), 'apertures' (opening polygons) or both"
    return f"{key}: {e.message}"


def _fill_defaults(instance: Any, schema: dict, root: dict) -> None:
    if "$ref" in schema:
        ref = schema["$ref"].split("/")[-1]
        schema = root["$defs"][ref]
    if isinstance(instance, dict):
        for name, sub in schema.get("properties", {}).items():
            if name not in instance and "default" in sub:
                instance[name] = copy.deepcopy(sub["default"])
            if name in instance:
                _fill_defaults(instance[name], sub, root)
    elif isinstance(instance, list) and isinstance(schema.get("items"), dict):
        for item in instance:
            _fill_defaults(item, schema["items"], root)


def validate_config(config: dict) -> dict:
    """Validate a study config and return a copy with defaults filled in.

    Raises
    ------
    ConfigError
        Naming the key, the value and what is allowed.
    """
    if not isinstance(config, dict):
        raise ConfigError(f"config: expected a mapping of keys, got {type(config).__name__}")
    schema = load_schema()
    cfg = copy.deepcopy(config)
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(cfg), key=lambda e: (len(list(e.absolute_path)), str(e.absolute_path)))
    if errors:
        raise ConfigError(format_error(errors[0]))
    _fill_defaults(cfg, schema, schema)
    _check_references(cfg)
    return cfg


_DAYS = (31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31)
_MONTHS = ("January", "February", "March", "April", "May", "June", "July", "August",
           "September", "October", "November", "December")


def _check_references(cfg: dict) -> None:
    for section in ("grids", "views", "window_groups"):
        seen = set()
        for i, item in enumerate(cfg.get(section, [])):
            if item["name"] in seen:
                raise ConfigError(f"config.{section}[{i}].name: '{item['name']}' is used twice; "
                                  "names must be unique")
            seen.add(item["name"])
    for i, grid in enumerate(cfg["grids"]):
        if grid.get("mode") == "lightfield":
            raise ConfigError(f"config.grids[{i}].mode: 'lightfield' grids are not computed yet "
                              "(grids give LM-83 illuminance); list points that need a 360-degree "
                              "lightfield under 'views'; allowed now: illuminance")
    for i, view in enumerate(cfg.get("views", [])):
        names = [d["name"] for d in view["directions"] if isinstance(d, dict)]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ConfigError(f"config.views[{i}].directions: name '{dup[0]}' is used twice in "
                              f"view '{view['name']}'; direction names must be unique")
    owner: dict[str, str] = {}
    for i, grp in enumerate(cfg.get("window_groups", [])):
        for j, mod in enumerate(grp.get("modifiers", [])):
            if owner.get(mod, grp["name"]) != grp["name"]:
                raise ConfigError(f"config.window_groups[{i}].modifiers[{j}]: '{mod}' is already "
                                  f"in window group '{owner[mod]}'; each glazing belongs to one group")
            owner[mod] = grp["name"]
    views = {v["name"] for v in cfg.get("views", [])}
    for i, img in enumerate(cfg.get("outputs", {}).get("images", [])):
        if img["view"] not in views:
            raise ConfigError(f"config.outputs.images[{i}].view: '{img['view']}' is not a view; "
                              f"defined views: {', '.join(sorted(views)) or 'none'}")
        last = _DAYS[img["month"] - 1]
        if img["day"] > last:
            raise ConfigError(f"config.outputs.images[{i}].day: {img['day']} is not a day of "
                              f"{_MONTHS[img['month'] - 1]}; allowed: 1 to {last} (the weather "
                              "year has 365 days: 29 February is dropped)")
        if not float(img["hour"]).is_integer() or not 1 <= img["hour"] <= 24:
            raise ConfigError(f"config.outputs.images[{i}].hour: {img['hour']} is not an hour of "
                              "the weather year; allowed: whole hours 1 to 24 (hour ending, local "
                              "standard time: 12 is 11:00-12:00)")
    sched = cfg.get("schedule", {})
    if sched.get("start_hour", 8) >= sched.get("end_hour", 18):
        raise ConfigError(f"config.schedule.start_hour: {sched['start_hour']} must be before "
                          f"end_hour {sched['end_hour']}")


def check_files(cfg: dict, base: Path | None = None) -> None:
    """Check that every input file named in the config exists.

    Raises
    ------
    ConfigError
        Naming the key and the missing path.
    """
    base = base or Path.cwd()
    items = [(f"config.scene.files[{i}]", f) for i, f in enumerate(cfg["scene"]["files"])]
    items += [(f"config.scene.meshes[{i}].file", m["file"])
              for i, m in enumerate(cfg["scene"].get("meshes", []))]
    items.append(("config.weather.file", cfg["weather"]["file"]))
    items += [(f"config.grids[{i}].pts", g["pts"]) for i, g in enumerate(cfg["grids"]) if "pts" in g]
    for key, path in items:
        p = Path(path)
        if not p.is_absolute():
            p = base / p
        if not p.is_file():
            raise ConfigError(f"{key}: file '{path}' does not exist (looked in {p.parent})")


def load_config(path: str | Path) -> dict:
    """Read a YAML study config (safe loader only) and validate it.

    Raises
    ------
    ConfigError
        Unreadable YAML (with line) or a schema violation.
    """
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p}: config file not found")
    try:
        with open(p) as f:
            data = yaml.safe_load(f)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}" if mark is not None else ""
        raise ConfigError(f"{p}{where}: not valid YAML: {getattr(exc, 'problem', exc)}") from None
    return validate_config(data)
