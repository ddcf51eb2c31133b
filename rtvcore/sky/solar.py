"""Solar position with NREL SPA (pvlib) at the middle of each hour, local standard time;
the sun disc's size."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: angular diameter of the sun disc [deg], its solid angle [sr] and the cosine of its
#: angular radius (a direction d is on the disc of sun s when d . s >= COS_SUN)
SUN_DIAMETER_DEG = 0.533
SUN_SOLID_ANGLE = 2 * np.pi * (1 - np.cos(np.radians(SUN_DIAMETER_DEG / 2)))
COS_SUN = np.cos(np.radians(SUN_DIAMETER_DEG / 2))


@dataclass
class SolarPosition:
    """Sun positions per hour.

    Attributes
    ----------
    altitude : (n,) float64
        Apparent (refraction-corrected) altitude [deg].
    azimuth : (n,) float64
        Degrees east of north.
    zenith_true : (n,) float64
        Geometric zenith angle [deg].
    """

    altitude: np.ndarray
    azimuth: np.ndarray
    zenith_true: np.ndarray

    def directions(self, north_rotation: float = 0.0) -> np.ndarray:
        """Unit vectors towards the sun in model coordinates, (n, 3) float64.

        Parameters
        ----------
        north_rotation : float
            Angle [deg] from the model's +Y axis to true north, counter-clockwise.
        """
        return direction_from_angles(self.altitude, self.azimuth, north_rotation)


def direction_from_angles(altitude, azimuth, north_rotation: float = 0.0) -> np.ndarray:
    """Directions from altitude and azimuth (east of true north), all in degrees.

    Returns
    -------
    (n, 3) float64
        +X east, +Y north of the model after rotating true north by
        ``north_rotation`` counter-clockwise from +Y.
    """
    alt = np.radians(np.asarray(altitude, dtype=np.float64))
    # true north lies north_rotation counter-clockwise of +Y, i.e. at -north_rotation
    # measured clockwise (the azimuth sense): subtract it to get the model azimuth
    az = np.radians(np.asarray(azimuth, dtype=np.float64) - north_rotation)
    ca = np.cos(alt)
    return np.stack([ca * np.sin(az), ca * np.cos(az), np.sin(alt)], axis=-1)


def solar_position(month, day, hour_ending, latitude: float, longitude: float, timezone: float,
                   elevation: float = 0.0, year: int = 2021, pressure=101325.0,
                   temperature=12.0) -> SolarPosition:
    """NREL SPA sun position at the middle of each hour (``hour_ending - 0.5``).

    Parameters
    ----------
    month, day : (n,) int
    hour_ending : (n,) float
        EPW hour (1..24), local standard time.
    latitude, longitude : float
        Degrees north, degrees east.
    timezone : float
        Hours east of UTC (standard time).
    elevation : float [m]
    year : int
        Calendar year used for the dates (a TMY file mixes years; the sun
        path differs between years by less than 0.01 deg).
    pressure : float or (n,) [Pa]
    temperature : float or (n,) [C]
        For the refraction correction.
    """
    import pandas as pd
    import pvlib

    month = np.asarray(month, dtype=int)
    day = np.asarray(day, dtype=int)
    seconds = np.round((np.asarray(hour_ending, dtype=np.float64) - 0.5) * 3600).astype("int64")
    dates = pd.to_datetime(dict(year=np.full(len(month), year), month=month, day=day))
    times = dates + pd.to_timedelta(seconds, unit="s")
    tz = f"Etc/GMT{-int(timezone):+d}" if float(timezone).is_integer() else None
    if tz is not None:
        index = pd.DatetimeIndex(times).tz_localize(tz)
    else:
        index = (pd.DatetimeIndex(times) - pd.to_timedelta(timezone, unit="h")).tz_localize("UTC")
    pres = np.nan_to_num(np.asarray(pressure, dtype=np.float64), nan=101325.0)
    temp = np.nan_to_num(np.asarray(temperature, dtype=np.float64), nan=12.0)
    sp = pvlib.solarposition.spa_python(index, latitude, longitude, altitude=elevation,
                                        pressure=pres, temperature=temp)
    return SolarPosition(90.0 - sp["apparent_zenith"].to_numpy(), sp["azimuth"].to_numpy(),
                         sp["zenith"].to_numpy())


def sun_path(month: int, day: int, latitude: float, longitude: float, timezone: float,
             elevation: float = 0.0, step_minutes: float = 1.0) -> tuple[np.ndarray, SolarPosition]:
    """The sun over one day, at the middle of each ``step_minutes`` interval of local standard
    time (NREL SPA, apparent altitude).

    Returns
    -------
    clock : (n,) float64, local standard time of each sample [h] (0-24)
    position : :class:`SolarPosition` of the samples
    """
    step = float(step_minutes) / 60.0
    clock = (np.arange(int(round(24.0 / step))) + 0.5) * step
    n = len(clock)
    # solar_position evaluates hour_ending - 0.5
    pos = solar_position(np.full(n, month), np.full(n, day), clock + 0.5, latitude, longitude,
                         timezone, elevation)
    return clock, pos
