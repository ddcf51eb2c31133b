"""Perez all-weather sky: luminous efficacy (Perez 1990) and luminance distribution (Perez 1993).

Vectorised over hours and sky patches.  The conventions follow Radiance's
``gendaymtx`` so that the two agree where they should:

- clearness epsilon clamped to [1, 11.9], brightness Delta to [0.01, 0.6];
  Delta at least 0.2 for the distribution when 1.065 < epsilon < 2.8;
- sun zenith angle for the sky model: 90 deg when the sun is at or below
  the horizon, at most 87 deg altitude (keeps the circumsolar peak off the
  zenith);
- patch luminances normalised so that sum(L_p Omega_p sin(alt_p)) equals the
  diffuse horizontal illuminance (the sky's own integral, not the analytic
  one, so a daylight coefficient calculation reproduces the EPW diffuse);
- ground luminance rho (Dv + Iv sin(alt)) / pi.

References
----------
.. [1] R. Perez, P. Ineichen, R. Seals, J. Michalsky, R. Stewart (1990),
   Modeling daylight availability and irradiance components from direct
   and global irradiance, Solar Energy 44(5), 271-289 (Table 4).
.. [2] R. Perez, R. Seals, J. Michalsky (1993), All-weather model for sky
   luminance distribution - preliminary configuration and validation,
   Solar Energy 50(3), 235-245 (Table 1), and its erratum, Solar Energy 51(5), 423.
.. [3] F. Kasten (1966), relative optical air mass approximation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtvcore.sky.skypatches import SkyPatches

SOLAR_CONSTANT = 1367.0  # W/m2
#: upper edges of the 8 clearness bins (the last is open)
CLEARNESS_EDGES = np.array([1.065, 1.230, 1.500, 1.950, 2.800, 4.500, 6.200])

# Perez 1993 Table 1: per bin, coefficients a1..a4, b1..b4, c1..c4, d1..d4, e1..e4
_LUMINANCE = np.array([
    [1.3525, -0.2576, -0.2690, -1.4366, -0.7670, 0.0007, 1.2734, -0.1233, 2.8000, 0.6004,
     1.2375, 1.0000, 1.8734, 0.6297, 0.9738, 0.2809, 0.0356, -0.1246, -0.5718, 0.9938],
    [-1.2219, -0.7730, 1.4148, 1.1016, -0.2054, 0.0367, -3.9128, 0.9156, 6.9750, 0.1774,
     6.4477, -0.1239, -1.5798, -0.5081, -1.7812, 0.1080, 0.2624, 0.0672, -0.2190, -0.4285],
    [-1.1000, -0.2515, 0.8952, 0.0156, 0.2782, -0.1812, -4.5000, 1.1766, 24.7219, -13.0812,
     -37.7000, 34.8438, -5.0000, 1.5218, 3.9229, -2.6204, -0.0156, 0.1597, 0.4199, -0.5562],
    [-0.5484, -0.6654, -0.2672, 0.7117, 0.7234, -0.6219, -5.6812, 2.6297, 33.3389, -18.3000,
     -62.2500, 52.0781, -3.5000, 0.0016, 1.1477, 0.1062, 0.4659, -0.3296, -0.0876, -0.0329],
    [-0.6000, -0.3566, -2.5000, 2.3250, 0.2937, 0.0496, -5.6812, 1.8415, 21.0000, -4.7656,
     -21.5906, 7.2492, -3.5000, -0.1554, 1.4062, 0.3988, 0.0032, 0.0766, -0.0656, -0.1294],
    [-1.0156, -0.3670, 1.0078, 1.4051, 0.2875, -0.5328, -3.8500, 3.3750, 14.0000, -0.9999,
     -7.1406, 7.5469, -3.4000, -0.1078, -1.0750, 1.5702, -0.0672, 0.4016, 0.3017, -0.4844],
    [-1.0000, 0.0211, 0.5025, -0.5119, -0.3000, 0.1922, 0.7023, -1.6317, 19.0000, -5.0000,
     1.2438, -1.9094, -4.0000, 0.0250, 0.3844, 0.2656, 1.0468, -0.3788, -2.4517, 1.4656],
    [-1.0500, 0.0289, 0.4260, 0.3590, -0.3250, 0.1156, 0.7781, 0.0025, 31.0625, -14.5000,
     -46.1148, 55.3750, -7.2312, 0.4050, 13.3500, 0.6234, 1.5000, -0.6426, 1.8564, 0.5636],
]).reshape(8, 5, 4)

# Perez 1990 Table 4: diffuse efficacy a, b, c, d (eqn 7) and direct efficacy (eqn 8) [lm/W]
_DIFFUSE_EFFICACY = np.array([
    [97.24, -0.46, 12.00, -8.91], [107.22, 1.15, 0.59, -3.95], [104.97, 2.96, -5.53, -8.77],
    [102.39, 5.59, -13.95, -13.90], [100.71, 5.94, -22.75, -23.74], [106.42, 3.83, -36.15, -28.83],
    [141.88, 1.90, -53.24, -14.03], [152.23, 0.35, -45.27, -7.98]])
_DIRECT_EFFICACY = np.array([
    [57.20, -4.55, -2.98, 117.12], [98.99, -3.46, -1.21, 12.38], [109.83, -4.90, -1.71, -8.81],
    [110.34, -5.84, -1.99, -4.56], [106.36, -3.97, -1.75, -6.16], [107.19, -1.25, -1.51, -26.73],
    [105.75, 0.77, -1.26, -34.44], [101.18, 1.58, -1.10, -8.29]])


@dataclass
class SkyConditions:
    """Per-hour Perez parameters.

    Attributes
    ----------
    clearness, brightness : (n,) float64, epsilon and Delta after clamping
    category : (n,) int, clearness bin 0..7
    diffuse_illuminance : (n,) float64, Dv [lx]
    direct_illuminance : (n,) float64, Iv direct normal [lx]
    zenith : (n,) float64, sun zenith used by the sky model [rad]
    valid : (n,) bool, hours with daylight (DNI + DHI > 1e-4 W/m2)
    """

    clearness: np.ndarray
    brightness: np.ndarray
    category: np.ndarray
    diffuse_illuminance: np.ndarray
    direct_illuminance: np.ndarray
    zenith: np.ndarray
    valid: np.ndarray


def air_mass(zenith: np.ndarray) -> np.ndarray:
    """Kasten (1966) relative air mass for zenith angles [rad]."""
    zdeg = np.degrees(zenith)
    return 1.0 / (np.cos(zenith) + 0.15 * np.power(93.885 - zdeg, -1.253))


def eccentricity(day_of_year: np.ndarray) -> np.ndarray:
    """Earth orbit eccentricity correction E0 (Spencer 1971)."""
    g = (np.asarray(day_of_year, dtype=np.float64) - 1.0) * (2 * np.pi / 365.0)
    return (1.00011 + 0.034221 * np.cos(g) + 0.00128 * np.sin(g) + 0.000719 * np.cos(2 * g)
            + 0.000077 * np.sin(2 * g))


def sky_conditions(dni, dhi, altitude_deg, day_of_year, dew_point) -> SkyConditions:
    """Clearness, brightness and illuminances for each hour.

    Parameters
    ----------
    dni, dhi : (n,) float [W/m2]
    altitude_deg : (n,) float, sun altitude [deg]
    day_of_year : (n,) int
    dew_point : (n,) float [C]
    """
    dni = np.asarray(dni, dtype=np.float64)
    dhi = np.asarray(dhi, dtype=np.float64)
    alt = np.radians(np.asarray(altitude_deg, dtype=np.float64))
    zen = np.where(alt <= 0, np.pi / 2, np.where(alt >= np.radians(87.0), np.radians(3.0),
                                                 np.pi / 2 - alt))
    valid = (dni + dhi) > 1e-4
    z3 = 1.041 * zen ** 3
    with np.errstate(divide="ignore", invalid="ignore"):
        eps = ((dhi + dni) / dhi + z3) / (1.0 + z3)
    eps = np.clip(np.nan_to_num(eps, nan=11.9, posinf=11.9), 1.0, 11.9)
    delta = np.clip(dhi * air_mass(zen) / (SOLAR_CONSTANT * eccentricity(day_of_year)), 0.01, 0.6)
    cat = np.searchsorted(CLEARNESS_EDGES, eps, side="right")
    w = np.exp(0.07 * np.asarray(dew_point, dtype=np.float64) - 0.075)
    a, b, c, d = _DIFFUSE_EFFICACY[cat].T
    eff_d = a + b * w + c * np.cos(zen) + d * np.log(delta)
    a, b, c, d = _DIRECT_EFFICACY[cat].T
    eff_b = np.maximum(a + b * w + c * np.exp(5.73 * zen - 5.0) + d * delta, 0.0)
    dv = np.where(valid, dhi * eff_d, 0.0)
    iv = np.where(valid, dni * eff_b, 0.0)
    return SkyConditions(eps, delta, cat, dv, iv, zen, valid)


def perez_parameters(cond: SkyConditions) -> np.ndarray:
    """Distribution parameters a..e per hour, (n, 5) float64 (Perez 1993 eqns 6-8)."""
    eps, zen, cat = cond.clearness, cond.zenith, cond.category
    delta = np.where((eps > 1.065) & (eps < 2.8), np.maximum(cond.brightness, 0.2), cond.brightness)
    x = _LUMINANCE[cat]  # (n, 5, 4)
    p = x[..., 0] + x[..., 1] * zen[:, None] + delta[:, None] * (x[..., 2] + x[..., 3] * zen[:, None])
    first = cat == 0
    if first.any():
        xf, zf, df = x[first], zen[first], delta[first]
        with np.errstate(invalid="ignore"):
            p[first, 2] = np.exp(np.power(df * (xf[:, 2, 0] + xf[:, 2, 1] * zf), xf[:, 2, 2])) - xf[:, 2, 3]
        p[first, 3] = -np.exp(df * (xf[:, 3, 0] + xf[:, 3, 1] * zf)) + xf[:, 3, 2] + df * xf[:, 3, 3]
    return p


def relative_luminance(params: np.ndarray, cos_zeta: np.ndarray, gamma: np.ndarray) -> np.ndarray:
    """Perez relative luminance, clipped at 0.

    Parameters
    ----------
    params : (n, 5) float64
    cos_zeta : (m,) or (n, m) float64, cosine of the sky element's zenith angle (> 0)
    gamma : (n, m) float64, angle between sky element and sun [rad]

    Returns
    -------
    (n, m) float64
    """
    a, b, c, d, e = (params[:, k:k + 1] for k in range(5))
    with np.errstate(over="ignore"):
        lv = (1 + a * np.exp(b / cos_zeta)) * (1 + c * np.exp(d * gamma) + e * np.cos(gamma) ** 2)
    return np.maximum(np.nan_to_num(lv, nan=0.0, posinf=0.0), 0.0)


def patch_luminance(cond: SkyConditions, sun_azimuth_deg: np.ndarray, patches: SkyPatches,
                    ground_reflectance: float = 0.2, sun_altitude_deg: np.ndarray | None = None,
                    chunk: int = 512) -> np.ndarray:
    """Absolute luminance of every sky patch (and the ground) for each hour.

    Parameters
    ----------
    cond : SkyConditions, n hours
    sun_azimuth_deg : (n,) float, degrees east of north (of the patches' frame)
    patches : SkyPatches
    ground_reflectance : float
    sun_altitude_deg : (n,) float, optional
        True sun altitude for the ground's direct component (default: from
        ``cond.zenith``).
    chunk : int
        Hours per block (memory: chunk x patches float64).

    Returns
    -------
    (n, patches.n) float32 [cd/m2]; column 0 is the ground.
    """
    n = len(cond.valid)
    out = np.zeros((n, patches.n), dtype=np.float32)
    params = perez_parameters(cond)
    alt_p = patches.altitude[1:]
    cz_p = np.maximum(np.sin(alt_p), 1e-6)  # cos of patch zenith angle
    sz_p = np.cos(alt_p)
    az_p = patches.azimuth[1:]
    weight = patches.solid_angle[1:] * np.sin(alt_p)
    az_s = np.radians(np.asarray(sun_azimuth_deg, dtype=np.float64))
    if sun_altitude_deg is None:
        sin_alt = np.cos(cond.zenith)
    else:
        sin_alt = np.sin(np.radians(np.asarray(sun_altitude_deg, dtype=np.float64)))
    idx = np.flatnonzero(cond.valid)
    for start in range(0, len(idx), chunk):
        h = idx[start:start + chunk]
        zs = cond.zenith[h][:, None]
        cosg = np.cos(zs) * cz_p + np.sin(zs) * sz_p * np.cos(az_p - az_s[h][:, None])
        gamma = np.arccos(np.clip(cosg, -1.0, 1.0))
        lv = relative_luminance(params[h], cz_p, gamma)
        norm = lv @ weight
        flat = norm <= 1e-12
        if flat.any():  # a zero distribution: uniform sky
            lv[flat] = 1.0
            norm[flat] = weight.sum()
        out[h, 1:] = lv * (cond.diffuse_illuminance[h] / norm)[:, None]
    ground = ground_reflectance * (cond.diffuse_illuminance
                                   + cond.direct_illuminance * np.maximum(sin_alt, 0.0)) / np.pi
    out[:, 0] = np.where(cond.valid, ground, 0.0)
    return out
