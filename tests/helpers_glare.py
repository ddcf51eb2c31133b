"""Generated angular fisheyes and the evalglare of the `test` extra (pyradiance), for the glare tests."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np

from rtvcore.outputs.hdr import Picture, write_hdr
from rtvcore.geometry.view_geometry import fisheye_directions, parse_view
from rtvcore.scene.radfile import radiance_bin_env

VIEW = "-vta -vv 180 -vh 180 -vd 0 1 0 -vu 0 0 1"


def direction(az_deg: float, el_deg: float) -> np.ndarray:
    """Unit vector at azimuth (east of the view direction +Y) and elevation [deg]."""
    a, e = np.radians(az_deg), np.radians(el_deg)
    return np.array([np.cos(e) * np.sin(a), np.cos(e) * np.cos(a), np.sin(e)])


def fisheye_scene(size: int = 600, background: float = 300.0, windows=(), discs=()) -> Picture:
    """A grey 180 deg angular fisheye looking +Y (up +Z) [cd/m2 in luminance].

    windows: (az_min, az_max, el_min, el_max [deg], luminance); discs: (az, el, radius [deg],
    luminance), painted in order (a disc inside a window replaces its pixels).
    """
    view = parse_view(VIEW)
    d, om = fisheye_directions(size, size, view)
    az = np.degrees(np.arctan2(d[..., 0], d[..., 1]))
    el = np.degrees(np.arcsin(np.clip(d[..., 2], -1, 1)))
    lum = np.full((size, size), float(background))
    for a0, a1, e0, e1, lw in windows:
        lum[(az >= a0) & (az <= a1) & (el >= e0) & (el <= e1)] = lw
    for a, e, r, ld in discs:
        lum[d @ direction(a, e) >= np.cos(np.radians(r))] = ld
    lum[om == 0] = 0
    return Picture(np.repeat((lum / 179.0)[..., None], 3, axis=2).astype(np.float32), view)


def run_evalglare(path: Path, *options: str) -> dict:
    """``evalglare OPTIONS -d path``: its dgp,...,ugr line as a dict, plus ``n_sources`` and
    ``sources`` (rows of its source table: No pixels x-pos y-pos L_s Omega_s Posindx ...)."""
    out = subprocess.run(["evalglare", *options, "-d", str(path)], capture_output=True, text=True,
                         env=radiance_bin_env(), check=True).stdout.splitlines()
    names, values = [x for x in out if x.startswith("dgp,")][-1].split(":", 1)
    rec = dict(zip(names.split(","), (float(v) for v in values.split())))
    rec["sources"] = []
    for i, line in enumerate(out):
        if "No pixels" in line:
            n = int(line.split()[0])
            rec["sources"] = [[float(v) for v in out[i + 1 + k].split()] for k in range(n)]
    rec["n_sources"] = len(rec["sources"])
    return rec


def evalglare_picture(pic: Picture, path: Path, *options: str) -> dict:
    """Write ``pic`` (VIEW= -vta ...) and run evalglare on it."""
    write_hdr(path, pic.rgb, VIEW)
    return run_evalglare(path, *options)
