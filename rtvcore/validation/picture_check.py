"""A rendered fisheye against Radiance's ``rpict`` of the same view, hour and sky.

The reference renders the scene's .rad files with the hour's sky as
:func:`rtvcore.sky.radsky.write_hour_sky` writes it (the engine's own patch sky
and sun), the same view, resolution and diffuse bounces, one jittered sample
per pixel (``-ps 1 -pj 1``) and an ambient cache.  Compared:

- ``mean_luminance``: the solid-angle weighted mean over the image circle
  with the sun disc's neighbourhood (within 2 deg of the sun) left out: a
  pixel ray of rpict hits the 0.533 deg disc or not, so its disc is only as
  good as its pixel grid;
- ``ev``, ``dgp``, ``ugr``: evalglare (``-d``) of each picture (180 deg);
  for a 360 deg picture, :func:`rtvcore.outputs.images.picture_metrics` of the front
  half of each.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np

from rtvcore.outputs.hdr import read_hdr
from rtvcore.outputs.images import picture_metrics
from rtvcore.metrics.glare_indices import SOURCE_THRESHOLD
from rtvcore.scene.radfile import radiance_bin_env
from rtvcore.validation.radiance_reference import AMBIENT, evalglare_metrics
from rtvcore.geometry.view_geometry import fisheye_directions

#: left out of the mean luminance around the sun [deg]
SUN_MARGIN = 2.0


def rpict_fisheye(rad_files, sky_rad, view: str, size: int, bounces: int, out,
                  sun_visible: bool = True, ambient=AMBIENT, ambient_file=None,
                  oversample: int = 1) -> Path:
    """Render ``view`` (Radiance view options, with ``-vp``) with rpict into ``out``.

    Runs in the folder of ``sky_rad`` (its ``.cal`` is found there).  Without
    ``sun_visible`` (``-dv-``) the sun lights the scene but is not seen.  ``ambient``:
    rpict's ambient options (default those of the trade-off study's reference);
    ``ambient_file``: an ambient cache to share between pictures of the same scene and sky
    (by default a fresh one beside ``out``); ``oversample`` N renders N x ``size`` pixels
    and averages them down (``pfilt``), so that the sun disc covers pixels by area rather than
    by whether one pixel ray hits it.
    """
    env = radiance_bin_env()
    sky_rad = Path(sky_rad).resolve()
    out = Path(out).resolve()
    octree = out.with_suffix(".oct")
    files = [str(Path(f).resolve()) for f in rad_files]
    with open(octree, "wb") as f:
        subprocess.run(["oconv", *files, sky_rad.name], stdout=f, cwd=sky_rad.parent, env=env,
                       check=True)
    amb = Path(ambient_file) if ambient_file else out.with_suffix(".amb")
    if not ambient_file:
        amb.unlink(missing_ok=True)         # a cache of another sky would be read back
    big = out.with_name(out.stem + "_big.hdr") if oversample > 1 else out
    n = size * max(1, int(oversample))
    with open(big, "wb") as f:
        subprocess.run(["rpict", *view.split(), "-x", str(n), "-y", str(n), "-ps", "1",
                        "-pj", "1", "-dv+" if sun_visible else "-dv-", "-ab", str(bounces),
                        *ambient, "-af", str(amb), str(octree)],
                       stdout=f, stderr=subprocess.DEVNULL, cwd=sky_rad.parent, env=env, check=True)
    if oversample > 1:
        with open(out, "wb") as f:
            subprocess.run(["pfilt", "-1", "-x", str(size), "-y", str(size), str(big)], stdout=f,
                           env=env, check=True)
    return out


def mean_luminance(path, sun=None) -> float:
    """Solid-angle weighted mean luminance [cd/m2] of a fisheye HDR, the sun's
    neighbourhood (``SUN_MARGIN``) left out when ``sun`` (3,) is given."""
    pic = read_hdr(path)
    h, w = pic.luminance.shape
    d, om = fisheye_directions(h, w, pic.view)
    keep = om > 0
    if sun is not None:
        s = np.asarray(sun, dtype=np.float64) / np.linalg.norm(sun)
        keep &= d @ s < np.cos(np.radians(SUN_MARGIN))
    return float((pic.luminance * om)[keep].sum() / om[keep].sum())


def picture_glare(path, threshold: float = SOURCE_THRESHOLD) -> dict:
    """Ev [lx], DGP, UGR of a fisheye HDR: evalglare for 180 deg, ours for 360 deg."""
    pic = read_hdr(path)
    if pic.view["vv"] > 180:
        g = picture_metrics(pic.luminance, pic.view, threshold)
        return {"ev": g.ev, "dgp": g.dgp, "ugr": g.ugr}
    rec = evalglare_metrics(Path(path), radiance_bin_env())
    return {"ev": rec["ev_image"], "dgp": rec["dgp"], "ugr": rec["ugr"]}
