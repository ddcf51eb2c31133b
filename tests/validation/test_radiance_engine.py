"""The Radiance engine answers every query the grid and view steps ask, and agrees with Embree.

Tolerances: zero-bounce queries (beam, disc, window group) are exact up to float rounding
and Radiance's source sampling (1e-3); Monte Carlo quantities get the engines' combined
noise at the sample counts used (stated per check).
"""

import numpy as np
import pytest

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.metrics.grid import grid_components
from rtvcore.sampling.samplers import LightfieldSettings, sample_sky, sample_sun
from rtvcore.sampling.wavelet_sampler import SamplerSettings

pytest.importorskip("pyradiance")

GROUPS = [["glass_south"], ["glass_west"]]


@pytest.fixture(scope="module")
def engines(office_scene, repo):
    files = [str(repo / "config" / "scene" / "office.rad")]
    st = EngineSettings(bounces=2, sensor_samples=1024, ray_samples=16, mf=1)
    emb = make_engine("embree", office_scene, st)
    emb.set_window_groups(GROUPS)
    rad = make_engine("radiance", office_scene, st, rad_files=files)
    rad.set_window_groups(GROUPS)
    return emb, rad


def test_beam_and_its_window_group(engines):
    emb, rad = engines
    pos = np.array([[2.0, 1.0, 0.76], [1.0, 4.0, 0.76], [6.0, 4.0, 0.76]])
    nrm = np.tile([0, 0, 1.0], (3, 1))
    suns = np.array([[0.0, -0.8, 0.6], [-0.9, 0.0, 0.436], [-0.6, -0.6, 0.53], [0, 0.5, -0.2]])
    e_b, g_b = emb.direct_sun_groups(pos, nrm, suns)
    e_r, g_r = rad.direct_sun_groups(pos, nrm, suns)
    np.testing.assert_allclose(e_r, e_b, atol=2e-3)
    lit = e_b > 0.01
    assert lit.any()
    np.testing.assert_array_equal(g_r[lit], g_b[lit])


def test_disc_view_and_disc_radiance(engines, office_scene):
    emb, rad = engines
    point = np.array([3.3, 1.2, 1.2])
    suns = np.array([[0.0, -0.85, 0.53], [0.3, -0.9, 0.32], [0.0, 0.8, 0.6]])
    suns /= np.linalg.norm(suns, axis=1, keepdims=True)
    t_b, v_b = emb.disc_view(point, suns)
    t_r, v_r = rad.disc_view(point, suns)
    np.testing.assert_allclose(v_r, v_b, atol=0.05)      # 64 rays over the disc
    np.testing.assert_allclose(t_r, t_b, atol=0.01)
    d = np.array([suns[0], suns[0] + [0.02, 0, 0]])
    np.testing.assert_allclose(rad.sun_disc_radiance(point, d, suns[0]),
                               emb.sun_disc_radiance(point, d, suns[0]), rtol=1e-2, atol=1.0)


def test_group_split_coefficients_agree(engines):
    """Window-group daylight coefficients, blinds open and closed, under a uniform sky: totals
    within 8 % (closed: 15 %) and, blinds open, each group's share within 0.06 of Embree's.
    At 16384 samples and 2 bounces, behind the closed shades (paths through a 5 % diffuser) at
    (1.5, 4.0): Embree 0.0414-0.0420 over 4 seeds, Radiance 0.0420-0.0463 over 4 runs (rcontrib
    seeds from the clock; mean 6 % above Embree), so 10 % failed once in CI; a share is a
    difference of two estimates, and the engines' splits differ by light that crosses two
    groups' glazing."""
    import copy
    import dataclasses
    emb, rad = (copy.copy(e) for e in engines)
    for e in (emb, rad):
        e.settings = dataclasses.replace(e.settings, sensor_samples=16384)
    pos = np.array([[2.0, 1.5, 0.76], [1.5, 4.0, 0.76], [6.0, 4.0, 0.76]])
    nrm = np.tile([0, 0, 1.0], (3, 1))
    for closed in (False, True):
        eb = emb.with_closed_shades(0.05) if closed else emb
        er = rad.with_closed_shades(0.05) if closed else rad
        a = eb.sensor_sky_coefficients_by_group(pos, nrm).sum(axis=2)   # (n, g + 1)
        b = er.sensor_sky_coefficients_by_group(pos, nrm).sum(axis=2)
        np.testing.assert_allclose(b.sum(axis=1), a.sum(axis=1), rtol=0.15 if closed else 0.08)
        if not closed:   # behind 5 % shades the split is a difference of two noisy estimates
            np.testing.assert_allclose(b / b.sum(axis=1, keepdims=True),
                                       a / a.sum(axis=1, keepdims=True), atol=0.06)


def test_grid_step_runs_on_radiance(engines):
    """The whole grid computation (blinds open and closed, beam with its group) on Radiance."""
    from rtvcore.settings.config import load_config
    from rtvcore.metrics.grid import grid_metrics
    from rtvcore.settings.study import study_settings
    from rtvcore.steps.inputs import study_sky
    _, rad = engines
    cfg = load_config("config/config.yaml")
    cfg["sky"]["mf"] = 1
    sky = study_sky(study_settings(cfg))
    sky.analysis = sky.analysis & (sky.month == 3) & (sky.day == 21)
    pos = np.array([[2.0, 1.5, 0.76], [1.5, 4.0, 0.76], [6.0, 4.0, 0.76]])
    c = grid_components(rad, rad.with_closed_shades(0.05), pos, np.tile([0, 0, 1.0], (3, 1)), sky)
    assert c.open.shape == c.closed[0].shape == (3, 3, int(sky.analysis.sum()))
    assert len(c.closed) == 1        # one shade state
    assert np.all(np.isfinite(c.open)) and c.closed[0][:, :2].sum() < 0.3 * c.open[:, :2].sum()
    assert set(np.unique(c.beam_group)) <= {-1, 0, 1} and (c.beam_group >= 0).any()
    m = grid_metrics(c)
    assert m.illuminance.shape == (3, int(sky.analysis.sum()))


def test_view_samplers_run_on_radiance(engines):
    """The sky and sun samplers with the Radiance engine: the illuminance their lightfields hold
    (uniform sky, upward; the sun's reflected light, towards the window) within 12 % / 25 % of
    Embree's (about 4 % / 8 % noise each at these sample counts)."""
    from rtvcore.sampling.lightfield import voronoi_solid_angles
    emb, rad = engines
    ls = LightfieldSettings(sky=SamplerSettings(16, 3, 1.0, 1, 0.05), sun=SamplerSettings(8, 3, 1.0, 2),
                            ray_samples=32, sun_ray_samples=4, scatter_resolution=24, scatter_samples=16)
    point = np.array([6.0, 4.0, 1.2])
    sun = np.array([0.0, -0.8, 0.6])
    out = {}
    for name, eng in (("embree", emb), ("radiance", rad)):
        sky = sample_sky(eng, point, ls)
        up = np.maximum(sky.directions[:, 2], 0)
        e_sky = float((voronoi_solid_angles(sky.directions) * up) @ np.asarray(sky.coefficients.sum(axis=1)).ravel())
        sf = sample_sun(eng, point, sun, sky, ls)
        south = np.maximum(-sf.directions[:, 1], 0)
        e_sun = float((voronoi_solid_angles(sf.directions) * south) @ sf.values)
        out[name] = (e_sky, e_sun)
    a, b = out["embree"], out["radiance"]
    assert a[0] > 0 and a[1] > 0
    assert b[0] == pytest.approx(a[0], rel=0.12)
    assert b[1] == pytest.approx(a[1], rel=0.25)
