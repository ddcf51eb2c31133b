"""Study configuration: loading, schema validation with clear messages, defaults.

The schema (``rtvcore/settings/schemas/config.schema.yaml``, also used by the
Snakefile through ``snakemake.utils.validate``) is the single definition of
what a study may contain.  :func:`validate_config` reports the first
problem as ``config.<key path>: <what is wrong>; <what is allowed>``.

Also here: command-line overrides (:func:`coerce_overrides`, :func:`deep_merge`)
and the schema as a table of keys (:func:`config_docs`, written to
``config/README.md``).  The validated config becomes typed settings in
:mod:`rtvcore.settings.study`; the steps' slices are :mod:`rtvcore.settings.jobs`.
"""

from __future__ import annotations

import copy
import functools
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from rtvcore.errors import ConfigError

if TYPE_CHECKING:   # jsonschema is imported where a config is validated, not by every job
    import jsonschema

SCHEMA_PATH = Path(__file__).parent / "schemas" / "config.schema.yaml"


@functools.lru_cache(maxsize=1)
def _parsed_schema() -> dict:
    with open(SCHEMA_PATH) as f:
        return yaml.safe_load(f)


def load_schema() -> dict:
    """The configuration JSON schema as a dict (a copy: the file is parsed once per process)."""
    return copy.deepcopy(_parsed_schema())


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
    if v in ("oneOf", "anyOf") and not isinstance(inst, (dict, list)):
        return f"{key}: value {shown} is not allowed; allowed: {_alternatives_text(val)}"
    return f"{key}: {e.message}"


def _alternatives_text(alternatives: list[dict]) -> str:
    """What a oneOf / anyOf of scalars allows, e.g. ``an integer >= 1 or 'auto'``."""
    out = []
    for alt in alternatives:
        if "const" in alt:
            out.append(repr(alt["const"]))
        elif "enum" in alt:
            out.append(" / ".join(map(repr, alt["enum"])))
        else:
            bound = [f">= {alt['minimum']}"] if "minimum" in alt else []
            out.append(" ".join([f"a{'n' if alt.get('type') == 'integer' else ''} "
                                 f"{alt.get('type', 'value')}"] + bound))
    return " or ".join(out)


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


def _first_error(schema: dict, instance) -> "jsonschema.ValidationError | None":
    """The schema error to report first (the shallowest key, then by path), or None."""
    import jsonschema
    errors = sorted(jsonschema.Draft202012Validator(schema).iter_errors(instance),
                    key=lambda e: (len(list(e.absolute_path)), str(e.absolute_path)))
    return errors[0] if errors else None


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
    error = _first_error(schema, cfg)
    if error is not None:
        raise ConfigError(format_error(error))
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
        if grid.get("shades") == "operated" and not any(
                g.get("mode", "illuminance") == "illuminance" for g in cfg["grids"]):
            raise ConfigError(f"config.grids[{i}].shades: operated takes the window groups' "
                              "states of an illuminance grid, and the study has none; add one "
                              "or set shades: open")
        if grid.get("shades") == "operated" and cfg.get("engine", "embree") == "radiance":
            raise ConfigError(f"config.grids[{i}].shades: operated needs one group's states "
                              "with the others open, which engine: radiance does not compute; "
                              "use engine: embree or shades: open")
        glare_keys = ("directions", "view_directions", "glare_sources", "shades")
        if grid.get("mode", "illuminance") == "illuminance" and any(k in grid for k in glare_keys):
            key = next(k for k in glare_keys if k in grid)
            raise ConfigError(f"config.grids[{i}].{key}: view directions and glare apply to "
                              "lightfield grids only (mode: lightfield); an illuminance grid has "
                              "sensor normals")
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
    for i, grp in enumerate(cfg.get("window_groups", [])):
        names = [st["name"] for st in grp.get("states", [])]
        bad = next((n for k, n in enumerate(names) if n == "open" or n in names[:k]), None)
        if bad is not None:
            raise ConfigError(f"config.window_groups[{i}].states: '{bad}' is "
                              + ("the open state's name" if bad == "open" else "used twice")
                              + f" in window group '{grp['name']}'; state names are unique and "
                              "not open")
        if (grp.get("rule", "lm83") == "schedule") != ("schedule" in grp):
            key = "schedule" if "schedule" in grp else "rule"
            raise ConfigError(f"config.window_groups[{i}].{key}: rule: schedule and a schedule "
                              f"file go together (window group '{grp['name']}' has rule "
                              f"{grp.get('rule', 'lm83')!r} and "
                              + ("a" if "schedule" in grp else "no") + " schedule)")
        for j, st in enumerate(grp.get("states", [])):
            if "material" in st and "reflectance" in st:
                raise ConfigError(f"config.window_groups[{i}].states[{j}].reflectance: a state "
                                  "given as a material takes its reflectance from the material")
            if "material" in st and cfg.get("engine", "embree") == "radiance":
                raise ConfigError(f"config.window_groups[{i}].states[{j}].material: engine: "
                                  "radiance takes diffusing shade states only (transmittance); "
                                  "use engine: embree")
        rule = grp.get("rule", "lm83")
        if "glare_limit" in grp and rule != "glare":
            raise ConfigError(f"config.window_groups[{i}].glare_limit: applies to rule: glare "
                              f"only (window group '{grp['name']}' has rule {rule!r})")
        if rule == "glare" and not cfg.get("views"):
            raise ConfigError(f"config.window_groups[{i}].rule: glare operates the shades from "
                              f"the views' glare, and the study has no views (config.views); "
                              "allowed without views: lm83, schedule, open, closed")
        if rule == "glare" and cfg.get("engine", "embree") == "radiance":
            raise ConfigError(f"config.window_groups[{i}].rule: glare needs the view glare of one "
                              "group's states with the others open, which engine: radiance does "
                              "not compute; use engine: embree or another rule")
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
    rng = cfg.get("outputs", {}).get("image_range", [10, 100000])
    if rng[0] >= rng[1]:
        raise ConfigError(f"config.outputs.image_range: {rng} must be [low, high] with low below "
                          "high (luminance [cd/m2] of the false-colour scale)")
    sun = cfg.get("outputs", {}).get("sunlight_exposure")
    if sun is not None:
        month, day = (int(x) for x in sun["date"].split("-"))
        if not (month == 2 and 1 <= day <= 28) and not (month == 3 and 1 <= day <= 21):
            raise ConfigError(f"config.outputs.sunlight_exposure.date: '{sun['date']}' is not a day "
                              "EN 17037 assesses; allowed: 02-01 to 03-21 (1 February to 21 March)")
        if not cfg.get("window_groups"):
            raise ConfigError("config.outputs.sunlight_exposure: it is assessed at the windows of "
                              "the window groups, and the study has none (config.window_groups)")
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
              for i, m in enumerate(cfg["scene"]["meshes"])]
    items.append(("config.weather.file", cfg["weather"]["file"]))
    items += [(f"config.grids[{i}].pts", g["pts"]) for i, g in enumerate(cfg["grids"])
              if "pts" in g]
    items += [(f"config.window_groups[{i}].schedule", g["schedule"])
              for i, g in enumerate(cfg["window_groups"]) if "schedule" in g]
    for key, path in items:
        p = Path(path)
        if not p.is_absolute():
            p = base / p
        if not p.is_file():
            raise ConfigError(f"{key}: file '{path}' does not exist (looked in {p.parent})")
    from rtvcore.settings.study import study_settings
    from rtvcore.shading import read_state_schedule
    for shading in study_settings(cfg).shading:   # every hour a state the group has, before any job
        if shading.rule == "schedule":
            read_state_schedule(shading, base)
    _check_state_materials(cfg, base)


def _check_state_materials(cfg: dict, base: Path) -> None:
    """Shade states given as materials name materials the scene files define (read, not
    compiled: planning stays quick)."""
    wanted = [(i, j, st["material"]) for i, g in enumerate(cfg.get("window_groups", []))
              for j, st in enumerate(g.get("states", [])) if "material" in st]
    if not wanted or "files" not in cfg.get("scene", {}):
        return
    from rtvcore.scene.materials import FOREIGN, MATERIAL_NREALS
    from rtvcore.scene.radfile import parse_file
    defined = []
    for f in cfg["scene"]["files"]:
        p = Path(f) if Path(f).is_absolute() else base / f
        defined += [prim.ident for prim in parse_file(p, cfg["scene"].get("allow_commands", False))
                    if prim.ptype in MATERIAL_NREALS or prim.ptype in FOREIGN or prim.ptype == "alias"]
    for i, j, name in wanted:
        if name not in defined:
            raise ConfigError(f"config.window_groups[{i}].states[{j}].material: '{name}' is not "
                              f"defined in the scene files; their materials: "
                              f"{', '.join(dict.fromkeys(defined)) or 'none'}")


#: top-level key of a step's config slice file (:mod:`rtvcore.settings.jobs`)
STEP_CONFIG_MARK = "rtv-step-config"


def read_config_file(path: str | Path) -> Any:
    """The data of a YAML (safe loader only) or JSON file, unvalidated.

    Raises
    ------
    ConfigError
        A missing file, unreadable YAML or JSON (with line).
    """
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p}: config file not found")
    if p.suffix == ".json":
        try:
            return json.loads(p.read_text())
        except json.JSONDecodeError as exc:
            raise ConfigError(f"{p}:{exc.lineno}: not valid JSON: {exc.msg}") from None
    try:
        with open(p) as f:
            return yaml.safe_load(f)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}" if mark is not None else ""
        raise ConfigError(f"{p}{where}: not valid YAML: {getattr(exc, 'problem', exc)}") from None


def load_config(path: str | Path) -> dict:
    """Read a study config (YAML or JSON) and validate it: returned with defaults filled in.

    Raises
    ------
    ConfigError
        A missing file, unreadable YAML or JSON (with line), a schema violation, or a step's
        config slice (:mod:`rtvcore.settings.jobs`) where a study config is wanted.
    """
    data = read_config_file(path)
    if isinstance(data, dict) and STEP_CONFIG_MARK in data:
        raise ConfigError(f"{path}: a step's config slice, not a study config (give the study's "
                          "config.yaml, or the slice to the step it was written for)")
    return validate_config(data)


# ---- command-line overrides (snakemake --config key=value) ----------------------------------

def _types(schema: dict, root: dict) -> set[str]:
    if "$ref" in schema:
        schema = root["$defs"][schema["$ref"].split("/")[-1]]
    t = schema.get("type")
    return {t} if isinstance(t, str) else set(t or ())


def _resolve(schema: dict, root: dict) -> dict:
    while "$ref" in schema:
        schema = root["$defs"][schema["$ref"].split("/")[-1]]
    return schema


def _coerce(value: Any, schema: dict, root: dict) -> Any:
    """``value`` with strings turned into the numbers / booleans the schema expects there."""
    import jsonschema
    schema = _resolve(schema, root)
    value = _coerce_own(value, schema, root)
    # alternatives (a direction is [x, y, z] or {name, direction}): the first that then fits
    for sub in schema.get("oneOf", []) + schema.get("anyOf", []):
        out = _coerce(value, sub, root)
        try:
            jsonschema.Draft202012Validator(_with_defs(sub, root)).validate(out)
            return out
        except jsonschema.ValidationError:
            continue
    return value


def _coerce_own(value: Any, schema: dict, root: dict) -> Any:
    """Coercion by the schema's own properties, items and type (not its alternatives)."""
    types = _types(schema, root)
    if isinstance(value, dict):
        props = schema.get("properties", {})
        extra = schema.get("additionalProperties")
        return {k: _coerce(v, props.get(k, extra if isinstance(extra, dict) else {}), root)
                for k, v in value.items()}
    if isinstance(value, list):
        items = schema.get("items", {})
        return [_coerce(v, items if isinstance(items, dict) else {}, root) for v in value]
    if isinstance(value, str) and types & {"integer", "number", "boolean", "null"}:
        try:
            parsed = yaml.safe_load(value)
        except yaml.YAMLError:
            return value
        if isinstance(parsed, bool) and "boolean" in types:
            return parsed
        if isinstance(parsed, int) and not isinstance(parsed, bool) and types & {"integer", "number"}:
            return parsed
        if isinstance(parsed, float) and "number" in types:
            return parsed
        if parsed is None and "null" in types:
            return None
    if isinstance(value, int) and not isinstance(value, bool) and types == {"string"}:
        return str(value)   # study=2024: snakemake reads a top-level 2024 as a number
    return value


def _with_defs(schema: dict, root: dict) -> dict:
    return {**schema, "$defs": root.get("$defs", {})}


def coerce_overrides(overrides: dict) -> dict:
    """Command-line overrides with the types the schema expects.

    ``snakemake --config "sky={'mf': 2}"`` parses the value with YAML's base
    loader, so nested scalars arrive as strings (``{'mf': '2'}``); here every
    string whose key the schema types as a number, integer or boolean is read
    as YAML again (``'2'`` -> 2, ``'0.4'`` -> 0.4, ``'true'`` -> True).
    Strings where the schema wants strings stay strings; a value that does not
    parse as the expected type is left for validation to report with its key.
    """
    schema = load_schema()
    return _coerce(overrides, schema, schema)


def deep_merge(base: dict, overrides: dict) -> dict:
    """``base`` with ``overrides`` merged in recursively: mappings merge key by key, anything
    else (numbers, strings, lists) replaces the value.  Neither argument is modified."""
    out = copy.deepcopy(base)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def override_paths(overrides: dict, prefix: str = "") -> list[tuple[str, Any]]:
    """(key path, value) of every leaf of an override mapping, e.g. ``('sky.mf', 2)``."""
    out = []
    for key, value in overrides.items():
        path = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, dict) and value:
            out += override_paths(value, path)
        else:
            out.append((path, value))
    return out


# ---- the schema as documentation (config/README.md) ------------------------------------------

def schema_keys(schema: dict | None = None) -> list[tuple[str, dict]]:
    """Every key of the schema as (path, schema), depth first: ``sky.mf``, ``grids[].name``,
    ``views[].directions[].direction``.  Sections and lists of mappings come before their
    keys."""
    root = schema or load_schema()
    out: list[tuple[str, dict]] = []

    def walk(sub: dict, path: str) -> None:
        sub = _resolve(sub, root)
        for name, prop in sub.get("properties", {}).items():
            p = f"{path}.{name}" if path else name
            out.append((p, prop))
            walk_value(prop, p)

    def walk_value(prop: dict, p: str) -> None:
        prop = _resolve(prop, root)
        if "properties" in prop:
            walk(prop, p)
        items = prop.get("items")
        if isinstance(items, dict):
            for alt in _alternatives(items, root):
                walk(alt, f"{p}[]")

    walk(root, "")
    return out


def is_leaf(prop: dict, root: dict | None = None) -> bool:
    """A key holding a value (not a section or a list of mappings)."""
    root = root or load_schema()
    prop = _resolve(prop, root)
    if "properties" in prop:
        return False
    items = prop.get("items")
    return not (isinstance(items, dict) and _alternatives(items, root))


def _alternatives(items: dict, root: dict) -> list[dict]:
    """The mapping schemas a list's entries may be (its own properties, or oneOf ones)."""
    items = _resolve(items, root)
    if "properties" in items:
        return [items]
    return [a for a in (_resolve(x, root) for x in items.get("oneOf", [])) if "properties" in a]


def _describe_type(prop: dict, root: dict) -> str:
    p = _resolve(prop, root)
    if "oneOf" in p:
        return " or ".join(_describe_type(a, root) for a in p["oneOf"])
    t = p.get("type", "")
    if t == "array":
        items = p.get("items", {})
        inner = _describe_type(items, root) if isinstance(items, dict) else ""
        n = ""
        if p.get("minItems") is not None and p.get("minItems") == p.get("maxItems"):
            n = f" of {p['minItems']}"
        return f"list{n} of {inner}" if inner else "list"
    if t == "object" and "properties" not in p:
        return "mapping"
    return {"object": "mapping"}.get(t, t)


def _allowed(prop: dict, root: dict) -> str:
    p = _resolve(prop, root)
    parts = []
    if "enum" in p:
        parts.append(", ".join(json.dumps(x) if isinstance(x, bool) else str(x) for x in p["enum"]))
    for k, op in (("minimum", ">="), ("exclusiveMinimum", ">"), ("maximum", "<="),
                  ("exclusiveMaximum", "<")):
        if k in p:
            parts.append(f"{op} {p[k]}")
    if "pattern" in p:
        parts.append("letters, digits, _ . -")
    items = p.get("items")
    if isinstance(items, dict) and not parts:
        inner = _allowed(items, root)
        if inner:
            parts.append(f"each {inner}")
    return "; ".join(parts)


def config_docs() -> str:
    """config/README.md: every key of the schema with type, default, allowed values and
    description (``python scripts/make_config_docs.py`` writes it; a test keeps it current)."""
    from rtvcore.settings.presets import OVERRIDABLE, PRESETS

    root = load_schema()
    required = set(root.get("required", []))
    lines = ["# Study configuration keys", "",
             "Generated from `rtvcore/settings/schemas/config.schema.yaml` by "
             "`python scripts/make_config_docs.py`; do not edit by hand.", "",
             root.get("description", "").strip(), "",
             "Give a study with `--configfile study.yaml` (it replaces the embedded default study "
             "`config/config.yaml`), or override single keys with `--config`, e.g. "
             "`--config \"sky={'mf': 2}\" study=office_mf2`: overrides merge key by key into "
             "the study, a list replaces the list. `x[]` is a key of each entry of list `x`; "
             "`accuracy.*` defaults are the `quick / default / high` presets' values.", "",
             "| key | type | default | allowed | description |", "|---|---|---|---|---|"]
    for path, prop in schema_keys(root):
        p = _resolve(prop, root)
        desc = " ".join(str(prop.get("description", p.get("description", ""))).split())
        if path in required:
            desc = ("**required.** " + desc).strip()
        default = json.dumps(prop["default"]) if "default" in prop else (
            json.dumps(p["default"]) if "default" in p else "")
        key = path.split(".", 1)[-1]
        if path.startswith("accuracy.") and key in OVERRIDABLE:
            default = "preset: " + " / ".join(
                f"{v:g}" if isinstance(v := getattr(PRESETS[k], key), (int, float)) else str(v)
                for k in ("quick", "default", "high"))
        if not is_leaf(prop, root):
            kind = "list of mappings" if p.get("type") == "array" else "section"
            lines.append(f"| **`{path}`** | {kind} | | | {desc} |")
            continue
        cell = lambda s: s.replace("|", "\\|")
        shown = default if default.startswith("preset") else (f"`{default}`" if default else "")
        lines.append(f"| `{path}` | {cell(_describe_type(prop, root))} | {cell(shown)} | "
                     f"{cell(_allowed(prop, root))} | {cell(desc)} |")
    return "\n".join(lines) + "\n"
