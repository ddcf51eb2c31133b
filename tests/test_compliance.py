"""LEED v4.1 option 1 and EN 17037 daylight provision at their boundary values."""

import numpy as np
import pytest

from rtvcore.metrics.compliance import (daylight_hours, en17037_hours_meeting, en17037_level,
                                leed_ase_justification, leed_option_one, leed_sda_points)


@pytest.mark.parametrize("sda,points", [(0.3999, 0), (0.40, 1), (2 / 5, 1), (0.5499, 1), (0.55, 2),
                                        (11 / 20, 2), (0.7499, 2), (0.75, 3), (3 / 4, 3), (1.0, 3),
                                        (0.0, 0)])
def test_leed_points_at_40_55_75_percent_inclusive(sda, points):
    assert leed_sda_points(sda) == points


def test_leed_average_is_weighted_and_extra_point_needs_every_space_at_55():
    # two spaces: 100 points at 60 %, 100 at 50 % -> average 55 % -> 2 points; one space < 55 %
    r = leed_option_one([0.60, 0.50], [100, 100], [0.0, 0.0])
    assert r["average_sda"] == pytest.approx(0.55) and r["sda_points"] == 2
    assert not r["every_space_55"] and r["points"] == 2
    # weights matter: 300 points at 50 %, 100 at 90 % -> 60 %
    assert leed_option_one([0.5, 0.9], [300, 100], [0, 0])["average_sda"] == pytest.approx(0.6)
    # both exactly 55 %: extra point -> 3
    r = leed_option_one([0.55, 0.55], [10, 30], [0, 0])
    assert r["every_space_55"] and r["sda_points"] == 2 and r["points"] == 3 and not r["exemplary"]
    # at 3 points the extra point is exemplary performance, the credit stays at 3
    r = leed_option_one([0.80, 0.76], [1, 1], [0, 0])
    assert r["points"] == 3 and r["exemplary"]


def test_ase_justification_strictly_above_ten_percent():
    assert leed_ase_justification([0.10, 0.1000001, 0.0999, 1 / 10, 0.5]).tolist() == \
        [False, True, False, False, True]
    r = leed_option_one([0.6, 0.6], [1, 1], [0.10, 0.11])
    assert r["justification"].tolist() == [False, True]


def test_daylight_hours_are_the_4380_highest_diffuse_hours():
    rng = np.random.default_rng(1)
    dhi = rng.uniform(0, 400, 8760)
    dhi[:4000] = 0.0
    m = daylight_hours(dhi)
    assert m.sum() == 4380
    assert dhi[m].min() >= dhi[~m].max()
    # ties at the cut: earlier hours first
    m = daylight_hours(np.ones(10), n=4)
    assert m.tolist() == [True] * 4 + [False] * 6


def test_en17037_hour_meets_when_half_and_95_percent_of_the_plane_reach_inclusive():
    # 20 points, 1 hour: exactly 10 points at exactly 300 lx -> 50 % of the plane: meets
    e = np.zeros((20, 3))
    e[:10, 0] = 300.0
    e[:9, 1] = 300.0            # 45 %: does not
    e[:10, 2] = 299.99          # below the threshold: does not
    assert en17037_hours_meeting(e, 300.0, 0.5).tolist() == [True, False, False]
    # 95 %: 19 of 20 points at exactly 100 lx meets, 18 does not
    e = np.zeros((20, 2))
    e[:19, 0] = 100.0
    e[:18, 1] = 100.0
    assert en17037_hours_meeting(e, 100.0, 0.95).tolist() == [True, False]


def _plane(level_e, min_e, hours_ok, n_hours, points=20):
    """A plane whose 10 best points read level_e and all points min_e in hours_ok hours."""
    e = np.zeros((points, n_hours))
    e[:, :hours_ok] = min_e
    e[: points // 2, :hours_ok] = level_e
    return e


@pytest.mark.parametrize("target,minimum,level", [
    (300, 100, "minimum"), (299, 100, "none"), (300, 99, "none"),
    (500, 300, "medium"), (499, 300, "minimum"), (500, 299, "minimum"),
    (750, 500, "high"), (749, 500, "medium"), (750, 499, "medium")])
def test_en17037_levels_at_their_illuminance_boundaries(target, minimum, level):
    e = _plane(target, minimum, 50, 100)
    assert en17037_level(e, n_daylight=100)["level"] == level


def test_en17037_half_of_the_daylight_hours_inclusive():
    # exactly 2190 of 4380 daylight hours meet: level met; 2189: not
    e = _plane(750, 500, 2190, 4380)
    assert en17037_level(e)["level"] == "high"
    e = _plane(750, 500, 2189, 4380)
    r = en17037_level(e)
    assert r["level"] == "none" and r["target_hours_high"] == 2189


def test_en17037_missing_daylight_hours_give_a_conservative_and_an_upper_level():
    # 4000 of 4380 daylight hours computed, 2000 of them high: missing 380 could make 2380
    e = _plane(750, 500, 2000, 4000)
    r = en17037_level(e, n_daylight=4380, n_missing=380)
    assert r["level"] == "none" and r["level_if_missing_pass"] == "high"
    e = _plane(750, 500, 2190, 4000)
    r = en17037_level(e, n_daylight=4380, n_missing=380)
    assert r["level"] == r["level_if_missing_pass"] == "high"
    with pytest.raises(ValueError):
        en17037_level(np.zeros((2, 4380)), n_daylight=4380, n_missing=1)
