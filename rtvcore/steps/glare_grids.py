"""Lightfield grids: annual glare at every point of a floor grid, in several view directions.

A grid with ``mode: lightfield`` gets a sky and sun lightfield per point (the
same samplers as the views) and, per point and direction, the hourly Ev,
DGP, DGPs and UGR of the analysis hours.  The steps, each one job of the
workflow:

1. :func:`rtvcore.steps.sampling.run_sample_grid_sky`: sky lightfields of one point chunk;
2. :func:`rtvcore.steps.sampling.run_sample_grid_suns`: sun lightfields of one point chunk
   for one share of the view suns (sun-only files; the sky stays in step 1's file);
3. :func:`run_grid_glare`: annual glare of one point chunk, (n, d, h) float32;
4. :func:`run_glare_grid_report`: the whole grid out of core, chunk by chunk:
   ``glare_grids/<grid>.h5`` (``points`` (n, 3), ``directions`` (d, 3),
   ``hours`` (h,) 0-based hours of the year, ``ev``, ``dgp``, ``dgps``, ``ugr``
   (n, d, h) float32), ``glare_grids/<grid>.csv`` (a row per point and
   direction: position, direction, mean Ev, glare autonomy ``ga_40`` = percent
   of analysis hours with DGP < 0.40, percent of hours above each DGP
   threshold, the EN 17037 protection-from-glare level, ClimateStudio's
   disturbing glare) and the grid's summary (spatial glare autonomy ``sga_40`` =
   percent of point-directions with ``ga_40`` >= 95 %, percent of points where
   every direction does, spatial disturbing glare ``sdg_38``, percent of
   point-directions reaching each EN 17037 glare level;
   :mod:`rtvcore.metrics.compliance`).

Glare is computed with the blinds open, or with ``shades: operated`` each
window group in its state of the hour as the views take it (shade fields per
point chunk, :func:`rtvcore.steps.view_glare.operated_view_glare`; the states of the
illuminance grid :func:`rtvcore.job_plan.lightfield_grid_blinds` names, the
blinds-open DGP kept as ``dgp_open``); an hour whose Ev is 0 (a dark view) has
no glare and counts as below every threshold.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from rtvcore.errors import InputError
from rtvcore.h5store import atomic_h5, open_checked, write_csv_atomic
from rtvcore.metrics.compliance import (EN17037_GLARE_LEVELS, EN17037_LEVEL_NAMES, disturbing_glare,
                                        en17037_glare_level, spatial_disturbing_glare)
from rtvcore.sampling.lightfield import read_merged_lightfields
from rtvcore.scene.model import Scene
from rtvcore.scene.points import GridSpec
from rtvcore.settings.jobs import GlareJob, ReportJob
from rtvcore.shading import with_glare_states
from rtvcore.sky.annual import AnnualSky, view_suns
from rtvcore.steps.inputs import grid_points, step_engine, view_field_paths
from rtvcore.steps.sampling import chunk_bounds
from rtvcore.steps.view_glare import operated_view_glare, view_hour_states

CHUNK_SCHEMA, CHUNK_VERSION = "rtv-glare-grid-chunk", 1
GRID_SCHEMA, GRID_VERSION = "rtv-glare-grid", 1
#: glare autonomy: DGP below this in an hour is no disturbing glare (EN 17037, honeybee)
GA_DGP = 0.40
#: a point-direction with glare autonomy of at least this [%] passes (spatial glare autonomy)
GA_PASS = 95.0
METRICS = ("ev", "dgp", "dgps", "ugr")


def horizontal_directions(n: int) -> np.ndarray:
    """``n`` horizontal view directions, the first +Y, then clockwise seen from above, (n, 3).

    4 gives +Y, +X, -Y, -X.
    """
    a = 2 * np.pi * np.arange(int(n)) / int(n)
    d = np.stack([np.sin(a), np.cos(a), np.zeros_like(a)], axis=1)
    d[np.abs(d) < 1e-12] = 0.0
    return d


def grid_view_directions(spec: GridSpec) -> tuple[list[str], np.ndarray]:
    """Names and unit directions (d, 3) of a lightfield grid's view directions: its
    ``directions`` if given, else ``view_directions`` (default 4) horizontal directions."""
    if spec.directions:
        names = [d.name for d in spec.directions]
        dirs = [np.asarray(d.direction, dtype=np.float64) for d in spec.directions]
        return names, np.asarray([v / np.linalg.norm(v) for v in dirs])
    d = horizontal_directions(spec.view_directions or 4)
    names = [f"az{int(round(np.degrees(np.arctan2(x, y)) % 360)):03d}" for x, y, _ in d]
    return names, d


def run_grid_glare(job: GlareJob, scene_path, sky_path, points_path, grid: str, chunk: int,
                   lf_paths, out, blinds_h5=None, glare_states=None) -> None:
    """Annual Ev, DGP, DGPs, UGR of one point chunk in every view direction, (n, d, h): with
    ``blinds_h5`` (grids/<grid>.h5 of an illuminance grid, ``shades: operated``) each window
    group in that grid's state of the hour, the blinds-open DGP beside (``dgp_open``)."""
    scene = Scene.read(scene_path)
    sky = AnnualSky.read(sky_path)
    g, spec = grid_points(points_path, grid), job.grid
    a, b = chunk_bounds(job.lightfield_points, len(g.positions), chunk)
    by_field = {name: read_merged_lightfields(paths, scene.scene_hash)[0]
                for name, paths in view_field_paths(lf_paths).items()}
    for name, fields in by_field.items():
        if len(fields) != b - a:
            raise InputError(f"grid '{grid}' chunk {chunk}: the {name} lightfields hold "
                             f"{len(fields)} points, the chunk has {b - a} (stale file)",
                             str(lf_paths[0]))
    if "open" not in by_field:
        raise InputError(f"grid '{grid}' chunk {chunk}: no open lightfields", str(lf_paths[0]))
    sky.suns = view_suns(sky, job.view_sun_spacing)
    _, dirs = grid_view_directions(spec)
    up = np.array([0.0, 0.0, 1.0])
    hours = sky.analysis_hours
    eng = step_engine(scene, job.engine, job.groups, sky)
    glare = job.glare.keywords()
    shading = with_glare_states(job.shading, glare_states)
    opened = np.zeros((len(shading), len(hours)), dtype=np.int8)
    states = opened
    if blinds_h5 is not None:    # shades: operated (engine embree: the config checks it)
        states = view_hour_states(shading, blinds_h5, hours)
    operated = bool(states.any())
    res = {m: np.zeros((b - a, len(dirs), len(hours)), dtype=np.float32)
           for m in METRICS + (("dgp_open",) if operated else ())}
    engines: dict = {}           # the state engines, made once for the chunk's points
    for k in range(b - a):
        point = {name: fields[k] for name, fields in by_field.items()}
        pos = by_field["open"][k].position
        r = operated_view_glare(eng, point, shading, states, sky, pos, dirs, up, hours,
                                engines, **glare)
        for m in METRICS:
            res[m][k] = r[m]
        if operated:
            res["dgp_open"][k] = operated_view_glare(eng, point, shading, opened, sky, pos, dirs,
                                                     up, hours, engines, **glare)["dgp"]
    attrs = {"grid": grid, "chunk": chunk, "start": a, "stop": b, "scene_hash": scene.scene_hash,
             "blinds": "operated" if operated else "open"}
    with atomic_h5(out, CHUNK_SCHEMA, CHUNK_VERSION, attrs) as f:
        f["hours"] = hours
        for m in res:
            f.create_dataset(m, data=res[m], compression="gzip", shuffle=True)


def glare_autonomy(dgp: np.ndarray, limit: float = GA_DGP) -> np.ndarray:
    """Percent of hours (last axis) with DGP below ``limit``; NaN (dark view) counts as below."""
    return 100.0 * np.mean(~(dgp >= limit), axis=-1)


def run_glare_grid_report(job: ReportJob, points_path, grid: str, chunk_paths, h5_out,
                          csv_out) -> dict:
    """The whole lightfield grid from its chunks, chunk by chunk (never all in memory)."""
    import pandas as pd
    g = grid_points(points_path, grid)
    names, dirs = grid_view_directions(job.grids[0])
    n, nd = len(g.positions), len(dirs)
    thresholds = job.dgp_thresholds
    parts = []
    for p in chunk_paths:
        with open_checked(p, CHUNK_SCHEMA, CHUNK_VERSION) as f:
            parts.append((int(f.attrs["start"]), int(f.attrs["stop"]), str(p)))
    parts.sort()
    covered = sum(b - a for a, b, _ in parts)
    if covered != n or any(parts[i][1] != parts[i + 1][0] for i in range(len(parts) - 1)):
        raise InputError(f"glare grid '{grid}': the chunks cover {covered} of {n} points "
                         "(a chunk is missing or stale)")
    rows = []
    with open_checked(parts[0][2], CHUNK_SCHEMA, CHUNK_VERSION) as f:
        hours, blinds = f["hours"][()], str(f.attrs.get("blinds", "open"))
    attrs = {"grid": grid, "blinds": blinds, "direction_names": json.dumps(names)}
    with atomic_h5(h5_out, GRID_SCHEMA, GRID_VERSION, attrs) as out:
        out["points"] = g.positions
        out["directions"] = dirs
        out["hours"] = hours
        for m in METRICS:
            out.create_dataset(m, shape=(n, nd, len(hours)), dtype=np.float32,
                               chunks=(1, nd, len(hours)), compression="gzip", shuffle=True)
        for a, b, p in parts:
            with open_checked(p, CHUNK_SCHEMA, CHUNK_VERSION) as f:
                if not np.array_equal(f["hours"][()], hours):
                    raise InputError("glare grid chunks hold different hours", p)
                if str(f.attrs.get("blinds", "open")) != blinds:
                    raise InputError(f"glare grid chunks hold glare with blinds "
                                     f"{f.attrs.get('blinds', 'open')} and {blinds} (stale)", p)
                block = {m: f[m][()] for m in METRICS}
                open_dgp = f["dgp_open"][()] if "dgp_open" in f else None
            for m in METRICS:
                out[m][a:b] = block[m]
            ga = glare_autonomy(block["dgp"])
            en_level = en17037_glare_level(block["dgp"])
            dg = disturbing_glare(block["dgp"])
            mean_ev = np.nanmean(block["ev"], axis=-1)
            for k in range(b - a):
                for j in range(nd):
                    row = {"x": g.positions[a + k, 0], "y": g.positions[a + k, 1],
                           "z": g.positions[a + k, 2], "direction": names[j],
                           "dx": dirs[j, 0], "dy": dirs[j, 1], "dz": dirs[j, 2],
                           "mean_ev": mean_ev[k, j], "ga_40": ga[k, j],
                           "en17037_glare_level": EN17037_LEVEL_NAMES[en_level[k, j]],
                           "disturbing_glare": bool(dg[k, j])}
                    for thr in thresholds:
                        row[f"percent_dgp_above_{thr:.2f}"] = 100.0 * float(
                            np.mean(block["dgp"][k, j] > thr))
                    if open_dgp is not None:
                        row["ga_40_blinds_open"] = float(glare_autonomy(open_dgp[k, j]))
                    rows.append(row)
    table = pd.DataFrame(rows)
    write_csv_atomic(table, csv_out, "%.4f")
    passes = (table["ga_40"].to_numpy() >= GA_PASS).reshape(n, nd)
    levels = table["en17037_glare_level"]
    return {"grid": grid, "points": n, "directions": nd, "hours": int(len(hours)),
            "sga_40": 100.0 * float(passes.mean()),
            "percent_points_all_directions_pass": 100.0 * float(passes.all(axis=1).mean()),
            "sdg_38": spatial_disturbing_glare(table["disturbing_glare"].to_numpy()),
            **{f"percent_directions_en17037_glare_{name}": 100.0 * float(
                levels.map(EN17037_LEVEL_NAMES.index).ge(EN17037_LEVEL_NAMES.index(name)).mean())
               for name, _ in EN17037_GLARE_LEVELS[::-1]},
            "blinds": blinds,
            **({"sga_40_blinds_open": 100.0 * float((table["ga_40_blinds_open"].to_numpy()
                                                     >= GA_PASS).mean())}
               if "ga_40_blinds_open" in table else {})}


def plot_glare_grid(csv: Path, out: Path, title: str, scene_path=None) -> None:
    """Glare autonomy on the plan (walls, windows and furniture outlined when the scene is
    given), one panel per view direction, the share of point-directions that pass in each."""
    import pandas as pd
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = pd.read_csv(csv)
    names = list(dict.fromkeys(t["direction"]))
    cols = min(2, len(names))
    rows = -(-len(names) // cols)
    scene = Scene.read(scene_path) if scene_path else None
    fig, axes = plt.subplots(rows, cols, figsize=(6.2 * cols, 4.4 * rows), dpi=110, squeeze=False)
    for ax in axes.ravel()[len(names):]:
        ax.set_axis_off()
    sc = None
    for ax, name in zip(axes.ravel(), names):
        s = t[t["direction"] == name]
        if scene is not None:
            from rtvcore.outputs.plan import draw_plan_outline
            draw_plan_outline(ax, scene, float(s["z"].mean()), legend=False)
        sc = ax.scatter(s["x"], s["y"], c=s["ga_40"], cmap="RdYlGn", vmin=50, vmax=100, s=90,
                        marker="s", edgecolors="k", linewidths=0.3, zorder=3)
        ax.quiver(s["x"], s["y"], s["dx"], s["dy"], scale=30, width=0.004, color="k", zorder=4)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"looking {name}: {100 * float((s['ga_40'] >= GA_PASS).mean()):.0f} % of "
                     f"points reach {GA_PASS:.0f} %", fontsize=10)
    fig.colorbar(sc, ax=axes.ravel().tolist(), shrink=0.8,
                 label="glare autonomy: % of analysis hours with DGP < 0.40")
    fig.suptitle(title + " (blinds open)", fontsize=11)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
