"""EN 17037 exposure to sunlight against the geometry done by hand: the box room's south window
(a thin wall, then 0.4 m reveals round the opening), the sun path of the day from NREL SPA."""

import numpy as np
import pytest
import yaml

from rtvcore.engine import EngineSpec
from rtvcore.errors import ConfigError
from rtvcore.scene.model import WindowGroup, compile_scene
from rtvcore.scene.points import GridSpec, Views, make_grids, write_points
from rtvcore.settings.config import validate_config
from rtvcore.settings.jobs import SunlightJob
from rtvcore.settings.study import SunlightSettings
from rtvcore.sky.solar import sun_path
from rtvcore.sky.weather import read_epw
from rtvcore.steps.sunlight import run_sunlight_exposure
from rtvcore.validation.box_room import BOX_ROOM

from conftest import EPW_TMY3, REPO, write

#: the window of BOX_ROOM: x from 0.5 to 4.5 m, z from 0.8 to 2.4 m in the plane y = 0
X0, X1, Z0, Z1 = 0.5, 4.5, 0.8, 2.4
DEPTH = 0.4
REVEALS = (f"wall polygon jamb_w\n0\n0\n12 {X0} 0 {Z0} {X0} -{DEPTH} {Z0} {X0} -{DEPTH} {Z1} {X0} 0 {Z1}\n"
           f"wall polygon jamb_e\n0\n0\n12 {X1} 0 {Z0} {X1} 0 {Z1} {X1} -{DEPTH} {Z1} {X1} -{DEPTH} {Z0}\n"
           f"wall polygon soffit\n0\n0\n12 {X0} 0 {Z1} {X0} -{DEPTH} {Z1} {X1} -{DEPTH} {Z1} {X1} 0 {Z1}\n"
           f"wall polygon sill_out\n0\n0\n12 {X0} 0 {Z0} {X1} 0 {Z0} {X1} -{DEPTH} {Z0} {X0} -{DEPTH} {Z0}\n")


def _by_hand(month, day, gamma, depth):
    """Minutes the sun is above gamma and a ray from the reference point (the window's middle,
    1.2 m high, 1 cm inside) leaves the opening's outer face inside the opening [h]."""
    w = read_epw(EPW_TMY3)
    clock, pos = sun_path(month, day, w.latitude, w.longitude, w.timezone, w.elevation)
    s = pos.directions(0.0)
    p = np.array([2.5, 0.01, 1.2])
    out = s[:, 1] < 0
    t = (p[1] + depth) / np.where(out, -s[:, 1], 1.0)         # to the plane y = -depth
    x, z = p[0] + t * s[:, 0], p[2] + t * s[:, 2]
    seen = out & (pos.altitude >= gamma) & (x > X0) & (x < X1) & (z > Z0) & (z < Z1)
    return seen.sum() / 60.0, clock, pos


@pytest.fixture(scope="module")
def points(tmp_path_factory):
    d = tmp_path_factory.mktemp("sun")
    path = d / "points.h5"
    write_points(path, make_grids([GridSpec("room", floor=((0, 0), (5, 0), (5, 10), (0, 10)))]),
                 Views())
    return path


@pytest.mark.parametrize("depth", [0.0, DEPTH])
@pytest.mark.parametrize("month, day, gamma", [(3, 21, 10.0), (2, 1, 15.0)])
def test_sun_hours_at_the_window_are_the_geometry_by_hand(tmp_path, points, depth, month, day, gamma):
    rad = write(tmp_path / "room.rad", BOX_ROOM + (REVEALS if depth else ""))
    group = WindowGroup("south", ("pane",))
    scene = tmp_path / "scene.h5"
    compile_scene([str(rad)], window_groups=[group]).write(scene)
    job = SunlightJob(EngineSpec(window_groups=(("pane",),)), (group,), str(EPW_TMY3), 0.0,
                      SunlightSettings(month, day, gamma))
    out = tmp_path / "sun.csv"
    row, = run_sunlight_exposure(job, scene, points, out)
    hours, _, _ = _by_hand(month, day, gamma, depth)
    assert (row["x"], row["y"], row["z"]) == pytest.approx((2.5, 0.01, 1.2))
    # the disc's edge at the opening's edge: within a few minutes of the centre's count
    assert row["sun_hours"] == pytest.approx(hours, abs=4 / 60)
    assert hours > (1.5 if depth else 4.0)       # the cases mean something
    if depth and month == 3:      # the reveals cut the equinox's morning and evening sun (not 1 Feb's)
        assert hours < _by_hand(month, day, gamma, 0.0)[0] - 0.5
    level = "high" if hours >= 4 else "medium" if hours >= 3 else "minimum" if hours >= 1.5 else "none"
    assert row["en17037_sunlight_level"] == level
    assert out.read_text().splitlines()[0].startswith("group,window,x,y,z,date,min_altitude,sun_hours")


def test_the_day_is_on_the_sites_clock():
    """Solar noon of 21 March at 74.6 W in UTC-5: 12:00, 1.6 min earlier for the site east of
    its zone's meridian (75 W), 7.4 min later for the equation of time (-7.4 min then)."""
    w = read_epw(EPW_TMY3)
    clock, pos = sun_path(3, 21, w.latitude, w.longitude, w.timezone, w.elevation)
    noon = clock[np.argmax(pos.altitude)]
    assert noon == pytest.approx(12 + (7.4 - 1.6) / 60, abs=1.5 / 60)
    # the day above 10 deg, as the spherical triangle gives it at the equinox (SPA's refraction
    # and the day's declination within a few minutes)
    phi = np.radians(w.latitude)
    h = np.degrees(np.arccos(np.sin(np.radians(10.0)) / np.cos(phi))) / 15
    assert (pos.altitude >= 10).sum() / 60 == pytest.approx(2 * h, abs=6 / 60)


def test_the_assessment_day_and_the_windows_are_checked():
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    cfg.setdefault("outputs", {})["sunlight_exposure"] = {"date": "04-01", "min_altitude": 10}
    with pytest.raises(ConfigError, match=r"config.outputs.sunlight_exposure.date: '04-01' is not a "
                                          r"day EN 17037 assesses; allowed: 02-01 to 03-21"):
        validate_config(cfg)
    cfg["outputs"]["sunlight_exposure"] = {"date": "03-21"}
    with pytest.raises(ConfigError, match="min_altitude"):
        validate_config(cfg)
    cfg["outputs"]["sunlight_exposure"] = {"date": "03-21", "min_altitude": 10}
    cfg["window_groups"] = []
    with pytest.raises(ConfigError, match="assessed at the windows of the window groups"):
        validate_config(cfg)
