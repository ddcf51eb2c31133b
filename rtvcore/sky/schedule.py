"""Analysis schedules: which hours of the year count.

EPW rows are hours *ending* at ``hour`` (1..24) local standard time: row
``h`` covers the interval (h - 1, h].  An hour is in an 08:00-18:00 window
when its whole interval lies inside the window, so LM-83's window gives 10
hours a day, 3650 a year.  With ``clock: dst_us`` or ``dst_eu`` the window is
local clock time: during daylight saving the standard-time interval is shifted
by one hour (switch days by the US rule, second Sunday of March to first
Sunday of November, or the EU rule, last Sunday of March to last Sunday of
October, in the reference year; the switch is taken at midnight, which only
moves hours outside any daytime window).
"""

from __future__ import annotations

import datetime as dt
from dataclasses import dataclass

import numpy as np

#: reference (non-leap) year for weekdays and day numbers
REFERENCE_YEAR = 2021
_CUMDAYS = np.cumsum([0, 31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31])


def day_of_year(month, day) -> np.ndarray:
    """Day number 1..365 in a non-leap year."""
    return _CUMDAYS[np.asarray(month, dtype=int) - 1] + np.asarray(day, dtype=int)


def _nth_sunday(year, month, n):
    d = dt.date(year, month, 1)
    first = d + dt.timedelta(days=(6 - d.weekday()) % 7)
    return first + dt.timedelta(weeks=n - 1)


def _last_sunday(year, month):
    d = dt.date(year + (month == 12), month % 12 + 1, 1) - dt.timedelta(days=1)
    return d - dt.timedelta(days=(d.weekday() - 6) % 7)


def dst_days(rule: str, year: int = REFERENCE_YEAR) -> tuple[int, int]:
    """First and last day of year with daylight saving for a rule (``us`` or ``eu``)."""
    if rule == "us":
        start, end = _nth_sunday(year, 3, 2), _nth_sunday(year, 11, 1)
    elif rule == "eu":
        start, end = _last_sunday(year, 3), _last_sunday(year, 10)
    else:
        raise ValueError(f"unknown daylight saving rule {rule!r} (us, eu)")
    return start.timetuple().tm_yday, end.timetuple().tm_yday - 1


@dataclass(frozen=True)
class AnalysisSchedule:
    """Which hours count (config ``schedule``): ``kind`` ``lm83`` (08:00-18:00 every day of
    the year), ``daylight`` (sun up), ``all`` or ``hours`` (``start_hour`` to ``end_hour``
    in ``months``), on the ``clock`` ``standard``, ``dst_us`` or ``dst_eu``."""

    kind: str = "lm83"
    clock: str = "standard"
    start_hour: float = 8.0
    end_hour: float = 18.0
    months: tuple[int, ...] = tuple(range(1, 13))


def analysis_mask(month, day, hour_ending, schedule: AnalysisSchedule,
                  sun_altitude=None) -> np.ndarray:
    """Boolean mask of the analysis hours.

    Parameters
    ----------
    month, day : (n,) int
    hour_ending : (n,) float, 1..24 local standard time
    schedule : AnalysisSchedule
    sun_altitude : (n,) float [deg], needed for ``kind: daylight``

    Returns
    -------
    (n,) bool
    """
    kind = schedule.kind
    month = np.asarray(month, dtype=int)
    h = np.asarray(hour_ending, dtype=np.float64)
    if kind == "all":
        return np.ones(len(h), dtype=bool)
    if kind == "daylight":
        if sun_altitude is None:
            raise ValueError("schedule kind 'daylight' needs sun altitudes")
        return np.asarray(sun_altitude) > 0
    start, end = (8.0, 18.0) if kind == "lm83" else (schedule.start_hour, schedule.end_hour)
    months = list(range(1, 13)) if kind == "lm83" else list(schedule.months)
    clock = schedule.clock
    shift = np.zeros(len(h))
    if clock != "standard":
        first, last = dst_days(clock.split("_")[1])
        doy = day_of_year(month, day)
        shift = ((doy >= first) & (doy <= last)).astype(np.float64)
    begin = h - 1 + shift
    return (begin >= start) & (h + shift <= end) & np.isin(month, months)
