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
    by area).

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
"""

from __future__ import annotations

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
