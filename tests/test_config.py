import copy

import pytest
import yaml

from rtvcore.config import check_files, load_config, validate_config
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


def test_lightfield_grids_are_refused_clearly(default_cfg):
    cfg = copy.deepcopy(default_cfg)
    cfg["grids"][0]["mode"] = "lightfield"
    with pytest.raises(ConfigError, match=r"config.grids\[0\].mode: 'lightfield' grids are not computed yet"):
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
