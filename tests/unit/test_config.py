import copy

import pytest
import yaml

from rtvcore.settings.config import check_files, load_config, validate_config
from rtvcore.errors import ConfigError

from conftest import REPO


@pytest.fixture(scope="module")
def default_cfg():
    with open(REPO / "config" / "config.yaml") as f:
        return yaml.safe_load(f)


def test_default_study_is_valid_and_complete(default_cfg):
    cfg = validate_config(default_cfg)
    assert cfg["study"] == "office_default"
    assert cfg["grids"][0]["mode"] == "illuminance"
    assert cfg["schedule"]["kind"] == "lm83"
    # defaults filled in where the file is silent
    assert cfg["scene"]["meshes"] == [] and cfg["accuracy"]["preset"] == "default"
    assert len(cfg["views"]) >= 4
    check_files(cfg, REPO)


def _set(cfg, path, value):
    d = cfg
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value


@pytest.mark.parametrize("path, value, message", [
    (["engine"], "povray", "config.engine: value 'povray' is not allowed; allowed values: embree, radiance"),
    (["sky", "mf"], 3, "config.sky.mf: value 3 is not allowed; allowed values: 1, 2, 4, 6"),
    (["site", "ground_reflectance"], 1.5, "config.site.ground_reflectance: value 1.5 is out of range; allowed: <= 1"),
    (["grids", 0, "spacing"], -1, "config.grids[0].spacing: value -1 is out of range; allowed: >= 0.05"),
    (["scene", "colour"], "red", "config.scene: unknown key 'colour'; allowed keys: allow_commands, files, meshes"),
    (["sky", "mf"], "four", "config.sky.mf: value 'four' has the wrong type; expected integer"),
    (["views", 0, "name"], "bad name!", "config.views[0].name: value 'bad name!' is not a valid name"),
    (["grids", 0, "mode"], "glare", "config.grids[0].mode: value 'glare' is not allowed; allowed values: illuminance, lightfield"),
])
def test_schema_errors_name_key_value_and_allowed(default_cfg, path, value, message):
    cfg = copy.deepcopy(default_cfg)
    _set(cfg, path, value)
    with pytest.raises(ConfigError) as err:
        validate_config(cfg)
    assert message in str(err.value)


def test_missing_required_and_both_floor_and_pts(default_cfg):
    cfg = copy.deepcopy(default_cfg)
    del cfg["weather"]
    with pytest.raises(ConfigError, match="config: missing required key 'weather'"):
        validate_config(cfg)
    cfg = copy.deepcopy(default_cfg)
    cfg["grids"][0]["pts"] = "x.pts"
    with pytest.raises(ConfigError, match=r"config.grids\[0\]: give exactly one of 'floor'"):
        validate_config(cfg)


def test_cross_references(default_cfg):
    cfg = copy.deepcopy(default_cfg)
    cfg["outputs"]["images"][0]["view"] = "nowhere"
    with pytest.raises(ConfigError, match=r"config.outputs.images\[0\].view: 'nowhere' is not a view"):
        validate_config(cfg)
    cfg = copy.deepcopy(default_cfg)
    cfg["views"].append(copy.deepcopy(cfg["views"][0]))
    with pytest.raises(ConfigError, match="is used twice"):
        validate_config(cfg)


def test_view_directions_belong_to_lightfield_grids(default_cfg):
    cfg = copy.deepcopy(default_cfg)
    cfg["grids"][0]["view_directions"] = 8
    with pytest.raises(ConfigError, match=r"config.grids\[0\].view_directions: view directions and glare apply "
                                          r"to lightfield grids only"):
        validate_config(cfg)
    cfg["grids"][0]["mode"] = "lightfield"
    assert validate_config(cfg)["grids"][0]["view_directions"] == 8
    cfg["grids"][0]["view_directions"] = 0
    with pytest.raises(ConfigError, match=r"config.grids\[0\].view_directions: value 0 is out of range"):
        validate_config(cfg)


def test_missing_input_file(default_cfg, tmp_path):
    cfg = validate_config(default_cfg)
    cfg["weather"]["file"] = "nowhere.epw"
    with pytest.raises(ConfigError, match="config.weather.file: file 'nowhere.epw' does not exist"):
        check_files(cfg, REPO)


def test_yaml_tags_that_construct_objects_are_refused(tmp_path):
    p = tmp_path / "evil.yaml"
    p.write_text("study: !!python/object/apply:os.system ['echo hi']\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(p)
    p.write_text("study: x\n  bad: [\n")
    with pytest.raises(ConfigError, match=r"evil.yaml:\d+: not valid YAML"):
        load_config(p)


# ---- command-line overrides ------------------------------------------------------------------

def test_overrides_get_the_schema_types_and_merge_key_by_key(default_cfg):
    from rtvcore.settings.config import coerce_overrides, deep_merge, override_paths
    # what snakemake's --config gives for "sky={'mf': 2}" etc. (YAML base loader: strings)
    raw = {"sky": {"mf": "2"}, "outputs": {"dgp_thresholds": ["0.3", "0.5"]},
           "accuracy": {"preset": "quick", "threshold": "1.5"}, "scene": {"allow_commands": "true"},
           "study": 2024, "views": [{"name": "south_desk", "position": ["1", "2", "1.2"],
                                     "directions": [["1", "0", "0"], {"name": "n", "direction": ["0", "1", "0"]}]}]}
    typed = coerce_overrides(raw)
    assert typed["sky"]["mf"] == 2 and isinstance(typed["sky"]["mf"], int)
    assert typed["outputs"]["dgp_thresholds"] == [0.3, 0.5]
    assert typed["accuracy"] == {"preset": "quick", "threshold": 1.5}
    assert typed["scene"]["allow_commands"] is True and typed["study"] == "2024"
    assert typed["views"][0]["position"] == [1, 2, 1.2]
    assert typed["views"][0]["directions"] == [[1, 0, 0], {"name": "n", "direction": [0, 1, 0]}]
    # a string where a number belongs stays a string: validation names it
    assert coerce_overrides({"sky": {"mf": "four"}}) == {"sky": {"mf": "four"}}
    # entries of a list whose schema has alternatives besides its own keys (window groups:
    # modifiers or apertures)
    groups = coerce_overrides({"window_groups": [{"name": "s", "modifiers": ["g"], "shade_transmittance": "0.1"},
                                                 {"name": "a", "apertures": [[["0", "0", "1"], ["1", "0", "1"], ["1", "0", "2"]]]}]})
    assert groups["window_groups"][0]["shade_transmittance"] == 0.1
    assert groups["window_groups"][1]["apertures"] == [[[0, 0, 1], [1, 0, 1], [1, 0, 2]]]
    merged = deep_merge(default_cfg, typed)
    assert merged["sky"] == {"mf": 2, "sun_spacing": default_cfg["sky"]["sun_spacing"]}
    assert merged["outputs"]["images"] == default_cfg["outputs"]["images"]   # siblings kept
    assert len(merged["views"]) == 1                                          # lists replace
    assert default_cfg["sky"]["mf"] == 4                                      # input untouched
    merged["outputs"]["images"] = [i for i in merged["outputs"]["images"] if i["view"] == "south_desk"]
    validate_config(merged)
    assert ("sky.mf", 2) in override_paths(typed)


# ---- config slices per step ------------------------------------------------------------------

def _item(step: str, cfg: dict):
    from rtvcore.settings.jobs import ITEM_STEPS
    section = ITEM_STEPS.get(step)
    if section == "views":
        return cfg["views"][0]["name"]
    if section == "grids":
        return next(g["name"] for g in cfg["grids"] if g["mode"] == "lightfield") \
            if step.startswith("glare_grid") else cfg["grids"][0]["name"]
    return None


def _texts(cfg: dict) -> dict[str, str]:
    """Every step's slice text of a validated config."""
    from rtvcore.settings.jobs import JOBS, job_text
    from rtvcore.settings.study import study_settings
    study = study_settings(validate_config(cfg))
    return {step: job_text(study, step, _item(step, cfg)) for step in JOBS
            if step != "sunlight_exposure" or study.outputs.sunlight is not None}


def test_step_slices_are_the_job_settings_serialised(default_cfg, tmp_path):
    import dataclasses
    import json
    import subprocess
    import sys
    from rtvcore.settings.jobs import JOBS, job_settings, load_job, write_job
    from rtvcore.settings.presets import PRESETS
    from rtvcore.settings.study import study_settings
    cfg = copy.deepcopy(default_cfg)
    cfg["accuracy"] = {"preset": "high", "levels": 3}
    cfg["grids"].append({"name": "glare_floor", "mode": "lightfield",
                         "floor": [[1, 1], [5, 1], [5, 5], [1, 5]]})
    cfg["outputs"]["sunlight_exposure"] = {"date": "03-21", "min_altitude": 10}
    cfg = validate_config(cfg)
    study = study_settings(cfg)
    assert study.accuracy == dataclasses.replace(PRESETS["high"], levels=3)
    for step, spec in JOBS.items():       # each slice reads back as the settings it was written from
        item = _item(step, cfg)
        job = job_settings(study, step, item)
        assert isinstance(job, spec.job)
        path = tmp_path / f"{step}.json"
        write_job(study, step, path, item)
        assert load_job(path, step, item) == job, step
        assert load_job(REPO / "config" / "config.yaml", step, item) is not None
    plain = copy.deepcopy(cfg)
    del plain["outputs"]["sunlight_exposure"]
    with pytest.raises(ConfigError, match="step sunlight_exposure: the study sets no "
                                          "outputs.sunlight_exposure"):
        job_settings(study_settings(validate_config(plain)), "sunlight_exposure")
    # resolved: the samplers' settings of the preset with the override, the engine's with sky.mf
    sky = job_settings(study, "sample_view_sky")
    assert sky.lightfield.sky.levels == 3 and sky.engine.settings.bounces == PRESETS["high"].bounces
    assert sky.engine.window_groups == () and sky.states == ()     # the blinds-open field
    shade = job_settings(study, "sample_view_shade_sky")
    assert [g.name for g in shade.states] == [g["name"] for g in cfg["window_groups"]]
    # the scene compiles the groups' apertures, not their shades (a shade change keeps the scene)
    scene = job_settings(study, "scene")
    assert [g.modifiers for g in scene.groups] == [tuple(g["modifiers"]) for g in cfg["window_groups"]]
    one = job_settings(study, "view_point", "west_desk")
    assert [v.name for v in one.views] == ["west_desk"] and one.grids == ()
    assert [i.view for i in job_settings(study, "images", "centre").images] == ["centre"]
    with pytest.raises(ConfigError, match="step 'glare' has no config slice; allowed steps: glare_grid, "):
        job_settings(study, "glare")
    with pytest.raises(ConfigError, match="config.views: no entry named 'nowhere'; defined: "):
        job_settings(study, "view_point", "nowhere")
    with pytest.raises(ConfigError, match="step 'view_point': give the view name"):
        job_settings(study, "view_point")
    # a slice as written is read without validation: a job reading it imports no jsonschema
    path = tmp_path / "grid_chunk.json"
    code = (f"import sys; from rtvcore.settings.jobs import load_job; "
            f"load_job({str(path)!r}, 'grid_chunk'); print('jsonschema' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True).stdout.split() == ["False"]
    # a slice changed by hand, or given to a step of another class, is refused
    doc = json.loads(path.read_text())
    doc["settings"]["engine"]["settings"]["mf"] = 5
    path.write_text(json.dumps(doc))
    with pytest.raises(ConfigError, match="grid_chunk.json: the config slice was changed after "):
        load_job(path, "grid_chunk")
    with pytest.raises(ConfigError, match=r"sky.json: the config slice of step sky, given to step "
                                          r"grid_chunk"):
        load_job(tmp_path / "sky.json", "grid_chunk")
    # an item step's slice is its item's: another grid's slice is refused, not used
    with pytest.raises(ConfigError, match=r"the config slice of step glare_grid/open_office_glare, given "
                                          r"to step glare_grid/open_office"):
        load_job(tmp_path / "glare_grid.json", "glare_grid", "open_office")
    with pytest.raises(ConfigError, match="given to step sample_view_suns"):
        load_job(tmp_path / "sample_view_sky.json", "sample_view_suns")
    # a value of the wrong type names its key
    from rtvcore.settings.jobs import GlareJob
    from rtvcore.settings.serial import from_data, to_data
    data = to_data(job_settings(study, "glare_grid", "glare_floor"))
    data["grid"]["spacing"] = "x"
    with pytest.raises(ConfigError, match=r"settings.grid.spacing: 'x' is not a number"):
        from_data(GlareJob, data)
    with pytest.raises(ConfigError, match="a step's config slice, not a study config"):
        load_config(tmp_path / "sky.json")


@pytest.mark.parametrize("key, value, changed", [
    # only the steps that read a key rerun when it changes
    (("outputs", "dgp_thresholds"), [0.3, 0.4], {"report", "glare_grid_report"}),
    (("outputs", "image_size"), 200, {"images"}),
    (("chunks", "points"), 32, {"grid_chunk"}),
    (("sky", "sun_spacing"), 3.0, {"sky", "grid_chunk"}),
    # the view suns' spacing: the view sun jobs and the glare, not the sky or grid jobs
    (("accuracy", "view_sun_spacing"), 3.0, {"sample_view_suns", "sample_view_shade_suns",
                                             "glare_grid_suns", "glare_grid_shade_suns",
                                             "view_glare", "view_field_glare", "glare_grid"}),
    (("outputs", "glare_sources"), "samples", {"view_glare", "view_field_glare"}),
    (("site", "north_rotation"), 10.0, {"sky", "sunlight_exposure"}),
])
def test_a_setting_changes_only_the_slices_of_the_steps_that_read_it(default_cfg, key, value,
                                                                       changed):
    before = _texts(default_cfg)
    cfg = copy.deepcopy(default_cfg)
    cfg[key[0]][key[1]] = value
    after = _texts(cfg)
    assert {s for s in before if before[s] != after[s]} == changed


def test_a_shade_rule_reruns_no_sampling_and_a_sampler_setting_no_grid(default_cfg):
    before = _texts(default_cfg)
    cfg = copy.deepcopy(default_cfg)
    cfg["window_groups"][0]["rule"] = "closed"
    after = _texts(cfg)
    assert not {s for s in before if before[s] != after[s]
                if s.startswith(("sample_", "glare_grid_s", "grid_chunk", "scene", "sky"))}
    cfg = copy.deepcopy(default_cfg)
    cfg["accuracy"] = {"levels": 2}
    after = _texts(cfg)
    moved = {s for s in before if before[s] != after[s]}
    assert "sample_view_sky" in moved and "grid_chunk" not in moved and "view_glare" not in moved


# ---- every key documented and read by code ---------------------------------------------------

def test_every_key_is_described_and_config_readme_is_current():
    from rtvcore.settings.config import config_docs, schema_keys
    missing = [p for p, prop in schema_keys() if not prop.get("description")]
    assert not missing, f"keys without a description: {missing}"
    readme = REPO / "config" / "README.md"
    assert readme.read_text() == config_docs(), "run: python scripts/make_config_docs.py"


def _leaf_fields(obj, path=""):
    """(path, value) of every leaf field of a settings tree (tuples of settings walked)."""
    import dataclasses
    if dataclasses.is_dataclass(obj):
        for f in dataclasses.fields(obj):
            yield from _leaf_fields(getattr(obj, f.name), f"{path}.{f.name}" if path else f.name)
    elif isinstance(obj, tuple) and obj and dataclasses.is_dataclass(obj[0]):
        yield from _leaf_fields(obj[0], path + "[0]")
    else:
        yield path, obj


def _changed(value):
    """Another value of the same type (a translated polygon, a longer tuple, ...)."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, (int, float)):
        return value + 1
    if isinstance(value, str):
        return value + "x"
    if isinstance(value, tuple):
        if value and isinstance(value[0], tuple):
            return tuple(_changed(v) for v in value)
        return tuple(_changed(v) for v in value) if value else (1.0,)
    if isinstance(value, dict):
        return {**value, "x": "y"}
    return 1.0 if value is None else value


def _replaced(obj, path: str, value):
    import dataclasses
    head, _, rest = path.partition(".")
    name, index = (head[:-3], True) if head.endswith("[0]") else (head, False)
    child = getattr(obj, name)
    if index:
        first = _replaced(child[0], rest, value) if rest else value
        return dataclasses.replace(obj, **{name: (first,) + child[1:]})
    return dataclasses.replace(obj, **{name: _replaced(child, rest, value) if rest else value})


#: leaf fields no step's slice holds, and why
UNSLICED = {
    "engine": "the name reaches the steps inside each slice's EngineSpec (engine.name)",
    "accuracy.preset": "no field: the preset's values are what the slices hold",
}


def test_every_setting_reaches_some_steps_slice(default_cfg):
    """No knob that no step reads: changing any leaf of the study's settings (one entry of each
    list) changes the slice of some step."""
    from rtvcore.settings.jobs import JOBS, job_text
    from rtvcore.settings.study import study_settings
    cfg = copy.deepcopy(default_cfg)
    cfg["grids"].append({"name": "glare_floor", "mode": "lightfield", "shades": "operated",
                         "floor": [[1, 1], [5, 1], [5, 5], [1, 5]], "glare_sources": "samples"})
    cfg["outputs"]["task_angle"] = 30
    cfg["outputs"]["sunlight_exposure"] = {"date": "03-21", "min_altitude": 10}
    study = study_settings(validate_config(cfg))

    def texts(s):
        return {step: job_text(s, step, _item(step, cfg)) for step in JOBS}

    base = texts(study)
    unread = []
    for path, value in _leaf_fields(study):
        if path in UNSLICED or path.endswith(".name") or path.startswith("grids[0].directions"):
            continue    # names are the items' keys (renaming one renames its files)
        if texts(_replaced(study, path, _changed(value))) == base:
            unread.append(path)
    assert not unread, f"settings no step's slice holds: {unread}"


def test_every_schema_key_becomes_a_setting(default_cfg):
    """Every key of the schema reaches the typed settings (a key the tree leaves out would be
    accepted and silently ignored): changing it to another valid value changes the settings."""
    from rtvcore.settings.config import is_leaf, schema_keys
    from rtvcore.settings.study import study_settings
    cfg = validate_config(default_cfg)
    base = study_settings(cfg)
    samples = {   # another valid value of each leaf (paths with [] take the first entry)
        "study": "other", "engine": "radiance", "scene.files": ["config/scene/office.rad"] * 2,
        "scene.meshes[].file": "x.obj", "scene.meshes[].materials": {"a": "b"},
        "scene.meshes[].default": "wall", "scene.meshes[].scale": 0.001,
        "scene.tessellation_tolerance": 0.02, "scene.allow_commands": True, "weather.file": "x.epw",
        "site.ground_reflectance": 0.3, "site.north_rotation": 5, "sky.mf": 2, "sky.sun_spacing": 3,
        "schedule.kind": "all", "schedule.clock": "dst_us", "schedule.start_hour": 9,
        "schedule.end_hour": 17, "schedule.months": [1], "grids[].name": "g2",
        "grids[].floor": [[0, 0], [2, 0], [2, 2]], "grids[].holes": [[[0, 0], [1, 0], [1, 1]]],
        "grids[].pts": "x.pts", "grids[].floor_z": 1, "grids[].spacing": 1, "grids[].height": 1,
        "grids[].margin": 0.5, "grids[].mode": "lightfield", "grids[].shades": "operated",
        "grids[].view_directions": 8, "grids[].directions[].name": "b",
        "grids[].directions[].direction": [0, 1, 0],
        "grids[].glare_sources": "samples", "grids[].breeam_space_type": "x",
        "grids[].point_check": "warn", "views[].name": "v2", "views[].position": [0, 0, 0],
        "views[].point_check": False, "views[].up": [0, 1, 0], "views[].directions[].name": "b",
        "views[].directions[].direction": [0, 1, 0],
        "window_groups[].name": "w2", "window_groups[].modifiers": ["x"],
        "window_groups[].apertures": [[[0, 0, 0], [1, 0, 0], [1, 1, 0]]],
        "window_groups[].shade_transmittance": 0.1, "window_groups[].states[].name": "s",
        "window_groups[].states[].transmittance": 0.2, "window_groups[].states[].reflectance": 0.3,
        "window_groups[].states[].material": "m", "window_groups[].rule": "closed",
        "window_groups[].glare_limit": 0.35, "window_groups[].schedule": "x.csv",
        "chunks.points": 8, "chunks.grid_jobs": 2, "chunks.sun_jobs": 3,
        "chunks.lightfield_points": 4, "chunks.lightfield_sun_jobs": 2,
        "outputs.images[].view": "x", "outputs.images[].month": 2, "outputs.images[].day": 2,
        "outputs.images[].hour": 10, "outputs.images[].angle": 360, "outputs.image_size": 100,
        "outputs.image_samples": 2, "outputs.image_range": [1, 10],
        "outputs.glare_threshold": 1000, "outputs.glare_sources": "samples", "outputs.task_angle": 30,
        "outputs.dgp_thresholds": [0.3], "outputs.sunlight_exposure.date": "02-01",
        "outputs.sunlight_exposure.min_altitude": 12, "outputs.sunlight_exposure.floor_z": 1.0}
    for path, prop in schema_keys():
        if not is_leaf(prop):
            continue
        if path.startswith("accuracy."):
            key = path.split(".", 1)[1]
            c = copy.deepcopy(cfg)
            c["accuracy"] = {"preset": "high"} if key == "preset" else {key: prop.get(
                "enum", [None, "on"])[-1] if "enum" in prop else (7 if "integer" in str(prop) else 0.5)}
        else:
            assert path in samples, f"no sample value for {path}"
            c = copy.deepcopy(cfg)
            c.setdefault("scene", {}).setdefault("meshes", [])
            if path.startswith("scene.meshes") and not c["scene"]["meshes"]:
                c["scene"]["meshes"] = [{"file": "a.obj", "materials": {}, "scale": 1.0}]
            if path.startswith("outputs.images") and not c["outputs"]["images"]:
                c["outputs"]["images"] = [{"view": "centre", "month": 1, "day": 1, "hour": 12,
                                           "angle": 180}]
            if path.startswith("window_groups[].states"):
                c["window_groups"][0]["states"] = [{"name": "a", "transmittance": 0.1}]
            if path.startswith("outputs.sunlight_exposure"):
                c["outputs"]["sunlight_exposure"] = {"date": "03-21", "min_altitude": 10,
                                                     "floor_z": 0.0}
            for section in ("grids", "views"):
                if path.startswith(f"{section}[].directions[]"):
                    c[section][0]["directions"] = [{"name": "a", "direction": [1, 0, 0]}]
            parts = path.split(".")
            node = c
            for k in parts[:-1]:
                node = node[k[:-2]][0] if k.endswith("[]") else node[k]
            node[parts[-1]] = copy.deepcopy(samples[path])
        if path == "window_groups[].shade_transmittance":     # a group without states
            c["window_groups"][0].pop("states", None)
        if path == "window_groups[].schedule":
            c["window_groups"][0]["rule"] = "schedule"
        if path in ("window_groups[].states[].material",):
            c["window_groups"][0]["states"][0].pop("transmittance")
        assert study_settings(c) != base, f"{path} does not reach the settings"


def test_grid_jobs_cap_the_jobs_of_a_large_grid_and_leave_a_small_one_alone():
    from rtvcore.settings.config import load_config
    from rtvcore.job_plan import grid_chunks, grid_sizes
    from rtvcore.settings.study import study_settings
    cfg = load_config(REPO / "config" / "config.yaml")
    n = grid_sizes(study_settings(cfg).grids)["open_office"]
    assert grid_chunks(n, 64, 16) == [(0, 64), (64, 128), (128, 192), (192, n)]
    for n, jobs in ((20_000, 16), (1024, 16), (1025, 16), (1023, 16), (64 * 16 + 1, 16), (5, 1)):
        parts = grid_chunks(n, 64, jobs)
        assert len(parts) <= jobs and parts[0][0] == 0 and parts[-1][1] == n
        assert all(a[1] == b[0] for a, b in zip(parts, parts[1:]))       # every point once
    assert len(grid_chunks(20_000, 64, 16)) == 16
    assert len(grid_chunks(20_000, 64, 1000)) == 313


def test_sun_jobs_auto_fills_the_workers_and_an_integer_is_kept():
    from rtvcore.job_plan import MAX_AUTO_SUN_JOBS, sun_jobs
    assert sun_jobs(3, 100, 2) == 3
    assert sun_jobs("auto", 4, 2) == 1
    assert sun_jobs("auto", 3, 8) == 3            # ceil(8 / 3)
    assert sun_jobs("auto", 1, 1000) == MAX_AUTO_SUN_JOBS
    assert sun_jobs("auto", 0, 2) == 2


def test_a_bad_sun_jobs_value_names_the_key_and_what_is_allowed(tmp_path):
    from rtvcore.settings.config import ConfigError, validate_config
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    cfg["chunks"]["sun_jobs"] = "six"
    with pytest.raises(ConfigError, match=r"chunks.sun_jobs: value 'six' .* an integer >= 1 or 'auto'"):
        validate_config(cfg)


def test_one_planner_for_the_chunks_the_rules_and_steps_share():
    from rtvcore.job_plan import lightfield_grid_chunks, sun_share
    assert lightfield_grid_chunks(35, 16) == [(0, 16), (16, 32), (32, 35)]
    assert lightfield_grid_chunks(0, 16) == []
    shares = [sun_share(10, 3, k).tolist() for k in range(3)]
    assert shares == [[0, 1, 2, 3], [4, 5, 6], [7, 8, 9]]
    with pytest.raises(ValueError, match="sun job 3 does not exist"):
        sun_share(10, 3, 3)
