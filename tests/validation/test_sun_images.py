"""The sun's images in glass and polished facades seen through a window, against Radiance.

The facade cases of :mod:`rtvcore.validation.facade_cases` (a side-lit room whose north
window faces a glazed or polished building across the street).  The image disc of each sun
(``EmbreeEngine.mirror_discs``) must carry what ``rtrace -ab 0`` returns along the image
direction under a 0.533 deg sun source: the window's transmittance times the facade's
reflectance, both at their own incidence (glass by Fresnel, smooth plastic with Radiance's
Fresnel rise), and the sun layers of view paths must hold none of it.
"""

import subprocess

import numpy as np
import pytest

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.engine.mirrors import image_planes, smooth_fresnel
from rtvcore.scene.model import compile_scene
from rtvcore.scene.radfile import radiance_bin_env
from rtvcore.validation.facade_cases import SOUTH_VIEWS, VIEWS, case_text

pytest.importorskip("pyradiance")

#: suns in the southern sky (altitude, azimuth from south, positive west) [deg]
SUNS = [(15, -40), (15, 0), (30, 0), (30, 40), (45, -40), (60, 0)]


def _sun(alt: float, az: float) -> np.ndarray:
    a, z = np.radians(alt), np.radians(az)
    return np.array([-np.sin(z) * np.cos(a), -np.cos(z) * np.cos(a), np.sin(a)])


def _rtrace_along(rad: str, sun: np.ndarray, origin, direction, folder) -> float:
    """rtrace -ab 0 along one ray under a sun source of radiance 1: its photopic value."""
    env = radiance_bin_env()
    (folder / "sun.rad").write_text("void light solar\n0\n0\n3 1e6 1e6 1e6\nsolar source sun\n"
                                    f"0\n0\n4 {sun[0]:.9f} {sun[1]:.9f} {sun[2]:.9f} 0.533\n")
    with open(folder / "s.oct", "wb") as f:
        subprocess.run(["oconv", rad, str(folder / "sun.rad")], stdout=f, env=env, check=True)
    ray = " ".join(f"{x:.9f}" for x in (*origin, *direction)) + "\n"
    out = subprocess.run(["rtrace", "-h", "-ab", "0", "-lr", "8", str(folder / "s.oct")],
                         input=ray, capture_output=True, text=True, env=env, check=True).stdout
    return float(np.array(out.split()[:3], dtype=float) @ [0.265, 0.670, 0.065]) / 1e6


@pytest.mark.parametrize("case", ["glass_facade", "polished_facade"])
def test_image_discs_match_rtrace(tmp_path, case):
    path = tmp_path / f"{case}.rad"
    path.write_text(case_text(case))
    scene = compile_scene([str(path)])
    eng = make_engine("embree", scene, EngineSettings(ray_samples=4))
    suns = np.array([_sun(*s) for s in SUNS])
    seen = 0
    for name, (pos, _) in VIEWS.items():
        d, t, vis = eng.mirror_discs(pos, suns)
        for k, s in enumerate(suns):
            # the image is in the facade (plane 1: the window's plane is parallel and its
            # image is blocked by the room); whole discs only (an edge falls between rays)
            assert vis[k, 0] == 0.0
            if vis[k, 1] < 1.0:
                continue
            ref = _rtrace_along(str(path), s, pos, d[k, 1], tmp_path)
            assert t[k, 1] == pytest.approx(ref, rel=2e-3), (name, k)
            seen += 1
            # nothing of it in the sun layers of view paths (the disc would be ~1e3 / sr)
            lay = eng.view_sun(pos[None], d[k, 1][None], s[None], samples=4)[0, 0]
            assert lay < 1.0
    assert seen >= 4


def test_image_planes_reflectance_and_shades(tmp_path):
    """Plane reflectances: glass by Fresnel, smooth plastic with Radiance's rise; a closed
    shade over the window shows no image and lets none through."""
    path = tmp_path / "p.rad"
    path.write_text(case_text("polished_facade"))
    scene = compile_scene([str(path)])
    planes = image_planes(scene.vertices, scene.triangles, scene.normals, scene.material_index,
                          scene.materials)
    assert planes.n == 2 and np.all(planes.fresnel == [False, True])
    c = np.array([1.0, 0.5, 0.1])
    np.testing.assert_allclose(planes.reflectance_at(1, c), 0.075 + smooth_fresnel(c) * 0.925)
    assert planes.reflectance_at(0, c)[0] == pytest.approx(0.0786, abs=1e-3)   # glass, normal
    assert planes.reflectance_at(0, c)[2] > 0.4                                   # and grazing
    eng = make_engine("embree", scene, EngineSettings())
    eng.set_window_groups([["pane"]])
    closed = eng.with_closed_shades(0.05)
    pos = VIEWS["centre"][0]
    sun = _sun(15, 0)[None]
    assert eng.mirror_discs(pos, sun)[2][0, 1] == 1.0
    assert closed.mirror_discs(pos, sun)[1][0].max() == 0.0


def test_metal_image_matches_rtrace(tmp_path):
    """A polished coloured metal plane (specularity < 1): Radiance's Fresnel rise of metal."""
    path = tmp_path / "metal.rad"
    path.write_text("void metal brass\n0\n0\n5 .8 .6 .3 .8 0\n"
                    "brass polygon plate\n0\n0\n12 -50 -50 0 50 -50 0 50 50 0 -50 50 0\n")
    eng = make_engine("embree", compile_scene([str(path)]), EngineSettings())
    pos = np.array([0.0, 0.0, 1.0])
    for alt in (10, 35, 70):
        s = _sun(alt, 20)
        d, t, vis = eng.mirror_discs(pos, s[None])
        assert vis[0, 0] == 1.0
        assert t[0, 0] == pytest.approx(_rtrace_along(str(path), s, pos, d[0, 0], tmp_path), rel=2e-3)


def test_curved_polished_surfaces_have_no_image_planes(tmp_path):
    """A polished metal column is a cylinder: its facets only approximate the curved surface
    (Radiance shows a thin streak, not flat-mirror discs), so they get no image planes; the
    flag survives the scene file."""
    from rtvcore.scene.model import Scene
    path = tmp_path / "column.rad"
    path.write_text("void metal polished\n0\n0\n5 .85 .85 .85 .95 0\n"
                    "polished cylinder column\n0\n0\n7 0 0 0 0 0 3 .2\n"
                    "polished polygon plate\n0\n0\n12 1 -1 0 3 -1 0 3 1 0 1 1 0\n")
    scene = compile_scene([str(path)])
    scene.write(tmp_path / "s.h5")
    back = Scene.read(tmp_path / "s.h5")
    assert back.surface_curved == [True, False]
    assert back.curved_triangles().sum() == (scene.surface_index == 0).sum() > 8
    eng = make_engine("embree", back, EngineSettings())
    assert eng.images.n == 1 and np.allclose(np.abs(eng.images.normal[0]), [0, 0, 1])


def test_rough_highlight_matches_rtrace(tmp_path):
    """The sun's glossy highlight on rough plastic seen by a view: Radiance's source lobe
    (rtrace -ab 0 -ss 0, the specular sampling off: what its dirnorm adds)."""
    from rtvcore.sky.solar import SUN_SOLID_ANGLE
    path = tmp_path / "rough.rad"
    path.write_text("void plastic satin\n0\n0\n5 0 0 0 .05 .05\n"
                    "satin polygon plate\n0\n0\n12 -100 -100 0 100 -100 0 100 100 0 -100 100 0\n")
    # representative suns 2 deg apart: this 5.7 deg lobe stays in the view layers (at 6 deg it
    # is each hour's own, tests/validation/test_glossy_lobes.py)
    eng = make_engine("embree", compile_scene([str(path)]), EngineSettings(view_sun_spacing=2.0))
    assert eng.lobe_planes.n == 0
    s = _sun(30, 0)
    pos = np.array([0.0, 0.0, 1.0])
    env = radiance_bin_env()
    (tmp_path / "sun.rad").write_text("void light solar\n0\n0\n3 1e6 1e6 1e6\nsolar source sun\n"
                                      f"0\n0\n4 {s[0]:.9f} {s[1]:.9f} {s[2]:.9f} 0.533\n")
    with open(tmp_path / "s.oct", "wb") as f:
        subprocess.run(["oconv", str(path), str(tmp_path / "sun.rad")], stdout=f, env=env, check=True)
    dirs = []
    for dev in (0, 1, 3, 6):
        a = np.radians(30 + dev)
        dirs.append([0.0, -np.cos(a), -np.sin(a)])
    dirs = np.array(dirs)
    rays = "".join(" ".join(f"{x:.9f}" for x in (*pos, *d)) + "\n" for d in dirs)
    out = subprocess.run(["rtrace", "-h", "-ab", "0", "-ss", "0", "-av", "0", "0", "0",
                          str(tmp_path / "s.oct")], input=rays, capture_output=True, text=True,
                         env=env, check=True).stdout
    ref = np.array(out.split(), dtype=float).reshape(-1, 3)[:, 1] / (1e6 * SUN_SOLID_ANGLE)
    ours = eng.view_sun(np.repeat(pos[None], len(dirs), 0), dirs, s[None], samples=1)[:, 0]
    np.testing.assert_allclose(ours, ref, rtol=2e-3)


def _rtrace_rays(rad: str, sun: np.ndarray, origin, dirs, folder, extra=()) -> np.ndarray:
    """rtrace -ab 0 (-ss 0: no specular sampling, Radiance's source lobes only) along rays
    under a sun source of radiance 1e6: photopic values per unit direct-normal illuminance."""
    from rtvcore.sky.solar import SUN_SOLID_ANGLE
    env = radiance_bin_env()
    (folder / "sun.rad").write_text("void light solar\n0\n0\n3 1e6 1e6 1e6\nsolar source sun\n"
                                    f"0\n0\n4 {sun[0]:.9f} {sun[1]:.9f} {sun[2]:.9f} 0.533\n")
    with open(folder / "s.oct", "wb") as f:
        subprocess.run(["oconv", rad, str(folder / "sun.rad")], stdout=f, env=env, check=True)
    rays = "".join(" ".join(f"{x:.9f}" for x in (*origin, *d)) + "\n" for d in dirs)
    out = subprocess.run(["rtrace", "-h", "-ab", "0", "-ss", "0", "-av", "0", "0", "0", *extra,
                          str(folder / "s.oct")], input=rays, capture_output=True, text=True,
                         env=env, check=True).stdout
    rgb = np.array(out.split(), dtype=float).reshape(-1, 3)
    return rgb @ np.array([0.265, 0.670, 0.065]) / (1e6 * SUN_SOLID_ANGLE)


def test_sun_through_a_rough_pane_is_radiances_lobe(tmp_path):
    """A rough translucent pane (trans, roughness 0.04, specular transmission): the sun seen
    through it is Radiance's transmitted lobe, not a crisp disc, traced for the hour's own sun
    (``glossy_lobes``) while the view paths keep the pane's diffuse glow; no beam reaches the
    eye or a sensor through it (as Radiance's shadow rays), a sensor behind it gets the sun
    through the lobe."""
    path = tmp_path / "frosted.rad"
    path.write_text("void trans frosted\n0\n0\n7 .8 .8 .8 0 .04 .6 .55\n"
                    "frosted polygon sheet\n0\n0\n12 -100 -100 2 100 -100 2 100 100 2 -100 100 2\n")
    scene = compile_scene([str(path)])
    eng = make_engine("embree", scene, EngineSettings())
    s = _sun(60, 10)
    pos = np.array([0.0, 0.0, 1.0])
    from rtvcore.geometry.frames import orthonormal_basis
    u, _ = orthonormal_basis(s[None])
    dirs = np.array([np.cos(np.radians(a)) * s + np.sin(np.radians(a)) * u[0] for a in (0, 1, 2, 4, 8)])
    ref = _rtrace_rays(str(path), s, pos, dirs, tmp_path)
    assert ref[0] < 0.01 / 6.8e-5          # a lobe, far below the crisp disc's 0.26 / omega
    # the view paths hold the glow alone (the same at every direction), the lobe is the hour's
    glow = eng.view_sun(np.repeat(pos[None], len(dirs), 0), dirs, s[None], samples=1)[:, 0]
    np.testing.assert_allclose(glow, 0.8 * 0.6 * 0.45 * s[2] / np.pi, rtol=1e-3)   # td cos / pi
    assert ref[-1] == pytest.approx(glow[-1], rel=0.01)    # 8 deg out: the lobe's tail only
    d, om, c, plane = eng.glossy_lobes(pos, s[None])
    valid = np.flatnonzero(plane[0] >= 0)
    assert len(valid) > 50
    pick = valid[np.argsort(-c[0, valid])][[0, 5, 20, 40, 60]]     # from the peak down
    ref = _rtrace_rays(str(path), s, pos, d[0, pick], tmp_path)
    np.testing.assert_allclose(glow[0] + c[0, pick], ref, rtol=2e-3)
    assert ref[0] > 30 * ref[-1] > 0
    # the samples hold the lobe's whole light: over the cone it integrates to the rough
    # specular transmittance ts (per unit direct-normal illuminance)
    total = (c[0, valid] * om[0, valid]).sum()
    assert total == pytest.approx(0.8 * 0.6 * 0.55, rel=0.05)
    assert eng.disc_view(pos, s[None])[1][0] == 0.0
    assert eng.direct_sun(pos[None], np.array([[0, 0, 1.0]]), s[None])[0, 0] == 0.0
    # a sensor facing up behind the pane: the lobe and the diffuse transmission, once; the
    # analytic value (td + ts) cos, Radiance's rtrace -I -ab 1 (the lobe found by its
    # hemisphere samples: a few per cent of noise)
    analytic = (0.8 * 0.6) * s[2]
    env = radiance_bin_env()
    ray = " ".join(f"{x:.6f}" for x in (*pos, 0, 0, 1)) + "\n"
    out = subprocess.run(["rtrace", "-I+", "-h", "-ab", "1", "-ad", "8192", "-aa", "0", "-as", "0",
                          "-lw", "1e-6", str(tmp_path / "s.oct")], input=ray * 8,
                         capture_output=True, text=True, env=env, check=True).stdout
    from rtvcore.sky.solar import SUN_SOLID_ANGLE
    e_ref = (np.array(out.split(), dtype=float).reshape(-1, 3) @ [0.265, 0.670, 0.065]).mean() / 1e6
    assert e_ref / SUN_SOLID_ANGLE == pytest.approx(analytic, rel=0.04)
    e = eng.sensor_sun(pos[None], np.array([[0, 0, 1.0]]), s, samples=65536)[0]
    assert e == pytest.approx(analytic, rel=0.01)


#: a diffuse floor under a horizontal frosted pane (``{rough}``: its roughness), both 200 m wide
FLOOR_UNDER_PANE = ("void trans frosted\n0\n0\n7 .8 .8 .8 0 {rough} .6 .55\n"
                    "frosted polygon sheet\n0\n0\n12 -100 -100 2 100 -100 2 100 100 2 -100 100 2\n"
                    "void plastic floor\n0\n0\n5 .5 .5 .5 0 0\n"
                    "floor polygon ground\n0\n0\n12 -100 -100 0 -100 100 0 100 100 0 100 -100 0\n")
#: a mirror wall above the pane, its front facing -x
MIRROR_ABOVE = "void mirror m\n0\n0\n3 .9 .9 .9\nm polygon wall\n0\n0\n12 5 -100 10 5 100 10 5 100 2.1 5 -100 2.1\n"


def _facing_down(path, text: str, point, sun, runs: int) -> np.ndarray:
    """Sun-only illuminance (per unit DNI) of a sensor facing down at ``point`` in the scene
    ``text`` (written to ``path``), 256 paths per run, one seed per run, (runs,)."""
    path.write_text(text)
    eng = make_engine("embree", compile_scene([str(path)]), EngineSettings())
    return np.array([eng.sensor_sun(np.array([point], dtype=float), np.array([[0, 0, -1.0]]), sun,
                                    samples=256, seed=k)[0] for k in range(runs)])


def test_a_floor_behind_a_rough_pane_gets_the_sun_as_a_beam(tmp_path):
    """A diffuse floor under the rough pane (sun only), seen by a sensor facing down: the sun
    reaches the floor through the narrow lobe as a beam of the pane's transmittance, so 256
    paths read the analytic value rho (td + ts) cos / (1 - rho rd) (the floor lit through the
    pane, its light between floor and pane) as closely as under a smooth pane (when a path
    off the floor found it only by falling into the 2 deg lobe, 8 runs spread by 45 %); and
    with a mirror above the pane, its virtual sun reaches the floor through either pane."""
    s = _sun(60, 10)
    analytic = 0.5 * (0.8 * 0.6) * s[2] / (1 - 0.5 * 0.8 * 0.4)
    for rough in (0.0, 0.04):
        v = _facing_down(tmp_path / f"floor_{rough}.rad", FLOOR_UNDER_PANE.format(rough=rough),
                         [0.0, 0.0, 1.0], s, 8)
        assert v.mean() == pytest.approx(analytic, rel=0.01), rough
        np.testing.assert_allclose(v, analytic, rtol=0.03)
    # a mirror above the pane: the floor's shadow rays towards its virtual sun cross the narrow
    # pane as they cross the smooth one (the pane's lobe no longer counts it on the way)
    sun = np.array([-0.5, 0.0, 0.866]) / np.linalg.norm([-0.5, 0.0, 0.866])
    lit = {rough: _facing_down(tmp_path / f"mirror_{rough}.rad",
                               FLOOR_UNDER_PANE.format(rough=rough) + MIRROR_ABOVE,
                               [1.5, 0.0, 0.5], sun, 6).mean() for rough in (0.0, 0.04)}
    assert lit[0.04] == pytest.approx(lit[0.0], rel=0.015)
    assert lit[0.0] > 1.4 * analytic / s[2] * sun[2]       # the mirror's sun is there


@pytest.mark.parametrize("case", ["clear_south", "ec_tinted"])
def test_sun_disc_through_glass_matches_rtrace(tmp_path, case):
    """The directly seen sun through clear glass and through tinted electrochromic glass (1 %)
    carries the glass's transmittance at the sun's own incidence, as rtrace -ab 0 sees it."""
    path = tmp_path / f"{case}.rad"
    path.write_text(case_text(case))
    eng = make_engine("embree", compile_scene([str(path)]), EngineSettings(ray_samples=4))
    suns = np.array([_sun(*s) for s in SUNS])
    seen = 0
    for name, (pos, _) in SOUTH_VIEWS.items():
        t, vis = eng.disc_view(pos, suns)
        for k, s in enumerate(suns):
            if vis[k] < 1.0:
                continue
            ref = _rtrace_along(str(path), s, pos, s, tmp_path)
            assert t[k] == pytest.approx(ref, rel=2e-3), (name, k)
            seen += 1
    assert seen >= 4
    if case == "ec_tinted":
        assert 0.002 < t[vis == 1.0].max() < 0.011
