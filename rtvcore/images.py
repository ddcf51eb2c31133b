"""Pictures reconstructed from lightfields: angular fisheye HDR and false-colour PNG."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from .hdr import fisheye_directions, parse_view, write_hdr
from .lightfield import PointLightfield
from .sky import AnnualSky


def view_string(vd, vu, angle: float = 180.0) -> str:
    vd = np.asarray(vd, dtype=float)
    vu = np.asarray(vu, dtype=float)
    return (f"-vta -vv {angle:g} -vh {angle:g} -vd {vd[0]:.6g} {vd[1]:.6g} {vd[2]:.6g} "
            f"-vu {vu[0]:.6g} {vu[1]:.6g} {vu[2]:.6g}")


def fisheye_luminance(lf: PointLightfield, sky: AnnualSky, hour: int, vd, vu, size: int = 600,
                      angle: float = 180.0, sun_index: int | None = None, disc=None):
    """Luminance image (size, size) [cd/m2] of one hour seen from the lightfield's point.

    Each pixel takes the nearest sky sample (its coefficients x the hour's patch
    luminances) plus the hour's sun layers at the pixel (view layer cell and scattered
    grid, :meth:`~rtvcore.sampling.SunField.radiance`).  With
    ``disc`` = (transmittance, visible share) of the hour's own sun disc
    (``disc_view``), the representative sun stands in for reflected sun only
    and the disc goes into the pixel that holds the hour's sun, its energy
    kept (luminance x visible solid angle / pixel solid angle).
    Returns (luminance, view dict); pixels outside the image circle are 0.
    """
    view = parse_view(view_string(vd, vu, angle))
    d, om = fisheye_directions(size, size, view)
    sun = sun_index if sun_index is not None else int(sky.suns.hour_sun[hour])
    use_sun = sun >= 0 and sun in lf.suns
    inside = om > 0
    pix = d[inside]
    lum = np.zeros((size, size))
    val = lf.sky_luminance(pix, sky.patch_luminance[hour])
    if use_sun:
        sf = lf.suns[sun]
        sval = lf.sun_radiance(sun, pix)
        if disc is None and len(sf.cone_values):       # the cone's own samples near the sun
            axis = sf.cone_directions.astype(np.float64).mean(0)
            axis /= np.linalg.norm(axis)
            cone_cos = float((sf.cone_directions @ axis).min())
            near = pix @ axis >= cone_cos
            if near.any():
                _, ci = cKDTree(sf.cone_directions.astype(np.float64)).query(pix[near])
                sval[near] += sf.cone_values[ci]
        val = val + sval * float(sky.direct_normal[hour])
    lum[inside] = val
    if disc is not None and disc[1] > 0 and sky.direct_normal[hour] > 0:
        s = sky.sun_direction[hour].astype(np.float64)
        flat = d.reshape(-1, 3) @ s
        flat[~inside.ravel()] = -2.0
        px = int(np.argmax(flat))
        if flat[px] > np.cos(np.radians(1.0)):          # the sun is in the picture
            e = float(sky.direct_normal[hour]) * disc[0] * disc[1]     # disc's share [lx . sr / sr]
            lum.flat[px] += e / om.flat[px]
    return lum, view


def write_fisheye(path, lum: np.ndarray, vd, vu, angle: float = 180.0) -> None:
    """Write a luminance image as a grey Radiance HDR with its VIEW= line."""
    rgb = np.repeat((lum / 179.0)[..., None], 3, axis=2)
    write_hdr(path, rgb, view_string(vd, vu, angle))


def false_colour(path, lum: np.ndarray, title: str = "", decades: int = 4) -> None:
    """False-colour PNG on a log scale of ``decades`` decades.

    The top of the scale is the 99.5th percentile of the lit pixels, so a sun
    disc of 10^9 cd/m2 saturates instead of turning the rest of the view black.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    lit = lum[lum > 0]
    top = max(float(np.percentile(lit, 99.5)) if len(lit) else 1.0, 1.0)
    low = top / 10 ** decades
    norm = LogNorm(vmin=low, vmax=top)
    fig, ax = plt.subplots(figsize=(6.4, 5.4), dpi=100)
    im = ax.imshow(np.clip(lum, low, top), cmap="inferno", norm=norm)
    ax.set_axis_off()
    ax.set_title(title, fontsize=9)
    fig.colorbar(im, ax=ax, label="luminance [cd/m2]", shrink=0.85)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
