import numpy as np
import pytest

from rtvcore.glare import glare_from_picture, glare_metrics, position_index
from rtvcore.hdr import Picture, fisheye_directions, parse_view, read_hdr, write_hdr

from conftest import SHARED

EVALGLARE = SHARED / "reference" / "evalglare"


@pytest.fixture(scope="module")
def testimage():
    if not (EVALGLARE / "testimage.hdr").is_file():
        pytest.skip("shared evalglare reference not available")
    return read_hdr(EVALGLARE / "testimage.hdr")


def evalglare_line(name):
    last = (EVALGLARE / name).read_text().strip().splitlines()[-1]
    keys, vals = last.split(":", 1)
    return dict(zip(keys.split(","), (float(v) for v in vals.split())))


def test_evalglare_test_image_fixed_threshold(testimage):
    ref = evalglare_line("out_b2000_d.txt")  # evalglare -b 2000 -d
    r = glare_from_picture(testimage, 2000)
    assert r.ev == pytest.approx(ref["E_v"], rel=1e-4)
    assert r.dgp == pytest.approx(ref["dgp"], abs=0.005)
    assert r.ugr == pytest.approx(ref["ugr"], abs=0.3)


def test_evalglare_test_image_relative_threshold(testimage):
    ref = evalglare_line("out_b5_d.txt")  # -b 5: five times the mean luminance
    r = glare_from_picture(testimage, 5)
    assert r.dgp == pytest.approx(ref["dgp"], abs=0.005)
    assert r.ugr == pytest.approx(ref["ugr"], abs=0.3)


def disc_picture(offset_deg, axis, size=2000, ls=20000.0, lb=500.0, radius_deg=2.0):
    view = parse_view("-vta -vv 180 -vh 180 -vd 0 1 0 -vu 0 0 1")
    d, om = fisheye_directions(size, size, view)
    a = np.radians(offset_deg)
    centre = {"side": [np.sin(a), np.cos(a), 0], "up": [0, np.cos(a), np.sin(a)],
              "down": [0, np.cos(a), -np.sin(a)]}[axis]
    lum = np.where(d @ np.array(centre) >= np.cos(np.radians(radius_deg)), ls, lb)
    lum[om == 0] = 0
    rgb = np.repeat((lum / 179.0)[..., None], 3, axis=2).astype(np.float32)
    return Picture(rgb, view), np.array(centre)


@pytest.mark.parametrize("offset, axis", [(0, "side"), (30, "side"), (30, "up"), (30, "down")])
def test_disc_on_uniform_background_analytic(offset, axis):
    pic, centre = disc_picture(offset, axis)
    r = glare_from_picture(pic, 2000)
    omega = 2 * np.pi * (1 - np.cos(np.radians(2.0)))
    cos = centre @ np.array([0, 1.0, 0])
    ev = np.pi * 500 + (20000 - 500) * omega * cos
    p = position_index(centre[None], [0, 1, 0], [0, 0, 1])[0]
    s = 20000 ** 2 * omega / p ** 2
    dgp = 5.87e-5 * ev + 0.092 * np.log10(1 + s / ev ** 1.87) + 0.159
    ugr = 8 * np.log10(0.25 / ((ev - 20000 * omega * cos) / np.pi) * s)
    assert r.ev == pytest.approx(ev, rel=0.005)
    assert r.dgp == pytest.approx(dgp, abs=0.002)
    assert r.ugr == pytest.approx(ugr, abs=0.1)
    if offset == 0:  # FACTS.md's published synthetic values
        assert r.ev == pytest.approx(1645.4, rel=0.005)
        assert r.dgp == pytest.approx(0.2919, abs=0.002) and r.ugr == pytest.approx(23.08, abs=0.1)


def test_position_index_continuity_and_cap():
    vd, vu = [0, 1, 0], [0, 0, 1]
    # at the side (tau = 90) the Guth and Iwata forms meet
    a = np.radians(40)
    above = np.array([[np.sin(a), np.cos(a), 1e-6]])
    below = np.array([[np.sin(a), np.cos(a), -1e-6]])
    assert position_index(above, vd, vu)[0] == pytest.approx(position_index(below, vd, vu)[0], rel=1e-3)
    assert position_index(np.array([[0, 1.0, 0]]), vd, vu)[0] == pytest.approx(1.0)
    assert position_index(np.array([[0, 0.05, 0.9987]]), vd, vu)[0] == 16.0


def test_undefined_and_extreme_views():
    d = np.random.default_rng(0).normal(size=(5000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    om = np.full(5000, 4 * np.pi / 5000)
    black = glare_metrics(d, om, np.zeros(5000), [0, 1, 0], [0, 0, 1])
    assert black.ev == 0 and np.isnan(black.dgp) and np.isnan(black.ugr)
    dim = glare_metrics(d, om, np.full(5000, 100.0), [0, 1, 0], [0, 0, 1])
    assert np.isnan(dim.ugr) and dim.n_sources == 0  # no glare source: UGR undefined
    assert dim.dgp == pytest.approx(5.87e-5 * dim.ev + 0.159)
    sun = np.full(5000, 100.0)
    sun[np.argmax(d @ np.array([0, 1.0, 0]))] = 1e9  # a 10^9 cd/m2 sun in view
    hot = glare_metrics(d, om, sun, [0, 1, 0], [0, 0, 1])
    assert np.isfinite(hot.ev) and hot.dgp == 1.0 and np.isfinite(hot.ugr)
    low = glare_metrics(d, om, np.full(5000, 100.0), [0, 1, 0], [0, 0, 1], low_light=True)
    assert low.dgp < dim.dgp


def test_hdr_round_trip(tmp_path):
    pic, _ = disc_picture(0, "side", size=200)
    write_hdr(tmp_path / "x.hdr", pic.rgb, "-vta -vv 180 -vh 180 -vd 0 1 0 -vu 0 0 1")
    back = read_hdr(tmp_path / "x.hdr")
    assert np.allclose(back.luminance, pic.luminance, rtol=0.01)
    assert back.view["vv"] == 180 and np.allclose(back.view["vd"], [0, 1, 0])


def test_full_sphere_fisheye_covers_4pi():
    view = parse_view("-vta -vv 360 -vh 360 -vd 0 1 0 -vu 0 0 1")
    d, om = fisheye_directions(1200, 1200, view)
    assert om.sum() == pytest.approx(4 * np.pi, rel=2e-3)
    assert np.allclose(np.linalg.norm(d[om > 0], axis=1), 1)


def test_task_area_threshold():
    # a bright task area raises a relative threshold: a 3000 cd/m2 patch outside it is no source
    pic, centre = disc_picture(0, "side", size=600, ls=20000.0, lb=500.0, radius_deg=10.0)
    view_thr = glare_from_picture(pic, 5)            # 5 x view mean (~ 5 x 600): the disc is a source
    from rtvcore.hdr import fisheye_directions as fd
    d, om = fd(600, 600, pic.view)
    m = om > 0
    task = glare_metrics(d[m], om[m], pic.luminance[m], [0, 1, 0], [0, 0, 1], threshold=5,
                         task_angle=5.0)              # 5 x the disc's own luminance: nothing above
    assert view_thr.n_sources == 1 and task.n_sources == 0 and np.isnan(task.ugr)
