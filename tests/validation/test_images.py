"""Fisheyes traced pixel by pixel agree with Radiance's rpict of the same view, hour and sky.

Two scenes: the default office (a south workstation, the winter noon the default study
pictures) and a genbox room with one glazed opening (walls facing out).  rpict renders
the hour's sky as the study writes it (``rtvcore.sky.radsky``), with ``-dv-`` so that its
sun lights the scene but is not seen (a pixel ray of rpict hits the 0.533 deg disc or
not, which at 64 px is noise); the disc our pictures draw is checked on its own
against the beam rtrace computes through the same glazing.
"""

import subprocess

import numpy as np
import pytest

from rtvcore.settings.config import load_config, validate_config
from rtvcore.engine import EngineSettings, make_engine
from rtvcore.errors import ConfigError
from rtvcore.geometry.view_geometry import fisheye_directions, parse_view
from rtvcore.outputs.images import false_colour, picture_metrics, write_fisheye
from rtvcore.scene.points import make_views
from rtvcore.settings.study import study_settings
from rtvcore.sky.radsky import write_hour_sky
from rtvcore.outputs.render import disc_picture, render_fisheye, view_string
from rtvcore.scene.model import compile_scene
from rtvcore.sky.skypatches import sky_patches
from rtvcore.sky.annual import build_sky
from rtvcore.sky.schedule import AnalysisSchedule
from rtvcore.sky.weather import read_epw

from conftest import EPW_TMY3, REPO, write

SIZE, SAMPLES = 64, 64
#: rpict's ambient settings for 64 px pictures (2-3 s per picture of the office)
AMBIENT_64 = ["-ad", "256", "-as", "128", "-aa", "0.25", "-ar", "32", "-lw", "1e-3"]


@pytest.fixture(scope="module")
def sky():
    return build_sky(read_epw(EPW_TMY3), 4, schedule=AnalysisSchedule("all"))


def _winter_noon(sky):
    """The clear December noon of the default study's picture (Dec 21, hour ending 12)."""
    h = int(np.flatnonzero((sky.month == 12) & (sky.day == 21) & (sky.hour == 12))[0])
    assert sky.direct_normal[h] > 10000
    return h


def _office():
    cfg = load_config(REPO / "config" / "config.yaml")
    views = make_views(study_settings(cfg).views)
    i = views.names.index("south_desk")
    files = [str(REPO / f) for f in cfg["scene"]["files"]]
    dirs = dict(zip(views.direction_names, views.directions))
    return files, views.positions[i], {"east": dirs["east"], "window": dirs["window"]}


def _box(tmp_path):
    from rtvcore.validation.box_room import genbox_room
    path = write(tmp_path / "box.rad", genbox_room(outward=True, glass=True))
    return [str(path)], np.array([2.5, 2.0, 1.2]), {"south": np.array([0, -1.0, 0]),
                                                      "east": np.array([1.0, 0, 0])}


def evalglare_metrics(path):
    from rtvcore.validation.picture_check import picture_glare
    return picture_glare(path)


@pytest.mark.parametrize("scene_name", ["office", "box"])
def test_traced_fisheye_matches_rpict(scene_name, sky, tmp_path):
    """Mean luminance within 5 % and evalglare DGP within 0.02 of rpict (-dv-) for both
    view directions; the drawn sun disc's illuminance within 2 % of rtrace's beam."""
    pytest.importorskip("pyradiance")
    from rtvcore.engine.radiance import RadianceEngine
    from rtvcore.validation.picture_check import mean_luminance, rpict_fisheye
    files, pos, dirs = _office() if scene_name == "office" else _box(tmp_path)
    scene = compile_scene(files, allow_commands=True)
    eng = make_engine("embree", scene, EngineSettings(mf=4, bounces=3))
    h = _winter_noon(sky)
    sun, dni = sky.sun_direction[h].astype(np.float64), float(sky.direct_normal[h])
    rad = write_hour_sky(tmp_path, "sky", sky.patch_luminance[h], 4, sun, dni)
    up = np.array([0, 0, 1.0])
    for name, vd in dirs.items():
        text = view_string(vd, up, 180, vp=pos)
        lum = render_fisheye(eng, pos, vd, up, sky.patch_luminance[h], sun, dni, size=SIZE,
                             samples=SAMPLES, direct_disc=False)
        write_fisheye(tmp_path / f"{name}.hdr", lum, text)
        ref = rpict_fisheye(files, rad, text, SIZE, 3, tmp_path / f"{name}_rpict.hdr",
                            sun_visible=False, ambient=AMBIENT_64)
        ratio = mean_luminance(tmp_path / f"{name}.hdr") / mean_luminance(ref)
        ours, theirs = evalglare_metrics(tmp_path / f"{name}.hdr"), evalglare_metrics(ref)
        assert ratio == pytest.approx(1.0, abs=0.05), (scene_name, name, ratio)
        assert ours["dgp"] == pytest.approx(theirs["dgp"], abs=0.02), (scene_name, name)
    # the sun disc, seen through the glazing from the eye: its illuminance on the eye
    vd = np.array([sun[0], sun[1], 0.0]) / np.hypot(sun[0], sun[1])
    view = parse_view(view_string(vd, up, 180))
    disc = disc_picture(eng, pos, view, 256, sun, dni)
    d, om = fisheye_directions(256, 256, view)
    e_ours = float((disc * om * (d @ vd)).sum())
    t, vis = RadianceEngine(files).disc_view(pos, sun[None])
    e_ref = dni * float(t[0] * vis[0]) * float(sun @ vd)
    assert e_ref > 1000, "the sun is seen from the eye"
    assert e_ours == pytest.approx(e_ref, rel=0.02)


def _neighbour_ratio_p90(lum, mask):
    """90th percentile of the ratio of horizontally neighbouring pixels, both in ``mask``."""
    m = mask[:, :-1] & mask[:, 1:] & (lum[:, :-1] > 0) & (lum[:, 1:] > 0)
    r = np.abs(np.log10(lum[:, :-1][m] / lum[:, 1:][m]))
    return float(10 ** np.percentile(r, 90))


def test_plain_walls_are_smooth(sky, tmp_path):
    """The box room looking east at the winter noon (side wall, floor, ceiling: matte; the
    sun patch on the floor): neighbouring pixels differ by under 20 % for 90 % of them with
    the scattered light smoothed (measured 13 %), over 3 times as much without (520 %)."""
    files, pos, dirs = _box(tmp_path)
    eng = make_engine("embree", compile_scene(files), EngineSettings(mf=4, bounces=3))
    h = _winter_noon(sky)
    args = (eng, pos, dirs["east"], [0, 0, 1.0], sky.patch_luminance[h], sky.sun_direction[h],
            float(sky.direct_normal[h]))
    smooth = render_fisheye(*args, size=128, samples=8)
    raw = render_fisheye(*args, size=128, samples=8, denoise=False)
    view = parse_view(view_string(dirs["east"], [0, 0, 1.0], 180))
    inside = fisheye_directions(128, 128, view)[1] > 0
    p_smooth, p_raw = _neighbour_ratio_p90(smooth, inside), _neighbour_ratio_p90(raw, inside)
    assert p_smooth < 1.2 and p_raw - 1 > 3 * (p_smooth - 1), (p_smooth, p_raw)
    # smoothing moves light within surfaces, it does not make or lose any
    assert smooth.mean() == pytest.approx(raw.mean(), rel=0.01)


def test_sun_disc_at_its_luminance(tmp_path):
    """Pixels smaller than the disc: the disc is drawn at DNI x T / disc solid angle (here a
    bare sky, T = 1), and the PNG shows it above the scale (the "over" colour, not lost)."""
    from rtvcore.sky.solar import SUN_SOLID_ANGLE
    scene = compile_scene([str(write(tmp_path / "g.rad", "void plastic g\n0\n0\n5 .2 .2 .2 0 0\n"
                                     "g polygon floor\n0\n0\n12 -50 -50 -1 50 -50 -1 50 50 -1 "
                                     "-50 50 -1\n"))])
    eng = make_engine("embree", scene, EngineSettings(mf=1, bounces=1))
    sun = np.array([0.3, -0.8, 0.5])
    sun /= np.linalg.norm(sun)
    view = parse_view(view_string(sun, [0, 0, 1.0], 180))
    size = 1600                                   # 0.11 deg pixels: the disc covers ~19
    disc = disc_picture(eng, [0, 0, 0], view, size, sun, 80000.0)
    d, om = fisheye_directions(size, size, view)
    # pixels wholly inside the disc (centre within 0.18 deg of the sun's, radius 0.27 deg)
    within = d @ sun > np.cos(np.radians(0.18))
    assert within.sum() >= 8
    assert disc[within].mean() == pytest.approx(80000.0 / SUN_SOLID_ANGLE, rel=0.01)
    assert disc.max() == pytest.approx(80000.0 / SUN_SOLID_ANGLE, rel=0.05)
    assert float((disc * om * (d @ sun)).sum()) == pytest.approx(80000.0, rel=1e-3)
    # a smaller picture on a study scale far below the sun, with the metrics printed
    view_png = parse_view(view_string(sun, [0, 0, 1.0], 180))
    disc = disc_picture(eng, [0, 0, 0], view_png, 200, sun, 80000.0)
    om = fisheye_directions(200, 200, view_png)[1]
    lum = disc + 500.0 * (om > 0)
    g = picture_metrics(lum, view_png)
    assert g.ev == pytest.approx(80000.0 + 500.0 * np.pi, rel=0.01) and g.dgp > 0.9
    import matplotlib.image as mpimg
    white = []
    for k, picture in enumerate((lum, 500.0 * (om > 0))):
        false_colour(tmp_path / f"s{k}.png", picture, view_png, "sun", (10, 1e5), g,
                     (100, 100), float(disc.max()))
        png = mpimg.imread(tmp_path / f"s{k}.png")
        white.append(int((png[..., :3] > 0.99).all(axis=2).sum()))
    assert white[0] > white[1]                 # the disc is drawn in the over colour


def test_360_picture_of_a_uniform_sky_has_no_rings(tmp_path):
    """A whole-sphere picture of a uniform sky over a black ground: every sky pixel has the
    sky's luminance (no rings) and the sky pixels' solid angles sum to 2 pi."""
    scene = compile_scene([str(write(tmp_path / "g.rad", "void plastic k\n0\n0\n5 0 0 0 0 0\n"
                                     "k polygon floor\n0\n0\n12 -1e3 -1e3 -1 1e3 -1e3 -1 "
                                     "1e3 1e3 -1 -1e3 1e3 -1\n"))])
    eng = make_engine("embree", scene, EngineSettings(mf=1, bounces=1))
    vec = np.full(sky_patches(1).n, 1000.0)
    vec[0] = 0.0
    lum = render_fisheye(eng, [0, 0, 0], [1.0, 0, 0], [0, 0, 1.0], vec, size=200, angle=360,
                         samples=1)
    view = parse_view(view_string([1.0, 0, 0], [0, 0, 1.0], 360))
    d, om = fisheye_directions(200, 200, view)
    up = (om > 0) & (d[..., 2] > 0.02)
    assert np.allclose(lum[up], 1000.0, rtol=1e-5)
    lit = lum > 0
    assert float(om[lit].sum()) == pytest.approx(2 * np.pi, rel=0.01)


def test_hour_sky_bins_directions_as_radiance(tmp_path):
    """The written .cal finds the patch of a direction as Radiance's reinhartb.cal (rbin + 1)
    and rtvcore.sky.skypatches do, and returns that patch's radiance (luminance / 179)."""
    pytest.importorskip("pyradiance")
    from rtvcore.scene.radfile import radiance_bin_env
    env = radiance_bin_env()
    rng = np.random.default_rng(3)
    d = rng.normal(size=(4000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    text = "\n".join(" ".join(f"{x:.9f}" for x in r) for r in d)
    for mf in (1, 4):
        pt = sky_patches(mf)
        write_hour_sky(tmp_path, f"s{mf}", np.arange(pt.n) * 179.0, mf)
        ours = subprocess.run(["rcalc", "-f", str(tmp_path / f"s{mf}.cal"), "-e",
                               "Dx=$1;Dy=$2;Dz=$3;$1=rtv_patch;$2=rtv_sky"], input=text,
                              capture_output=True, text=True, env=env, check=True).stdout
        theirs = subprocess.run(["rcalc", "-f", "reinhartb.cal", "-e", f"MF:{mf}", "-e",
                                 "Dx=$1;Dy=$2;Dz=$3;$1=rbin"], input=text,
                                capture_output=True, text=True, env=env, check=True).stdout
        o = np.array(ours.split(), float).reshape(-1, 2)
        idx = pt.index(d)
        assert np.array_equal(np.array(theirs.split(), float) + 1, idx)
        assert np.array_equal(o[:, 0], idx) and np.allclose(o[:, 1], idx)


def test_image_range_must_rise():
    cfg = load_config(REPO / "config" / "config.yaml")
    cfg["outputs"]["image_range"] = [1e5, 10]
    with pytest.raises(ConfigError, match=r"config.outputs.image_range: .* low below high"):
        validate_config(cfg)
