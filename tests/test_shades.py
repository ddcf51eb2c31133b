"""Closed shades per window group: each group's glazing becomes its own shade, with its own
``shade_transmittance`` (not one value for every group)."""

import numpy as np
import pytest

from conftest import REPO


@pytest.fixture(scope="module")
def engine(office_scene):
    from rtvcore.engine import EngineSettings
    from rtvcore.engine.embree import EmbreeEngine
    eng = EmbreeEngine(office_scene, EngineSettings(bounces=1, sensor_samples=512, seed=3))
    eng.set_window_groups([["glass_south"], ["glass_west"]])
    return eng


def test_each_group_gets_its_own_shade(engine):
    closed = engine.with_closed_shades([0.05, 0.5])
    for g, t in enumerate((0.05, 0.5)):
        tris = engine.tri_group == g
        assert tris.any()
        assert np.allclose(closed._lobes["td"][tris], t) and np.allclose(closed._lobes["rd"][tris], 0.4)
    # one value still closes every group alike; a wrong count is refused
    same = engine.with_closed_shades(0.05)
    assert np.allclose(same._lobes["td"][engine.tri_group >= 0], 0.05)
    with pytest.raises(ValueError, match="3 transmittance values for 2 window groups"):
        engine.with_closed_shades([0.1, 0.2, 0.3])


def test_a_group_shade_changes_only_the_light_through_that_group(engine):
    from rtvcore.sky.skypatches import sky_patches
    pos = np.array([[3.0, 1.5, 0.76], [1.5, 4.0, 0.76]])   # by the south window, by the west window
    nrm = np.tile([0.0, 0.0, 1.0], (2, 1))
    lum = np.ones(sky_patches(engine.settings.mf).n)          # uniform sky
    base = engine.with_closed_shades([0.05, 0.05]).sensor_sky_coefficients_by_group(pos, nrm) @ lum
    south = engine.with_closed_shades([0.5, 0.05]).sensor_sky_coefficients_by_group(pos, nrm) @ lum
    # (point, group): ten times the transmittance, about ten times the light through the south
    # shades (the shades' own inter-reflections aside), the west part as it was (same paths)
    ratio = south[:, 0] / base[:, 0]
    assert np.all((ratio > 6) & (ratio < 12)), ratio
    assert np.allclose(south[:, 1], base[:, 1], rtol=0.15)


def test_radiance_engine_keeps_a_shade_per_group():
    pytest.importorskip("pyradiance")
    from rtvcore.engine.radiance import RadianceEngine
    eng = RadianceEngine([str(REPO / "config" / "scene" / "office.rad")])
    assert eng.shade is None
    early = eng.with_closed_shades(0.1)          # groups may be set after closing
    eng.set_window_groups([["glass_south"], ["glass_west"]])
    closed = eng.with_closed_shades([0.05, 0.3])
    assert closed.shade == [(0.05, 0.4), (0.3, 0.4)]
    early.set_window_groups([["glass_south"], ["glass_west"]])
    assert early.shade == [(0.1, 0.4), (0.1, 0.4)]
    # the scene variant writes each group's own shade material
    text = "".join(open(f).read() for f in closed._variant(None).files)
    assert "void trans glass_south\n0\n0\n7 0.45 0.45 0.45 0 0 0.111111 0" in text
    assert "void trans glass_west\n0\n0\n7 0.7 0.7 0.7 0 0 0.428571 0" in text
