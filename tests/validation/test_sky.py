import json
import subprocess

import numpy as np
import pytest

from rtvcore.errors import InputError
from rtvcore.sky.perez import patch_luminance, sky_conditions
from rtvcore.sky.radmatrix import read_matrix, rgb_to_luminance, write_matrix
from rtvcore.sky.schedule import analysis_mask
from rtvcore.sky.annual import AnnualSky, build_sky
from rtvcore.sky.schedule import AnalysisSchedule
from rtvcore.sky.skypatches import sky_patches
from rtvcore.sky.solar import direction_from_angles, solar_position
from rtvcore.sky.weather import read_epw

from conftest import EPW_PVGIS, EPW_TMY3
from helpers_epw import DEW, DHI, DNI, epw_lines, set_field, set_location, write_epw

pyradiance = pytest.importorskip("pyradiance")


def radiance_env():
    from rtvcore.scene.radfile import radiance_bin_env
    return radiance_bin_env()


@pytest.fixture(scope="module")
def tmy3():
    return read_epw(EPW_TMY3)


def test_spa_test_vector():
    # Reda & Andreas (2004): 2003-10-17 12:30:30 UTC-7 -> zenith 50.111622, azimuth 194.340241
    hour_ending = 12 + 30.5 / 60 + 0.5  # mid-hour 12:30:30
    pos = solar_position([10], [17], [hour_ending], 39.742476, -105.1786, -7, 1830.14,
                         year=2003, pressure=82000.0, temperature=11.0)
    assert 90 - pos.altitude[0] == pytest.approx(50.111622, abs=1e-5)
    assert pos.azimuth[0] == pytest.approx(194.340241, abs=1e-5)


@pytest.mark.parametrize("mf, n", [(1, 145), (2, 577), (4, 2305), (6, 5185)])
def test_patch_counts_and_solid_angles(mf, n):
    p = sky_patches(mf)
    assert p.n == n + 1
    assert p.solid_angle[1:].sum() == pytest.approx(2 * np.pi, rel=1e-12)
    d = p.directions()
    assert np.array_equal(p.index(d), np.arange(p.n))
    # patch 1 is due north on the horizon row, patch 2 is east of it
    assert d[1][1] > 0.9 and abs(d[1][0]) < 1e-12 and d[2][0] > 0


def test_tregenza_cosine_sum_matches_facts():
    p = sky_patches(1)
    assert (p.solid_angle[1:] * np.sin(p.altitude[1:])).sum() == pytest.approx(3.15880, abs=1e-5)


def test_north_rotation_turns_the_sun():
    # north 90 deg counter-clockwise from +Y: true north is model -X, true east is model +Y
    d = direction_from_angles([0, 0], [0, 90], north_rotation=90)
    assert np.allclose(d, [[-1, 0, 0], [0, 1, 0]], atol=1e-12)


def gendaymtx(epw, mf, tmp_path):
    out = tmp_path / f"g{mf}.smx"
    with open(out, "wb") as f:
        subprocess.run(["gendaymtx", "-m", str(mf), "-s", "-of", str(epw)], stdout=f,
                       stderr=subprocess.DEVNULL, env=radiance_env(), check=True)
    return rgb_to_luminance(read_matrix(out)).T  # hours x patches


@pytest.mark.parametrize("mf", [1, 2])
def test_against_gendaymtx(tmy3, mf, tmp_path):
    ref = gendaymtx(EPW_TMY3, mf, tmp_path)
    sky = build_sky(tmy3, mf, 0.2, dew_point_hours=3, schedule=AnalysisSchedule("all"))
    ours = sky.patch_luminance.astype(np.float64)
    assert ours.shape == ref.shape
    p = sky_patches(mf)
    w = p.solid_angle[1:] * np.sin(p.altitude[1:])
    e_ref, e_ours = ref[:, 1:] @ w, ours[:, 1:] @ w
    meaningful = tmy3.dhi > 50  # W/m2: hours with meaningful diffuse light
    rel = e_ours[meaningful] / e_ref[meaningful] - 1
    # horizontal illuminance from the two matrices: 95 % of hours within 1 %, median within 0.2 %
    assert np.mean(np.abs(rel) < 0.01) > 0.95
    assert abs(np.median(rel)) < 0.002
    # patch luminances: median relative difference under 1 %, 90th percentile under 5 %
    # (the residue is the sun position: SPA against Radiance's sun.c, up to 1.2 deg)
    pl = np.abs(ours[meaningful, 1:] / ref[meaningful, 1:] - 1)
    assert np.median(pl) < 0.01 and np.percentile(pl, 90) < 0.05
    # ground luminance
    g = ours[meaningful, 0] / ref[meaningful, 0] - 1
    assert abs(np.median(g)) < 0.005
    # night hours are zero in both
    night = (tmy3.dni + tmy3.dhi) <= 1e-4
    assert np.all(ours[night] == 0) and np.all(ref[night] == 0)


def test_horizontal_diffuse_against_epw_illuminance(tmy3):
    sky = build_sky(tmy3, 1, schedule=AnalysisSchedule("all"))
    p = sky_patches(1)
    e = sky.patch_luminance[:, 1:].astype(np.float64) @ (p.solid_angle[1:] * np.sin(p.altitude[1:]))
    ok = (tmy3.dhi > 50) & np.isfinite(tmy3.dhi_illum)
    ratio = e[ok] / tmy3.dhi_illum[ok]
    # the matrix integrates exactly to the Perez 1990 diffuse illuminance; TMY3's own column
    # (also modelled, with other inputs) is about 5 % lower: median 1.050, 5-95 % 0.98-1.21
    assert np.median(ratio) == pytest.approx(1.05, abs=0.01)
    assert np.allclose(e, sky.diffuse_horizontal, rtol=1e-4, atol=1e-3)
    pv = read_epw(EPW_PVGIS)
    assert np.isnan(pv.dhi_illum).all()  # PVGIS files carry no illuminance (999999)


def test_lm83_schedule_counts_and_boundaries(tmy3):
    m = analysis_mask(tmy3.month, tmy3.day, tmy3.hour, AnalysisSchedule("lm83", "standard"))
    assert m.sum() == 3650
    day = (tmy3.month == 1) & (tmy3.day == 1)
    assert tmy3.hour[day & m].tolist() == list(range(9, 19))  # 08:00-09:00 ... 17:00-18:00
    dst = analysis_mask(tmy3.month, tmy3.day, tmy3.hour, AnalysisSchedule("lm83", "dst_us"))
    assert dst.sum() == 3650
    july = (tmy3.month == 7) & (tmy3.day == 1)
    assert tmy3.hour[july & dst].tolist() == list(range(8, 18))  # clock 08:00 = standard 07:00
    assert analysis_mask(tmy3.month, tmy3.day, tmy3.hour, AnalysisSchedule("all")).sum() == 8760
    custom = analysis_mask(tmy3.month, tmy3.day, tmy3.hour,
                           AnalysisSchedule("hours", start_hour=9, end_hour=17, months=(6, 7)))
    assert custom.sum() == 8 * 61


def test_representative_suns(tmy3):
    sky = build_sky(tmy3, 1, sun_spacing=5.0)
    s = sky.suns
    assert np.all(s.directions[:, 2] > 0)  # never below the horizon
    has_sun = sky.direct_normal > 0
    assert np.all(s.hour_sun[has_sun] >= 0) and np.all(s.hour_sun[~has_sun] == -1)
    emax, emean = s.error_stats()
    assert emax <= 5.0 / np.sqrt(2) + 0.2 and emean < 2.0
    assert s.hours_per_sun.sum() == has_sun.sum()
    fine = build_sky(tmy3, 1, sun_spacing=2.0).suns
    assert fine.n > s.n and fine.error_stats()[0] < emax


def test_hdf5_round_trip_and_smx_with_dctimestep(tmy3, tmp_path):
    sky = build_sky(tmy3, 1, sun_spacing=5.0, chunk_hours=1000)
    sky.write(tmp_path / "sky.h5")
    back = AnnualSky.read(tmp_path / "sky.h5")
    assert np.array_equal(back.patch_luminance, sky.patch_luminance)
    assert back.analysis.sum() == 3650 and len(back.chunk_bounds) == 4
    assert back.chunk_bounds[-1][1] == 3650
    assert json.loads(back.attrs["repairs"]) == []
    # the sun steps' read: the hours and suns as they are, no luminances to multiply by mistake
    suns_only = AnnualSky.read(tmp_path / "sky.h5", luminance=False)
    assert np.array_equal(suns_only.suns.hour_sun, back.suns.hour_sun)
    assert np.array_equal(suns_only.direct_normal, back.direct_normal)
    with pytest.raises(InputError, match="read without its patch luminances"):
        suns_only.sky_product(np.ones((2, sky.patch_luminance.shape[1])), [9])
    sky.write_smx(tmp_path / "sky.smx")
    # a "sensor" whose coefficients are Omega_p sin(alt_p): dctimestep gives horizontal diffuse
    p = sky_patches(1)
    dc = np.zeros((1, p.n, 3))
    dc[0, 1:, :] = (p.solid_angle[1:] * np.sin(p.altitude[1:]))[:, None]
    write_matrix(tmp_path / "dc.mtx", dc)
    out = subprocess.run(["dctimestep", str(tmp_path / "dc.mtx"), str(tmp_path / "sky.smx")],
                         capture_output=True, env=radiance_env(), check=True).stdout
    vals = np.array(out.decode().split()[-3 * 8760:], dtype=float).reshape(8760, 3)
    e = rgb_to_luminance(vals)
    assert np.allclose(e, sky.diffuse_horizontal, rtol=2e-3, atol=0.5)
    # with the sun in its patch, the horizontal global illuminance is conserved
    sky.write_smx(tmp_path / "sun.smx", with_sun=True)
    m = rgb_to_luminance(read_matrix(tmp_path / "sun.smx")).T
    direct = (m - sky.patch_luminance)[:, 1:] * p.solid_angle[1:]
    assert np.allclose(direct.sum(1), sky.direct_normal, rtol=1e-4, atol=1e-2)


# ---- extremes --------------------------------------------------------------

def one_hour(dni, dhi, altitude, azimuth=180.0, dew=11.0, mf=2):
    cond = sky_conditions([dni], [dhi], [altitude], [172], [dew])
    p = sky_patches(mf)
    lum = patch_luminance(cond, [azimuth], p, 0.2, [altitude])
    e = lum[0, 1:].astype(np.float64) @ (p.solid_angle[1:] * np.sin(p.altitude[1:]))
    return cond, lum, e


@pytest.mark.parametrize("altitude", [0.5, 2.0, 45.0, 89.9, 90.0, -1.0])
@pytest.mark.parametrize("dni, dhi", [(800, 60), (0, 300), (50, 5), (900, 0.5)])
def test_extreme_sun_positions_are_finite_and_conserve_diffuse(altitude, dni, dhi):
    cond, lum, e = one_hour(dni, dhi, altitude)
    assert np.all(np.isfinite(lum)) and lum.min() >= 0
    assert e == pytest.approx(cond.diffuse_illuminance[0], rel=1e-5)
    assert np.isfinite(cond.direct_illuminance[0]) and cond.direct_illuminance[0] >= 0


def test_night_and_sun_only_hours():
    cond, lum, e = one_hour(0, 0, -20)
    assert not cond.valid[0] and lum.max() == 0
    cond, lum, e = one_hour(500, 0, 30)  # beam without diffuse: black sky, lit ground
    assert e == 0 and lum[0, 0] > 0


def synthetic_year(tmp_path, name, lat, lon, tz, dni, dhi):
    lines = set_location(epw_lines(), lat, lon, tz)
    out = lines[:8]
    for i, line in enumerate(lines[8:]):
        hour = i % 24 + 1
        day = 6 <= hour <= 18
        line = set_field(line, DNI, dni if day else 0)
        out.append(set_field(line, DHI, dhi if day else 0))
    return write_epw(tmp_path / name, out)


@pytest.mark.parametrize("name, lat, lon, tz, dni, dhi", [
    ("tromso.epw", 69.65, 18.96, 1, 600, 80),       # polar: midnight sun, polar night
    ("overcast.epw", 40.0, -74.6, -5, 0, 250),
    ("clear.epw", 40.0, -74.6, -5, 900, 40),
])
def test_synthetic_years_are_finite(tmp_path, name, lat, lon, tz, dni, dhi):
    w = read_epw(synthetic_year(tmp_path, name, lat, lon, tz, dni, dhi))
    sky = build_sky(w, 1, sun_spacing=5.0)
    assert np.all(np.isfinite(sky.patch_luminance)) and sky.patch_luminance.min() >= 0
    assert np.all(sky.suns.directions[:, 2] > 0)
    assert np.all(np.isfinite(sky.direct_normal)) and np.all(sky.direct_normal[sky.sun_altitude <= 0] == 0)
    p = sky_patches(1)
    e = sky.patch_luminance[:, 1:].astype(np.float64) @ (p.solid_angle[1:] * np.sin(p.altitude[1:]))
    assert np.allclose(e, sky.diffuse_horizontal, rtol=1e-4, atol=1e-3)
    if name == "tromso.epw":
        # December: the sun never rises, so no representative sun serves a December hour
        dec = sky.month == 12
        assert np.all(sky.sun_altitude[dec] < 0) and np.all(sky.suns.hour_sun[dec] == -1)


# ---- bad weather files -------------------------------------------------------

def test_truncated_file(tmp_path):
    lines = epw_lines()[:8 + 5000]
    with pytest.raises(InputError, match=r"got 5000 \(truncated file\?\)"):
        read_epw(write_epw(tmp_path / "t.epw", lines))


def test_wrong_field_count_names_line(tmp_path):
    lines = epw_lines()
    lines[100] = ",".join(lines[100].split(",")[:30])
    with pytest.raises(InputError, match=r"t.epw:101: expected 35 comma-separated fields, got 30"):
        read_epw(write_epw(tmp_path / "t.epw", lines))


@pytest.mark.parametrize("value, text", [(9999, "missing"), ("nan", "missing"), (-50, "out of range"),
                                         (2500, "out of range")])
def test_bad_irradiance_names_line(tmp_path, value, text):
    lines = epw_lines()
    lines[8 + 4000] = set_field(lines[8 + 4000], DNI, value)
    with pytest.raises(InputError, match=rf"b.epw:4009: direct normal irradiance .* is {text}"):
        read_epw(write_epw(tmp_path / "b.epw", lines))


def test_repairs_are_recorded(tmp_path):
    lines = epw_lines()
    lines[8 + 10] = set_field(lines[8 + 10], DHI, -0.4)
    lines[8 + 11] = set_field(lines[8 + 11], DEW, 99.9)
    w = read_epw(write_epw(tmp_path / "r.epw", lines))
    assert w.dhi[10] == 0 and w.dew_point[11] == 11.0
    assert any("set to 0" in r for r in w.repairs) and any("dew point" in r for r in w.repairs)


def test_leap_year_file_drops_feb_29(tmp_path):
    lines = epw_lines()
    feb28 = [l for l in lines[8:] if l.split(",")[1:3] == ["2", "28"]]
    feb29 = [set_field(l, 2, 29) for l in feb28]
    i = 8 + 59 * 24
    leap = lines[:i] + feb29 + lines[i:]
    w = read_epw(write_epw(tmp_path / "leap.epw", leap))
    assert w.n_hours == 8760 and not ((w.month == 2) & (w.day == 29)).any()
    assert any("29 February dropped" in r for r in w.repairs)


def test_not_an_epw(tmp_path):
    with pytest.raises(InputError, match="first line must start with 'LOCATION'"):
        read_epw(write_epw(tmp_path / "x.epw", ["hello", "world"]))
    with pytest.raises(InputError, match="weather file not found"):
        read_epw(tmp_path / "none.epw")


def test_sun_hours_and_sky_product(tmy3):
    """One test of "hours with sun" (the representative suns map exactly those hours), and the
    sky product against a loop over hours."""
    sky = build_sky(tmy3, 1, sun_spacing=5.0)
    has = sky.sun_hours()
    assert has.dtype == bool and has.shape == (sky.n_hours,)
    assert np.array_equal(has, sky.suns.hour_sun >= 0)
    assert not np.any(has & (sky.sun_altitude <= 0)) and np.all(sky.direct_normal[has] > 0)
    hrs = sky.analysis_hours
    assert np.array_equal(sky.sun_hours(hrs), has[hrs])
    rng = np.random.default_rng(4)
    c = rng.random((5, sky.patch_luminance.shape[1]))
    e = sky.sky_product(c, hrs[:50])
    assert e.shape == (5, 50) and e.dtype == np.float64
    for i, h in enumerate(hrs[:50]):
        np.testing.assert_allclose(e[:, i], sky.sky_product(c, h), rtol=1e-12)
        np.testing.assert_allclose(e[:, i], (c * sky.patch_luminance[h]).sum(axis=1), rtol=1e-9)


def test_a_bad_irradiance_reads_as_a_number_with_its_unit_and_line(tmp_path):
    """A negative DNI names the file, the line and the value as a user writes it (no numpy
    repr such as np.float64(-50.0))."""
    from conftest import EPW_TMY3
    from rtvcore.sky.weather import read_epw
    lines = EPW_TMY3.read_text().splitlines()
    cells = lines[20].split(",")
    cells[14] = "-50"                      # direct normal irradiance [W/m2], EPW field 15
    lines[20] = ",".join(cells)
    bad = tmp_path / "bad.epw"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError) as err:
        read_epw(bad)
    text = str(err.value)
    assert "bad.epw:21" in text and "-50 W/m2 is out of range" in text and "np." not in text
