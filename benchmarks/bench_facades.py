"""Annual view glare on the facade cases against rpict + evalglare of the same hours.

For each case of :mod:`rtvcore.validation.facade_cases` and each of its views, ``--hours``
hours spread over the year whose sun (the hour's own, mid-hour, from the default study's
weather) shows an image in the facade across the street from that view (the rough pane:
is seen through the window), sunny (DNI > 200 W/m2); ours is the workflow's annual view path (sky and sun lightfields
of the ``--preset``, each hour's exact sun discs, ``annual_view_glare``), the reference
:func:`rtvcore.validation.radiance_reference.radiance_view` (a 2048 x 2048 rpict fisheye of
gendaylit's sky from the same illuminances, ``-L``, at the preset's bounces; evalglare -d,
whose image Ev is the Ev reference: rtrace -I does not see the sun in glass, and at 512
pixels the sun's image covers 1-2 pixels).  Printed per case:
the hours, MAE and mean signed error of DGP, relative MAE of Ev, over all hours and over
those with reference DGP in [0.25, 0.75]; ``--csv`` writes the rows.

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_facades.py [--cases glass_facade
...] [--hours 20] [--preset default] [--resolution 2048] [--csv docs/facades.csv]`` (about 35 s
of rpict per hour and view at 2048 pixels).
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
WEATHER = REPO / "config" / "weather" / "USA_NJ_McGuire.AFB.724096_TMY3.epw"
#: rpict samples every specular lobe (its default -st 0.15 turns the sky's glossy reflection
#: in a facade of specularity <= 0.15 into diffuse light: the metal facade's sky part then
#: reads 13 % lower along the facade than the material's own lobe gives); the smooth and
#: transmitting cases are the same either way
RADIANCE_OPTIONS = ("-st", "0")


def spread(hours: np.ndarray, n: int) -> np.ndarray:
    """At most ``n`` of ``hours`` spread evenly over them."""
    return hours[np.linspace(0, len(hours) - 1, min(n, len(hours))).astype(int)] if len(hours) else hours


def run_case(case: str, n_hours: int, preset: str, folder: Path, resolution: int,
             reference: pd.DataFrame | None = None, patch_sky: bool = False,
             bounces: int | None = None, hours_by: str = "images",
             converged: tuple[int, int] | None = None, overrides: dict | None = None,
             extend: bool = False) -> pd.DataFrame:
    from rtvcore.engine import make_engine
    from rtvcore.metrics.annual_glare import annual_view_glare
    from rtvcore.settings.presets import accuracy_settings
    from rtvcore.sampling import samplers as sampling
    from rtvcore.sampling.lightfield import make_point_lightfield
    from rtvcore.scene.model import compile_scene
    from rtvcore.settings.jobs import engine_settings, lightfield_settings
    from rtvcore.sky.annual import build_sky
    from rtvcore.sky.weather import read_epw
    from rtvcore.metrics.annual_glare import sun_discs
    from rtvcore.sky.annual import view_suns
    from rtvcore.validation.facade_cases import case_files, case_text, case_views, selection_case
    from rtvcore.validation.radiance_reference import radiance_view

    path = folder / f"{case}.rad"
    path.write_text(case_text(case))
    for name, text in case_files(case, folder).items():
        (folder / name).write_text(text)
    weather = read_epw(WEATHER)
    cfg = {"accuracy": {"preset": preset, **({"bounces": bounces} if bounces else {}),
                        **(overrides or {})}, "sky": {"mf": 4}}
    sky = build_sky(weather, 4)
    eng = make_engine("embree", compile_scene([str(path)]), engine_settings(cfg))
    sel_case, by_image = selection_case(case)
    (folder / "select.rad").write_text(case_text(sel_case))
    select = make_engine("embree", compile_scene([str(folder / "select.rad")]), engine_settings(cfg))
    ls = lightfield_settings(cfg)
    rows = []
    for view, (p, vd) in case_views(case).items():
        up = np.array([0.0, 0.0, 1.0])
        hours = sky.analysis_hours
        # the hours whose sun the facade plane mirrors into the view (the polished case's
        # geometry: a rough facade has no image plane, its lobe is centred there), or that see
        # the sun through the window (the rough pane as clear glass: its lobe is centred there)
        if by_image:
            _, _, vis = select.mirror_discs(p, sky.sun_direction[hours])
        else:
            vis = select.disc_view(p, sky.sun_direction[hours])[1][:, None]
        seen = vis.max(axis=1) > 0.5
        cand = hours[seen & (weather.dni[hours] > 200)]
        # an earlier run's rpict rows of this case and view: their hours (same case text,
        # weather, preset), only ours recomputed
        old = None if reference is None else reference[(reference.case == case)
                                                       & (reference.view == view)].set_index("hour")
        stored = np.sort(old.index.to_numpy()) if old is not None else np.zeros(0, dtype=int)
        by = "stored" if len(stored) and not extend else hours_by
        if by == "stored":
            cand = stored
        elif by == "in_range":     # sunny hours, first those the case's selection picks
            cand = hours[weather.dni[hours] > 100]
        # --extend: the stored hours and up to n_hours in all, the new ones picked as hours_by
        # picks them among the others (only they are rendered)
        n_new = n_hours
        if extend:
            cand = np.setdiff1d(cand, stored)
            n_new = max(n_hours - len(stored), 0)
        t = time.perf_counter()
        lf = make_point_lightfield(view, p, sampling.sample_sky(eng, p, ls))
        sky.suns = view_suns(sky, accuracy_settings(cfg).view_sun_spacing)
        # (the default's suns those of its hours alone: a sun's field is as it was measured)
        need = np.unique(sky.suns.hour_sun[np.concatenate(
            [stored, cand if by == "in_range" else spread(cand, n_new)]).astype(np.int64)])
        need = need[need >= 0]
        for j, sf in zip(need, sampling.sample_suns(eng, p, sky.suns.directions[need], lf.sky, ls)):
            lf.suns[int(j)] = sf

        def glare(hs):
            return annual_view_glare(lf, sky, vd[None], up, hours=hs,
                                     **sun_discs(eng, p, sky.sun_direction[hs], sky.direct_normal[hs]))
        if by == "in_range":
            d = glare(cand)["dgp"][0]
            ok = (d >= 0.25) & (d <= 0.75)
            first = cand[ok & seen[np.searchsorted(hours, cand)]]
            rest = np.setdiff1d(cand[ok], first)
            cand = np.concatenate([spread(first, n_new), spread(rest, n_new - min(n_new, len(first)))])
            cand.sort()
        fresh = spread(cand, n_new) if by != "stored" else np.zeros(0, dtype=int)
        sel = np.sort(np.concatenate([stored, fresh]).astype(np.int64)) if extend \
            else (cand if by == "stored" else fresh)
        ours = glare(sel)
        t_ours = time.perf_counter() - t
        kept = np.isin(sel, stored)
        ref = pd.DataFrame(index=range(len(sel)), columns=["ev_image", "ev", "dgp"], dtype=float)
        stored_cols = {"ev_image": "ev_ref", "ev": "ev_rtrace", "dgp": "dgp_ref"}
        if converged and extend and "ev_converged" in old:     # kept where stored
            stored_cols.update(ev_converged="ev_converged", ev_converged_se="ev_converged_se")
        for k, col in stored_cols.items():
            if kept.any():
                ref.loc[kept, k] = old.loc[sel[kept], col].to_numpy()
        have_converged = ref["ev_converged"].notna().to_numpy() if "ev_converged" in ref \
            else np.zeros(len(sel), dtype=bool)

        def radiance_rows(rows_at, pictures):
            """rpict + evalglare (``pictures``) and / or the converged rtrace -I at these rows."""
            hs = sel[rows_at]
            sky_rows = [(sky.sun_direction[h], float(sky.direct_normal[h]),
                         float(sky.diffuse_horizontal[h])) for h in hs]
            new, c = radiance_view([str(path)], view, p, up, vd[None], ["d"], hs, sky_rows,
                                   eng.settings.bounces, 0.2, workdir=folder,
                                   resolution=resolution, photometric=True,
                                   options=RADIANCE_OPTIONS, mf=sky.mf,
                                   patch_skies=[sky.patch_luminance[h] for h in hs]
                                   if patch_sky else None, converged=converged,
                                   pictures=pictures)
            keys = (("ev_image", "ev", "dgp") if pictures else ()) + \
                (("ev_converged", "ev_converged_se") if converged else ())
            for k in keys:
                ref.loc[rows_at, k] = new[k].to_numpy()
            return sum(c["t_rpict"])

        # pictures of the hours not stored; the converged rtrace -I wherever it is not stored
        t_rpict = 0.0
        if (~kept).any():
            t_rpict += radiance_rows(np.flatnonzero(~kept), True)
        if converged and (kept & ~have_converged).any():
            t_rpict += radiance_rows(np.flatnonzero(kept & ~have_converged), False)
        for i, h in enumerate(sel):
            r = ref.iloc[i]
            rows.append({"case": case, "view": view, "hour": int(h), "ev": ours["ev"][0, i],
                         "dgp": ours["dgp"][0, i], "ev_ref": r["ev_image"], "ev_rtrace": r["ev"],
                         "dgp_ref": r["dgp"],
                         **({k: r[k] for k in ("ev_converged", "ev_converged_se")}
                            if converged else {})})
        print(f"{case} {view}: {len(sel)} hours ({int((~kept).sum())} rendered), ours {t_ours:.1f} s, "
              f"rpict {t_rpict:.1f} s",
              file=sys.stderr, flush=True)
    return pd.DataFrame(rows)


#: columns of the summary: over all hours, then over those with reference DGP in [0.25, 0.75]
SUMMARY_COLUMNS = ["case", "hours", "DGP MAE", "DGP mean error", "Ev rel. MAE %",
                   "hours in [0.25, 0.75]", "DGP MAE", "DGP mean error", "Ev rel. MAE %",
                   "Ev rel. MAE % against rtrace -I (which sees no sun in glass)"]


def summary_rows(df: pd.DataFrame) -> list[list]:
    """Per case: hours, DGP MAE, mean signed DGP error, Ev relative MAE against the picture
    (all hours, then reference DGP in [0.25, 0.75]), and Ev against rtrace -I's."""
    rows = []
    for case, g in df.groupby("case", sort=False):
        row = [case]
        for sub in (g, g[(g.dgp_ref >= 0.25) & (g.dgp_ref <= 0.75)]):
            e = sub.dgp - sub.dgp_ref
            rel = (np.abs(sub.ev - sub.ev_ref) / sub.ev_ref).mean() if len(sub) else np.nan
            row += [len(sub), float(np.abs(e).mean()), float(e.mean()), float(100 * rel)]
        row.append(float(100 * (np.abs(g.ev - g.ev_rtrace) / g.ev_rtrace).mean()))
        rows.append(row)
    return rows


#: columns of the Ev table against the converged rtrace -I (``--converged``)
CONVERGED_COLUMNS = ["case", "hours", "ours: mean error %", "ours: rel. MAE %",
                     "picture: mean error %", "rtrace -I (cached): mean error %",
                     "converged: mean standard error %"]


def converged_rows(df: pd.DataFrame) -> list[list]:
    """Per case: ours, the picture's Ev and the cached rtrace -I's against the converged Ev
    (mean signed and mean absolute relative errors), and the converged Ev's own standard error."""
    rows = []
    for case, g in df.groupby("case", sort=False):
        c = g.ev_converged
        rows.append([case, len(g), float(100 * (g.ev / c - 1).mean()),
                     float(100 * (np.abs(g.ev / c - 1)).mean()),
                     float(100 * (g.ev_ref / c - 1).mean()),
                     float(100 * (g.ev_rtrace / c - 1).mean()),
                     float(100 * (g.ev_converged_se / c).mean())])
    return rows


def summary(df: pd.DataFrame) -> str:
    lines = ["| case | hours | DGP MAE | DGP mean error | Ev rel. MAE | hours in [0.25, 0.75] | "
             "DGP MAE | DGP mean error | Ev rel. MAE |", "|---|---|---|---|---|---|---|---|---|"]
    for r in summary_rows(df):
        parts = [f"{n} | {mae:.4f} | {me:+.4f} | {rel:.2f} %" for n, mae, me, rel
                 in (r[1:5], r[5:9])]
        lines.append(f"| {r[0]} | " + " | ".join(parts) + " |")
    return "\n".join(lines)


def labelled_rows(entry: str) -> pd.DataFrame:
    """The rows of an earlier ``--csv``: ``PATH``, or ``LABEL=PATH`` whose cases are then
    summarised as ``case (LABEL)`` (one case measured against several references)."""
    label, _, path = entry.rpartition("=")
    df = pd.read_csv(path)
    if label:
        df["case"] = df["case"] + f" ({label})"
    return df


def accuracy_override(text: str) -> tuple[str, object]:
    """``KEY=VALUE`` of ``--accuracy``: the value as YAML reads it (a number, a word)."""
    import yaml
    key, _, value = text.partition("=")
    return key, yaml.safe_load(value)


def main() -> None:
    from rtvcore.validation.facade_cases import ALL_CASES
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=list(ALL_CASES))
    ap.add_argument("--resolution", type=int, default=2048, help="rpict pixels per side")
    ap.add_argument("--hours", type=int, default=20, help="hours per view")
    ap.add_argument("--preset", default="default")
    ap.add_argument("--bounces", type=int, help="diffuse bounces of both sides (ours and rpict's "
                    "-ab) instead of the preset's: a shade that scatters both ways makes the "
                    "reference's ambient tree costly at 8")
    ap.add_argument("--hours-by", choices=("images", "in_range"), default="images",
                    help="the hours: sunny ones whose sun the case shows (its image in the facade, "
                         "or seen through the window), or sunny ones (DNI > 100 W/m2) whose DGP "
                         "(ours) is in [0.25, 0.75], those first")
    ap.add_argument("--converged", nargs=2, type=int, metavar=("AD", "REPEATS"),
                    help="add the view's Ev by rtrace -I without the ambient cache (-aa 0, AD "
                         "divisions, mean of REPEATS traces; with --reference-csv only that is "
                         "run): the reference both Radiance figures approximate")
    ap.add_argument("--accuracy", nargs="*", default=[], metavar="KEY=VALUE",
                    help="accuracy settings over the preset's (e.g. sky_budget=0.032)")
    ap.add_argument("--csv", help="write the rows here")
    ap.add_argument("--md", help="write the table here (markdown, with the command)")
    ap.add_argument("--sky", choices=("gendaylit", "patches"), default="gendaylit",
                    help="the reference's sky: gendaylit -L of the same illuminances, or the "
                         "study's own patch sky (the renderers compared alone)")
    ap.add_argument("--reference-csv", help="take the hours and rpict rows of each case and view "
                                            "from this earlier --csv (only ours is recomputed)")
    ap.add_argument("--extend", action="store_true",
                    help="with --reference-csv: keep its hours and rows and add hours (picked as "
                         "--hours-by picks them among the others) up to --hours per view; only "
                         "the new ones are rendered")
    ap.add_argument("--from-csv", nargs="+", metavar="[LABEL=]PATH",
                    help="summarise these rows (of earlier --csv runs) instead of running; a "
                         "LABEL is added to the case names")
    from results import record_arguments
    record_arguments(ap)
    a = ap.parse_args()
    if a.extend and not a.reference_csv:
        ap.error("--extend adds hours to a --reference-csv")
    from results import table as result_table
    if a.from_csv:
        df = pd.concat([labelled_rows(f) for f in a.from_csv], ignore_index=True)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            ref = pd.read_csv(a.reference_csv) if a.reference_csv else None
            df = pd.concat([run_case(c, a.hours, a.preset, Path(tmp), a.resolution, ref,
                                     a.sky == "patches", a.bounces, a.hours_by,
                                     tuple(a.converged) if a.converged else None,
                                     dict(accuracy_override(x) for x in a.accuracy), a.extend)
                            for c in a.cases],
                           ignore_index=True)
    if a.csv:
        df.to_csv(a.csv, index=False)
    table = summary(df)
    tables = [result_table("", SUMMARY_COLUMNS, summary_rows(df))]
    if "ev_converged" in df:
        crow = converged_rows(df)
        tables.append(result_table("Ev against rtrace -I without the ambient cache",
                                   CONVERGED_COLUMNS, crow))
        table += ("\n\nEv against rtrace -I without the ambient cache:\n\n| "
                  + " | ".join(CONVERGED_COLUMNS) + " |\n|" + "---|" * len(CONVERGED_COLUMNS)
                  + "".join(f"\n| {r[0]} | {r[1]} | " + " | ".join(f"{x:+.2f}" for x in r[2:]) + " |"
                            for r in crow))
    print(table)
    if a.record:
        from results import record
        record(a.record, f"Facade and glazing cases: annual view glare against rpict + evalglare "
               f"({a.record})", tables,
               a.notes or (f"Preset {a.preset}{f', {a.bounces} bounces' if a.bounces else ''}, "
                           f"{a.resolution} x {a.resolution} fisheyes, {a.sky} sky; the cases "
                           "are `rtvcore/validation/facade_cases.py`; Ev against the picture's "
                           "(rtrace -I does not see the sun in glass) and against rtrace -I's."))
    if a.md:
        Path(a.md).write_text(
            "# Facade and glazing cases against rpict + evalglare\n\n"
            "Written by `benchmarks/bench_facades.py` (" + " ".join(sys.argv[1:]) + f", preset "
            f"{a.preset}{f', {a.bounces} bounces' if a.bounces else ''}, {a.resolution} x "
            f"{a.resolution} fisheyes); the cases are "
            "`rtvcore/validation/facade_cases.py`. Ev reference: evalglare's image Ev (rtrace -I "
            "does not see the sun in glass).\n\n" + table + "\n")


if __name__ == "__main__":
    main()
