"""Compliance with daylight rating systems, as pure functions on arrays.

One home per rule; every threshold is a named constant with its source
(``shared/reference/FACTS.md``, "Compliance metrics" and "IES LM-83").

LEED v4.1 EQ Daylight, option 1 (simulation)
    Points from the average sDA300/50% of the regularly occupied floor area
    (blinds operated by the LM-83 rule): >= 40 % -> 1, >= 55 % -> 2,
    >= 75 % -> 3 (inclusive).  One more point when every regularly occupied
    space reaches sDA >= 55 % (inclusive); the credit has at most 3 points, so
    at 3 points the extra point counts as exemplary performance.  A space
    with ASE1000,250 > 10 % (strictly greater) needs a written glare
    justification (v4.1 no longer disqualifies that area).  Here a space is a
    grid; the average is weighted by the number of points (equal spacing:
    by area).  The sDA takes LM-83's blinds rule for every window group (its
    last state in the hours the rule closes it), whatever rule operates the
    group in the building's grids and views.  Two more readings sit beside it (``compliance.csv``, as
    honeybee-radiance-postprocess reads the credit): the credit fails when in
    some hour more than 2 % of the points keep >= 1000 lx of beam with the
    shades operated (the simulated states: a diffusing shade stops the beam),
    or with every shade a 0.02 multiplier on the light through its group
    (honeybee's default ``--shade-transmittance``).

EN 17037 daylight provision (climate-based)
    Over the reference plane, the target illuminance E_T (300 / 500 / 750 lx
    for minimum / medium / high) on >= 50 % of the plane and the minimum
    illuminance E_Tm (100 / 300 / 500 lx) on >= 95 % of the plane, each for
    at least 50 % of the daylight hours.  Daylight hours: the 4380 hours of
    the year with the highest diffuse horizontal irradiance (as honeybee and
    ClimateStudio take them; ties broken by hour order).  Evaluated as the
    standard words it, plane first: an hour meets a criterion when the share
    of points with E >= threshold is >= the plane fraction; the criterion is
    met when at least 2190 of the 4380 daylight hours meet it (all
    comparisons inclusive).  (honeybee-radiance-postprocess evaluates time
    first: the share of points whose own hours reach 50 %; the two agree on
    uniform planes and can differ on others; ClimateStudio's documentation
    describes the plane-first evaluation, and ranks the hours by diffuse
    horizontal *illuminance*, which orders them nearly the same.)  The level
    is computed with every blind open (movable shading not applied: a choice
    of this workflow, stated in compliance.csv's documentation).

    The grids hold only the analysis hours: daylight hours outside them have
    no illuminance.  :func:`en17037_level` therefore returns a conservative
    level (those hours counted as failing) and the level if they all passed;
    when the two agree the level is certain.

EN 17037 protection from glare
    Per occupant view direction, DGP must not exceed the level's limit, 0.45
    (minimum), 0.40 (medium) or 0.35 (high), for more than 5 % of the usage
    time: "exceed" is DGP > limit (strict) and 5 % is allowed (inclusive).
    The usage time here is the view's analysis hours (the schedule); an hour
    without a DGP (a dark view) does not exceed.  The standard asks for the
    glare protection in place: the glare tables name the shading state the
    DGP was computed with (``blinds``), and with the blinds open the level is
    a lower bound of what the shades would reach.

WELL v2 L06 Daylight Simulation and L01 Light Exposure (IES LM-83 method)
    As honeybee-radiance-postprocess implements WELL v2 (Q2 2025) from
    LM-83 grids with the blinds operated: L06 earns 1 point at sDA300/50%
    >= 55 % and 2 points at >= 75 % of the regularly occupied area; L01
    complies at sDA150/50% >= 30 % (all inclusive).  Here the area is every
    illuminance grid, weighted by points.  The hours are this study's analysis
    hours (honeybee: 08:00-17:00 every day, 3650 h; the ``lm83`` schedule's).
    The WELL manual's tiers were not checked against its own text.

BREEAM Hea 01 daylighting, CBDM route (criterion 4b, NC 2018 Table 5.3)
    Per space type one or two levels, each: the hours in which the grid's
    spatial mean illuminance reaches an average target (e.g. 300 lx for
    2000 h), and the hours the worst-lit point reaches a minimum (e.g. 90 lx
    for 2000 h), both inclusive; a grid complies at a level when both hold; a
    space type earns a level's credits when the grids complying at that level
    hold at least its share of the type's area (points).  The hours are the
    sun-up hours of the year with the blinds open (honeybee's reading of the
    route); a study whose schedule leaves sun-up hours out gets counts that can
    only be low (the number of hours left out is reported).  Levels as
    honeybee-radiance-postprocess tabulates them (:data:`BREEAM_SPACE_TYPES`).

Spatial disturbing glare (ClimateStudio's sDG)
    The share of the view directions over the occupied floor area (a
    lightfield grid's point-directions) with DGP >= 0.38 (inclusive) for at
    least 5 % (inclusive) of the occupied hours.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: LEED v4.1 EQ Daylight option 1: (average sDA share, points), highest first (inclusive)
LEED_SDA_POINTS = ((0.75, 3), (0.55, 2), (0.40, 1))
#: LEED v4.1: sDA every regularly occupied space must reach for the extra point (inclusive)
LEED_SPACE_SDA = 0.55
#: LEED v4.1 EQ Daylight: most points the credit gives (more: exemplary performance)
LEED_MAX_POINTS = 3
#: LEED v4.1: ASE1000,250 share above which a glare justification is needed (strict)
LEED_ASE_LIMIT = 0.10

#: EN 17037 daylight provision levels: (name, target E_T [lx], minimum E_Tm [lx]), highest first
EN17037_LEVELS = (("high", 750.0, 500.0), ("medium", 500.0, 300.0), ("minimum", 300.0, 100.0))
#: EN 17037: share of the reference plane that must reach E_T / E_Tm (inclusive)
EN17037_TARGET_PLANE, EN17037_MINIMUM_PLANE = 0.50, 0.95
#: EN 17037: share of the daylight hours each criterion must hold for (inclusive)
EN17037_TIME = 0.50
#: EN 17037: daylight hours, the hours of the year with the highest diffuse horizontal irradiance
EN17037_DAYLIGHT_HOURS = 4380
#: names of the levels by index (0: none met)
EN17037_LEVEL_NAMES = ("none", "minimum", "medium", "high")

#: EN 17037 protection from glare: (level name, DGP limit), highest first; a view direction
#: reaches a level when DGP > limit (strict) in at most EN17037_GLARE_TIME of its hours
EN17037_GLARE_LEVELS = (("high", 0.35), ("medium", 0.40), ("minimum", 0.45))
#: EN 17037 protection from glare: share of the usage time the limit may be exceeded (inclusive)
EN17037_GLARE_TIME = 0.05
#: EN 17037 exposure to sunlight: hours of possible direct sun on the day each level needs
EN17037_SUNLIGHT_LEVELS = (("high", 4.0), ("medium", 3.0), ("minimum", 1.5))
#: ClimateStudio's spatial disturbing glare: DGP (inclusive) and share of hours (inclusive)
SDG_DGP, SDG_TIME = 0.38, 0.05

#: WELL v2 L06 (IES LM-83 method): (sDA300/50% share, points), highest first (inclusive)
WELL_L06_SDA_POINTS = ((0.75, 2), (0.55, 1))
#: WELL v2 L01 (IES LM-83 method): illuminance [lx] of its sDA and the share that complies
WELL_L01_LUX, WELL_L01_SDA = 150.0, 0.30


@dataclass(frozen=True)
class BreeamLevel:
    """One level of a BREEAM Hea 01 (CBDM) space type: ``credits`` when grids holding
    ``area`` (share) of the type's area have a spatial mean >= ``average_lux`` in at least
    ``average_hours`` and a worst-lit point >= ``minimum_lux`` in at least ``minimum_hours``
    (no minimum test: None)."""

    credits: int
    area: float
    average_lux: float
    average_hours: int
    minimum_lux: float | None
    minimum_hours: int | None


def _levels(*rows) -> tuple[BreeamLevel, ...]:
    return tuple(BreeamLevel(*r) for r in rows)


#: BREEAM Hea 01 CBDM space types (``grids[].breeam_space_type``), highest level first
BREEAM_SPACE_TYPES: dict[str, tuple[BreeamLevel, ...]] = {
    "education/preschools": _levels((2, 0.8, 300, 2000, 90, 2000)),
    "education/higher_education": _levels((2, 0.8, 300, 2000, 90, 2000), (1, 0.6, 300, 2000, 90, 2000)),
    "healthcare/staff_and_public_areas": _levels((2, 0.8, 300, 2650, 90, 2650),
                                                 (1, 0.8, 300, 2000, 90, 2000)),
    "healthcare/patients_areas_and_consulting_rooms": _levels((2, 0.8, 300, 2650, 90, 2650),
                                                              (1, 0.8, 300, 2000, 90, 2000)),
    "multi_residential/kitchen": _levels((2, 1.0, 100, 3450, 30, 3450)),
    "multi_residential/living_rooms_dining_rooms_studies": _levels((2, 1.0, 100, 3450, 30, 3450)),
    "multi_residential/non_residential_or_communal_spaces": _levels((2, 0.8, 200, 2650, 60, 2650)),
    "retail/sales_areas": _levels((1, 0.35, 200, 2650, 200, 2650)),
    "retail/other_occupied_areas": _levels((1, 0.8, 200, 2650, 60, 2650)),
    "prison/cells_and_custody_cells": _levels((2, 0.8, 100, 3150, None, None)),
    "prison/internal_association_or_atrium": _levels((2, 0.8, 300, 2650, 210, 2650)),
    "prison/patient_care_spaces": _levels((2, 0.8, 300, 2650, 210, 2650)),
    "prison/teaching_lecture_and_seminar_spaces": _levels((2, 0.8, 300, 2000, 90, 2000)),
    "office/occupied_spaces": _levels((2, 0.8, 300, 2000, 90, 2000)),
    "creche/occupied_spaces": _levels((2, 0.8, 300, 2000, 90, 2000)),
    "other/occupied_spaces": _levels((1, 0.8, 300, 2000, 90, 2000)),
}

#: shares within this of a boundary count as on it (a share of 0.4 from 2/5 points is 0.4)
_TOL = 1e-9


def leed_sda_points(sda: float) -> int:
    """LEED v4.1 option 1 points for an average sDA300/50%.

    Parameters
    ----------
    sda : float
        Average sDA300/50% as a share (0..1) of the regularly occupied area.

    Returns
    -------
    int, 0..3 (40 %, 55 %, 75 % inclusive)
    """
    for share, points in LEED_SDA_POINTS:
        if sda >= share - _TOL:
            return points
    return 0


def leed_ase_justification(ase) -> np.ndarray:
    """True where ASE1000,250 (share 0..1) exceeds 10 % (strict): a glare justification is needed.

    Parameters
    ----------
    ase : float or (k,) float

    Returns
    -------
    bool or (k,) bool
    """
    return np.asarray(ase, dtype=np.float64) > LEED_ASE_LIMIT + _TOL


def leed_option_one(sda, weights, ase) -> dict:
    """LEED v4.1 EQ Daylight option 1 over the spaces (grids) of a study.

    Parameters
    ----------
    sda : (k,) float
        sDA300/50% per space (share 0..1, blinds operated by the LM-83 rule).
    weights : (k,) float
        Floor area or point count per space (the average's weights).
    ase : (k,) float
        ASE1000,250 per space (share 0..1).

    Returns
    -------
    dict
        ``average_sda`` (share), ``sda_points`` (0..3, from the average),
        ``every_space_55`` (bool), ``points`` (with the extra point, at most 3),
        ``exemplary`` (the extra point on top of 3), ``justification``
        ((k,) bool, ASE > 10 %).
    """
    sda = np.asarray(sda, dtype=np.float64)
    w = np.asarray(weights, dtype=np.float64)
    if len(sda) == 0 or w.sum() <= 0:
        raise ValueError("LEED option 1 needs at least one space with a positive weight")
    average = float((sda * w).sum() / w.sum())
    base = leed_sda_points(average)
    every = bool(np.all(sda >= LEED_SPACE_SDA - _TOL))
    return {"average_sda": average, "sda_points": base, "every_space_55": every,
            "points": min(LEED_MAX_POINTS, base + int(every)),
            "exemplary": bool(every and base == LEED_MAX_POINTS),
            "justification": leed_ase_justification(ase)}


def daylight_hours(diffuse_horizontal, n: int = EN17037_DAYLIGHT_HOURS) -> np.ndarray:
    """EN 17037 daylight hours: the ``n`` hours with the highest diffuse horizontal irradiance.

    Parameters
    ----------
    diffuse_horizontal : (h,) float
        Diffuse horizontal irradiance per hour of the year [W/m2] (EPW column).
    n : int
        Number of daylight hours (4380, half the year).

    Returns
    -------
    (h,) bool; ties at the cut are broken by hour order (earlier hours first).
    """
    d = np.asarray(diffuse_horizontal, dtype=np.float64)
    if n > len(d):
        raise ValueError(f"{n} daylight hours asked for from a year of {len(d)} hours")
    order = np.argsort(-d, kind="stable")
    mask = np.zeros(len(d), dtype=bool)
    mask[order[:n]] = True
    return mask


def en17037_hours_meeting(e, threshold: float, plane_fraction: float) -> np.ndarray:
    """Hours in which a share of the plane reaches an illuminance.

    Parameters
    ----------
    e : (n, h) float
        Illuminance [lx] of the plane's n points in h hours.
    threshold : float
        Illuminance [lx], inclusive.
    plane_fraction : float
        Share of the points (0..1) that must reach it, inclusive.

    Returns
    -------
    (h,) bool
    """
    e = np.asarray(e)
    return _plane_share_met((e >= threshold).sum(axis=0), len(e), plane_fraction)


def _plane_share_met(count: np.ndarray, n: int, plane_fraction: float) -> np.ndarray:
    """(h,) bool: ``count`` of ``n`` points is at least the plane fraction (inclusive)."""
    return count.astype(np.float64) / n >= plane_fraction - _TOL


def en17037_thresholds() -> np.ndarray:
    """(2 k,) float: the illuminances [lx] the levels test, target then minimum per level."""
    return np.array([x for _, target, minimum in EN17037_LEVELS for x in (target, minimum)])


def en17037_counts(e) -> np.ndarray:
    """(2 k, h) int64: per :func:`en17037_thresholds` and hour, the points with E >= it.

    Summed over parts of a plane (its points in chunks) they are the whole plane's counts
    (:func:`en17037_level_from_counts`).
    """
    e = np.asarray(e)
    return np.stack([(e >= t).sum(axis=0) for t in en17037_thresholds()])


def en17037_level(e, n_daylight: int = EN17037_DAYLIGHT_HOURS, n_missing: int = 0) -> dict:
    """EN 17037 daylight provision level of a reference plane.

    Parameters
    ----------
    e : (n, h) float
        Illuminance [lx] of the plane's points in the daylight hours that
        were computed (blinds open).
    n_daylight : int
        Daylight hours of the year (4380); a criterion needs
        ``EN17037_TIME * n_daylight`` of them (inclusive).
    n_missing : int
        Daylight hours without illuminance (outside the computed hours).

    Returns
    -------
    dict
        ``level`` (``none``/``minimum``/``medium``/``high``, missing hours
        counted as failing), ``level_if_missing_pass`` (counted as meeting),
        and per level name ``target_hours_<name>`` / ``minimum_hours_<name>``:
        the computed daylight hours meeting the target / minimum criterion.
    """
    e = np.asarray(e)
    return en17037_level_from_counts(en17037_counts(e), len(e), n_daylight, n_missing)


def en17037_level_from_counts(counts: np.ndarray, n: int,
                              n_daylight: int = EN17037_DAYLIGHT_HOURS, n_missing: int = 0) -> dict:
    """:func:`en17037_level` from :func:`en17037_counts` of a plane of ``n`` points."""
    counts = np.asarray(counts)
    if counts.shape[1] + n_missing > n_daylight:
        raise ValueError(f"{counts.shape[1]} computed + {n_missing} missing hours exceed "
                         f"{n_daylight} daylight hours")
    need = EN17037_TIME * n_daylight
    out: dict = {}
    level = upper = 0
    for k, (name, target, minimum) in enumerate(EN17037_LEVELS):
        t = int(_plane_share_met(counts[2 * k], n, EN17037_TARGET_PLANE).sum())
        m = int(_plane_share_met(counts[2 * k + 1], n, EN17037_MINIMUM_PLANE).sum())
        out[f"target_hours_{name}"], out[f"minimum_hours_{name}"] = t, m
        rank = len(EN17037_LEVELS) - k
        if t >= need and m >= need:
            level = max(level, rank)
        if t + n_missing >= need and m + n_missing >= need:
            upper = max(upper, rank)
    out["level"] = EN17037_LEVEL_NAMES[level]
    out["level_if_missing_pass"] = EN17037_LEVEL_NAMES[upper]
    return out


def en17037_glare_shares(dgp) -> dict[str, np.ndarray]:
    """Share of hours each EN 17037 glare limit is exceeded, per view direction.

    Parameters
    ----------
    dgp : (..., h) float
        Hourly DGP of one or more view directions over the usage hours (NaN: a dark view,
        not exceeding).

    Returns
    -------
    dict: level name -> (...) float, share (0..1) of the hours with DGP > the level's limit
    """
    d = np.asarray(dgp, dtype=np.float64)
    if d.shape[-1] == 0:
        raise ValueError("EN 17037 protection from glare needs at least one usage hour")
    return {name: np.mean(d > limit, axis=-1) for name, limit in EN17037_GLARE_LEVELS}


def en17037_glare_level(dgp) -> np.ndarray:
    """EN 17037 protection-from-glare level per view direction.

    Parameters
    ----------
    dgp : (..., h) float, hourly DGP over the usage hours (see :func:`en17037_glare_shares`)

    Returns
    -------
    (...) int, index into :data:`EN17037_LEVEL_NAMES` (0 none .. 3 high): the highest level
    whose limit is exceeded in at most 5 % of the hours
    """
    shares = en17037_glare_shares(dgp)
    level = np.zeros(np.shape(next(iter(shares.values()))), dtype=np.int64)
    for k, (name, _) in enumerate(EN17037_GLARE_LEVELS):
        rank = len(EN17037_GLARE_LEVELS) - k
        level = np.where((shares[name] <= EN17037_GLARE_TIME + _TOL) & (level < rank), rank, level)
    return level


def disturbing_glare(dgp) -> np.ndarray:
    """ClimateStudio's disturbing glare per view direction: DGP >= 0.38 in >= 5 % of the hours.

    Parameters
    ----------
    dgp : (..., h) float, hourly DGP over the occupied hours (NaN: dark, not glare)

    Returns
    -------
    (...) bool
    """
    d = np.asarray(dgp, dtype=np.float64)
    if d.shape[-1] == 0:
        raise ValueError("disturbing glare needs at least one occupied hour")
    return np.mean(d >= SDG_DGP - _TOL, axis=-1) >= SDG_TIME - _TOL


def spatial_disturbing_glare(disturbing) -> float:
    """sDG [%]: the share of view directions with disturbing glare (:func:`disturbing_glare`).

    Parameters
    ----------
    disturbing : (n, d) or (k,) bool, per point-direction of a lightfield grid
    """
    b = np.asarray(disturbing, dtype=bool)
    if b.size == 0:
        raise ValueError("sDG needs at least one view direction")
    return 100.0 * float(b.mean())


def well_l06_points(sda: float) -> int:
    """WELL v2 L06 points (0..2) for the sDA300/50% share (0..1) of the regularly occupied area."""
    return next((p for share, p in WELL_L06_SDA_POINTS if sda >= share - _TOL), 0)


def well_l01_complies(sda150: float) -> bool:
    """WELL v2 L01: sDA150/50% share (0..1) of the regularly occupied area >= 30 %."""
    return bool(sda150 >= WELL_L01_SDA - _TOL)


def breeam_thresholds(space_type: str) -> tuple[np.ndarray, np.ndarray]:
    """The average and minimum illuminances [lx] a space type's levels test, each (k,)
    (a level without a minimum test: none of its own)."""
    levels = BREEAM_SPACE_TYPES[space_type]
    return (np.unique([lv.average_lux for lv in levels]),
            np.unique([lv.minimum_lux for lv in levels if lv.minimum_lux is not None]))


def breeam_grid_hours(mean_hours: dict[float, int], worst_hours: dict[float, int],
                      space_type: str) -> list[tuple[int, int | None]]:
    """Per level of the space type, (hours the spatial mean reaches its average lux, hours
    the worst-lit point reaches its minimum lux or None)."""
    return [(mean_hours[lv.average_lux],
             None if lv.minimum_lux is None else worst_hours[lv.minimum_lux])
            for lv in BREEAM_SPACE_TYPES[space_type]]


def breeam_grid_credits(hours: list[tuple[int, int | None]], space_type: str) -> int:
    """Credits of the highest level whose two tests the grid passes (0: none), from
    :func:`breeam_grid_hours`; a grid alone, before the area share of its space type."""
    for lv, (avg, worst) in zip(BREEAM_SPACE_TYPES[space_type], hours):
        if avg >= lv.average_hours and (lv.minimum_hours is None or worst >= lv.minimum_hours):
            return lv.credits
    return 0


def breeam_space_type_credits(grid_credits, weights, space_type: str) -> int:
    """Credits of a space type: the highest level whose complying grids (credits >= the
    level's) hold at least its area share of the type's grids (weighted by ``weights``)."""
    c = np.asarray(grid_credits)
    w = np.asarray(weights, dtype=np.float64)
    if len(c) == 0 or w.sum() <= 0:
        raise ValueError(f"BREEAM space type '{space_type}' has no grid with a positive weight")
    for lv in BREEAM_SPACE_TYPES[space_type]:
        if w[c >= lv.credits].sum() / w.sum() >= lv.area - _TOL:
            return lv.credits
    return 0


def en17037_sunlight_level(hours: float) -> str:
    """The EN 17037 exposure-to-sunlight level of a window's hours of possible direct sun on
    the day assessed (:data:`EN17037_SUNLIGHT_LEVELS`, boundaries inclusive): ``none`` below
    1.5 h."""
    for name, need in EN17037_SUNLIGHT_LEVELS:
        if hours >= need - 1e-9:
            return name
    return "none"
