"""Annual view glare with a window group's shade closed against rpict + evalglare, and the
two-group superposition against a lightfield sampled with both groups closed.

Part 1, per scene, the workflow's operated glare (:func:`rtvcore.steps.view_glare.operated_view_glare`:
the open lightfield and the group's shade field, each hour's sun discs in the engine of its
state) with one group in its closed state (a diffusing shade, 5 % transmittance, 0.4
reflectance), against Radiance rendering the same scene with that group's glazing a ``trans``
of the same diffuse transmittance and reflectance (:func:`rtvcore.validation.radiance_reference.radiance_view`:
rpict fisheye, evalglare -d, rtrace -I for Ev; the study's own patch sky, so the renderers
alone are compared):

- ``box``: the genbox-style south room of :mod:`rtvcore.validation.facade_cases` (one 4 x 1.6 m
  clear window, group ``window``), its two views;
- ``office``: the default office, group ``south`` closed, ``west`` open, view south_desk
  looking at the window and east.

Part 2 (``office``): the hours with both groups closed, ours (the two one-group fields and the
open one superposed, :class:`rtvcore.sampling.superposed.SuperposedLightfield`) against a
lightfield sampled with both shades closed: what the sum of one-group fields leaves out
(light through one group reflected by the other group's shade).

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_shade_glare.py [--hours 8]
[--resolution 512] [--csv docs/shade_glare.csv] [--record shade_glare]`` (about 10 min at 8 hours).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parent.parent
OFFICE = REPO / "config" / "scene" / "office.rad"
SHADE_T, SHADE_R = 0.05, 0.4
UP = np.array([0.0, 0.0, 1.0])


def shade_material(name: str) -> str:
    """The closed shade as Radiance's ``trans`` (diffuse reflectance and transmittance)."""
    a = SHADE_T + SHADE_R
    return f"void trans {name}\n0\n0\n7 {a:.6g} {a:.6g} {a:.6g} 0 0 {SHADE_T / a:.6g} 0\n"


def scenes(folder: Path) -> dict:
    """name -> (scene file, Radiance file with the first group shaded, groups' modifiers, views)."""
    from rtvcore.validation.facade_cases import SOUTH_ROOM, SOUTH_VIEWS
    box = folder / "box.rad"
    box.write_text(SOUTH_ROOM)
    box_ref = folder / "box_shaded.rad"
    box_ref.write_text(SOUTH_ROOM.replace("void glass pane\n0\n0\n3 .96 .96 .96\n", shade_material("pane")))
    office_text = OFFICE.read_text()
    glass = "void glass glass_south\n0\n0\n3 0.96 0.96 0.96"
    alias = "void alias glass_west glass_south"
    if glass not in office_text or alias not in office_text:
        raise SystemExit(f"{OFFICE}: the south glazing is not defined as this benchmark expects")
    office_ref = folder / "office_shaded.rad"
    office_ref.write_text(office_text.replace(glass, shade_material("glass_south")).replace(
        alias, "void glass glass_west\n0\n0\n3 0.96 0.96 0.96"))
    office_views = {"south_desk_window": (np.array([3.3, 1.2, 1.2]), np.array([0.0, -1.0, 0.0])),
                    "south_desk_east": (np.array([3.3, 1.2, 1.2]), np.array([1.0, 0.0, 0.0]))}
    return {"box": (box, box_ref, [["pane"]], SOUTH_VIEWS),
            "office": (OFFICE, office_ref, [["glass_south"], ["glass_west"]], office_views)}


def select_hours(sky, eng, p, n: int) -> np.ndarray:
    """``n`` analysis hours: three quarters with the sun seen through the open window (DNI >
    200 W/m2 as lux > 20,000), the rest overcast, spread over the year."""
    h = sky.analysis_hours
    vis = eng.disc_view(p, sky.sun_direction[h])[1]
    sunny = h[(vis > 0.5) & (sky.direct_normal[h] > 20000)]
    dull = h[(sky.direct_normal[h] == 0) & (sky.diffuse_horizontal[h] > 5000)]
    k = (3 * n) // 4
    pick = lambda c, m: c[np.linspace(0, len(c) - 1, min(m, len(c))).astype(int)] if len(c) else c
    return np.sort(np.concatenate([pick(sunny, k), pick(dull, n - k)]))


#: part 1's table: ours against rpict + evalglare (Ev: rtrace -I) per scene and view
ONE_GROUP_TITLE = "One group closed: ours against rpict + evalglare (rtrace -I Ev)"
ONE_GROUP_COLUMNS = ["scene", "view", "hours", "Ev ours / ref (mean)", "Ev rel. MAE [%]", "DGP MAE",
                     "DGP mean error"]
#: part 2's table: the superposed one-group fields against a field sampled with both closed
BOTH_TITLE = ("Both office groups closed: the superposed one-group fields against a field sampled "
              "with both closed")
BOTH_COLUMNS = ["view", "hours", "Ev superposed / sampled (mean)", "Ev rel. MAE [%]", "DGP MAE",
                "DGP mean error"]


def one_group_rows(df: pd.DataFrame) -> list[list]:
    """Part 1's rows (:data:`ONE_GROUP_COLUMNS`) from the hours' rows."""
    rows = []
    for (scene, view), g in df.groupby(["scene", "view"], sort=False):
        e = g.dgp - g.dgp_ref
        rows.append([scene, view, len(g), g.ev.mean() / g.ev_ref.mean(),
                     100 * (np.abs(g.ev - g.ev_ref) / g.ev_ref).mean(), np.abs(e).mean(), e.mean()])
    return rows


def both_rows(two: pd.DataFrame) -> list[list]:
    """Part 2's rows (:data:`BOTH_COLUMNS`) from the hours' rows."""
    rows = []
    for view, g in two.groupby("view", sort=False):
        e = g.dgp - g.dgp_both
        rows.append([view, len(g), g.ev.mean() / g.ev_both.mean(),
                     100 * (np.abs(g.ev - g.ev_both) / g.ev_both).mean(), np.abs(e).mean(), e.mean()])
    return rows


def _line(row: list) -> str:
    *labels, ratio, rel, mae, me = row
    return "| " + " | ".join(map(str, labels)) + f" | {ratio:.3f} | {rel:.1f} % | {mae:.4f} | {me:+.4f} |"


def default_notes(args) -> str:
    """What the recorded tables compare (from the module's docstring)."""
    return (f"Annual view glare (preset {args.preset}, {args.hours} hours per view) with one window "
            "group's diffusing shade closed (5 % transmittance, 0.4 reflectance): the workflow's "
            "`operated_view_glare` against Radiance rendering the same scene with that glazing a "
            f"`trans` of the same transmittance and reflectance (rpict {args.resolution} x "
            f"{args.resolution} fisheye + `evalglare -d`, `rtrace -I` for Ev, the study's own "
            "patch sky), on the genbox-style south room of `rtvcore.validation.facade_cases` and "
            "the default office (south closed, west open); and, in the office, both groups closed: "
            "the superposed one-group fields against a lightfield sampled with both shades closed.")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hours", type=int, default=8)
    ap.add_argument("--resolution", type=int, default=512)
    ap.add_argument("--preset", default="default")
    ap.add_argument("--csv", type=Path)
    from results import record_arguments
    record_arguments(ap)
    args = ap.parse_args()

    from rtvcore.engine import make_engine
    from rtvcore.metrics.annual_glare import annual_view_glare
    from rtvcore.settings.presets import accuracy_settings
    from rtvcore.sampling.lightfield import make_point_lightfield
    from rtvcore.sampling.samplers import sample_sky
    from rtvcore.scene.model import compile_scene
    from rtvcore.settings.jobs import engine_settings, lightfield_settings
    from rtvcore.shading import GroupShading, ShadeState, state_engine
    from rtvcore.sky.annual import build_sky
    from rtvcore.sky.weather import read_epw
    from rtvcore.steps.view_glare import operated_view_glare
    from rtvcore.sampling.samplers import sample_sun_share
    from rtvcore.metrics.annual_glare import sun_discs
    from rtvcore.sky.annual import view_suns
    from rtvcore.validation.radiance_reference import radiance_view

    cfg = {"accuracy": {"preset": args.preset}, "sky": {"mf": 4}}
    weather = read_epw(REPO / "config" / "weather" / "USA_NJ_McGuire.AFB.724096_TMY3.epw")
    sky = build_sky(weather, 4)
    sky.suns = view_suns(sky, accuracy_settings(cfg).view_sun_spacing)
    ls = lightfield_settings(cfg)
    glare = {"threshold": 2000.0, "task_angle": None, "sources": "evalglare"}

    def field(eng, p):
        lf = make_point_lightfield("v", p, sample_sky(eng, p, ls))
        sample_sun_share(eng, lf, sky.suns, np.arange(sky.suns.n), sky.mf, ls)
        return lf

    rows, parts2 = [], []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for name, (scene_file, ref_file, groups, views) in scenes(folder).items():
            eng = make_engine("embree", compile_scene([str(scene_file)]), engine_settings(cfg))
            eng.set_window_groups(groups)
            shading = [GroupShading(f"g{g}", (ShadeState("closed", SHADE_T, SHADE_R),))
                       for g in range(len(groups))]
            closed = np.zeros(len(groups), dtype=np.int64)
            closed[0] = 1
            for view, (p, vd) in views.items():
                hours = select_hours(sky, eng, p, args.hours)
                t = time.perf_counter()
                fields = {"open": field(eng, p), "g0.1": field(state_engine(eng, shading, closed), p)}
                states = np.repeat(closed[:, None], len(hours), axis=1)
                ours = operated_view_glare(eng, fields, shading, states, sky, p, vd[None], UP,
                                           hours, **glare)
                t_ours = time.perf_counter() - t
                sky_rows = [(sky.sun_direction[h], float(sky.direct_normal[h]),
                             float(sky.diffuse_horizontal[h])) for h in hours]
                ref, cost = radiance_view([str(ref_file)], view, p, UP, vd[None], ["d"], hours,
                                          sky_rows, eng.settings.bounces, 0.2, workdir=folder,
                                          resolution=args.resolution, photometric=True,
                                          mf=sky.mf, patch_skies=[sky.patch_luminance[h] for h in hours])
                for i, h in enumerate(hours):
                    rows.append({"scene": name, "view": view, "hour": int(h),
                                 "sunny": bool(sky.direct_normal[h] > 0),
                                 "ev": ours["ev"][0, i], "dgp": ours["dgp"][0, i],
                                 "ev_ref": ref.iloc[i]["ev"], "dgp_ref": ref.iloc[i]["dgp"]})
                print(f"{name} {view}: {len(hours)} h, ours {t_ours:.1f} s, rpict "
                      f"{sum(cost['t_rpict']):.1f} s", file=sys.stderr, flush=True)
                if len(groups) == 2:
                    fields["g1.1"] = field(state_engine(eng, shading, [0, 1]), p)
                    both = field(state_engine(eng, shading, [1, 1]), p)
                    states = np.ones((2, len(hours)), dtype=np.int64)
                    sup = operated_view_glare(eng, fields, shading, states, sky, p, vd[None], UP,
                                              hours, **glare)
                    d = sun_discs(state_engine(eng, shading, [1, 1]), p, sky.sun_direction[hours],
                                  sky.direct_normal[hours])
                    ref2 = annual_view_glare(both, sky, vd[None], UP, hours=hours, **d, **glare)
                    parts2.append(pd.DataFrame({"view": view, "hour": hours,
                                                "ev": sup["ev"][0], "dgp": sup["dgp"][0],
                                                "ev_both": ref2["ev"][0], "dgp_both": ref2["dgp"][0]}))
    df = pd.DataFrame(rows)
    print(f"\n## {ONE_GROUP_TITLE}\n")
    print("| scene | view | hours | Ev ours / ref (mean) | Ev rel. MAE | DGP MAE | DGP mean error |")
    print("|---|---|---:|---:|---:|---:|---:|")
    tables = [(ONE_GROUP_TITLE, ONE_GROUP_COLUMNS, one_group_rows(df))]
    for row in tables[-1][2]:
        print(_line(row))
    if parts2:
        two = pd.concat(parts2)
        print(f"\n## {BOTH_TITLE}\n")
        print("| view | hours | Ev superposed / sampled (mean) | Ev rel. MAE | DGP MAE | DGP mean error |")
        print("|---|---:|---:|---:|---:|---:|")
        tables.append((BOTH_TITLE, BOTH_COLUMNS, both_rows(two)))
        for row in tables[-1][2]:
            print(_line(row))
    if args.csv:
        df.to_csv(args.csv, index=False)
    if args.record:
        from results import record, table
        record(args.record, "Glare with the shades operated against rpict + evalglare",
               [table(*t) for t in tables], args.notes or default_notes(args))


if __name__ == "__main__":
    main()
