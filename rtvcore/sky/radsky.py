"""One hour's sky as a Radiance scene description: the study's own patch sky and sun.

The files let Radiance (``rpict``, ``rtrace``) render exactly the sky the
engine sees for that hour, for checking a picture or rendering it further:

- ``<stem>.cal``: the hour's patch radiances (luminance / 179 [W/sr/m2]) as a
  function ``rtv_sky`` of the ray direction (``Dx, Dy, Dz``), the patch
  found as :meth:`rtvcore.sky.skypatches.SkyPatches.index` finds it (Reinhart
  MF rows, gendaymtx order, 0 the ground) and looked up with ``select``;
- ``<stem>.rad``: a ``brightfunc`` on that function, a glow for the sky and
  ground hemispheres, and the sun as a 0.533 deg ``light`` source of radiance
  direct-normal illuminance / (179 x disc solid angle), left out when it is
  below the horizon or dark.

Radiance finds the ``.cal`` file through ``RAYPATH`` (which holds ``.``):
run Radiance in the folder of the two files.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rtvcore.h5store import atomic_path
from rtvcore.sky.skypatches import sky_patches
from rtvcore.sky.solar import SUN_DIAMETER_DEG, SUN_SOLID_ANGLE

#: Radiance's luminous efficacy of its radiance unit [lm/W]
RADIANCE_EFFICACY = 179.0


def _numbers(values) -> str:
    return ", ".join(f"{float(v):.7g}" for v in values)


def sky_cal_text(patch_luminance: np.ndarray, mf: int) -> str:
    """The ``.cal`` text of one hour's patch sky.

    ``patch_luminance`` (p,) [cd/m2], ground first, ``p`` the patches of Reinhart ``mf``.
    """
    pt = sky_patches(mf)
    lum = np.asarray(patch_luminance, dtype=np.float64).ravel()
    if len(lum) != pt.n:
        raise ValueError(f"{len(lum)} patch luminances for MF {mf} ({pt.n} patches)")
    nrows = len(pt.row_count)
    return (
        f"{{ rtvcore: one hour's sky, Reinhart MF {mf} patches (0 ground), radiance [W/sr/m2] }}\n"
        f"rtv_alpha : {pt.alpha!r};\n"
        f"rtv_nrows : {nrows};\n"
        "rtv_clip(x) : if(x - 1, 1, if(-1 - x, -1, x));\n"
        "rtv_alt = asin(rtv_clip(Dz));\n"
        "rtv_az0 = atan2(Dx, Dy);\n"
        "rtv_az = if(-rtv_az0, rtv_az0 + 2*PI, rtv_az0);\n"
        "rtv_r0 = floor(rtv_alt / rtv_alpha);\n"
        "rtv_row = if(rtv_r0 - (rtv_nrows - 1), rtv_nrows - 1, rtv_r0);\n"
        f"rtv_start(r) : select(r + 1, {_numbers(pt.row_start[:-1])});\n"
        f"rtv_count(r) : select(r + 1, {_numbers(pt.row_count)});\n"
        "rtv_j0 = floor(rtv_az / (2*PI) * rtv_count(rtv_row) + .5);\n"
        "rtv_j = if(rtv_j0 - rtv_count(rtv_row) + .5, rtv_j0 - rtv_count(rtv_row), rtv_j0);\n"
        "rtv_patch = if(Dz, rtv_start(rtv_row) + rtv_j, 0);\n"
        f"rtv_sky = select(rtv_patch + 1, {_numbers(lum / RADIANCE_EFFICACY)});\n")


def sky_rad_text(cal_name: str, sun=None, dni: float = 0.0) -> str:
    """The ``.rad`` text: the patch sky of ``cal_name`` and the sun (``sun`` (3,), ``dni`` [lx])."""
    text = (f"# rtvcore: one hour's sky (patches from {cal_name}) and sun\n"
            f"void brightfunc rtv_skyfunc\n2 rtv_sky {cal_name}\n0\n0\n\n"
            "rtv_skyfunc glow rtv_sky_glow\n0\n0\n4 1 1 1 0\n\n"
            "rtv_sky_glow source rtv_sky\n0\n0\n4 0 0 1 180\n\n"
            "rtv_sky_glow source rtv_ground\n0\n0\n4 0 0 -1 180\n")
    if sun is not None and dni > 0 and float(np.asarray(sun)[2]) > 0:
        s = np.asarray(sun, dtype=np.float64) / np.linalg.norm(sun)
        r = float(dni) / (RADIANCE_EFFICACY * SUN_SOLID_ANGLE)
        text += (f"\nvoid light rtv_sun_light\n0\n0\n3 {r:.7g} {r:.7g} {r:.7g}\n\n"
                 f"rtv_sun_light source rtv_sun\n0\n0\n4 {s[0]:.9g} {s[1]:.9g} {s[2]:.9g} "
                 f"{SUN_DIAMETER_DEG}\n")
    return text


def write_hour_sky(folder, stem: str, patch_luminance: np.ndarray, mf: int, sun=None,
                   dni: float = 0.0) -> Path:
    """Write ``<stem>.cal`` and ``<stem>.rad`` into ``folder``; returns the ``.rad`` path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    cal = folder / f"{stem}.cal"
    rad = folder / f"{stem}.rad"
    for path, text in ((cal, sky_cal_text(patch_luminance, mf)),
                       (rad, sky_rad_text(cal.name, sun, dni))):
        with atomic_path(path) as tmp:
            Path(tmp).write_text(text)
    return rad
