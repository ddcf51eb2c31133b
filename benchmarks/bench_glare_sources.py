"""The annual path's two glare-source definitions against evalglare on rendered fisheyes.

For a few hours of the default study (sun in view, sun not in view, overcast, low light) and the
window directions of two view points:

- reference: ``rpict`` 180 deg angular fisheye (512 x 512, the scene's .rad, ``gendaylit`` sky
  of the hour, the preset's bounces, as the trade-off study's Radiance reference) and
  ``evalglare -d`` of it;
- the same picture's pixels as samples: ``glare_metrics`` with evalglare's sources (grouping and
  peak extraction) and with every pixel above 2000 cd/m2 a source ("samples");
- the study's lightfields: ``hourly_view_metrics`` with ``sources="evalglare"`` (grouped on the
  exact sample graph, ``lf_evalglare``, and on the coarse fisheye the annual path uses,
  ``lf_evalglare_raster``) and ``sources="samples"`` (each hour's own sun disc, as
  ``run_view_glare``);
- the cost of the annual evaluation of both definitions: all 3650 hours of one view direction.

Needs the lightfields of a finished run (``snakemake ... --config "accuracy={'preset': 'quick'}"``)::

    PYTHONPATH=. python benchmarks/bench_glare_sources.py results/office_default [--reuse-radiance]

(``--reuse-radiance``: take the Radiance and picture columns from the last run's CSV.)
The annual ``evalglare`` definition keeps every peak alone (``peak_groups=False``); the column
``lf_evalglare_grouped`` groups them as evalglare does.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from rtvcore.metrics.annual_glare import annual_view_glare, hourly_view_metrics
from rtvcore.sky.solar import SUN_SOLID_ANGLE
from rtvcore.metrics.glare import glare_from_picture, sample_graph, source_raster
from rtvcore.outputs.hdr import read_hdr
from rtvcore.scene.points import read_points
from rtvcore.settings.presets import accuracy_settings
from rtvcore.scene.radfile import radiance_bin_env
from rtvcore.scene.model import Scene
from rtvcore.sky.annual import AnnualSky
from rtvcore.sky.annual import hour_index, view_suns
from rtvcore.steps.inputs import study_engine, view_lightfield
from rtvcore.settings.study import study_settings
from rtvcore.validation.radiance_reference import AMBIENT, RPICT_RESOLUTION, sky_description
from rtvcore.sky.weather import read_weather

#: (view, direction, month, day, hour ending): the sun in view (DGP saturated and not), bright
#: windows without the sun in view (DGP 0.33-0.7 in the study's annual table), a dim hour
CASES = [("south_desk", "window", 12, 21, 12), ("south_desk", "window", 2, 10, 11),
         ("south_desk", "window", 6, 21, 13), ("south_desk", "east", 12, 21, 12),
         ("west_desk", "window", 6, 21, 18), ("west_desk", "window", 9, 21, 17),
         ("west_desk", "north", 6, 21, 18), ("south_desk", "window", 1, 5, 9),
         ("south_desk", "east", 5, 7, 12), ("south_desk", "window", 5, 18, 13),
         ("west_desk", "north", 5, 10, 13), ("west_desk", "window", 4, 23, 12),
         ("centre", "south", 1, 1, 9), ("centre", "south", 8, 16, 15), ("east_desk", "west", 5, 5, 12),
         ("south_desk", "window", 1, 2, 17), ("west_desk", "north", 4, 6, 18),
         ("centre", "south", 1, 2, 16), ("east_desk", "west", 1, 1, 17)]


def _evalglare(path: Path, env) -> dict:
    out = subprocess.run(["evalglare", "-d", str(path)], capture_output=True, text=True, env=env,
                         check=True).stdout
    names, values = [x for x in out.splitlines() if x.startswith("dgp,")][-1].split(":", 1)
    return dict(zip(names.split(","), (float(v) for v in values.split())))


def main(run_dir: str, reuse: bool = False) -> None:
    run = Path(run_dir)
    old = pd.read_csv(run / "bench_glare_sources.csv") if reuse else None
    cfg = json.loads((run / "study.json").read_text())
    scene = Scene.read(run / "scene.h5")
    sky = AnnualSky.read(run / "sky.h5")
    sky.suns = view_suns(sky, accuracy_settings(cfg).view_sun_spacing)
    _, views = read_points(run / "points.h5")
    w = read_weather(cfg["weather"]["file"])
    eng = study_engine(study_settings(cfg), scene)
    env = radiance_bin_env()
    bounces = accuracy_settings(cfg).bounces
    fields = {}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for view, dname, month, day, hour in CASES:
            i = views.names.index(view)
            if view not in fields:
                base = run / "work" / "lightfields" / view
                fields[view] = view_lightfield([base / "sky.h5", *sorted(base.glob("suns_*.h5"))],
                                               scene.scene_hash)[0]   # as run_view_glare merges them
            lf = fields[view]
            j = [k for k in np.flatnonzero(views.direction_view == i) if views.direction_names[k] == dname][0]
            vd, up, point = views.directions[j], views.up[i], views.positions[i]
            h = hour_index(sky, month, day, hour)
            # lightfield: the view-glare step's luminance for this hour
            sun = int(sky.suns.hour_sun[h])
            use_sun = sun >= 0 and sun in lf.suns
            d, om, coef, sval = lf.view_sphere(sun if use_sun else None, direct=False)
            lum = np.asarray(coef @ sky.patch_luminance[h].astype(np.float64), dtype=np.float64)
            if use_sun:
                lum = lum + sval * float(sky.direct_normal[h])
            t, vis = eng.disc_view(point, sky.sun_direction[h][None])
            disc = (sky.sun_direction[h][None], vis * SUN_SOLID_ANGLE,
                    np.array([sky.direct_normal[h] * t[0] / SUN_SOLID_ANGLE]))
            lfm = {s: hourly_view_metrics(d, om, lum[:, None], vd, up, disc=disc, sources=s)
                   for s in ("evalglare", "samples")}
            lfm["evalglare_grouped"] = hourly_view_metrics(d, om, lum[:, None], vd, up, disc=disc,
                                                           peak_groups=True)
            # the annual path's default grouping: on a coarse fisheye of the view (SourceRaster)
            lfm["evalglare_raster"] = hourly_view_metrics(d, om, lum[:, None], vd, up, disc=disc,
                                                          raster=source_raster(lf.sky_tree, vd, up))
            case = f"{view} {dname} {month:02d}-{day:02d} {hour:02d}h"
            lf_cols = {f"{q}_lf_{s}": float(m[q][0]) for s, m in lfm.items() for q in ("dgp", "ugr")}
            lf_cols.update({f"n_src_lf_{s}": int(m["n_sources"][0]) for s, m in lfm.items()})
            if old is not None:
                keep = old[old["case"] == case].iloc[0]
                rows.append({**{c: keep[c] for c in ("case", "max_lum_image", "dgp_evalglare", "ugr_evalglare",
                                                     "dgp_img_evalglare_def", "ugr_img_evalglare_def",
                                                     "dgp_img_samples_def", "ugr_img_samples_def")}, **lf_cols})
                continue
            # Radiance picture
            (tmp / "sky.rad").write_text(sky_description(sky.sun_direction[h], float(w.dni[h]),
                                                         float(w.dhi[h]), cfg["site"]["ground_reflectance"], env))
            with open(tmp / "s.oct", "wb") as f:
                subprocess.run(["oconv", *cfg["scene"]["files"], str(tmp / "sky.rad")], stdout=f, env=env, check=True)
            img = tmp / f"{view}_{dname}_{month:02d}{day:02d}_{hour:02d}.hdr"
            with open(img, "wb") as f:
                subprocess.run(["rpict", "-vta", "-vp", *map(str, point), "-vd", *map(str, vd), "-vu", *map(str, up),
                                "-vh", "180", "-vv", "180", "-x", str(RPICT_RESOLUTION), "-y", str(RPICT_RESOLUTION),
                                "-ps", "1", "-ab", str(bounces), *AMBIENT, str(tmp / "s.oct")],
                               stdout=f, stderr=subprocess.DEVNULL, env=env, check=True)
            ref = _evalglare(img, env)
            pic = read_hdr(img)
            pe, ps = glare_from_picture(pic), glare_from_picture_samples(pic)
            rows.append({"case": case, "max_lum_image": float(pic.luminance.max()),
                         "dgp_evalglare": ref["dgp"], "ugr_evalglare": ref["ugr"],
                         "dgp_img_evalglare_def": pe.dgp, "ugr_img_evalglare_def": pe.ugr,
                         "dgp_img_samples_def": ps.dgp, "ugr_img_samples_def": ps.ugr, **lf_cols})
            print(rows[-1], flush=True)
    table = pd.DataFrame(rows)
    table.to_csv(run / "bench_glare_sources.csv", index=False)
    with pd.option_context("display.width", 250, "display.max_columns", 30):
        print(table.round(3).to_string(index=False))
    # the lightfield sees a sun disc at the window's edge that the picture's pixels miss in one
    # hour (the same for every definition: a disc-visibility difference, not a source definition)
    lf_ok = (table["dgp_lf_samples"] - table["dgp_evalglare"]).abs() < 0.2
    sun = table["max_lum_image"] > 1e6
    for label, sel in (("all", np.ones(len(table), bool)), ("all but disc-visibility outliers", lf_ok),
                       ("  sun in view", lf_ok & sun), ("  no sun in view", lf_ok & ~sun)):
        x = table[sel]
        for kind in ("img_evalglare_def", "img_samples_def", "lf_evalglare", "lf_evalglare_raster",
                     "lf_evalglare_grouped", "lf_samples"):
            dd = (x[f"dgp_{kind}"] - x["dgp_evalglare"]).abs()
            du = (x[f"ugr_{kind}"] - x["ugr_evalglare"]).abs()
            print(f"{label:34s} {len(x):2d} {kind:21s} DGP MAD {dd.mean():.4f} max {dd.max():.4f} | "
                  f"UGR MAD {du.mean():.2f} max {du.max():.2f}")
    # cost: all analysis hours of one view direction, both definitions
    view = "west_desk"
    i = views.names.index(view)
    dirs = views.directions[views.direction_view == i]
    disc = eng.disc_view(views.positions[i], sky.sun_direction[sky.analysis_hours])
    for s in ("samples", "evalglare", "samples", "evalglare"):   # twice: warm caches, then measure
        t0 = time.perf_counter()
        annual_view_glare(fields[view], sky, dirs, views.up[i], disc=disc, sources=s)
        print(f"annual {view} {len(dirs)} directions x {len(sky.analysis_hours)} h, sources={s}: "
              f"{time.perf_counter() - t0:.1f} s")
    d, *_ = fields[view].view_sphere(None)
    t0 = time.perf_counter()
    g = sample_graph(d)
    print(f"sample graph of the sky view sphere ({len(d)} samples, {len(g.touch)} neighbour pairs): "
          f"{time.perf_counter() - t0:.2f} s")


def glare_from_picture_samples(pic):
    """The picture's pixels with every pixel above 2000 cd/m2 a source of its own."""
    from rtvcore.metrics.glare import glare_metrics
    from rtvcore.geometry.view_geometry import fisheye_directions

    h, w = pic.rgb.shape[:2]
    d, om = fisheye_directions(h, w, pic.view)
    m = om > 0
    return glare_metrics(d[m], om[m], pic.luminance[m], pic.view["vd"], pic.view["vu"], group=False)


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(args[0] if args else "results/office_default", "--reuse-radiance" in sys.argv)
