"""The trade-off study's pieces: exact Voronoi areas, the per-hour sun disc, the disc sample in
the glare metrics, the Radiance sun and sky conventions, the error table, the settings."""

import subprocess

import numpy as np
import pandas as pd
import pytest
from scipy.spatial import SphericalVoronoi

from rtvcore.metrics.annual_glare import hourly_view_metrics
from rtvcore.engine import make_engine
from rtvcore.sky.solar import SUN_SOLID_ANGLE
from rtvcore.errors import InputError
from rtvcore.sampling.lightfield import _hull_voronoi_areas, voronoi_solid_angles
from rtvcore.scene.model import compile_scene
from rtvcore.tradeoff.report import error_stats
from rtvcore.tradeoff.settings import TRADEOFF_SETTINGS, grid_runs, render_key, render_keys, setting_study

from conftest import write

BLACK = "void plastic black\n0\n0\n5 0 0 0 0 0\n"


def test_hull_voronoi_areas_match_scipy_spherical_voronoi():
    rng = np.random.default_rng(3)
    # uniform and strongly clustered sets (adaptive samples crowd along edges)
    d1 = rng.normal(size=(2000, 3))
    d2 = np.concatenate([rng.normal(size=(500, 3)), [0, 0, 1] + 0.01 * rng.normal(size=(1500, 3))])
    for d in (d1, d2):
        d = d / np.linalg.norm(d, axis=1, keepdims=True)
        ours = _hull_voronoi_areas(d)
        ref = SphericalVoronoi(d).calculate_areas()
        np.testing.assert_allclose(ours, ref, rtol=1e-8, atol=1e-14)
        assert voronoi_solid_angles(d).sum() == pytest.approx(4 * np.pi, rel=1e-9)


@pytest.fixture(scope="module")
def edge_scene(tmp_path_factory):
    """An opaque half-plane wall x < 0 at height 1 above the origin (a sharp edge overhead)."""
    path = write(tmp_path_factory.mktemp("edge") / "edge.rad",
                 BLACK + "black polygon roof\n0\n0\n12 -10 -10 1 0 -10 1 0 10 1 -10 10 1\n")
    return compile_scene([str(path)])


def test_disc_view_visible_share_and_transmittance(edge_scene):
    eng = make_engine("embree", edge_scene)
    clear = np.array([0.5, 0.0, 0.866])           # over the open side
    blocked = np.array([-0.5, 0.0, 0.866])         # behind the roof
    edge = np.array([0.0, 0.3, 0.954])             # centred on the roof's edge x = 0
    below = np.array([0.0, 1.0, -0.1])
    t, vis = eng.disc_view(np.zeros(3), np.array([clear, blocked, edge, below]), rays=256)
    assert vis[0] == 1 and t[0] == pytest.approx(1.0)
    assert vis[1] == 0 and t[1] == 0
    assert vis[2] == pytest.approx(0.5, abs=0.07)   # half the disc; 16 x 16 rays
    assert vis[3] == 0


def test_disc_sample_equals_an_explicit_sample():
    rng = np.random.default_rng(1)
    d = rng.normal(size=(400, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    om = voronoi_solid_angles(d)
    lum = rng.uniform(100, 3000, size=(400, 2))
    sun = np.array([[0.2, -0.9, 0.3], [0.0, -0.8, 0.6]])
    sun /= np.linalg.norm(sun, axis=1, keepdims=True)
    w = np.array([SUN_SOLID_ANGLE, 0.5 * SUN_SOLID_ANGLE])
    L = np.array([1e9, 3e8])
    vd, vu = np.array([0, -1.0, 0]), np.array([0, 0, 1.0])
    with_disc = hourly_view_metrics(d, om, lum, vd, vu, disc=(sun, w, L))
    for h in range(2):
        dd = np.vstack([d, sun[h]])
        oo = np.r_[om, w[h]]
        ll = np.r_[lum[:, h], L[h]][:, None]
        ref = hourly_view_metrics(dd, oo, ll, vd, vu)
        for key in ("ev", "dgp", "ugr", "source_omega", "max_lum"):
            assert with_disc[key][h] == pytest.approx(ref[key][0], rel=1e-9)


def test_radiance_sky_has_our_sun_direction():
    pytest.importorskip("pyradiance")
    from rtvcore.scene.radfile import radiance_bin_env
    from rtvcore.validation.radiance_reference import radiance_azimuth, sky_description

    assert radiance_azimuth(np.array([0, -1.0, 0.2])) == pytest.approx(0)     # south
    assert radiance_azimuth(np.array([-1.0, 0, 0.2])) == pytest.approx(90)    # west
    env = radiance_bin_env()
    sun = np.array([0.3, -0.5, 0.6])
    sun /= np.linalg.norm(sun)
    text = sky_description(sun, 700.0, 100.0, 0.2, env)
    line = [x for x in text.splitlines() if x.startswith("4 ") and "0.533" in x][0]
    got = np.array([float(v) for v in line.split()[1:4]])
    np.testing.assert_allclose(got, sun, atol=2e-4)
    assert "source sun" not in sky_description(sun, 0.0, 100.0, 0.2, env)
    out = subprocess.run(["oconv", "-"], input=text.encode(), capture_output=True, env=env)
    assert out.returncode == 0


def test_radiance_direct_sun_many_suns_match_embree(tmp_path):
    pytest.importorskip("pyradiance")
    path = write(tmp_path / "edge.rad",
                 BLACK + "black polygon roof\n0\n0\n12 -10 -10 1 0 -10 1 0 10 1 -10 10 1\n")
    scene = compile_scene([str(path)])
    suns = np.array([[0.5, 0.0, 0.866], [-0.5, 0.0, 0.866], [0.3, 0.3, 0.906], [0, 1, -0.2],
                     [0.5, 0.0, 0.866]])
    pos = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    nrm = np.tile([0, 0, 1.0], (2, 1))
    ours = make_engine("embree", scene).direct_sun(pos, nrm, suns)
    ref = make_engine("radiance", scene, rad_files=[str(path)]).direct_sun(pos, nrm, suns)
    np.testing.assert_allclose(ref, ours, atol=2e-3)
    assert ours[0, 0] == pytest.approx(0.866, rel=1e-3) and ours[0, 1] == 0 and ours[0, 3] == 0


def test_error_table():
    ref = pd.DataFrame({"view": "v", "direction": "d", "hour": [1, 2, 3, 4],
                        "ev": [1000.0, 2000, 4000, 500], "dgp": [0.3, 0.4, 0.5, 0.2],
                        "ugr": [np.nan, 20, 30, -3]})
    test = ref.assign(ev=[1100.0, 1800, 4000, 500], dgp=[0.31, 0.34, 0.5, 0.2],
                      ugr=[5, 21, 30, np.nan])
    e = error_stats(test, ref)
    assert e["cases"] == 4
    assert e["ev_rel_mad"] == pytest.approx(100 * (0.1 + 0.1) / 4)
    assert e["ev_rel_msd"] == pytest.approx(0.0)
    assert e["ev_mad"] == pytest.approx(300 / 4)
    assert e["dgp_max"] == pytest.approx(0.06) and e["dgp_over_005"] == 1
    assert e["dgp_msd"] == pytest.approx(-0.05 / 4)
    # UGR without source (NaN) or below 0 counts as 0
    assert e["ugr_mad"] == pytest.approx((5 + 1) / 4)


def test_settings_and_reference_keys(repo):
    from rtvcore.sampling.settings import LightfieldSettings
    from rtvcore.settings.config import load_config
    from rtvcore.settings.study import study_settings
    study = study_settings(load_config(repo / "config" / "config.yaml"))
    assert render_key(setting_study(study, "default")) == "b8_mf4"
    assert render_key(setting_study(study, "mf_2")) == "b3_mf2"
    assert set(render_keys(study)) >= {"b2_mf4", "b3_mf4", "b4_mf4", "b8_mf4", "b12_mf4", "b3_mf2"}
    c = setting_study(study, "budget_0.004")
    assert LightfieldSettings.from_accuracy(c.accuracy).sky.max_fraction == 0.004
    assert c.accuracy.seed == study.accuracy.seed and c.views == study.views
    with pytest.raises(InputError, match="unknown trade-off setting 'nope'"):
        setting_study(study, "nope")
    runs = grid_runs(study)      # the grid's same-engine references and Radiance's
    assert runs["radiance"].engine == "radiance" and runs["radiance"].accuracy.sensor_samples == 4096
    assert runs["reference_b8_mf4"].accuracy.sensor_samples == 16384
    assert "default" in TRADEOFF_SETTINGS
