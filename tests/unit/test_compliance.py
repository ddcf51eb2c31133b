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


# EN 17037 protection from glare: DGP > limit (strict) in at most 5 % (inclusive) of the hours
@pytest.mark.parametrize("value, level", [(0.35, "high"), (0.3501, "medium"), (0.40, "medium"),
                                          (0.4001, "minimum"), (0.45, "minimum"),
                                          (0.4501, "none")])
def test_en17037_glare_level_at_its_dgp_limits(value, level):
    from rtvcore.metrics.compliance import EN17037_LEVEL_NAMES, en17037_glare_level
    dgp = np.full(100, 0.2)
    dgp[:6] = value                     # 6 % of the hours at the value: the limit decides
    assert EN17037_LEVEL_NAMES[int(en17037_glare_level(dgp))] == level


def test_en17037_glare_five_percent_of_the_hours_is_allowed_six_is_not():
    from rtvcore.metrics.compliance import en17037_glare_level, en17037_glare_shares
    dgp = np.full((2, 100), 0.2)
    dgp[0, :5] = 0.9                    # 5 %: every level reached
    dgp[1, :6] = 0.9                    # 6 %: none
    dgp[1, 50] = np.nan                 # a dark hour never exceeds
    assert en17037_glare_level(dgp).tolist() == [3, 0]
    assert en17037_glare_shares(dgp)["minimum"].tolist() == [0.05, 0.06]
    with pytest.raises(ValueError):
        en17037_glare_level(np.zeros((3, 0)))


def test_disturbing_glare_at_0_38_and_five_percent_inclusive():
    from rtvcore.metrics.compliance import disturbing_glare, spatial_disturbing_glare
    dgp = np.full((4, 100), 0.2)
    dgp[0, :5] = 0.38                   # 5 % at exactly 0.38: disturbing
    dgp[1, :4] = 0.9                    # 4 %: not
    dgp[2, :5] = 0.3799                 # just below the DGP: not
    dgp[3, :20] = np.nan                # dark hours are no glare
    assert disturbing_glare(dgp).tolist() == [True, False, False, False]
    assert spatial_disturbing_glare(disturbing_glare(dgp)) == 25.0
    with pytest.raises(ValueError):
        spatial_disturbing_glare(np.zeros(0, dtype=bool))


def test_well_l06_points_and_l01_at_their_boundaries():
    from rtvcore.metrics.compliance import well_l01_complies, well_l06_points
    assert [well_l06_points(s) for s in (0.5499, 0.55, 0.7499, 0.75, 1.0)] == [0, 1, 1, 2, 2]
    assert [well_l01_complies(s) for s in (0.2999, 0.30)] == [False, True]


def test_breeam_grid_needs_both_tests_at_their_hours_inclusive():
    from rtvcore.metrics.compliance import breeam_grid_credits
    office = "office/occupied_spaces"            # 300 lx / 2000 h average, 90 lx / 2000 h minimum
    assert breeam_grid_credits([(2000, 2000)], office) == 2
    assert breeam_grid_credits([(1999, 5000)], office) == 0
    assert breeam_grid_credits([(5000, 1999)], office) == 0
    # two levels: healthcare's 2 credits need 2650 h, 1 credit 2000 h
    care = "healthcare/staff_and_public_areas"
    assert breeam_grid_credits([(2650, 2650), (2650, 2650)], care) == 2
    assert breeam_grid_credits([(2649, 2650), (2649, 2650)], care) == 1
    # no minimum test for prison cells
    assert breeam_grid_credits([(3150, None)], "prison/cells_and_custody_cells") == 2


def test_breeam_space_type_credits_from_the_area_share_of_complying_grids():
    from rtvcore.metrics.compliance import breeam_space_type_credits
    office = "office/occupied_spaces"            # 80 % of the area
    assert breeam_space_type_credits([2, 2, 0], [40, 40, 20], office) == 2     # exactly 80 %
    assert breeam_space_type_credits([2, 2, 0], [40, 39, 21], office) == 0
    higher = "education/higher_education"        # 2 credits at 80 %, 1 at 60 %
    assert breeam_space_type_credits([2, 2, 0], [30, 30, 40], higher) == 1
    with pytest.raises(ValueError):
        breeam_space_type_credits([], [], office)


def test_breeam_hours_from_chunks_are_the_spatial_mean_and_the_worst_point():
    """GridCompliance counts BREEAM's hours chunk by chunk as the whole grid gives them."""
    from rtvcore.outputs.exports import GridCompliance
    rng = np.random.default_rng(5)
    e = rng.gamma(1.5, 250.0, (30, 400))
    day = np.ones(8760, dtype=bool)
    whole = GridCompliance("g", np.arange(400), day)
    whole.add(e, e, np.zeros_like(e))
    parts = GridCompliance("g", np.arange(400), day)
    for a, b in ((0, 7), (7, 30)):
        parts.add(e[a:b], e[a:b], np.zeros_like(e[a:b]))
    expect = (int((e.mean(axis=0) >= 300).sum()), int((e >= 90).sum(axis=1).min()))
    assert whole.breeam_hours() == parts.breeam_hours() == [expect]


def test_breeam_space_types_are_the_schema_enum():
    import yaml
    from rtvcore.metrics.compliance import BREEAM_SPACE_TYPES
    from conftest import REPO
    schema = yaml.safe_load((REPO / "rtvcore" / "settings" / "schemas" / "config.schema.yaml").read_text())
    grid = schema["properties"]["grids"]["items"]["properties"]["breeam_space_type"]
    assert sorted(grid["enum"]) == sorted(BREEAM_SPACE_TYPES)


def test_sun_the_operated_shades_leave_in_counts_hours_over_two_percent():
    """honeybee's LEED reading: an hour in which more than 2 % of the points get >= 1000 lx of
    beam with the shades as operated (through no group, or an open one) fails."""
    from rtvcore.outputs.exports import GridCompliance, compliance_rows
    n, a = 100, 4
    beam = np.zeros((n, a))
    grp = np.full((n, a), -1, dtype=np.int8)
    beam[:3, 0] = 2000                  # 3 % through no group: no shade stops it
    beam[:2, 1] = 2000                  # 2 %: not more than 2 %
    beam[:5, 2], grp[:5, 2] = 2000, 0   # 5 % through group 0, closed that hour
    beam[:5, 3], grp[:5, 3] = 2000, 0   # ... open that hour
    state = np.array([[0, 0, 1, 0]])
    e = np.full((n, a), 500.0)
    c = GridCompliance("g", np.arange(a), np.ones(8760, dtype=bool))
    c.add(e, e, beam, grp, state)
    assert c.sunlit_hours_operated() == 2
    row = compliance_rows([(c, 0.0)], np.ones(8760, dtype=bool)).iloc[0]
    assert row["leed_points"] == 3 and row["leed_points_if_those_hours_fail"] == 0
    assert row["lm83_hours_sun_over_2_percent_operated"] == 2


def test_shades_as_a_two_percent_multiplier_leave_strong_sun_over_1000_lx():
    """honeybee-radiance-postprocess's default LEED reading (--shade-transmittance 0.02):
    every group's beam times 0.02, the beam through no group as it is; 60,000 lx of beam
    through a group is 1,200 lx behind its shade (counted), 40,000 lx is 800 lx (not)."""
    from rtvcore.outputs.exports import GridCompliance, HONEYBEE_SHADE_MULTIPLIER, compliance_rows
    assert HONEYBEE_SHADE_MULTIPLIER == 0.02
    n, a = 100, 3
    beam = np.zeros((n, a))
    grp = np.zeros((n, a), dtype=np.int8)
    beam[:3, 0] = 60000                  # 3 % of the points: 1200 lx behind the shade
    beam[:3, 1] = 40000                  # 800 lx
    beam[:3, 2], grp[:3, 2] = 1500, -1   # through no group: no shade
    e = np.full((n, a), 500.0)
    c = GridCompliance("g", np.arange(a), np.ones(8760, dtype=bool))
    c.add(e, e, beam, grp, np.ones((1, a), dtype=np.int8))
    assert c.sunlit_hours_multiplied() == 2 and c.sunlit_hours_operated() == 1
    row = compliance_rows([(c, 0.0)], np.ones(8760, dtype=bool)).iloc[0]
    assert row["lm83_hours_sun_over_2_percent_shade_multiplier"] == 2
    assert row["leed_points_shade_multiplier"] == 0 and row["leed_points"] == 3


def test_en17037_sunlight_levels_at_their_boundaries():
    from rtvcore.metrics.compliance import en17037_sunlight_level
    assert [en17037_sunlight_level(h) for h in (0.0, 1.49, 1.5, 2.99, 3.0, 3.99, 4.0, 9.0)] == [
        "none", "none", "minimum", "minimum", "medium", "medium", "high", "high"]
