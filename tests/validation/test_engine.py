"""Engines against analytic cases, against each other, and their basic guarantees.

Tolerances are set from the Monte Carlo noise of each case: an estimate that
averages N binary outcomes of probability p has relative standard deviation
sqrt((1 - p) / (p N)); we allow 4 of those (or the stated figure).
"""

import numpy as np
import pytest

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.sky.solar import SUN_SOLID_ANGLE
from rtvcore.engine.surfaces import glass_fresnel
from rtvcore.scene.model import compile_scene
from rtvcore.sky.skypatches import sky_patches

from conftest import three_skies, write

pytest.importorskip("pyradiance")

BLACK = "void plastic black\n0\n0\n5 0 0 0 0 0\n"


def scene_from(tmp_path, text, name="s.rad"):
    path = write(tmp_path / name, text)
    return compile_scene([str(path)]), path


def far_floor():
    return BLACK + "black polygon f\n0\n0\n12 -1 -1 -50 1 -1 -50 1 1 -50 -1 1 -50\n"


def cie_overcast(p, lz=1.0):
    lum = lz * (1 + 2 * np.sin(p.altitude)) / 3
    lum[0] = 0.0
    return lum


@pytest.fixture(scope="module")
def open_field(tmp_path_factory):
    return scene_from(tmp_path_factory.mktemp("open"), far_floor())


@pytest.mark.parametrize("engine", ["embree", "radiance"])
def test_unobstructed_sensor_analytic_skies(open_field, engine):
    scene, path = open_field
    n = 40000
    eng = make_engine(engine, scene, EngineSettings(mf=4, sensor_samples=n, bounces=0),
                      rad_files=[str(path)])
    p = sky_patches(4)
    c = eng.sensor_sky_coefficients(np.zeros((2, 3)), np.array([[0, 0, 1.0], [1, 0, 0]]))
    c = c.astype(np.float64)
    uniform = np.ones(p.n)
    uniform[0] = 0.0
    # horizontal: pi L, every sample reaches the sky
    assert c[0] @ uniform == pytest.approx(np.pi, rel=2e-3)
    # CIE overcast: 7 pi Lz / 9, up to the patch discretisation (luminance taken at the patch
    # centre; 0.1 % for MF 4) and the noise of cosine-weighted sampling (0.2 %)
    assert c[0] @ cie_overcast(p) == pytest.approx(7 * np.pi / 9, rel=4e-3)
    # vertical: pi L / 2 from the sky, and pi L / 2 (1 + rho) with a ground of luminance rho L
    tol = 4 / np.sqrt(n)
    assert c[1] @ uniform == pytest.approx(np.pi / 2, rel=tol)
    ground = uniform.copy()
    ground[0] = 0.2
    assert c[1] @ ground == pytest.approx(np.pi / 2 * 1.2, rel=tol)
    # vertical CIE overcast: Lz (pi / 6 + 4 / 9)
    assert c[1] @ cie_overcast(p) == pytest.approx(np.pi / 6 + 4 / 9, rel=tol)


def roof_with_opening(a, b, c):
    outer = [[-50, -50, c], [50, -50, c], [50, 50, c], [-50, 50, c]]
    hole = [[0, 0, c], [0, b, c], [a, b, c], [a, 0, c]]   # opposite orientation
    pts = outer + [outer[0], hole[0]] + hole[1:] + [hole[0]]
    body = " ".join(f"{v}" for p in pts for v in p)
    return BLACK + f"black polygon roof\n0\n0\n{3 * len(pts)} {body}\n"


@pytest.mark.parametrize("engine", ["embree", "radiance"])
def test_sensor_under_rectangular_opening_matches_view_factor(tmp_path, engine):
    a, b, c = 2.0, 1.5, 1.0
    scene, path = scene_from(tmp_path, roof_with_opening(a, b, c))
    x, y = a / c, b / c
    f = (x / np.sqrt(1 + x * x) * np.arctan(y / np.sqrt(1 + x * x))
         + y / np.sqrt(1 + y * y) * np.arctan(x / np.sqrt(1 + y * y))) / (2 * np.pi)
    n = 40000
    eng = make_engine(engine, scene, EngineSettings(mf=2, sensor_samples=n, bounces=0),
                      rad_files=[str(path)])
    p = sky_patches(2)
    uniform = np.ones(p.n)
    uniform[0] = 0
    e = eng.sensor_sky_coefficients(np.array([[1e-4, 1e-4, 0.0]]), np.array([[0, 0, 1.0]]))[0] @ uniform
    tol = 4 * np.sqrt((1 - f) / (f * n))
    assert e == pytest.approx(np.pi * f, rel=tol)


def glass_over_sensor():
    return ("void glass clear\n0\n0\n3 0.96 0.96 0.96\n"
            "clear polygon pane\n0\n0\n12 -40 -40 1 40 -40 1 40 40 1 -40 40 1\n")


@pytest.mark.parametrize("theta", [0.0, 30.0, 60.0, 75.0])
def test_direct_sun_through_glass(tmp_path, theta):
    scene, path = scene_from(tmp_path, glass_over_sensor())
    sun = np.array([[np.sin(np.radians(theta)), 0.0, np.cos(np.radians(theta))]])
    pos, nrm = np.zeros((1, 3)), np.array([[0, 0, 1.0]])
    ours = make_engine("embree", scene).direct_sun(pos, nrm, sun)[0, 0]
    ref = make_engine("radiance", scene, rad_files=[str(path)]).direct_sun(pos, nrm, sun)[0, 0]
    t = glass_fresnel(np.array([np.cos(np.radians(theta))]), np.array([0.96]), np.array([1.52]))[1][0]
    assert ours == pytest.approx(t * np.cos(np.radians(theta)), rel=1e-5)
    # Radiance's glass, evaluated by rtrace -I -ab 0 with the sun only
    assert ours == pytest.approx(ref, rel=5e-3)
    if theta == 0:
        assert t == pytest.approx(0.881, abs=1e-3)  # transmissivity 0.96 -> transmittance 0.88


def test_sun_disc_seen_directly_and_in_a_mirror(tmp_path):
    text = far_floor() + ("void mirror m\n0\n0\n3 0.9 0.9 0.9\n"
                          "m polygon mir\n0\n0\n12 -5 -5 0 5 -5 0 5 5 0 -5 5 0\n")
    scene, _ = scene_from(tmp_path, text)
    eng = make_engine("embree", scene, EngineSettings(ray_samples=4, bounces=1))
    sun = np.array([0.0, -np.sqrt(0.5), np.sqrt(0.5)])
    o = np.array([[0, 0, 1.0], [0, 0, 1.0], [0, 0, 1.0]])
    mirror_dir = sun * np.array([1, 1, -1])  # looking down into the mirror, reflected to the sun
    d = np.array([sun, mirror_dir, [0, 1.0, 0.2]])
    v = eng.sun_coefficients(o, d, sun)
    assert v[0] == pytest.approx(1 / SUN_SOLID_ANGLE, rel=1e-6)
    assert v[1] == pytest.approx(0.9 / SUN_SOLID_ANGLE, rel=1e-6)
    assert v[2] == 0


def test_same_seed_same_result(open_field):
    scene, _ = open_field
    eng = make_engine("embree", scene, EngineSettings(sensor_samples=256, mf=1, bounces=3))
    pos, nrm = np.zeros((3, 3)), np.array([[1, 0, 0.0], [0, 1, 0], [0.5, 0.5, 0.7]])
    a = eng.sensor_sky_coefficients(pos, nrm)
    b = eng.sensor_sky_coefficients(pos, nrm)
    c = eng.sensor_sky_coefficients(pos, nrm, seed=99)
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_ray_starting_on_a_surface_does_not_hit_it(tmp_path):
    text = BLACK + "black polygon floor\n0\n0\n12 0 0 0 10 0 0 10 10 0 0 10 0\n" \
                   "black polygon wall\n0\n0\n12 0 10 0 10 10 0 10 10 3 0 10 3\n"
    scene, _ = scene_from(tmp_path, text)
    eng = make_engine("embree", scene)
    o = np.array([[5, 5, 0.0], [5, 5, 0.0], [5, 5, 0.0], [5, 9.999999, 1.0]])
    d = np.array([[0, 0, 1.0], [0, 0, -1.0], [0, 0.999, 0.0447], [0, -1.0, 0]])
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    dist, tri = eng.intersect(o, d)
    floor = set(np.flatnonzero(scene.surface_index == scene.surfaces.index("floor")))
    assert tri[0] == -1 and tri[1] == -1          # up: open sky; down: not its own floor
    assert tri[2] >= 0 and tri[2] not in floor    # grazing: reaches the wall, not the floor
    assert dist[2] == pytest.approx(5 / 0.999 * np.linalg.norm([0, 0.999, 0.0447]), rel=1e-4)
    assert tri[3] == -1 or tri[3] in floor        # leaving the wall it started on


def test_office_embree_against_radiance(office_scene, repo):
    """Sky daylight coefficients at grid points under three real skies agree within the noise."""
    from rtvcore.settings.config import load_config
    from rtvcore.scene.points import make_grids
    from rtvcore.settings.study import study_settings
    from rtvcore.sky.annual import build_sky
    from rtvcore.sky.schedule import AnalysisSchedule
    from rtvcore.sky.weather import read_epw

    cfg = load_config(repo / "config" / "config.yaml")
    grid = make_grids(study_settings(cfg).grids)[0]
    pos, nrm = grid.positions[::7], grid.normals[::7]
    skies = three_skies(build_sky(read_epw(cfg["weather"]["file"]), 2, schedule=AnalysisSchedule("all")))
    st = EngineSettings(mf=2, sensor_samples=16384, bounces=2, seed=5)
    e = make_engine("embree", office_scene, st).sensor_sky_coefficients(pos, nrm) @ skies
    st2 = EngineSettings(mf=2, sensor_samples=16384, bounces=2, seed=6)
    e2 = make_engine("embree", office_scene, st2).sensor_sky_coefficients(pos, nrm) @ skies
    files = [str(repo / "config" / "scene" / "office.rad")]
    # rcontrib -u+ seeds from the clock: 4x the samples keep its noise out of the bias check
    st_ref = EngineSettings(mf=2, sensor_samples=65536, bounces=2)
    r = make_engine("radiance", office_scene, st_ref, rad_files=files).sensor_sky_coefficients(pos, nrm) @ skies
    rel = e / r - 1
    noise = np.mean(np.abs(e / e2 - 1))  # the Embree engine's own run-to-run difference
    # measured (4 Radiance runs): mean |embree / radiance - 1| 1.3-1.4 %, embree seed-to-seed
    # 1.6 %, bias +0.8 to +0.95 % (at 16384 Radiance samples the bias ranged 0.76-1.5 %)
    assert np.mean(np.abs(rel)) < 0.03, np.mean(np.abs(rel))
    assert np.mean(np.abs(rel)) < 1.3 * noise + 0.005
    assert abs(np.mean(rel)) < 0.015, np.mean(rel)
