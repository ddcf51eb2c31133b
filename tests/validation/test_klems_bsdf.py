"""Klems ``BSDF`` materials in the Embree engine, against Radiance reading the same XML.

The XML is made by Radiance's own ``bsdf2klems`` from a function that is neither symmetric
in azimuth nor reciprocal nor the same on both sides (a forward-scattering transmission peak,
reflection that differs front and back), so that a wrong side, patch order, frame or
incident / exiting role shows.  Checked: the luminance ray by ray under a sun against
``rtrace -ab 0`` (viewer and sun on either side), the illuminance behind the panel under the
sun (``rtrace -I -ab 1``) and under a uniform sky (``-ab 2``), which exercises the paths drawn
from the matrices; beams do not pass a BSDF, as Radiance's shadow rays do not.
"""

import subprocess
from pathlib import Path

import numpy as np
import pytest

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.errors import InputError
from rtvcore.scene.model import Scene, compile_scene
from rtvcore.scene.radfile import find_beside
from rtvcore.sky.solar import SUN_SOLID_ANGLE

from conftest import write

#: the test BSDF (bsdf2klems takes f(in, out), vectors away from the surface, front z > 0)
FUNCTION = """
fwd(ix, iy, iz, ox, oy, oz) = max(0, -(ix*ox + iy*oy + iz*oz));
shade(ix, iy, iz, ox, oy, oz) = if(iz*oz, if(iz, 0.3/PI + 0.2*max(0, ox), 0.1/PI),
    0.05/PI + 3*fwd(ix, iy, iz, ox, oy, oz)^40 + 0.1*max(0, oy));
"""
#: a tilted panel of it (its normal is the BSDF's front), with diffuse arguments added
PANEL = ("void BSDF shade\n6 0 shade.xml 0.3 1 0 .\n0\n9 .05 .05 .05 0 0 0 .02 .02 .02\n"
         "shade polygon panel\n0\n0\n12 -5 -5 1 5 -5 1.5 5 5 1.5 -5 5 1\n")


def _env():
    from rtvcore.scene.radfile import radiance_bin_env
    return radiance_bin_env()


def _panel(folder, function: str, name: str, xml: str, panel: str, *basis) -> Path:
    """A folder with the panel scene and its XML, made by bsdf2klems from ``function``
    (the function ``name``, both sides, Klems ``basis`` options such as -h)."""
    (folder / "f.cal").write_text(function)
    with open(folder / xml, "w") as f:
        subprocess.run(["bsdf2klems", "-n", "16", *basis, "+forward", "+backward", "-f", "f.cal",
                        name], stdout=f, stderr=subprocess.DEVNULL, cwd=folder, env=_env(),
                       check=True)
    write(folder / "panel.rad", panel)
    return folder


@pytest.fixture(scope="module")
def panel(tmp_path_factory):
    pytest.importorskip("pyradiance")
    return _panel(tmp_path_factory.mktemp("klems"), FUNCTION, "shade", "shade.xml", PANEL, "-h")


def _rtrace(folder, extra: str, rays: np.ndarray, options, irradiance=False) -> np.ndarray:
    (folder / "light.rad").write_text(extra)
    env = _env()
    with open(folder / "s.oct", "wb") as f:
        subprocess.run(["oconv", "panel.rad", "light.rad"], stdout=f, env=env, cwd=folder, check=True)
    text = "\n".join(" ".join(f"{x:.9f}" for x in r) for r in rays) + "\n"
    args = ["rtrace", "-h", *options, *(["-I"] if irradiance else []), "s.oct"]
    out = subprocess.run(args, input=text, capture_output=True, text=True, env=env, cwd=folder,
                         check=True).stdout
    return np.array(out.split(), dtype=float).reshape(-1, 3) @ [0.265, 0.670, 0.065]


def _sun_source(sun) -> str:
    return ("void light solar\n0\n0\n3 1e6 1e6 1e6\nsolar source sun\n"
            f"0\n0\n4 {sun[0]:.9f} {sun[1]:.9f} {sun[2]:.9f} 0.533\n")


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def test_a_klems_bsdf_matches_rtrace_ray_by_ray_on_both_sides(panel):
    scene = compile_scene([str(panel / "panel.rad")])
    scene.write(panel / "scene.h5")      # the XML travels with the compiled scene
    (panel / "shade.xml").rename(panel / "moved.xml")
    try:
        eng = make_engine("embree", Scene.read(panel / "scene.h5"), EngineSettings(ray_samples=4))
    finally:
        (panel / "moved.xml").rename(panel / "shade.xml")
    rng = np.random.default_rng(3)
    for sun in (_unit([0.3, -0.5, 0.8]), _unit([-0.6, 0.2, -0.7])):    # above, then below
        o = np.where(rng.random((12, 1)) < 0.5, [[0.4, -0.3, 0.0]], [[0.2, 0.5, 3.0]])
        target = np.column_stack([rng.uniform(-3, 3, (12, 2)), np.zeros(12)])
        target[:, 2] = 1.25 + 0.05 * target[:, 0]     # on the panel's plane
        d = _unit(target - o)
        ref = _rtrace(panel, _sun_source(sun), np.hstack([o, d]), ("-ab", "0", "-ss", "0")) / 1e6
        ours = eng.radiance(o, d, np.zeros(eng.patches.n), sun=sun, dni=SUN_SOLID_ANGLE)
        # 1e-3: Radiance's colour conversion of a purely Lambertian block reads 3e-4 low
        np.testing.assert_allclose(ours, ref, rtol=1e-3)
        assert (ref > 0).all()
    # no beam passes a BSDF surface (Radiance's shadow rays stop at it)
    assert eng.direct_sun(np.zeros((1, 3)), np.array([[0, 0, 1.0]]), _unit([[0.3, -0.5, 0.8]]))[0, 0] == 0


def test_the_illuminance_behind_a_klems_bsdf_matches_rtrace_under_sun_and_sky(panel):
    scene = compile_scene([str(panel / "panel.rad")])
    pos = np.array([[0.0, 0.0, 0.0], [1.0, -1.0, 0.5]])
    nrm = _unit([[0.0, 0.0, 1.0], [0.0, 0.6, 0.8]])
    sun = _unit([0.2, -0.6, 0.77])
    eng = make_engine("embree", scene, EngineSettings(sensor_samples=32768, bounces=1))
    ref = _rtrace(panel, _sun_source(sun), np.hstack([pos, nrm]),
                  ("-ab", "1", "-ad", "131072", "-aa", "0", "-lw", "1e-7", "-st", "0"),
                  irradiance=True) / 1e6
    ours = eng.sensor_sun(pos, nrm, sun) * SUN_SOLID_ANGLE
    np.testing.assert_allclose(ours, ref, rtol=0.02)
    # a sky bright above 60 degrees only (reinhartb.cal bins rbin -1 .. 144, ours 0 .. 145),
    # seen through the panel's forward peak: what the paths drawn from the matrices see (a
    # uniform sky would not tell, any direction sees it alike; paths leaving the panel
    # cosine-distributed read 14-18 % low here)
    eng = make_engine("embree", scene, EngineSettings(sensor_samples=8192, bounces=2, mf=1))
    values = np.zeros(eng.patches.n)
    values[-19:] = 1.0             # the top two rows and the zenith cap
    bins = find_beside("reinhartb.cal", str(panel / "panel.rad")).read_text()
    (panel / "sky.cal").write_text("MF : 1;\n" + bins + "\nskybright = select(rbin + 2, "
                                   + ", ".join(f"{v:g}" for v in values) + ");\n")
    sky = ("void brightfunc skyfunc\n2 skybright sky.cal\n0\n0\n"
           "skyfunc glow skyglow\n0\n0\n4 1 1 1 0\nskyglow source sky\n0\n0\n4 0 0 1 180\n"
           "skyglow source ground\n0\n0\n4 0 0 -1 180\n")
    ref = _rtrace(panel, sky, np.hstack([pos, nrm]),
                  ("-ab", "2", "-ad", "16384", "-aa", "0", "-lw", "1e-7", "-st", "0"), irradiance=True)
    ours = eng.sensor_sky_coefficients(pos, nrm) @ values
    np.testing.assert_allclose(ours, ref, rtol=0.04)     # both sides' noise is about 1-2 %


def test_a_bsdf_the_embree_engine_does_not_read_is_named(panel, tmp_path):
    xml = (panel / "shade.xml").read_text()
    (tmp_path / "shade.xml").write_text(xml.replace("<IncidentDataStructure>Columns",
                                                    "<IncidentDataStructure>TensorTree3"))
    write(tmp_path / "panel.rad", PANEL)
    with pytest.raises(InputError, match=r"panel.rad:1: BSDF 'shade' \(shade.xml\): a tensor-tree "
                                         r"BSDF.*engine: radiance"):
        compile_scene([str(tmp_path / "panel.rad")])
    scene = compile_scene([str(tmp_path / "panel.rad")], foreign_ok=True)   # Radiance renders it
    assert any("BSDF 'shade'" in f for f in scene.foreign)
    write(tmp_path / "panel.rad", PANEL.replace("6 0 shade.xml", "6 0.01 shade.xml"))
    with pytest.raises(InputError, match=r"thickness 0.01: a proxy BSDF is rendered by engine: radiance"):
        compile_scene([str(tmp_path / "panel.rad")])
    write(tmp_path / "panel.rad", PANEL.replace("shade.xml", "none.xml"))
    with pytest.raises(InputError, match=r"BSDF 'shade': file 'none.xml' not found"):
        compile_scene([str(tmp_path / "panel.rad")])
    write(tmp_path / "panel.rad", PANEL.replace("0.3 1 0 .", "-0.05 0 1 ."))
    (tmp_path / "shade.xml").write_text(xml)
    with pytest.raises(InputError, match=r"up vector .* parallel to a surface normal"):
        make_engine("embree", compile_scene([str(tmp_path / "panel.rad")]), EngineSettings())


#: the facade case's fabric (a narrow through peak) as an aBSDF panel
APANEL = ("void aBSDF shade\n5 fabric.xml 0.3 1 0 .\n0\n0\n"
          "shade polygon panel\n0\n0\n12 -5 -5 1 5 -5 1.5 5 5 1.5 -5 5 1\n")


@pytest.fixture(scope="module")
def apanel(tmp_path_factory):
    pytest.importorskip("pyradiance")
    from rtvcore.validation.facade_cases import FABRIC_CAL
    return _panel(tmp_path_factory.mktemp("absdf"), FABRIC_CAL, "fabric", "fabric.xml", APANEL)


def test_an_absdf_passes_its_through_peak_straight_as_rtrace_does(apanel):
    eng = make_engine("embree", compile_scene([str(apanel / "panel.rad")]),
                      EngineSettings(ray_samples=4, sensor_samples=32768, bounces=1))
    rng = np.random.default_rng(5)
    sun = _unit([0.25, -0.45, 0.86])
    o = np.array([[0.3, 0.2, 0.0]])
    # around the straight-through view of the sun (its through peak and the surround's
    # function near it) and further off
    d = _unit(sun + np.vstack([np.zeros(3), rng.normal(scale=0.06, size=(8, 3)),
                               rng.normal(scale=0.5, size=(8, 3))]))
    d = d[d[:, 2] > 0.3]
    rays = np.hstack([np.repeat(o, len(d), 0), d])
    ref = _rtrace(apanel, _sun_source(sun), rays, ("-ab", "0", "-ss", "0")) / 1e6
    ours = eng.radiance(np.repeat(o, len(d), 0), d, np.zeros(eng.patches.n), sun=sun,
                        dni=SUN_SOLID_ANGLE)
    # the others see the shade's glow (near the sun the surround's function: the peak is
    # not spread over its patch); the ray straight at the sun sees the disc through the
    # peak (rtrace's view ray hits the source; the exact disc here, radiance() draws it by
    # Monte Carlo) and a glow below 1e-3 of it
    np.testing.assert_allclose(ours[1:], ref[1:], rtol=1e-3)
    disc = eng.sun_disc_radiance(o[0], sun[None], sun)[0] * SUN_SOLID_ANGLE
    np.testing.assert_allclose(disc, ref[0], rtol=2e-3)
    thru = eng.direct_sun(o, np.array([[0, 0, 1.0]]), sun[None])[0, 0] / sun[2]
    assert 0.02 < thru < 0.1 and disc == pytest.approx(thru, rel=1e-3)
    # behind it: the beam through the peak and the scattered rest
    pos = np.array([[0.0, 0.0, 0.0], [1.0, -1.0, 0.5]])
    nrm = _unit([[0.0, 0.0, 1.0], [0.0, 0.6, 0.8]])
    ref = _rtrace(apanel, _sun_source(sun), np.hstack([pos, nrm]),
                  ("-ab", "1", "-ad", "131072", "-aa", "0", "-lw", "1e-7", "-st", "0"),
                  irradiance=True) / 1e6
    np.testing.assert_allclose(eng.sensor_sun(pos, nrm, sun) * SUN_SOLID_ANGLE, ref, rtol=0.02)


def test_an_absdf_takes_its_whole_through_peak_out_of_the_scattered_part(apanel):
    """The through peak passes straight and leaves the tables the scattered light is sampled
    from: for every viewer direction with a through part, that part and the table's
    transmittance add up to the plain BSDF's transmittance of the same XML (when only the
    straight-through patch was taken out, the peak's other patches were counted twice: +17 %
    on this fabric)."""
    write(apanel / "plain.rad", APANEL.replace("void aBSDF shade\n5 fabric.xml",
                                               "void BSDF shade\n6 0 fabric.xml"))
    mats = [next(iter(make_engine("embree", compile_scene([str(apanel / f)]),
                                  EngineSettings())._bsdfs.values()))
            for f in ("panel.rad", "plain.rad")]
    rng = np.random.default_rng(2)
    b = _unit(rng.normal(size=(2000, 3)))
    n = _unit(np.tile([0.0, -0.05, 1.0], (len(b), 1)))
    thru = mats[0].through(b, n)[0]
    has = thru > 0
    assert has.sum() > 200
    ratio = (mats[0].albedo(b, n)[1] + thru)[has] / mats[1].albedo(b, n)[1][has]
    assert ratio.mean() == pytest.approx(1.0, abs=0.05)
