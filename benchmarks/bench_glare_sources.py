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
        [--record glare_sources]

(``--reuse-radiance``: take the Radiance and picture columns from the last run's CSV.)
The annual ``evalglare`` definition keeps every peak alone (``peak_groups=False``); the column
``lf_evalglare_grouped`` groups them as evalglare does.
"""

from __future__ import annotations

import argparse
import json
import subprocess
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


#: the summary's columns: mean and max absolute differences from evalglare on the picture
SUMMARY_COLUMNS = ["hours", "n", "glare sources", "DGP MAD", "DGP max", "UGR MAD", "UGR max"]
#: the definitions the summary compares with evalglare
KINDS = ("img_evalglare_def", "img_samples_def", "lf_evalglare", "lf_evalglare_raster",
         "lf_evalglare_grouped", "lf_samples")
#: the cost's columns: the annual evaluation of one view, then the sample graph
COST_COLUMNS = ["view", "directions", "hours", "sources", "pass", "time [s]"]
GRAPH_COLUMNS = ["samples", "neighbour pairs", "time [s]"]


def summary_rows(table: pd.DataFrame) -> list[list]:
    """Per hour selection and glare-source definition: rows of :data:`SUMMARY_COLUMNS`."""
    # the lightfield sees a sun disc at the window's edge that the picture's pixels miss in one
    # hour (the same for every definition: a disc-visibility difference, not a source definition)
    lf_ok = (table["dgp_lf_samples"] - table["dgp_evalglare"]).abs() < 0.2
    sun = table["max_lum_image"] > 1e6
    rows = []
    for label, sel in (("all", np.ones(len(table), bool)), ("all but disc-visibility outliers", lf_ok),
                       ("  sun in view", lf_ok & sun), ("  no sun in view", lf_ok & ~sun)):
        x = table[sel]
        for kind in KINDS:
            dd = (x[f"dgp_{kind}"] - x["dgp_evalglare"]).abs()
            du = (x[f"ugr_{kind}"] - x["ugr_evalglare"]).abs()
            rows.append([label, len(x), kind, dd.mean(), dd.max(), du.mean(), du.max()])
    return rows


def _summary_line(row: list) -> str:
    return ("{:34s} {:2d} {:21s} DGP MAD {:.4f} max {:.4f} | UGR MAD {:.2f} max {:.2f}"
            .format(*row))


def case_rows(table: pd.DataFrame) -> tuple[list[str], list[list]]:
    """The per-hour table as recorded: its columns (luminance with its unit) and rows."""
    columns = ["max_lum_image [cd/m2]" if c == "max_lum_image" else c for c in table.columns]
    return columns, table.astype(object).values.tolist()


def default_notes(run: Path) -> str:
    """What the recorded tables compare (from the module's docstring)."""
    return (f"The annual path's glare sources on the lightfields of the study `{run.name}` "
            "(`hourly_view_metrics` with `sources=\"evalglare\"`, grouped on the exact sample "
            "graph and on the annual path's coarse fisheye, and with `sources=\"samples\"`), and "
            "the picture's own pixels through `glare_metrics` (evalglare's sources; every pixel "
            f"above 2000 cd/m2 a source), against `evalglare -d` on `rpict` {RPICT_RESOLUTION} x "
            f"{RPICT_RESOLUTION} 180 deg fisheyes (the scene's .rad, the hour's `gendaylit` sky, "
            f"the preset's bounces) for {len(CASES)} hours of the views' window directions (sun "
            "in view, sun not in view, overcast, low light); then the cost of the annual "
            "evaluation of both definitions for one view.")


def compare(run: Path, reuse: bool = False) -> list[tuple]:
    """The hours, the summary and the cost, printed.

    Returns
    -------
    (title, columns, rows) of each table
    """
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
    summary = summary_rows(table)
    for row in summary:
        print(_summary_line(row))
    # cost: all analysis hours of one view direction, both definitions
    view = "west_desk"
    i = views.names.index(view)
    dirs = views.directions[views.direction_view == i]
    disc = eng.disc_view(views.positions[i], sky.sun_direction[sky.analysis_hours])
    cost = []   # twice: warm caches, then measure
    for k, s in enumerate(("samples", "evalglare", "samples", "evalglare")):
        t0 = time.perf_counter()
        annual_view_glare(fields[view], sky, dirs, views.up[i], disc=disc, sources=s)
        cost.append([view, len(dirs), len(sky.analysis_hours), s, "warm-up" if k < 2 else "measured",
                     time.perf_counter() - t0])
        print("annual {} {} directions x {} h, sources={}: {:.1f} s".format(*cost[-1][:4], cost[-1][5]))
    d, *_ = fields[view].view_sphere(None)
    t0 = time.perf_counter()
    g = sample_graph(d)
    graph = [[len(d), len(g.touch), time.perf_counter() - t0]]
    print("sample graph of the sky view sphere ({} samples, {} neighbour pairs): {:.2f} s"
          .format(*graph[0]))
    return [("per hour: DGP and UGR of each definition", *case_rows(table)),
            ("mean (max) absolute difference from evalglare on the picture", SUMMARY_COLUMNS, summary),
            (f"cost: all analysis hours of {view}", COST_COLUMNS, cost),
            ("sample graph of the sky view sphere", GRAPH_COLUMNS, graph)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", nargs="?", default="results/office_default",
                    help="results/<study> of a finished run (its lightfields)")
    ap.add_argument("--reuse-radiance", action="store_true",
                    help="take the Radiance and picture columns from the last run's CSV")
    from results import record_arguments
    record_arguments(ap)
    args = ap.parse_args()
    tables = compare(Path(args.run), args.reuse_radiance)
    if args.record:
        from results import record, table
        record(args.record, f"Annual glare sources against evalglare ({Path(args.run).name})",
               [table(*t) for t in tables], args.notes or default_notes(Path(args.run)))


def glare_from_picture_samples(pic):
    """The picture's pixels with every pixel above 2000 cd/m2 a source of its own."""
    from rtvcore.metrics.glare import glare_metrics
    from rtvcore.geometry.view_geometry import fisheye_directions

    h, w = pic.rgb.shape[:2]
    d, om = fisheye_directions(h, w, pic.view)
    m = om > 0
    return glare_metrics(d[m], om[m], pic.luminance[m], pic.view["vd"], pic.view["vu"], group=False)


if __name__ == "__main__":
    main()
