"""Planar mirrors as virtual suns, against analytic values and Radiance's own virtual sources.

The box room (genbox-like, walls facing out, a south window of clear glass) with a
1 x 1 m ``mirror`` on the floor in the beam of a sun 30 deg high (benchmarks/bench_mirror.py):
the mirror throws a sun patch on the ceiling and shows the sun's image to a view in the
reflected beam.  References are ``rtrace -I`` with the sun as a light source and Radiance's
mirror at its default ``-dr 2`` (pyradiance's binaries).
"""

from pathlib import Path

import numpy as np
import pytest

from rtvcore.metrics.annual_glare import hour_discs, hourly_view_metrics
from rtvcore.engine import EngineSettings, make_engine
from rtvcore.sky.solar import SUN_SOLID_ANGLE
from rtvcore.engine.mirrors import mirror_planes
from rtvcore.engine.surfaces import glass_fresnel
from rtvcore.sampling.lightfield import voronoi_solid_angles
from rtvcore.settings.presets import PRESETS
from rtvcore.settings.jobs import engine_settings
from rtvcore.scene.model import compile_scene

from rtvcore.validation.mirror_cases import (OFFICE_SENSORS, OFFICE_SUN, OFFICE_VIEWS, SENSORS,
                                             SUN, VIEWS, box_scene, office_scene, view_ev)

from conftest import write

REPO = Path(__file__).resolve().parents[2]

pytest.importorskip("pyradiance")

#: the reference's bounces (rtrace -ab 9)
REF_BOUNCES = 8

OPEN_MIRROR = ("void mirror m\n0\n0\n3 .9 .9 .9\n"
               "m polygon a\n0\n0\n12 -5 -5 0 5 -5 0 5 5 0 -5 5 0\n")


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    """The box room with its floor mirror, and rtrace -I references per unit DNI."""
    scene, path = box_scene(tmp_path_factory.mktemp("mirror"))
    rad = make_engine("radiance", scene, EngineSettings(), rad_files=[str(path)])
    # rcontrib -ab 0: the beam of the sun and of its virtual source
    refs = {0: (rad.direct_sun(*SENSORS, SUN[None])[:, 0], rad.direct_sun(*VIEWS, SUN[None])[:, 0])}
    # -ab 9: converged for the presets' 8 and 12 bounces (Russian roulette after 5 interactions;
    # -ab 9 and 13 differ by 0.3 % in a 10 m deep room, docs/measurements.md "Bounces and overcast
    # view Ev")
    rad = make_engine("radiance", scene, EngineSettings(bounces=REF_BOUNCES, sensor_samples=65536),
                      rad_files=[str(path)])
    refs["converged"] = (rad.sensor_sun(*SENSORS, SUN), rad.sensor_sun(*VIEWS, SUN))
    return scene, refs


def test_mirror_planes_and_the_sun_in_an_open_mirror(tmp_path):
    """A sensor above a bare mirror gets R cos of the image exactly, once; a view sees the
    image disc at R, with nothing of it left in the sun layers."""
    scene = compile_scene([str(write(tmp_path / "m.rad", OPEN_MIRROR))])
    mp = mirror_planes(scene.vertices, scene.triangles, scene.normals, scene.material_index,
                       scene.materials)
    assert mp.n == 1 and np.all(mp.plane_of == 0) and np.allclose(np.abs(mp.normal[0]), [0, 0, 1])
    eng = make_engine("embree", scene, EngineSettings(sensor_samples=1024, bounces=3))
    sun = np.array([0.0, -np.sqrt(0.5), np.sqrt(0.5)])
    pos = np.array([[0, 0, 1.0], [0, 0, 1.0], [1, 2, 0.5]])
    nrm = np.array([[0, 0, -1.0], [0, 0, 1.0], [0, -1.0, 0]])
    e = eng.sensor_sun(pos, nrm, sun)
    # facing down: the image only; facing up: the sun only; facing south: both at cos 45
    np.testing.assert_allclose(e, [0.9 * np.sqrt(0.5), np.sqrt(0.5), 1.9 * np.sqrt(0.5)], rtol=1e-5)
    assert eng.reflected_sensor_sun(pos, nrm, sun).max() == 0.0      # nothing counted twice
    image = sun * np.array([1, 1, -1])
    d, t, vis = eng.mirror_discs(pos[0], sun[None])
    assert np.allclose(d[0, 0], image) and t[0, 0] == pytest.approx(0.9) and vis[0, 0] == 1.0
    o = np.repeat(pos[:1], 2, 0)
    assert eng.view_sun(o, np.array([image, [0, 0.6, -0.8]]), sun[None], samples=1).max() == 0.0
    # a sun below the plane's other side: no image
    assert eng.mirror_discs(np.array([0, 0, -1.0]), sun[None])[2][0, 0] == 0.0


def test_ceiling_patch_and_grid_sensors_match_rtrace(room):
    """The grid's way (each hour's beam with the virtual sun, plus sampled reflections) in the
    patch the mirror throws on the ceiling and on the work plane under it, against rtrace with
    the preset's bounces.  The reflections use the preset's sensor samples: the grid's own
    ``grid_sun_samples`` (256 / 1024) are unbiased here but carry 10 % / 3 % noise per point
    (measured over 10 seeds, benchmarks/bench_mirror.py)."""
    scene, refs = room
    # the ceiling sensor's beam: R T cos(60 deg) (glass at 30 deg incidence), as Radiance's
    t_glass = glass_fresnel(np.array([np.cos(np.radians(30))]), np.array([0.96]), np.array([1.52]))[1][0]
    assert refs[0][0][0] == pytest.approx(0.9 * t_glass * 0.5, rel=1e-4)
    for preset in ("default", "high"):
        eng = make_engine("embree", scene, engine_settings({"accuracy": {"preset": preset},
                                                            "sky": {"mf": 4}}))
        beam = eng.direct_sun(*SENSORS, SUN[None])[:, 0]
        np.testing.assert_allclose(beam, refs[0][0], rtol=1e-4, atol=1e-7)
        e = beam + eng.reflected_sensor_sun(*SENSORS, SUN)
        assert PRESETS[preset].bounces >= REF_BOUNCES
        ref = refs["converged"][0]
        assert e[0] == pytest.approx(ref[0], rel=0.01)
        # default: -2.3 % here, its 2048 samples carry 1.8 % noise at this sensor (10 seeds)
        assert e[1] == pytest.approx(ref[1], rel=0.03 if preset == "high" else 0.04)


@pytest.mark.parametrize("preset", ["default", "high"])
def test_view_ev_near_a_floor_mirror_matches_rtrace(room, preset):
    """View Ev from the layered sun lightfield: facing the ceiling patch, and in the reflected
    beam looking into the mirror (the sun's image in view), against rtrace -I with the
    preset's bounces; the image disc is exact and the same under both presets.

    Facing the patch, against rtrace -ab 9: ``default`` (8 bounces) +0.3 %, ``high`` (12)
    +1.5 to +3.2 % (the reference itself spreads by 1.6 % from run to run: 0.01025-0.01042; at
    3 / 4 bounces they read 3.5 % low / 0.8 % high against -ab 4 / 5).
    The scattered layer (32 x 64 directions x 16 paths) carries about 4 % noise per point here
    (unbiased over 8 seeds), and the view layer's adaptive sampling reads the sharp-edged
    patch 1.9 % low under both presets (against 2e5 uniform view paths)."""
    scene, refs = room
    assert PRESETS[preset].bounces >= REF_BOUNCES
    ref = refs["converged"][1]
    eng = make_engine("embree", scene, engine_settings({"accuracy": {"preset": preset},
                                                        "sky": {"mf": 4}}))
    for k, tol in enumerate((0.04, 0.03)):       # measured +0.3 / +3.2 % and 0.0 / 0.0 %
        ev, parts = view_ev(eng, VIEWS[0][k], VIEWS[1][k], SUN, preset)
        assert ev == pytest.approx(ref[k], rel=tol), (k, parts)
    # the image's share: R T cos(30 deg), Radiance's virtual source at -ab 0 exactly
    t_glass = glass_fresnel(np.array([np.cos(np.radians(30))]), np.array([0.96]), np.array([1.52]))[1][0]
    assert parts["images"] == pytest.approx(0.9 * t_glass * np.cos(np.radians(30)), rel=1e-4)
    assert parts["images"] == pytest.approx(refs[0][1][1], rel=1e-4)


def test_two_discs_per_hour_in_the_glare_metrics():
    """The sun and its mirror image as two discs of an hour: one disc alone as before, both
    as samples of their own (``samples`` sources) exactly; with evalglare's sources the image
    is one more peak source and adds its Ev."""
    rng = np.random.default_rng(3)
    d = rng.normal(size=(400, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    om = voronoi_solid_angles(d)
    lum = rng.uniform(100, 3000, size=(400, 2))
    suns = np.array([[0.2, -0.9, 0.3], [0.0, -0.8, 0.6]])
    suns /= np.linalg.norm(suns, axis=1, keepdims=True)
    images = (suns[:, None] * np.array([1, 1, -1.0]), np.array([[0.8], [0.6]]), np.array([[1.0], [0.5]]))
    dni, t, vis = np.array([800.0, 600.0]), np.array([0.88, 0.88]), np.array([1.0, 0.3])
    disc = hour_discs(suns, dni, (t, vis), images)
    assert disc[0].shape == (2, 2, 3)
    assert disc[2][0, 1] == pytest.approx(800 * 0.8 / SUN_SOLID_ANGLE)
    vd, vu = np.array([0, -1.0, -0.3]), np.array([0, 0, 1.0])
    vd /= np.linalg.norm(vd)
    one = hourly_view_metrics(d, om, lum, vd, vu, disc=(suns, vis * SUN_SOLID_ANGLE,
                                                        dni * t / SUN_SOLID_ANGLE))
    first = hourly_view_metrics(d, om, lum, vd, vu, disc=hour_discs(suns, dni, (t, vis)))
    both = hourly_view_metrics(d, om, lum, vd, vu, disc=disc)
    for key in ("ev", "dgp", "ugr", "n_sources"):
        np.testing.assert_array_equal(first[key], one[key])
    e_img = disc[1][:, 1] * disc[2][:, 1] * (disc[0][:, 1] @ vd)
    np.testing.assert_allclose(both["ev"], one["ev"] + e_img, rtol=1e-12)
    np.testing.assert_array_equal(both["n_sources"], one["n_sources"] + 1)
    assert np.all(both["dgp"] > one["dgp"])
    grouped = [hourly_view_metrics(d, om, lum, vd, vu, disc=x, peak_groups=True)["n_sources"]
               for x in ((suns, vis * SUN_SOLID_ANGLE, dni * t / SUN_SOLID_ANGLE), disc)]
    np.testing.assert_array_equal(grouped[1], grouped[0] + 1)     # far apart: not one group
    samples = hourly_view_metrics(d, om, lum, vd, vu, disc=disc, sources="samples")
    for h in range(2):
        ref = hourly_view_metrics(np.vstack([d, disc[0][h]]), np.r_[om, disc[1][h]],
                                  np.r_[lum[:, h], disc[2][h]][:, None], vd, vu, sources="samples")
        for key in ("ev", "dgp", "ugr", "source_omega", "max_lum", "n_sources"):
            assert samples[key][h] == pytest.approx(ref[key][0], rel=1e-9), (h, key)


def test_office_with_a_floor_mirror(tmp_path):
    """The second scene: the default office with a floor mirror in a low west sun.  The ceiling
    patch's beam is Radiance's virtual source exactly; the work plane under it and the view
    looking into the mirror (the sun's image) agree with rtrace -I -ab 9 within 3 % (default
    preset).  (The east desk facing the patch reads 4-5 % low with or without the mirror: the
    view layer under-reads the far sunlit floor, benchmarks/bench_mirror.py --scene office.)"""
    scene, path = office_scene(tmp_path, REPO / "config" / "scene" / "office.rad")
    rad = make_engine("radiance", scene, EngineSettings(bounces=REF_BOUNCES, sensor_samples=32768),
                      rad_files=[str(path)])
    eng = make_engine("embree", scene, engine_settings({"accuracy": {"preset": "default"},
                                                        "sky": {"mf": 4}}))
    beam = eng.direct_sun(*OFFICE_SENSORS, OFFICE_SUN[None])[:, 0]
    np.testing.assert_allclose(beam, rad.direct_sun(*OFFICE_SENSORS, OFFICE_SUN[None])[:, 0],
                               rtol=1e-4, atol=1e-7)
    assert beam[0] > 0.3
    e = beam + eng.reflected_sensor_sun(*OFFICE_SENSORS, OFFICE_SUN)
    np.testing.assert_allclose(e, rad.sensor_sun(*OFFICE_SENSORS, OFFICE_SUN), rtol=0.03)
    point, direction = OFFICE_VIEWS[0][1], OFFICE_VIEWS[1][1]
    ev, parts = view_ev(eng, point, direction, OFFICE_SUN, "default")
    assert parts["images"] == pytest.approx(
        rad.direct_sun(point[None], direction[None], OFFICE_SUN[None])[0, 0], rel=1e-4)
    assert ev == pytest.approx(rad.sensor_sun(point[None], direction[None], OFFICE_SUN)[0], rel=0.03)


def test_annual_view_glare_counts_the_image_once(tmp_path, repo):
    """The annual path with each hour's discs (``study.sun_discs``): at the view looking into
    the mirror, the image adds DNI x Radiance's virtual-source beam (rcontrib -ab 0) to every
    hour's Ev, and the sun layers hold none of it."""
    from rtvcore.sampling import samplers as sampling
    from rtvcore.metrics.annual_glare import annual_view_glare
    from rtvcore.sampling.lightfield import make_point_lightfield
    from rtvcore.settings.jobs import lightfield_settings
    from rtvcore.sky.annual import build_sky
    from rtvcore.metrics.annual_glare import sun_discs
    from rtvcore.sky.annual import view_suns
    from rtvcore.sky.weather import read_epw
    sky = build_sky(read_epw(repo / "config" / "weather" / "USA_NJ_McGuire.AFB.724096_TMY3.epw"), 1)
    scene, path = box_scene(tmp_path)
    cfg = {"accuracy": {"preset": "default"}, "sky": {"mf": 1}}
    eng = make_engine("embree", scene, engine_settings(cfg))
    p, vd, up = VIEWS[0][1], VIEWS[1][1], np.array([0, 0, 1.0])
    hours = sky.analysis_hours
    _, _, vis = eng.mirror_discs(p, sky.sun_direction[hours])
    sel = hours[np.flatnonzero((vis[:, 0] > 0) & (sky.direct_normal[hours] > 100))[::20]]
    assert len(sel) >= 5
    ls = lightfield_settings(cfg)
    lf = make_point_lightfield("v", p, sampling.sample_sky(eng, p, ls))
    sky.suns = view_suns(sky, 6.0)
    need = np.unique(sky.suns.hour_sun[sel])
    for j, sf in zip(need, sampling.sample_suns(eng, p, sky.suns.directions[need], lf.sky, ls)):
        lf.suns[int(j)] = sf
    discs = sun_discs(eng, p, sky.sun_direction[sel], sky.direct_normal[sel])
    both = annual_view_glare(lf, sky, vd[None], up, hours=sel, **discs)["ev"][0]
    direct = annual_view_glare(lf, sky, vd[None], up, hours=sel, disc=discs["disc"])["ev"][0]
    rad = make_engine("radiance", scene, EngineSettings(mf=1), rad_files=[str(path)])
    beam = rad.direct_sun(p[None], vd[None], sky.sun_direction[sel])[0]
    np.testing.assert_allclose(both - direct, sky.direct_normal[sel] * beam, rtol=1e-4)
    # the layers of every sun used hold no image (the disc there would be ~1e4 / sr)
    img = discs["images"][0][:, 0]
    for h, j in enumerate(sky.suns.hour_sun[sel]):
        assert lf.suns[int(j)].radiance(img[h][None])[0] < 1.0


#: a sun in the west-ish sky, and a vertical mirror 5 m east whose front faces it (or away)
WEST_SUN = np.array([-0.5, 0.0, 0.866]) / np.linalg.norm([-0.5, 0.0, 0.866])
_FLOOR = ("void plastic floor\n0\n0\n5 .5 .5 .5 0 0\n"
          "floor polygon ground\n0\n0\n12 -100 -100 0 -100 100 0 100 100 0 100 -100 0\n")
_PANES = {"none": "",
          "trans": "void trans t\n0\n0\n7 .8 .8 .8 0 0 .6 .55\n"
                   "t polygon sheet\n0\n0\n12 -100 -100 2 100 -100 2 100 100 2 -100 100 2\n",
          "glass": "void glass g\n0\n0\n3 .96 .96 .96\n"
                   "g polygon sheet\n0\n0\n12 -100 -100 2 100 -100 2 100 100 2 -100 100 2\n"}
_WALL = {"front": "12 5 -100 10 5 100 10 5 100 2.1 5 -100 2.1",
         "back": "12 5 -100 2.1 5 100 2.1 5 100 10 5 -100 10"}


@pytest.mark.parametrize("facing", ["front", "back"])
@pytest.mark.parametrize("pane", ["none", "trans", "glass"])
def test_a_mirror_reflects_from_its_front_through_what_a_beam_passes(tmp_path, pane, facing):
    """A vertical mirror above a pane over a floor: Radiance's ``m_mirror`` is black from
    behind and makes no virtual source there; from the front its virtual sun reaches the floor
    through glass or a smooth ``trans``. The beam of the sun and of its virtual sun on floor
    sensors equals Radiance's (``rcontrib -ab 0`` through the Radiance engine), and a path that
    meets the mirror's back ends there."""
    path = write(tmp_path / "m.rad", _FLOOR + _PANES[pane]
                 + f"void mirror m\n0\n0\n3 .9 .9 .9\nm polygon wall\n0\n0\n{_WALL[facing]}\n")
    scene = compile_scene([str(path)])
    pos = np.array([[x, 0.0, 0.01] for x in (-2.0, 0.0, 1.5, 3.0, 6.0)])
    up = np.tile([0.0, 0.0, 1.0], (len(pos), 1))
    ours = make_engine("embree", scene, EngineSettings()).direct_sun(pos, up, WEST_SUN[None])[:, 0]
    ref = make_engine("radiance", scene, EngineSettings(), rad_files=[str(path)]).direct_sun(
        pos, up, WEST_SUN[None])[:, 0]
    np.testing.assert_allclose(ours, ref, rtol=2e-3, atol=1e-4)
    beam = {"none": 1.0, "trans": 0.8 * 0.6 * 0.55, "glass": None}[pane]
    lit = ours[2] / ours[0]          # x = 1.5 is in the mirror's beam, x = -2 is not
    if facing == "back":
        assert lit == pytest.approx(1.0, rel=1e-3)
    elif beam is not None:
        assert lit == pytest.approx(1.9, rel=1e-3)      # the sun and R = 0.9 of it
    # a view ray at the mirror's back sees black; at its front, the sunlit floor in it
    eng = make_engine("embree", scene, EngineSettings())
    at = eng.view_sun(np.array([[4.0, 0.0, 5.0]]), np.array([[1.0, 0.0, -0.3]]), WEST_SUN[None],
                      samples=4)[0, 0]
    assert (at == 0.0) == (facing == "back")
