"""Primitives only Radiance renders (transfunc, patterns, instances, tensor-tree BSDFs) with
engine: radiance; BRTDfunc and Klems BSDF in both engines.

The compiler keeps what the project's own steps need (the surfaces' geometry for point
checks, window groups naming shade materials) and passes the rest to Radiance; the Embree
engine refuses such a scene naming the primitive.  A roller shade as a ``BRTDfunc`` whose
specular transmission comes from a ``.cal`` file, rendered by either engine, must give
the illuminance behind it that the same optics as a plain ``trans`` give in the Embree engine.
"""

import subprocess

import numpy as np
import pytest

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.errors import InputError
from rtvcore.scene.model import Scene, WindowGroup, check_window_groups, compile_scene
from rtvcore.validation.facade_cases import ROOM

from conftest import write

#: the room's window pane as a roller shade: front / back diffuse reflectance 0.3, diffuse
#: transmittance 0.1, specular (direct-direct) transmittance 0.05 from a function file
BRTD_SHADE = ("void BRTDfunc roller\n10 0 0 0 tsp tsp tsp 0 0 0 roller.cal\n0\n"
              "9 .3 .3 .3 .3 .3 .3 .1 .1 .1\n")
#: a procedural material only Radiance renders (a transmitting one: a window group may name it)
FOREIGN_SHADE = "void transfunc roller\n2 tsp roller.cal\n0\n6 .45 .45 .45 0 .333 .333\n"
#: the same optics as trans: rd = C (1 - t) = 0.3, td = C t (1 - ts) = 0.1, ts = C t ts = 0.05
TRANS_SHADE = "void trans roller\n0\n0\n7 .45 .45 .45 0 0 .333333333 .333333333\n"
#: the window as a diffusing Klems BSDF (diffuse reflectance 0.3 each side, diffuse
#: transmittance 0.1), its XML made by Radiance's bsdf2klems from a function; and a pattern
BSDF_PANE = "void BSDF roller\n6 0 roller.xml 0 0 1 .\n0\n0\n"
BSDF_FUNCTION = "roller(ix, iy, iz, ox, oy, oz) = if(iz * oz, 0.3 / PI, 0.1 / PI);\n"
#: the same shade as trans: rd = C (1 - t) = 0.3, td = C t = 0.1
TRANS_DIFFUSER = "void trans roller\n0\n0\n7 .4 .4 .4 0 0 .25 0\n"
PATTERN = ("void brightfunc dirt\n2 dirt_f roller.cal\n0\n0\n"
           "dirt plastic dirty_wall\n0\n0\n5 .5 .5 .5 0 0\n")


def _room(tmp_path, shade: str, extra: str = ""):
    (tmp_path / "roller.cal").write_text("tsp = 0.05;\ndirt_f = 0.9;\n")
    text = shade + ROOM.replace("void glass pane\n0\n0\n3 .96 .96 .96\n", "").replace(
        "pane polygon window", "roller polygon window") + extra
    return write(tmp_path / "room.rad", text)


def test_embree_refuses_and_names_the_engine(tmp_path):
    path = _room(tmp_path, FOREIGN_SHADE)
    with pytest.raises(InputError, match=r"transfunc.*engine: radiance") as err:
        compile_scene([str(path)])
    assert "room.rad" in str(err.value) and ":1" in str(err.value)
    scene = compile_scene([str(path)], foreign_ok=True)
    assert len(scene.foreign) == 1 and "transfunc 'roller'" in scene.foreign[0]
    # geometry kept: the window is there for point checks, and a window group may name it
    assert scene.triangles_of_modifiers(["roller"]).sum() == 2
    check_window_groups(scene, [WindowGroup("north", ("roller",))])
    scene.write(tmp_path / "scene.h5")
    back = Scene.read(tmp_path / "scene.h5")
    assert back.foreign == scene.foreign and back.materials[0].mtype == "transfunc"
    with pytest.raises(InputError, match=r"Embree engine cannot render transfunc 'roller'.*engine: radiance"):
        make_engine("embree", back, EngineSettings())


def test_a_klems_bsdf_window_matches_trans_in_both_engines_and_patterns_pass_through(tmp_path):
    pytest.importorskip("pyradiance")
    from rtvcore.scene.radfile import radiance_bin_env
    (tmp_path / "roller_f.cal").write_text(BSDF_FUNCTION)
    with open(tmp_path / "roller.xml", "w") as f:
        subprocess.run(["bsdf2klems", "-n", "64", "-f", "roller_f.cal", "roller"], stdout=f,
                       stderr=subprocess.DEVNULL, cwd=tmp_path, env=radiance_bin_env(), check=True)
    path = _room(tmp_path, BSDF_PANE, PATTERN)
    with pytest.raises(InputError, match="brightfunc.*engine: radiance"):
        compile_scene([str(path)])
    scene = compile_scene([str(path)], foreign_ok=True)
    kinds = " ".join(scene.foreign)
    assert "plastic 'dirty_wall'" in kinds and "brightfunc 'dirt'" in kinds
    assert "BSDF" not in kinds          # a Klems matrix: the Embree engine renders it too
    # near the window (rcontrib's own noise at 16384 samples is about 5 % there, 15 % at
    # the back of the room); Klems patches spread the diffuse transmission a little
    settings = EngineSettings(bounces=2, sensor_samples=16384, mf=1)
    rad = make_engine("radiance", scene, settings, rad_files=[str(path)])
    (tmp_path / "t").mkdir()
    trans = _room(tmp_path / "t", TRANS_DIFFUSER)
    emb = make_engine("embree", compile_scene([str(trans)]), settings)
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "roller.xml").write_text((tmp_path / "roller.xml").read_text())
    emb_bsdf = make_engine("embree", compile_scene([str(_room(tmp_path / "b", BSDF_PANE))]),
                           settings)
    pos, nrm = np.array([[2.5, 8.5, 0.8], [1.0, 9.0, 1.5]]), np.array([[0, 0, 1.0], [0, 1.0, 0]])
    sky = np.ones(rad.patches.n)
    e_trans = emb.sensor_sky_coefficients(pos, nrm) @ sky
    np.testing.assert_allclose(rad.sensor_sky_coefficients(pos, nrm) @ sky, e_trans, rtol=0.1)
    np.testing.assert_allclose(emb_bsdf.sensor_sky_coefficients(pos, nrm) @ sky, e_trans, rtol=0.05)


def test_brtdfunc_shade_matches_trans_in_both_engines(tmp_path):
    pytest.importorskip("pyradiance")
    settings = EngineSettings(bounces=2, sensor_samples=16384, mf=1)
    pos = np.array([[2.5, 8.5, 0.8], [1.0, 9.0, 1.5]])
    nrm = np.array([[0, 0, 1.0], [0, 1.0, 0]])
    brtd = _room(tmp_path, BRTD_SHADE)
    brtd_scene = compile_scene([str(brtd)])
    rad = make_engine("radiance", brtd_scene, settings, rad_files=[str(brtd)])
    emb_brtd = make_engine("embree", brtd_scene, settings)
    (tmp_path / "t").mkdir()
    trans = _room(tmp_path / "t", TRANS_SHADE)
    emb = make_engine("embree", compile_scene([str(trans)]), settings)
    sky = np.ones(rad.patches.n)      # uniform sky and ground of luminance 1
    e_rad = rad.sensor_sky_coefficients(pos, nrm) @ sky
    e_emb = emb.sensor_sky_coefficients(pos, nrm) @ sky
    np.testing.assert_allclose(e_rad, e_emb, rtol=0.1)
    np.testing.assert_allclose(emb_brtd.sensor_sky_coefficients(pos, nrm) @ sky, e_emb, rtol=0.05)
    # the direct-direct part: the sun's beam through the shade, 0.05 cos
    sun = np.array([[0.0, 0.8, 0.6]])
    for eng in (rad, emb_brtd):
        np.testing.assert_allclose(eng.direct_sun(pos[:1], nrm[:1], sun)[0, 0], 0.05 * 0.6, rtol=1e-3)


def test_scene_compile_command(tmp_path, capsys):
    """``rtv scene compile`` refuses a transfunc naming engine: radiance, and with ``--radiance``
    (what a config's ``engine: radiance`` does) compiles it and says what Radiance renders."""
    from rtvcore.cli import main
    path = _room(tmp_path, FOREIGN_SHADE)
    assert main(["scene", "compile", str(path), "-o", str(tmp_path / "a.h5")]) != 0
    assert "engine: radiance" in capsys.readouterr().err
    assert not (tmp_path / "a.h5").exists()
    assert main(["scene", "compile", str(path), "--radiance", "-o", str(tmp_path / "b.h5")]) in (0, None)
    assert "rendered by Radiance only: transfunc 'roller'" in capsys.readouterr().out
    assert Scene.read(tmp_path / "b.h5").foreign


def test_config_engine_decides(tmp_path):
    """With a config, its ``engine`` decides; the shade may be a window group's glazing."""
    import yaml
    from rtvcore.cli import main
    from conftest import EPW_TMY3
    path = _room(tmp_path, FOREIGN_SHADE)
    for engine, ok in (("embree", False), ("radiance", True)):
        cfg = tmp_path / f"{engine}.yaml"
        cfg.write_text(yaml.safe_dump({
            "study": "shade", "engine": engine, "scene": {"files": [str(path)]},
            "weather": {"file": str(EPW_TMY3)},
            "grids": [{"name": "g", "floor": [[0, 0], [5, 0], [5, 10], [0, 10]]}],
            "window_groups": [{"name": "north", "modifiers": ["roller"]}]}))
        code = main(["scene", "compile", "--config", str(cfg), "-o", str(tmp_path / f"{engine}.h5")])
        assert (code in (0, None)) == ok


def test_pattern_modified_by_a_material(tmp_path):
    """Radiance follows a surface's modifier chain to a material: ``mat texfunc t`` then
    ``t polygon p`` is a textured ``mat``; the surface keeps its geometry and is listed."""
    path = write(tmp_path / "t.rad", "void plastic mat\n0\n0\n5 .5 .5 .5 0 0\n"
                 "mat texfunc bumps\n4 dx dy dz .\n0\n0\n"
                 "bumps polygon p\n0\n0\n12 0 0 0 1 0 0 1 1 0 0 1 0\n")
    with pytest.raises(InputError, match="engine: radiance"):
        compile_scene([str(path)])
    scene = compile_scene([str(path)], foreign_ok=True)
    assert scene.n_triangles == 2 and scene.materials[scene.material_index[0]].name == "mat"
    assert any("polygon 'p'" in f for f in scene.foreign)
