import dataclasses

import numpy as np
import pytest
from scipy import stats

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.sky.solar import SUN_SOLID_ANGLE
from rtvcore.errors import InputError
from rtvcore.sampling.fields import KIND_DIRECT
from rtvcore.sampling.lightfield import (make_point_lightfield, read_lightfields, voronoi_solid_angles,
                                write_lightfields)
from rtvcore.geometry.mapping import (disk_to_square, hemisphere_to_square, jittered_grid, sphere_to_square,
                             square_to_cone, square_to_disk, square_to_hemisphere, square_to_sphere)
from rtvcore.sampling.samplers import LightfieldSettings, sample_sky, sample_sun, sun_reaches, sun_visible
from rtvcore.scene.model import compile_scene
from rtvcore.sky.skypatches import sky_patches
from rtvcore.sampling.wavelet_sampler import SamplerSettings, wavelet_sample

from conftest import three_skies, write


# ---- mapping -----------------------------------------------------------------

def test_round_trips():
    rng = np.random.default_rng(0)
    uv = rng.random((20000, 2))
    assert np.abs(disk_to_square(square_to_disk(uv)) - uv).max() < 1e-6
    assert np.abs(hemisphere_to_square(square_to_hemisphere(uv)) - uv).max() < 1e-6
    axis = np.array([0.3, -0.2, 0.9])
    assert np.abs(hemisphere_to_square(square_to_hemisphere(uv, axis), axis) - uv).max() < 1e-6
    uv2 = rng.random((20000, 2)) * [2, 1]
    d = square_to_sphere(uv2)
    assert np.allclose(np.linalg.norm(d, axis=1), 1)
    assert np.abs(sphere_to_square(d) - uv2).max() < 1e-6


def test_uniform_square_gives_uniform_directions():
    # chi-square over the Tregenza patches: counts proportional to solid angle
    rng = np.random.default_rng(1)
    n = 200000
    d = square_to_sphere(rng.random((n, 2)) * [2, 1])
    p = sky_patches(1)
    up = d[:, 2] >= 0
    counts = np.bincount(p.index(d[up]), minlength=p.n)[1:]
    expected = p.solid_angle[1:] / (2 * np.pi) * up.sum()
    assert stats.chisquare(counts, expected).pvalue > 1e-3
    assert abs(up.mean() - 0.5) < 4 * 0.5 / np.sqrt(n)
    # a non-area-preserving map (uniform polar angle) fails the same test
    th, ph = rng.random(n) * np.pi / 2, rng.random(n) * 2 * np.pi
    bad = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], 1)
    counts = np.bincount(p.index(bad), minlength=p.n)[1:]
    assert stats.chisquare(counts, p.solid_angle[1:] / (2 * np.pi) * n).pvalue < 1e-6


def test_neighbouring_cells_stay_neighbours():
    res = 64
    g = (np.arange(res) + 0.5) / res
    uu, vv = np.meshgrid(g, g, indexing="ij")
    d = square_to_hemisphere(np.stack([uu.ravel(), vv.ravel()], 1)).reshape(res, res, 3)
    step = max(np.arccos(np.clip((d[1:] * d[:-1]).sum(-1), -1, 1)).max(),
               np.arccos(np.clip((d[:, 1:] * d[:, :-1]).sum(-1), -1, 1)).max())
    assert step < 5.0 / res  # adjacent cells stay adjacent: no jump (a seam would be ~1 rad)
    # across the seam of the double square, the two hemispheres meet at the horizon
    edge = square_to_sphere(np.array([[1 - 1e-9, 0.3], [1 + 1e-9, 0.3]]))
    assert np.arccos(edge[0] @ edge[1]) < 1e-6


def test_cone_map_covers_the_cone_uniformly():
    rng = np.random.default_rng(2)
    axis = np.array([0.0, 0.6, 0.8])
    half = np.radians(0.5)
    d = square_to_cone(rng.random((50000, 2)), axis, half)
    cos = d @ axis
    assert cos.min() >= np.cos(half) - 1e-12
    # equal area: cos(theta) is uniform between cos(half) and 1
    assert stats.kstest((1 - cos) / (1 - np.cos(half)), "uniform").pvalue > 1e-3


# ---- the wavelet sampler on synthetic lightfields -----------------------------

DISC = np.array([0.3, -0.5, 0.6]) / np.linalg.norm([0.3, -0.5, 0.6])


def disc_field(d):
    v = np.full(len(d), 1.0)
    v[d @ DISC >= np.cos(np.radians(3.0))] = 1000.0
    return v


def window_field(d):
    return np.where((d[:, 0] > 0.2) & (d[:, 0] < 0.6) & (d[:, 2] > 0), 11.0, 1.0)


def line_field(d):
    return np.where(np.abs(d[:, 0] - 0.1) < 0.02, 100.0, 1.0)  # a 2.3 deg wide band


def exact_integral(fn):
    # fine uniform quadrature on the area-preserving map
    uv = jittered_grid(4096, 2048, np.random.default_rng(9), width=2)
    return fn(square_to_sphere(uv)).mean() * 4 * np.pi


@pytest.mark.parametrize("fn", [disc_field, window_field, line_field])
def test_synthetic_lightfields(fn):
    exact = exact_integral(fn)
    st = SamplerSettings(start_resolution=32, levels=6, threshold=0.1, seed=1, max_fraction=0.05)
    full = 2 * st.max_resolution() ** 2
    for seed in range(1, 6):
        st = dataclasses.replace(st, seed=seed)
        s = wavelet_sample(lambda uv, lev: fn(square_to_sphere(uv)), lambda v: v[:, 0], st)
        d = square_to_sphere(s.uv)
        omega = voronoi_solid_angles(d)
        assert len(d) <= 0.02 * full
        assert (omega * s.values[:, 0]).sum() == pytest.approx(exact, rel=0.01)
        if fn is disc_field:
            assert (s.values[:, 0] == 1000).sum() > 20  # found at every seed


def test_solid_angles_sum_to_4pi_and_duplicates():
    d = square_to_sphere(np.random.default_rng(3).random((3000, 2)) * [2, 1])
    om = voronoi_solid_angles(np.concatenate([d, d[:5]]))
    assert om.sum() == pytest.approx(4 * np.pi, rel=1e-4)
    assert np.allclose(om[:5], om[-5:])


# ---- samplers with the engine --------------------------------------------------

def box_scene(tmp_path):
    text = ("void plastic white\n0\n0\n5 .5 .5 .5 0 0\n"
            "!genbox white room 4 4 3 -i\n")
    return compile_scene([str(write(tmp_path / "box.rad", text))], allow_commands=True)


def mirror_scene(tmp_path, material="mirror m\n0\n0\n3 .9 .9 .9"):
    text = ("void plastic grey\n0\n0\n5 .3 .3 .3 0 0\n"
            f"void {material}\n"
            "grey polygon ground\n0\n0\n12 -30 -30 0 30 -30 0 30 30 0 -30 30 0\n"
            "m polygon mirror\n0\n0\n12 -1.5 1.5 0.01 1.5 1.5 0.01 1.5 4.5 0.01 -1.5 4.5 0.01\n")
    return compile_scene([str(write(tmp_path / "m.rad", text))])


def test_sun_skipped_where_it_cannot_reach(tmp_path):
    pytest.importorskip("pyradiance")
    eng = make_engine("embree", box_scene(tmp_path), EngineSettings(mf=1, bounces=1))
    ls = LightfieldSettings(sky=SamplerSettings(8, 2, 0.5, 1), ray_samples=4, coarse_factor=1)
    sky = sample_sky(eng, np.array([2.0, 2.0, 1.5]), ls)
    assert sky.coefficients.nnz == 0
    assert not sun_reaches(sky, np.array([0, -0.6, 0.8]), 1)


def test_mirror_reflection_of_the_sun_is_found(tmp_path, monkeypatch):
    """The specular search finds the sun reflected in a perfectly specular surface that has
    no image disc (a polished metal plane beyond the image planes' cap; within it, and a
    ``mirror``'s, the image is an exact disc, below)."""
    from rtvcore.engine import mirrors
    scene = mirror_scene(tmp_path, "metal m\n0\n0\n5 .9 .9 .9 1 0")
    exact = make_engine("embree", scene, EngineSettings(mf=4, bounces=1))
    monkeypatch.setattr(mirrors, "MAX_PLANES", 0)
    eng = make_engine("embree", scene, EngineSettings(mf=4, bounces=1, ray_samples=64))
    assert eng.images.n == 0
    point = np.array([0.0, 0.0, 1.5])
    mirror_hit = np.array([0.0, 3.0, 0.01])
    to_mirror = (mirror_hit - point) / np.linalg.norm(mirror_hit - point)
    sun = to_mirror * np.array([1, 1, -1])  # the mirror sends the sun towards the point
    ls = LightfieldSettings(sky=SamplerSettings(32, 5, 1.0, 1, 0.016), sun=SamplerSettings(16, 6, 0.5, 2),
                            ray_samples=16, direct_cone=True)
    sky = sample_sky(eng, point, ls)
    assert sun_reaches(sky, sun, 4)
    sf = sample_sun(eng, point, sun, sky, ls)
    bright = (sf.values >= 0.5 * 0.9 / SUN_SOLID_ANGLE) & (sf.kind != KIND_DIRECT)
    assert bright.sum() >= 3
    assert np.all(np.degrees(np.arccos(np.clip(sf.directions[bright] @ to_mirror, -1, 1))) < 0.5)
    # uniform sampling at the same starting resolution misses it
    uv = jittered_grid(32, 16, np.random.default_rng(0), width=2)
    uniform = eng.reflected_sun_coefficients(np.repeat(point[None], len(uv), 0), square_to_sphere(uv),
                                             sun)
    assert uniform.max() < 0.5 * 0.9 / SUN_SOLID_ANGLE
    # the sun itself is in view: the direct cone resolves a disc worth 1 lx of normal illuminance
    assert sun_visible(eng, point, sun)
    cone = sf.kind == KIND_DIRECT
    assert cone.sum() > 50
    # within the cap, polished metal (with Radiance's Fresnel rise) and a mirror: the image
    # is no part of the layers, its disc is exact
    monkeypatch.undo()
    cos_i = abs(float(to_mirror[2]))
    for eng, refl in ((exact, 0.9 + mirrors.smooth_fresnel(np.array([cos_i]))[0] * 0.1),
                      (make_engine("embree", mirror_scene(tmp_path), EngineSettings(mf=4, bounces=1)), 0.9)):
        sf = sample_sun(eng, point, sun, sample_sky(eng, point, ls), ls)
        assert sf.values[sf.kind != KIND_DIRECT].max() < 0.01 / SUN_SOLID_ANGLE
        d, t, vis = eng.mirror_discs(point, sun[None])
        assert d.shape == (1, 1, 3) and np.allclose(d[0, 0], to_mirror)
        assert t[0, 0] == pytest.approx(refl, rel=1e-5) and vis[0, 0] == 1.0   # the mean over the disc


def test_lightfield_store_round_trip(tmp_path):
    scene = mirror_scene(tmp_path)
    eng = make_engine("embree", scene, EngineSettings(mf=1, bounces=1))
    ls = LightfieldSettings(sky=SamplerSettings(8, 3, 0.5, 1), ray_samples=4, coarse_factor=1)
    sky = sample_sky(eng, np.array([0, 0, 1.5]), ls)
    lf = make_point_lightfield("p0", [0, 0, 1.5], sky)
    assert lf.sky_omega.sum() == pytest.approx(4 * np.pi, rel=1e-4)
    write_lightfields(tmp_path / "lf.h5", [lf], {"scene_hash": scene.scene_hash})
    back = read_lightfields(tmp_path / "lf.h5", scene.scene_hash)[0]
    assert back.name == "p0" and np.allclose(back.sky.directions, sky.directions)
    assert (back.sky.coefficients != sky.coefficients).nnz == 0
    with pytest.raises(InputError, match="another scene"):
        read_lightfields(tmp_path / "lf.h5", "0" * 64)


def test_office_view_adaptive_against_dense_uniform(repo, office_scene):
    """Vertical illuminance under three skies at a workstation: adaptive vs dense uniform."""
    from rtvcore.settings.config import load_config
    from rtvcore.scene.points import make_views
    from rtvcore.settings.study import study_settings
    from rtvcore.sky.annual import build_sky
    from rtvcore.sky.schedule import AnalysisSchedule
    from rtvcore.sky.weather import read_epw

    cfg = load_config(repo / "config" / "config.yaml")
    views = make_views(study_settings(cfg).views)
    skies = three_skies(build_sky(read_epw(cfg["weather"]["file"]), 4, schedule=AnalysisSchedule("all")))
    point = views.positions[0]
    vdirs = views.directions[views.direction_view == 0]

    def ev(d, omega, coef):
        lum = coef @ skies
        return np.array([(omega * np.maximum(d @ v, 0)) @ lum for v in vdirs])

    eng = make_engine("embree", office_scene, EngineSettings(mf=4, ray_samples=16, bounces=2))
    uv = jittered_grid(1024, 512, np.random.default_rng(5), width=2)  # the finest level, uniform
    d = square_to_sphere(uv)
    ref = ev(d, np.full(len(d), 4 * np.pi / len(d)),
             eng.sky_coefficients(np.repeat(point[None], len(d), 0), d, as_sparse=True))
    ref_rays = eng.rays_traced
    errs = []
    for seed in (1, 2, 3):
        eng.rays_traced = 0
        ls = LightfieldSettings(sky=SamplerSettings(32, 5, 1.0, seed, 0.016), ray_samples=16,
                                coarse_factor=2)
        s = sample_sky(eng, point, ls)
        lf = make_point_lightfield("v", point, s)
        got = ev(s.directions.astype(np.float64), lf.sky_omega.astype(np.float64), s.coefficients)
        errs.append(got / ref - 1)
        assert s.rays <= 0.06 * ref_rays   # measured 5.5 %: two renderings (render_again)
    errs = np.array(errs)
    # measured over 6 seeds: the adaptive estimate reads +1.0 to +1.4 % above the dense one
    # on average (also before Sobol' paths: +1.0 %), single cases up to +4.1 %: the 16-path
    # noise of the few samples on the brightest sources and a slight excess where refinement
    # followed a sample that came out bright.  A lost source or a wrong solid angle would be
    # off by far more.
    assert abs(np.mean(errs)) < 0.025, errs
    assert np.all(np.abs(errs) < 0.06), errs


def test_grid_nearest_is_the_kd_query():
    """The nearest-sample estimate found 2 x 2 cells at a time equals the query cell by cell:
    sparse and clustered samples, and samples on cell centres (ties between neighbours)."""
    from scipy.spatial import cKDTree

    from rtvcore.sampling.wavelet_sampler import _grid_cells, _grid_nearest

    rng = np.random.default_rng(8)
    res = 256
    nu, nv = 2 * res, res
    centres = (_grid_cells(nu, nv) + 0.5) / np.array([nu / 2, nv])
    sets = [rng.random((300, 2)) * [2, 1],                              # sparse: most blocks one sample
            np.concatenate([rng.random((2000, 2)) * 0.05 + 0.5, rng.random((50, 2)) * [2, 1]]),
            centres[rng.choice(len(centres), 400, replace=False)]]      # exactly on cell centres
    for u in sets:
        tree = cKDTree(u)
        got = _grid_nearest(tree, centres, nu, nv, res)
        assert np.array_equal(got, tree.query(centres)[1])
    # the sparse set takes most blocks whole (else this would test nothing)
    block = (_grid_cells(nu // 2, nv // 2) * 2 + 1.0) / res
    dist, _ = cKDTree(sets[0]).query(block, k=2)
    assert np.mean(dist[:, 1] - dist[:, 0] > np.sqrt(2) / res) > 0.5
