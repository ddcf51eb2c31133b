"""Names that must match the scene or another section are checked before any long job (issue 14.2)."""
import copy

import pytest
import yaml

from rtvcore.cli import main
from rtvcore.settings.config import validate_config
from rtvcore.errors import ConfigError, InputError
from rtvcore.scene.model import (MeshSpec, WindowGroup, check_window_groups, compile_scene,
                                 glazing_modifiers)

from conftest import REPO, write


@pytest.fixture(scope="module")
def default_cfg():
    with open(REPO / "config" / "config.yaml") as f:
        return yaml.safe_load(f)


def test_office_glazing_modifiers(office_scene, default_cfg):
    assert glazing_modifiers(office_scene) == ["glass_south", "glass_west", "skylight_trans"]
    from rtvcore.settings.study import study_settings
    check_window_groups(office_scene, study_settings(validate_config(default_cfg)).groups)


@pytest.mark.parametrize("modifier, why", [
    ("glass_sooth", "matches no surface of the scene"),
    ("wall_mat", "is on surfaces of plastic material, which lets no light through; a window "
                 "group names the glazing its blinds cover"),
])
def test_window_group_modifier_must_name_glazing(office_scene, modifier, why):
    groups = [WindowGroup("south", ("glass_south",)), WindowGroup("west", ("glass_west", modifier))]
    with pytest.raises(InputError) as err:
        check_window_groups(office_scene, groups)
    assert str(err.value) == (f"config.window_groups[1].modifiers[1]: '{modifier}' of window group "
                              f"'west' {why}; glazing modifiers in the scene: glass_south, "
                              "glass_west, skylight_trans")


def test_window_group_modifier_of_an_unused_material(tmp_path):
    rad = write(tmp_path / "r.rad", "void glass spare\n0\n0\n3 .9 .9 .9\nvoid glass pane_mat\n0\n0\n3 .9 .9 .9\n"
                "pane_mat polygon pane\n0\n0\n9 0 0 0 1 0 0 1 1 0\n")
    scene = compile_scene([str(rad)])
    with pytest.raises(InputError, match=r"'spare' of window group 'g' is a material of the scene, "
                                         r"but no surface uses it; glazing modifiers in the scene: pane_mat"):
        check_window_groups(scene, [WindowGroup("g", ("spare",))])


def test_scene_compile_refuses_a_misspelt_window_group(tmp_path, default_cfg, capsys):
    """`rtv scene compile --config` (the first workflow step) stops and writes no scene."""
    cfg = copy.deepcopy(default_cfg)
    cfg["scene"]["files"] = [str(REPO / f) for f in cfg["scene"]["files"]]
    cfg["window_groups"][0]["modifiers"] = ["glass_sooth"]
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(cfg))
    out = tmp_path / "scene.h5"
    assert main(["scene", "compile", "--config", str(path), "-o", str(out)]) == 2
    assert ("config.window_groups[0].modifiers[0]: 'glass_sooth' of window group 'south' matches "
            "no surface of the scene; glazing modifiers in the scene: glass_south, glass_west, "
            "skylight_trans") in capsys.readouterr().err
    assert not out.exists()


def test_a_glazing_in_two_groups_is_refused(default_cfg):
    cfg = copy.deepcopy(default_cfg)
    cfg["window_groups"][1]["modifiers"] = ["glass_west", "glass_south"]
    with pytest.raises(ConfigError, match=r"config.window_groups\[1\].modifiers\[1\]: 'glass_south' is "
                                          r"already in window group 'south'"):
        validate_config(cfg)


@pytest.mark.parametrize("month, day, hour, message", [
    (2, 30, 12, r"config.outputs.images\[0\].day: 30 is not a day of February; allowed: 1 to 28"),
    (2, 29, 12, r"day: 29 is not a day of February; allowed: 1 to 28 \(the weather year has 365 days"),
    (4, 31, 12, r"day: 31 is not a day of April; allowed: 1 to 30"),
    (6, 21, 0, r"config.outputs.images\[0\].hour: 0 is not an hour of the weather year; allowed: "
               r"whole hours 1 to 24"),
    (6, 21, 12.5, r"hour: 12.5 is not an hour of the weather year"),
])
def test_image_dates_must_exist(default_cfg, month, day, hour, message):
    cfg = copy.deepcopy(default_cfg)
    cfg["outputs"]["images"][0].update(month=month, day=day, hour=hour)
    with pytest.raises(ConfigError, match=message):
        validate_config(cfg)
    cfg["outputs"]["images"][0].update(month=month, day=min(day, 28), hour=24)
    validate_config(cfg)


def test_image_view_must_exist_and_direction_names_be_unique(default_cfg):
    cfg = copy.deepcopy(default_cfg)
    cfg["outputs"]["images"][1]["view"] = "west_dsk"
    with pytest.raises(ConfigError, match=r"config.outputs.images\[1\].view: 'west_dsk' is not a view; "
                                          r"defined views: centre, east_desk, south_desk, west_desk"):
        validate_config(cfg)
    cfg = copy.deepcopy(default_cfg)
    cfg["views"][0]["directions"][1]["name"] = "east"
    with pytest.raises(ConfigError, match=r"config.views\[0\].directions: name 'east' is used twice"):
        validate_config(cfg)


def test_mesh_material_keys_must_name_mesh_parts(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    mats = write(tmp_path / "m.rad", "void plastic white\n0\n0\n5 .5 .5 .5 0 0\n"
                 "void glass clear\n0\n0\n3 .9 .9 .9\n")
    obj = tmp_path / "box.obj"
    trimesh.creation.box(extents=[1, 1, 1]).export(obj)
    scene = compile_scene([str(mats)], [MeshSpec(str(obj), default="white")])
    parts = sorted({s for s in scene.surfaces})
    assert len(parts) == 1
    with pytest.raises(InputError, match=r"'materials' names 'Glas', which no part of the mesh is "
                                         r"called \(its material, geometry or node names: .+\); a "
                                         r"misspelt name would leave its part with the default"):
        compile_scene([str(mats)], [MeshSpec(str(obj), {"Glas": "clear"}, "white")])
