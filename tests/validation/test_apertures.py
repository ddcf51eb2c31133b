"""Window groups given by aperture polygons: openings without glass carry blinds (issue 14 item 3).

The room is ``genbox white room 5 10 3 -i`` whose south wall has a 3 x 1.5 m opening
without glass; the window group ``south`` names the opening by its polygon.
"""
import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from rtvcore.settings.config import validate_config
from rtvcore.engine import EngineSettings, make_engine
from rtvcore.errors import ConfigError, InputError
from rtvcore.scene.model import (WindowGroup, aperture_modifier, check_window_groups, compile_scene,
                                 glazing_modifiers, group_modifiers)
from rtvcore.steps.inputs import study_engine
from rtvcore.settings.study import study_settings
from rtvcore.validation.box_room import genbox_room

from conftest import EPW_TMY3, write

pytest.importorskip("pyradiance")

OPENING = [[1, 0, 0.9], [4, 0, 0.9], [4, 0, 2.4], [1, 0, 2.4]]
GROUPS = [{"name": "south", "apertures": [OPENING], "shade_transmittance": 0.05}]
#: the same group as the scene sees it
SCENE_GROUPS = [WindowGroup("south", apertures=(tuple(tuple(float(x) for x in v) for v in OPENING),))]
POINTS = np.array([[x, y, 0.76] for x in (1.3, 2.5, 3.7) for y in (1.5, 4.0, 8.0)])
NORMALS = np.tile([0, 0, 1.0], (len(POINTS), 1))
SUN = np.array([0.0, -0.8, 0.6])  # due south, 37 deg up: through the opening onto the floor near it


@pytest.fixture(scope="module")
def rooms(tmp_path_factory):
    d = tmp_path_factory.mktemp("apertures")
    rad = write(d / "room.rad", genbox_room(outward=False, glass=False))
    return str(rad), compile_scene([str(rad)]), compile_scene([str(rad)], window_groups=SCENE_GROUPS)


def _cfg(rad, engine="embree", groups=GROUPS):
    return validate_config({"study": "ap", "engine": engine,
                            "scene": {"files": [rad]}, "weather": {"file": str(EPW_TMY3)},
                            "grids": [{"name": "g", "floor": [[0, 0], [5, 0], [5, 10], [0, 10]]}],
                            "window_groups": copy.deepcopy(groups),
                            "accuracy": {"bounces": 2, "sensor_samples": 1024}, "sky": {"mf": 1}})


def test_apertures_become_invisible_group_surfaces(rooms):
    _, hole, scene = rooms
    mod = aperture_modifier("south")
    assert group_modifiers(SCENE_GROUPS[0]) == [mod]
    tris = scene.triangles_of_modifiers([mod])
    assert tris.sum() == 2 and scene.areas()[tris].sum() == pytest.approx(4.5)
    assert scene.n_triangles == hole.n_triangles + 2 and scene.scene_hash != hole.scene_hash
    m = scene.materials[scene.material_index[tris][0]]
    assert (m.mtype, m.params[:3], m.params[7]) == ("glass", (1.0, 1.0, 1.0), 1.0)
    assert glazing_modifiers(scene) == []  # not a user glazing name
    check_window_groups(scene, SCENE_GROUPS)
    with pytest.raises(InputError, match=r"config.window_groups\[0\].apertures: window group 'south' has "
                                         r"apertures, but the scene was compiled without them"):
        check_window_groups(hole, SCENE_GROUPS)


def test_open_aperture_changes_nothing_and_credits_the_group(rooms):
    rad, hole, scene = rooms
    st = EngineSettings(bounces=0, sensor_samples=1024, mf=1, sky_portals="off")  # one estimator
    e_hole = make_engine("embree", hole, st).sensor_sky_coefficients(POINTS, NORMALS)
    eng = study_engine(study_settings(_cfg(rad)), scene)
    eng.settings = st
    assert eng.n_groups == 1 and (eng.tri_group >= 0).sum() == 2
    split = eng.sensor_sky_coefficients_by_group(POINTS, NORMALS)
    # the sky seen through the opening: the same with the open aperture, and all of it the group's
    assert e_hole.sum(1).min() > 0
    np.testing.assert_allclose(split.sum(1), e_hole, rtol=1e-5, atol=1e-7)
    assert np.abs(split[:, 1]).max() == 0.0
    # the closed shade is a diffuser: no sky is seen through it directly
    assert eng.with_closed_shades(0.05).sensor_sky_coefficients(POINTS, NORMALS).max() == 0.0


def test_closed_shade_on_an_aperture_with_interreflection(rooms):
    rad, hole, scene = rooms
    eng = study_engine(study_settings(_cfg(rad)), scene)
    st = EngineSettings(bounces=2, sensor_samples=1024, mf=1)
    eng.settings = st
    hole_e = make_engine("embree", hole, st).sensor_sky_coefficients(POINTS, NORMALS).sum()
    split = eng.sensor_sky_coefficients_by_group(POINTS, NORMALS)
    assert split.sum() == pytest.approx(hole_e, rel=0.03)   # Monte Carlo noise of both runs
    assert split[:, 1].sum() == 0.0   # every path that reaches the sky leaves through the opening
    closed = eng.with_closed_shades(0.05).sensor_sky_coefficients(POINTS, NORMALS).sum()
    assert 0.01 < closed / hole_e < 0.15


def test_beam_through_an_aperture_belongs_to_the_group(rooms):
    rad, hole, scene = rooms
    eng = study_engine(study_settings(_cfg(rad)), scene)
    e, g = eng.direct_sun_groups(POINTS, NORMALS, SUN[None])
    e_hole, g_hole = make_engine("embree", hole).direct_sun_groups(POINTS, NORMALS, SUN[None])
    lit = e_hole[:, 0] > 0
    assert lit.any() and (~lit).any()
    np.testing.assert_allclose(e, e_hole, atol=1e-6)
    assert (g[lit, 0] == 0).all() and (g_hole[:, 0] == -1).all()
    assert eng.with_closed_shades(0.05).direct_sun(POINTS, NORMALS, SUN[None]).max() == 0.0


def test_radiance_engine_credits_the_aperture_to_the_group(rooms):
    rad, hole, scene = rooms
    eng = study_engine(study_settings(_cfg(rad, "radiance")), scene)
    assert eng.group_modifiers == [[aperture_modifier("south")]]
    e, g = eng.direct_sun_groups(POINTS, NORMALS, SUN[None])
    e_emb = make_engine("embree", hole).direct_sun(POINTS, NORMALS, SUN[None])
    np.testing.assert_allclose(e, e_emb, atol=2e-3)
    lit = e_emb[:, 0] > 0
    assert (g[lit, 0] == 0).all() and (g[~lit, 0] == -1).all()


def test_config_window_group_by_apertures(rooms):
    rad, _, _ = rooms
    cfg = _cfg(rad)
    assert cfg["window_groups"][0]["apertures"] == [OPENING]
    with pytest.raises(ConfigError, match=r"config.window_groups\[0\]: give 'modifiers' \(glazing names\), "
                                          r"'apertures' \(opening polygons\) or both"):
        _cfg(rad, groups=[{"name": "south"}])
    bent = [WindowGroup("south", apertures=(SCENE_GROUPS[0].apertures[0][:2] + ((4.0, 0.05, 2.4),)
                                            + SCENE_GROUPS[0].apertures[0][3:],))]
    with pytest.raises(InputError, match=r"config.window_groups\[0\].apertures\[0\]: the aperture's vertices "
                                         r"lie up to 12.5 mm off its plane; allowed: 1 mm"):
        compile_scene([rad], window_groups=bent)


def test_rtv_scene_compile_adds_the_apertures(rooms, tmp_path):
    from rtvcore.cli import main
    from rtvcore.scene.model import Scene
    rad, _, scene = rooms
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump({"study": "ap", "scene": {"files": [rad]},
                                    "weather": {"file": str(EPW_TMY3)},
                                    "grids": [{"name": "g", "floor": [[0, 0], [5, 0], [5, 10], [0, 10]]}],
                                    "window_groups": GROUPS}))
    assert main(["scene", "compile", "--config", str(path), "-o", str(tmp_path / "s.h5")]) == 0
    assert Scene.read(tmp_path / "s.h5").scene_hash == scene.scene_hash


def test_radiance_engine_sky_split_and_shade_on_an_aperture(rooms):
    rad, hole, scene = rooms
    cfg = _cfg(rad, "radiance")
    cfg["accuracy"].update(bounces=1, sensor_samples=1024)
    eng = study_engine(study_settings(cfg), scene)
    split = eng.sensor_sky_coefficients_by_group(POINTS, NORMALS)
    total = split.sum()
    ref = make_engine("radiance", hole, eng.settings, rad_files=[rad]).sensor_sky_coefficients(
        POINTS, NORMALS).sum()
    # glass of index 1 is an open opening for Radiance too (measured: +3.5 % at 256 samples, Monte
    # Carlo noise of the two runs, up to -11 % in some runs; +0.8 % at 1024)
    assert total == pytest.approx(ref, rel=0.08)
    assert abs(split[:, 1].sum()) < 1e-3 * total   # the rest: nothing reaches the sky another way
    closed = eng.with_closed_shades(0.05).sensor_sky_coefficients_by_group(POINTS, NORMALS)
    assert 0.01 < closed.sum() / total < 0.15   # (the radiance engine's shade acts in the group split)


def test_the_workflow_scene_step_compiles_apertures_from_its_slice(rooms, tmp_path):
    """`rtv scene compile --config <scene slice>`: the slice carries the groups' apertures."""
    import subprocess
    import sys
    from rtvcore.scene.model import Scene
    from rtvcore.settings.jobs import write_job
    rad, _, scene = rooms
    path = tmp_path / "scene.json"
    write_job(study_settings(_cfg(rad)), "scene", path)
    out = tmp_path / "scene.h5"
    proc = subprocess.run([sys.executable, "-m", "rtvcore.cli", "scene", "compile", "--config",
                           str(path), "-o", str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert Scene.read(out).scene_hash == scene.scene_hash


def test_engine_spec_carries_the_groups_and_the_radiance_engine_keeps_its_apertures(rooms):
    from rtvcore.engine import engine_for
    from rtvcore.settings.jobs import engine_spec
    rad, _, scene = rooms
    embree = engine_spec(study_settings(_cfg(rad)))
    assert embree.name == "embree" and embree.window_groups == ((aperture_modifier("south"),),)
    assert embree.rad_files == () and embree.rad_text == ""   # compiled into the scene
    assert (embree.settings.mf, embree.settings.bounces, embree.settings.sensor_samples) == (1, 2, 1024)
    spec = engine_spec(study_settings(_cfg(rad, "radiance")))
    assert spec.rad_files == (rad,) and f"{aperture_modifier('south')} polygon south.aperture.0" in spec.rad_text
    eng = engine_for(scene, spec)
    # the apertures' text lives in the engine's own folder, read after the scene files
    extra = Path(eng.files[-1])
    assert eng.files[0] == str(Path(rad).resolve()) and extra.parent == eng.tmp
    assert extra.read_text() == spec.rad_text and eng.group_modifiers == [[aperture_modifier("south")]]
    folder = eng.tmp
    del eng
    import gc
    gc.collect()
    assert not folder.exists()   # removed with the engine
