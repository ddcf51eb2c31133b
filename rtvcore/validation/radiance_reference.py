"""The Radiance reference of the trade-off study: rpict fisheye images, evalglare, rtrace -I.

For each test hour the sky is Radiance's own: ``gendaylit -ang`` at the
hour's sun position (the same mid-hour sun as ours) with the weather file's
direct-normal and diffuse-horizontal irradiance, a ground glow of the
study's reflectance; the scene's .rad files as they are.  Per view point and
hour one ambient file is shared by the view directions.  Metrics:

- ``ev``: ``rtrace -I -ab (bounces + 1)`` at the eye, the view direction as
  the normal (the sun as a light source, so exact for a visible disc; the
  sensor's hemisphere is the first ambient level, as in the engine);
  ``ev_image`` is evalglare's image-based value for comparison;
- ``dgp``, ``ugr``: ``evalglare -d`` of a 180 deg angular fisheye (2000 cd/m2
  threshold as ours).  With the sun in view, a pixel ray either hits the
  0.533 deg disc or not, so the image's sun is only as good as its pixel
  grid (stated with the results).
"""

from __future__ import annotations

import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from rtvcore.scene.radfile import radiance_bin_env

#: rpict / rtrace settings: bounces from the setting, the rest chosen so one 512 x 512 fisheye
#: of the default office takes about 15 s (first direction of a view and hour) on this machine
RPICT_RESOLUTION = 512
AMBIENT = ["-ad", "512", "-as", "256", "-aa", "0.2", "-ar", "64", "-lw", "1e-4"]


def radiance_azimuth(direction: np.ndarray) -> float:
    """Sun azimuth as gendaylit's ``-ang`` takes it: degrees from south, positive west."""
    x, y = float(direction[0]), float(direction[1])
    return float(np.degrees(np.arctan2(-x, -y)))


def sky_description(sun: np.ndarray, dni_w: float, dhi_w: float, ground: float, env,
                    photometric: bool = False) -> str:
    """gendaylit sky (sun and Perez sky glow) plus the ground glow, as Radiance scene text.

    ``photometric``: ``dni_w`` and ``dhi_w`` are the direct-normal and diffuse-horizontal
    illuminances [lx] (gendaylit ``-L``: the same sun and sky as an annual sky built from
    them), else irradiances [W/m2] (``-W``, gendaylit's own luminous efficacy).
    """
    alt = float(np.degrees(np.arcsin(np.clip(sun[2] / np.linalg.norm(sun), -1, 1))))
    args = ["gendaylit", "-ang", f"{alt:.4f}", f"{radiance_azimuth(sun):.4f}",
            "-L" if photometric else "-W", f"{max(dni_w, 0.0):.2f}", f"{max(dhi_w, 0.0):.2f}",
            "-g", f"{ground:.3f}"]
    if dni_w <= 0 or alt <= 0:
        args += ["-s"]                       # no sun
    text = subprocess.run(args, capture_output=True, text=True, env=env, check=True).stdout
    return text + ("\nskyfunc glow sky_glow 0 0 4 1 1 1 0\nsky_glow source sky 0 0 4 0 0 1 180\n"
                   "skyfunc glow ground_glow 0 0 4 1 1 1 0\n"
                   "ground_glow source ground 0 0 4 0 0 -1 180\n")


def evalglare_metrics(path: Path, env) -> dict:
    out = subprocess.run(["evalglare", "-d", str(path)], capture_output=True, text=True,
                         env=env, check=True).stdout
    line = [x for x in out.splitlines() if x.startswith("dgp,")][-1]
    names, values = line.split(":", 1)
    rec = dict(zip(names.split(","), (float(v) for v in values.split())))
    return {"dgp": rec["dgp"], "ugr": rec["ugr"], "ev_image": rec["E_v"]}


def radiance_view(rad_files: list[str], view: str, point, up, dirs, names, hours, sky_rows,
                  bounces: int, ground: float, workdir: str | Path | None = None,
                  resolution: int = RPICT_RESOLUTION, photometric: bool = False,
                  options: tuple[str, ...] = (), patch_skies: list | None = None, mf: int = 4,
                  converged: tuple[int, int] | None = None, pictures: bool = True):
    """Rows (direction, hour) of the Radiance reference for one view point, and costs.

    ``sky_rows``: for each hour, (sun direction (3,), DNI, DHI) in W/m2, or in lx with
    ``photometric`` (:func:`sky_description`).  ``resolution``: pixels per side of the
    fisheye; a sun image of 0.533 deg (the sun seen in glass) covers about 1.8 pixels at
    512 and its illuminance in the picture varies by a factor 2 from hour to hour; 2048
    puts about 30 pixels on it.  ``ev`` (rtrace -I) does not see the sun in glass (Radiance
    makes no virtual source of glass): with such images ``ev_image`` is the reference.
    ``options``: more rpict / rtrace options, e.g. ``("-st", "0")``: by default (-st 0.15)
    Radiance does not sample the rough specular reflection of a surface whose specularity is
    at most 0.15 and adds that share to its diffuse ambient instead (normal.c, SP_RBLT), so
    the sky's glossy reflection in a satin facade is spread as if diffuse.
    ``patch_skies``: for each hour the study's own patch luminances (p,) [cd/m2] of Reinhart
    ``mf`` (:mod:`rtvcore.sky.radsky`) instead of gendaylit's sky, with the sun of
    ``sky_rows`` in lx: Radiance then renders exactly the sky the engine integrates, and the
    comparison is of the renderers alone (gendaylit's Perez distribution differs from the
    study's, which follows gendaymtx, by a few percent on vertical planes).
    ``converged``: (ambient divisions, repeats) of :func:`rtrace_illuminance` at the eye,
    which adds ``ev_converged`` [lx] and its standard error ``ev_converged_se``: the view's
    Ev without the ambient cache that both ``ev`` and the picture interpolate; with
    ``pictures`` False, only that (no rpict, evalglare or cached rtrace).
    """
    from rtvcore.sky.radsky import write_hour_sky
    env = radiance_bin_env()
    rows, t_pict, t_ev = [], [], []
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        tmp = Path(tmp)
        # the scene files' folders too: their function files (BRTDfunc .cal, BSDF .xml)
        folders = list(dict.fromkeys(str(Path(f).resolve().parent) for f in rad_files))
        env = {**env, "RAYPATH": os.pathsep.join([str(tmp), *folders, env.get("RAYPATH", ".")])}
        for i, (h, (sun, dni_w, dhi_w)) in enumerate(zip(hours, sky_rows)):
            if patch_skies is not None:
                write_hour_sky(tmp, "sky", np.asarray(patch_skies[i]), mf, np.asarray(sun), dni_w)
            else:
                (tmp / "sky.rad").write_text(sky_description(np.asarray(sun), dni_w, dhi_w, ground,
                                                             env, photometric))
            with open(tmp / "s.oct", "wb") as f:
                subprocess.run(["oconv", *rad_files, str(tmp / "sky.rad")], stdout=f, env=env,
                               check=True)
            amb = tmp / f"h{h}.amb"
            common = ["-ab", str(bounces), *AMBIENT, *options, "-af", str(amb)]
            for vd, name in zip(dirs, names):
                row = {"view": view, "direction": name, "hour": int(h)}
                if pictures:
                    img = tmp / "view.hdr"
                    t = time.perf_counter()
                    with open(img, "wb") as f:
                        subprocess.run(["rpict", "-vta", "-vp", *map(str, point), "-vd", *map(str, vd),
                                        "-vu", *map(str, up), "-vh", "180", "-vv", "180",
                                        "-x", str(resolution), "-y", str(resolution),
                                        "-ps", "1", *common, str(tmp / "s.oct")],
                                       stdout=f, stderr=subprocess.DEVNULL, env=env, check=True)
                    t_pict.append(time.perf_counter() - t)
                    rec = evalglare_metrics(img, env)
                    t = time.perf_counter()
                    ray = " ".join(f"{x:.6f}" for x in (*point, *vd)) + "\n"
                    # a sensor's hemisphere is itself the first ambient level: -ab bounces + 1
                    # counts the same interreflections as the view rays' -ab bounces
                    sensor = ["-ab", str(bounces + 1), *AMBIENT, *options, "-af", str(tmp / f"h{h}i.amb")]
                    out = subprocess.run(["rtrace", "-I+", "-h", "-w", *sensor, str(tmp / "s.oct")],
                                         input=ray, capture_output=True, text=True, env=env,
                                         check=True).stdout.split()
                    t_ev.append(time.perf_counter() - t)
                    rgb = np.array([float(x) for x in out[:3]])
                    row.update(ev=179.0 * float(rgb @ np.array([0.265, 0.670, 0.065])), **rec)
                if converged is not None:
                    t = time.perf_counter()
                    mean, se = rtrace_illuminance(tmp / "s.oct", np.asarray(point)[None],
                                                  np.asarray(vd)[None], bounces + 1, *converged,
                                                  env=env, options=options)
                    t_ev.append(time.perf_counter() - t)
                    row.update(ev_converged=179.0 * mean[0], ev_converged_se=179.0 * se[0])
                rows.append(row)
    return pd.DataFrame(rows), {"t_rpict": t_pict, "t_rtrace": t_ev}


#: rtrace settings of the converged illuminance reference (:func:`rtrace_illuminance`): pure
#: Monte Carlo (no ambient cache, no super-sampling: ``-as`` re-samples the strata of
#: highest variance and with ``-aa 0`` and few ``-ad`` reads a small bright window seen at a
#: grazing angle low, e.g. 0.00148 for 0.00251 at -ad 1024), Russian roulette below ``-lw``
CONVERGED = ["-aa", "0", "-as", "0", "-lr", "-12", "-lw", "1e-8"]


def overcast_sky_description(ground: float, folder: str | Path) -> str:
    """CIE overcast sky of zenith luminance 1 with a sharp horizon and its ground, scene text.

    L = (1 + 2 sin alt) / 3 above the horizon, ``ground x 7 / 9`` below (the ground reflects
    the horizontal illuminance 7 pi / 9), as a ``brightfunc`` whose .cal file is written to
    ``folder``; with the sky and ground glows of :func:`sky_description`.  Not ``gensky
    -c``: its skybright.cal blends sky and ground with weights (Dz + 1.01)^+-10 over about
    10 deg either side of the horizon, which a patch sky does not; views towards distant
    windows read 2-4 % lower under the blend (the default office's centre and east views,
    rtrace -I -ab 9; benchmarks/bench_view_ev.py --gensky), under 1.1 % the others.
    ``gendaylit``'s perezlum.cal blends the same way.
    """
    cal = Path(folder) / "cie_overcast.cal"
    cal.write_text(f"overcast = if(Dz, (1 + 2 * Dz) / 3, {ground * 7 / 9:.9g});\n")
    return (f"void brightfunc skyfunc\n2 overcast {cal.resolve()}\n0\n0\n"
            "skyfunc glow sky_glow 0 0 4 1 1 1 0\nsky_glow source sky 0 0 4 0 0 1 180\n"
            "skyfunc glow ground_glow 0 0 4 1 1 1 0\n"
            "ground_glow source ground 0 0 4 0 0 -1 180\n")


def rtrace_illuminance(octree: str | Path, positions, normals, ab: int, ad: int = 2048,
                       repeats: int = 64, env=None,
                       options: tuple[str, ...] = ()) -> tuple[np.ndarray, np.ndarray]:
    """Irradiance of sensors by ``rtrace -I -ab ab`` (:data:`CONVERGED`), mean of repeats.

    Each sensor is traced ``repeats`` times (with ``-aa 0`` every trace draws new
    random numbers), so the mean converges without an ambient cache.

    Parameters
    ----------
    octree : path of the Radiance octree
    positions, normals : (n, 3) float64, world [m]
    ab : ambient bounces; the sensor's hemisphere is the first (``-ab`` = engine bounces + 1)
    ad, repeats : hemisphere samples per trace, traces per sensor
    options : more rtrace options (e.g. ``("-st", "0")``)

    Returns
    -------
    mean : (n,) float64, irradiance in the octree's radiance units (luminance of the
        sky glow 1: illuminance per unit luminance)
    standard_error : (n,) float64, of the mean
    """
    env = env or radiance_bin_env()
    rays = np.hstack([np.asarray(positions, dtype=np.float64).reshape(-1, 3),
                      np.asarray(normals, dtype=np.float64).reshape(-1, 3)])
    text = "".join(" ".join(f"{x:.6f}" for x in r) + "\n" for r in rays) * repeats
    out = subprocess.run(["rtrace", "-I+", "-h", "-w", "-ab", str(ab), "-ad", str(ad), *CONVERGED,
                          *options, str(octree)], input=text, capture_output=True, text=True, env=env,
                         check=True).stdout
    rgb = np.array(out.split(), dtype=np.float64).reshape(repeats, len(rays), 3)
    e = rgb @ np.array([0.265, 0.670, 0.065])
    return e.mean(axis=0), e.std(axis=0, ddof=1) / np.sqrt(repeats)
