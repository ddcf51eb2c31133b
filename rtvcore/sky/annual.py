"""Annual skies: weather file -> hourly Perez patch luminances, suns, schedule, chunks.

The sky file (schema ``rtv-sky`` version 1), all per hour of the 8760-hour
year (EPW row order, 29 February dropped):

==================================  =============  ==========================================
dataset                             shape, type    meaning
==================================  =============  ==========================================
hours/month, hours/day              (h,) int16
hours/hour                          (h,) float32   hour ending, local standard time (1..24)
sky/patch_luminance                 (h, p) float32 luminance of ground (column 0) and sky
                                                   patches in gendaymtx order [cd/m2], sky only
sky/patch_direction                 (p, 3) f64     patch centres, model coordinates
sky/patch_solid_angle               (p,) float64   [sr]
sun/direction                       (h, 3) f32     unit vector to the sun (model coordinates)
sun/altitude, sun/azimuth           (h,) float32   apparent altitude, azimuth east of true north [deg]
sun/direct_normal_illuminance       (h,) float32   Iv [lx]; 0 when the sun is below the horizon
illuminance/diffuse_horizontal      (h,) float32   Dv from the Perez efficacy [lx]
illuminance/global_horizontal       (h,) float32   Dv + Iv sin(alt) [lx]
illuminance/epw_*                   (h,) float32   the weather file's own columns (NaN if missing)
schedule/analysis                   (h,) bool      analysis hours
suns/direction                      (s, 3) f64     representative suns (model coordinates)
suns/hours                          (s,) int32     hours mapped to each
suns/hour_sun                       (h,) int32     representative sun of each hour, -1 without sun
suns/hour_error                     (h,) float32   angle to that sun [deg], NaN without sun
chunks/analysis_hours               (a,) int32     indices of the analysis hours
chunks/bounds                       (k, 2) int32   [start, stop) into analysis_hours per chunk
==================================  =============  ==========================================

Root attributes: site (latitude, longitude, timezone, elevation, name), mf,
ground_reflectance, north_rotation, sun_spacing, weather_sha256, repairs
(JSON), sun_error_max / sun_error_mean [deg], direct_dropped_hours (hours with
DNI > 0 whose mid-hour sun is below the horizon).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rtvcore.errors import InputError
from rtvcore.h5store import atomic_h5, open_checked, sha256_file
from rtvcore.sky.perez import patch_luminance, sky_conditions
from rtvcore.sky.radmatrix import write_matrix
from rtvcore.sky.schedule import AnalysisSchedule, analysis_mask, day_of_year
from rtvcore.sky.skypatches import sky_patches
from rtvcore.sky.solar import solar_position
from rtvcore.sky.suns import RepresentativeSuns, representative_suns
from rtvcore.sky.weather import Weather

SCHEMA = "rtv-sky"
SCHEMA_VERSION = 1


@dataclass
class AnnualSky:
    """Everything the integration needs from the weather, per hour (see module docstring)."""

    month: np.ndarray
    day: np.ndarray
    hour: np.ndarray
    patch_luminance: np.ndarray
    sun_direction: np.ndarray
    sun_altitude: np.ndarray
    sun_azimuth: np.ndarray
    direct_normal: np.ndarray
    diffuse_horizontal: np.ndarray
    global_horizontal: np.ndarray
    epw_illuminance: dict
    analysis: np.ndarray
    suns: RepresentativeSuns
    chunk_bounds: np.ndarray
    mf: int
    attrs: dict = field(default_factory=dict)

    @property
    def n_hours(self) -> int:
        return len(self.month)

    @property
    def analysis_hours(self) -> np.ndarray:
        return np.flatnonzero(self.analysis).astype(np.int32)

    def sun_hours(self, hours: np.ndarray | None = None) -> np.ndarray:
        """Whether each hour has direct sun (DNI > 0, sun above the horizon), (h,) bool, or
        (len(hours),) for the hours given (the one test of "hours with sun")."""
        has = (self.direct_normal > 0) & (self.sun_altitude > 0)
        return has if hours is None else has[hours]

    def sky_product(self, coefficients, hours, dtype=np.float64) -> np.ndarray:
        """Coefficients times the hours' patch luminances: the one home of the sky product.

        Parameters
        ----------
        coefficients : (..., p) array or (n, p) sparse matrix, per unit patch luminance
        hours : int or (a,) int, rows of the sky
        dtype : the patch luminances' dtype in the product (float32 keeps it float32)

        Returns
        -------
        (..., a) for an array of hours, (...,) for one hour [cd/m2, or lx for illuminance
        coefficients]
        """
        self._check_luminance()
        lum = self.patch_luminance[hours].astype(dtype).T
        if isinstance(coefficients, np.ndarray) and coefficients.ndim > 2 and np.ndim(hours):
            # one (n ..., p) @ (p, a) product: a 3-D operand would be one product per leading row
            c = coefficients
            return (c.reshape(-1, c.shape[-1]) @ lum).reshape(*c.shape[:-1], lum.shape[1])
        return coefficients @ lum

    def sky_vectors(self, hours: np.ndarray | None = None) -> np.ndarray:
        """Patch luminances for hours, (len(hours), p) float32 [cd/m2]."""
        self._check_luminance()
        return self.patch_luminance if hours is None else self.patch_luminance[hours]

    def _check_luminance(self) -> None:
        if self.patch_luminance.shape[1] == 0:
            raise InputError("this sky was read without its patch luminances "
                             "(AnnualSky.read(path, luminance=False)): a step that needs them "
                             "reads them")

    def write(self, path: str | Path) -> None:
        """Write atomically (layout in the module docstring)."""
        patches = sky_patches(self.mf)
        with atomic_h5(path, SCHEMA, SCHEMA_VERSION, self.attrs) as f:
            g = f.create_group("hours")
            g["month"] = self.month.astype(np.int16)
            g["day"] = self.day.astype(np.int16)
            g["hour"] = self.hour.astype(np.float32)
            g = f.create_group("sky")
            # gzip level 1: 2 % larger than level 4 and a third faster to read (every glare
            # and grid job reads the whole year)
            g.create_dataset("patch_luminance", data=self.patch_luminance.astype(np.float32),
                             chunks=(min(256, self.n_hours), patches.n), compression="gzip",
                             compression_opts=1, shuffle=True)
            g["patch_direction"] = patches.directions()
            g["patch_solid_angle"] = patches.solid_angle
            g = f.create_group("sun")
            g["direction"] = self.sun_direction.astype(np.float32)
            g["altitude"] = self.sun_altitude.astype(np.float32)
            g["azimuth"] = self.sun_azimuth.astype(np.float32)
            g["direct_normal_illuminance"] = self.direct_normal.astype(np.float32)
            g = f.create_group("illuminance")
            g["diffuse_horizontal"] = self.diffuse_horizontal.astype(np.float32)
            g["global_horizontal"] = self.global_horizontal.astype(np.float32)
            for k, v in self.epw_illuminance.items():
                g[f"epw_{k}"] = np.asarray(v, dtype=np.float32)
            f.create_group("schedule")["analysis"] = self.analysis
            g = f.create_group("suns")
            g["direction"] = self.suns.directions
            g["hours"] = self.suns.hours_per_sun.astype(np.int32)
            g["hour_sun"] = self.suns.hour_sun
            g["hour_error"] = self.suns.hour_error.astype(np.float32)
            g.attrs["spacing"] = self.suns.spacing
            g = f.create_group("chunks")
            g["analysis_hours"] = self.analysis_hours
            g["bounds"] = self.chunk_bounds.astype(np.int32)

    @classmethod
    def read(cls, path: str | Path, luminance: bool = True) -> "AnnualSky":
        """Read a sky file, checking schema and shapes.

        ``luminance`` False leaves the patch luminances unread, ``patch_luminance`` an (h, 0)
        array (any sky product then fails on its shape): for the steps that use only the hours
        and the suns, as reading them (about 0.5 s, compressed) would be most of the read.
        """
        with open_checked(path, SCHEMA, SCHEMA_VERSION) as f:
            try:
                mf = int(f.attrs["mf"])
                h = f["hours/month"].shape[0]
                lum = (f["sky/patch_luminance"][()] if luminance
                       else np.empty((h, 0), dtype=f["sky/patch_luminance"].dtype))
                suns = RepresentativeSuns(f["suns/direction"][()], f["suns/hour_sun"][()],
                                          f["suns/hour_error"][()].astype(np.float64),
                                          f["suns/hours"][()], float(f["suns"].attrs["spacing"]))
                epw = {k[4:]: f["illuminance"][k][()] for k in f["illuminance"] if k.startswith("epw_")}
                sky = cls(f["hours/month"][()], f["hours/day"][()], f["hours/hour"][()], lum,
                          f["sun/direction"][()], f["sun/altitude"][()], f["sun/azimuth"][()],
                          f["sun/direct_normal_illuminance"][()],
                          f["illuminance/diffuse_horizontal"][()],
                          f["illuminance/global_horizontal"][()], epw, f["schedule/analysis"][()],
                          suns, f["chunks/bounds"][()], mf, dict(f.attrs))
            except KeyError as exc:
                raise InputError(f"sky file lacks {exc}", str(path)) from None
        if lum.shape != (h, sky_patches(mf).n if luminance else 0) or sky.sun_direction.shape != (h, 3) \
                or sky.analysis.shape != (h,) or suns.hour_sun.shape != (h,) \
                or (len(suns.directions) and suns.hour_sun.max() >= len(suns.directions)):
            raise InputError("sky file has inconsistent array shapes", str(path))
        return sky

    def write_smx(self, path: str | Path, fmt: str = "float", with_sun: bool = False) -> None:
        """Write a gendaymtx-compatible sky matrix (patches x hours x RGB radiance).

        The sky is grey (R = G = B = L / 179).  With ``with_sun`` the sun's
        direct normal illuminance is added to the one patch that contains
        it, as radiance Iv / (179 Omega_patch), which conserves its energy
        (gendaymtx spreads it over the 4 nearest patches).
        """
        rad = self.patch_luminance.astype(np.float64) / 179.0
        if with_sun:
            patches = sky_patches(self.mf)
            has = self.sun_hours()
            idx = patches.index(self.sun_direction[has])
            rows = np.flatnonzero(has)
            np.add.at(rad, (rows, idx), self.direct_normal[has] / (179.0 * patches.solid_angle[idx]))
        data = np.repeat(rad.T[:, :, None], 3, axis=2)
        write_matrix(path, data, fmt, command=f"rtv sky (mf {self.mf}, sky{' + sun' if with_sun else ' only'})")


def hour_chunks(n: int, size: int) -> np.ndarray:
    """[start, stop) bounds splitting ``n`` items into chunks of at most ``size``, (k, 2) int."""
    starts = np.arange(0, max(n, 1), size)
    return np.stack([starts, np.minimum(starts + size, n)], axis=1)


def build_sky(weather: Weather, mf: int = 4, ground_reflectance: float = 0.2,
              north_rotation: float = 0.0, schedule: AnalysisSchedule | None = None,
              sun_spacing: float = 3.0, chunk_hours: int = 8760,
              dew_point_hours: int = 3) -> AnnualSky:
    """Compute the annual sky for a weather file.

    Parameters
    ----------
    weather : Weather
    mf : int
        Reinhart subdivision.
    ground_reflectance : float
    north_rotation : float
        Angle [deg] from the model's +Y axis to true north, counter-clockwise.
    schedule : AnalysisSchedule, optional
        The analysis hours (default LM-83's).
    sun_spacing : float
        Representative sun cell size [deg].
    chunk_hours : int
        Analysis hours per integration chunk.
    dew_point_hours : int
        Trailing mean of the dew point over this many hours (3, as gendaymtx
        does, smooths the hourly readings; 1 uses each hour's own value).
    """
    schedule = schedule or AnalysisSchedule()
    doy = day_of_year(weather.month, weather.day)
    pos = solar_position(weather.month, weather.day, weather.hour, weather.latitude,
                         weather.longitude, weather.timezone, weather.elevation,
                         pressure=weather.pressure, temperature=weather.temperature)
    dew = weather.dew_point
    if dew_point_hours > 1:
        padded = np.r_[np.full(dew_point_hours - 1, dew[0]), dew]
        dew = np.convolve(padded, np.ones(dew_point_hours) / dew_point_hours, "valid")
    cond = sky_conditions(weather.dni, weather.dhi, pos.altitude, doy, dew)
    patches = sky_patches(mf)
    # the sky model works in true azimuths; rotating patches is the same as
    # rotating the sun the other way
    lum = patch_luminance(cond, pos.azimuth - north_rotation, patches, ground_reflectance,
                          pos.altitude)
    sun_dir = pos.directions(north_rotation)
    up = pos.altitude > 0
    direct = np.where(up, cond.direct_illuminance, 0.0)
    dropped = int(((cond.direct_illuminance > 0) & ~up).sum())
    ghi = cond.diffuse_illuminance + direct * np.maximum(np.sin(np.radians(pos.altitude)), 0)
    mask = analysis_mask(weather.month, weather.day, weather.hour, schedule, pos.altitude)
    suns = representative_suns(sun_dir, up & (direct > 0), sun_spacing)
    emax, emean = suns.error_stats()
    chunks = hour_chunks(int(mask.sum()), chunk_hours)
    attrs = {"latitude": weather.latitude, "longitude": weather.longitude,
             "timezone": weather.timezone, "elevation": weather.elevation,
             "site_name": weather.name, "weather_file": Path(weather.path).name,
             "weather_sha256": sha256_file(weather.path), "repairs": json.dumps(weather.repairs),
             "mf": mf, "ground_reflectance": ground_reflectance, "north_rotation": north_rotation,
             "sun_spacing": sun_spacing,
             "schedule": json.dumps(dataclasses.asdict(schedule), sort_keys=True),
             "sun_error_max": emax, "sun_error_mean": emean, "direct_dropped_hours": dropped,
             "dew_point_hours": dew_point_hours, "solar_position": "NREL SPA (pvlib), apparent"}
    epw = {"global_horizontal": weather.ghi_illum, "direct_normal": weather.dni_illum,
           "diffuse_horizontal": weather.dhi_illum}
    return AnnualSky(weather.month, weather.day, weather.hour, lum, sun_dir, pos.altitude,
                     pos.azimuth, direct, cond.diffuse_illuminance, ghi, epw, mask, suns, chunks,
                     mf, attrs)


def view_suns(sky: AnnualSky, spacing: float) -> RepresentativeSuns:
    """Representative suns for view lightfields: analysis hours with sun only, at the accuracy's
    ``view_sun_spacing`` [deg]."""
    has = sky.analysis & sky.sun_hours()
    return representative_suns(sky.sun_direction, has, spacing)


def hour_index(sky: AnnualSky, month: int, day: int, hour: float) -> int:
    """Row of the sky's hour table for a month, day and hour ending (standard time)."""
    m = np.flatnonzero((sky.month == month) & (sky.day == day) & (np.abs(sky.hour - hour) < 0.01))
    if len(m) == 0:
        raise InputError(f"no hour {month}/{day} {hour:g}:00 in the weather year")
    return int(m[0])


def sky_summary(sky: AnnualSky) -> str:
    """Text summary for the command line and logs."""
    a = sky.attrs
    lines = [f"site: {a.get('site_name', '')} lat {a['latitude']:.3f} lon {a['longitude']:.3f} "
             f"UTC{a['timezone']:+g}",
             f"sky: MF {sky.mf}, {sky.patch_luminance.shape[1]} patches (ground first)",
             f"hours: {sky.n_hours}, analysis hours: {int(sky.analysis.sum())}, "
             f"daylight hours: {int((sky.diffuse_horizontal > 0).sum())}",
             f"representative suns: {sky.suns.n} (spacing {sky.suns.spacing} deg), hour map error "
             f"max {a['sun_error_max']:.2f} deg, mean {a['sun_error_mean']:.2f} deg",
             f"hours with DNI but sun below horizon (direct dropped): {a['direct_dropped_hours']}",
             f"integration chunks: {len(sky.chunk_bounds)}",
             f"weather repairs: {', '.join(json.loads(a['repairs'])) or 'none'}"]
    return "\n".join(lines)
