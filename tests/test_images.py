"""Pictures reconstructed from lightfields agree with the lightfield's own metrics."""

import subprocess

import numpy as np
import pytest

from rtvcore.annual_glare import hourly_view_metrics
from rtvcore.engine import EngineSettings, make_engine
from rtvcore.glare import glare_from_picture, glare_metrics
from rtvcore.hdr import read_hdr
from rtvcore.images import false_colour, fisheye_luminance, write_fisheye
from rtvcore.lightfield import make_point_lightfield
from rtvcore.sampling import LightfieldSettings, sample_sky, sample_sun
from rtvcore.scene import compile_scene
from rtvcore.sky import build_sky
from rtvcore.wavelet_sampler import SamplerSettings
from rtvcore.weather import read_epw

from conftest import EPW_TMY3, write


@pytest.fixture(scope="module")
def room_lightfield(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("room")
    text = ("void plastic white\n0\n0\n5 .6 .6 .6 0 0\nvoid glass clear\n0\n0\n3 .96 .96 .96\n"
            "white polygon floor\n0\n0\n12 -20 -20 0 20 -20 0 20 20 0 -20 20 0\n"
            "white polygon wall\n0\n0\n12 -3 2 0 3 2 0 3 2 2.5 -3 2 2.5\n")
    scene = compile_scene([str(write(tmp / "room.rad", text))])
    eng = make_engine("embree", scene, EngineSettings(mf=2, bounces=1))
    sky = build_sky(read_epw(EPW_TMY3), 2, schedule={"kind": "all"})
    hour = int(np.argmax(sky.direct_normal * (sky.month == 3) * (sky.sun_azimuth > 150)))
    ls = LightfieldSettings(sky=SamplerSettings(16, 5, 1.0, 1), sun=SamplerSettings(8, 5, 1.0, 2),
                            ray_samples=8, sun_ray_samples=4)
    point = np.array([0.0, -1.0, 1.2])
    s = sample_sky(eng, point, ls)
    lf = make_point_lightfield("p", point, s)
    sun = int(sky.suns.hour_sun[hour])
    lf.suns[sun] = sample_sun(eng, point, sky.suns.directions[sun], s, ls)
    return lf, sky, hour, sun


def test_picture_metrics_match_the_lightfield(room_lightfield, tmp_path):
    lf, sky, hour, sun = room_lightfield
    vd, vu = np.array([0, 1.0, 0]), np.array([0, 0, 1.0])  # looking at the sunlit wall
    d, om, coef, sval = lf.view_sphere(sun)
    lum = coef @ sky.patch_luminance[hour].astype(np.float64) + sval * sky.direct_normal[hour]
    direct = hourly_view_metrics(d, om, lum[:, None], vd, vu)
    img, _ = fisheye_luminance(lf, sky, hour, vd, vu, size=800, sun_index=sun)
    write_fisheye(tmp_path / "v.hdr", img, vd, vu)
    false_colour(tmp_path / "v.png", img, "test")
    pic = read_hdr(tmp_path / "v.hdr")
    assert pic.view["type"] == "a" and np.allclose(pic.view["vd"], vd)
    from rtvcore.hdr import fisheye_directions
    pd_, pom = fisheye_directions(800, 800, pic.view)
    m = pom > 0
    per_pixel = glare_metrics(pd_[m], pom[m], pic.luminance[m], vd, vu, group=False)
    # the image resamples the same lightfield: Ev within 2 %, DGP within 0.02
    assert per_pixel.ev == pytest.approx(direct["ev"][0], rel=0.02)
    assert per_pixel.dgp == pytest.approx(direct["dgp"][0], abs=0.02)
    grouped = glare_from_picture(pic)
    assert grouped.ev == pytest.approx(per_pixel.ev, rel=1e-9)
    assert (tmp_path / "v.png").stat().st_size > 1000


def test_evalglare_reads_the_reconstructed_picture(room_lightfield, tmp_path):
    pytest.importorskip("pyradiance")
    from rtvcore.radfile import radiance_bin_env
    lf, sky, hour, sun = room_lightfield
    vd, vu = np.array([0, 1.0, 0]), np.array([0, 0, 1.0])
    img, _ = fisheye_luminance(lf, sky, hour, vd, vu, size=600, sun_index=sun)
    write_fisheye(tmp_path / "v.hdr", img, vd, vu)
    out = subprocess.run(["evalglare", "-b", "2000", str(tmp_path / "v.hdr")], capture_output=True,
                         text=True, env=radiance_bin_env(), timeout=120)
    assert out.returncode == 0, out.stderr
    vals = out.stdout.split(":")[-1].split()
    dgp_ref = float(vals[0])
    ours = glare_from_picture(read_hdr(tmp_path / "v.hdr"), 2000)
    assert ours.dgp == pytest.approx(dgp_ref, abs=0.01)


def test_picture_with_the_hours_own_sun_disc(room_lightfield, tmp_path):
    """Looking at the sun: the picture with the hour's own disc keeps the disc's illuminance
    (Ev within 2 % of the lightfield's metrics with the same disc) and its glare."""
    lf, sky, hour, sun = room_lightfield
    s = sky.sun_direction[hour].astype(np.float64)
    vd = s * np.array([1, 1, 0])
    vd /= np.linalg.norm(vd)
    vu = np.array([0, 0, 1.0])
    t, vis = 0.9, 0.5            # a half-visible disc behind 90 % transmission
    d, om, coef, sval = lf.view_sphere(sun, direct=False)
    lum = coef @ sky.patch_luminance[hour].astype(np.float64) + sval * sky.direct_normal[hour]
    from rtvcore.engine.base import SUN_SOLID_ANGLE
    disc = (s[None], np.array([vis * SUN_SOLID_ANGLE]),
            np.array([sky.direct_normal[hour] * t / SUN_SOLID_ANGLE]))
    ref = hourly_view_metrics(d, om, lum[:, None], vd, vu, disc=disc)
    img, _ = fisheye_luminance(lf, sky, hour, vd, vu, size=800, sun_index=sun, disc=(t, vis))
    write_fisheye(tmp_path / "s.hdr", img, vd, vu)
    pic = read_hdr(tmp_path / "s.hdr")
    ours = glare_from_picture(pic, 2000)
    assert ours.ev == pytest.approx(ref["ev"][0], rel=0.02)
    e_disc = sky.direct_normal[hour] * t * vis * float(s @ vd)
    assert e_disc > 0.3 * ref["ev"][0]          # the disc matters in this view
    assert ours.dgp == pytest.approx(ref["dgp"][0], abs=0.03)
