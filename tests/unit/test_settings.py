"""Typed accuracy settings: one list of keys, defaults equal to the default preset, one mf."""

import dataclasses

import pytest

from rtvcore.settings.config import load_config, load_schema
from rtvcore.engine import EngineSettings
from rtvcore.errors import ConfigError, InputError
from rtvcore.settings.presets import OVERRIDABLE, PRESETS, AccuracySettings, accuracy_settings
from rtvcore.sampling.samplers import LightfieldSettings

from conftest import EPW_TMY3, REPO


def test_schema_accuracy_keys_are_the_settings_fields():
    """The schema (user-facing validation) and the typed settings list the same keys."""
    props = load_schema()["properties"]["accuracy"]["properties"]
    names = [f.name for f in dataclasses.fields(AccuracySettings)]
    assert set(props) == set(names) | {"preset"}
    assert OVERRIDABLE == tuple(n for n in names if n != "seed")
    assert set(PRESETS) == set(props["preset"]["enum"])


def test_defaults_are_the_default_preset():
    mf = load_schema()["properties"]["sky"]["properties"]["mf"]["default"]
    assert PRESETS["default"] == AccuracySettings()
    assert EngineSettings() == EngineSettings.from_accuracy(PRESETS["default"], mf)
    assert LightfieldSettings() == LightfieldSettings.from_accuracy(PRESETS["default"])
    # the table of rtvcore/settings/presets.py's docstring: default 8 bounces, 6 paths per sky direction
    assert (EngineSettings().bounces, LightfieldSettings().ray_samples) == (8, 6)
    assert LightfieldSettings().sky.max_fraction == PRESETS["default"].sky_budget == 0.004
    # rtv dc's defaults are the preset's too
    from rtvcore.cli import build_parser
    args = build_parser().parse_args(["dc", "scene.h5", "x.pts", "-o", "dc.mtx"])
    assert (args.bounces, args.samples, args.seed, args.sky_portals) == (8, 2048, 1, "auto")
    off = build_parser().parse_args(["dc", "scene.h5", "x.pts", "-o", "dc.mtx", "--sky-portals", "off"])
    assert off.sky_portals == "off"


def test_settings_are_frozen_and_resolved_once_from_the_config():
    for obj, key in ((AccuracySettings(), "bounces"), (EngineSettings(), "bounces"),
                     (LightfieldSettings(), "ray_samples")):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(obj, key, 1)
    acc = accuracy_settings({"accuracy": {"preset": "high", "levels": 3, "seed": 7}})
    assert acc == dataclasses.replace(PRESETS["high"], levels=3, seed=7)
    assert accuracy_settings({}) == PRESETS["default"]
    ls = LightfieldSettings.from_accuracy(acc)
    assert (ls.sky.levels, ls.sky.seed, ls.sun.seed, ls.cone.seed) == (3, 7, 8, 9)
    assert ls.sky.max_fraction == 0.032 and ls.sun.levels == PRESETS["high"].sun_levels
    with pytest.raises(ConfigError, match="config.accuracy.preset: value 'fast' is not allowed"):
        accuracy_settings({"accuracy": {"preset": "fast"}})


@pytest.fixture(scope="module")
def sky_mf1():
    pytest.importorskip("pyradiance")
    from rtvcore.sky.annual import build_sky
    from rtvcore.sky.schedule import AnalysisSchedule
    from rtvcore.sky.weather import read_epw
    return build_sky(read_epw(EPW_TMY3), 1, schedule=AnalysisSchedule("all"))


@pytest.mark.parametrize("scene_name", ["office", "box"])
def test_engine_and_sky_agree_on_mf(scene_name, sky_mf1, office_scene, tmp_path):
    """A step's engine takes config.sky.mf; a sky file of another mf is refused, naming both."""
    from conftest import write
    from rtvcore.scene.model import compile_scene
    from rtvcore.validation.box_room import genbox_room
    from rtvcore.steps.inputs import study_engine
    from rtvcore.settings.study import study_settings
    cfg = load_config(REPO / "config" / "config.yaml")
    if scene_name == "office":
        scene = office_scene
    else:
        scene = compile_scene([str(write(tmp_path / "box.rad", genbox_room()))])
        cfg["window_groups"] = []
    assert cfg["sky"]["mf"] == 4
    with pytest.raises(InputError, match=r"the sky file has MF 1 .* but config.sky.mf is 4"):
        study_engine(study_settings(cfg), scene, sky=sky_mf1)
    cfg["sky"]["mf"] = 1
    acc = accuracy_settings(cfg)
    eng = study_engine(study_settings(cfg), scene, acc, sky=sky_mf1)
    assert eng.settings == EngineSettings.from_accuracy(acc, 1)
    assert eng.patches.n == sky_mf1.patch_luminance.shape[1]   # coefficients fit the sky
