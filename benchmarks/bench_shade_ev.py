"""View Ev with closed diffusing shades on the default office against a converged rtrace -I.

The office's shaded Ev reads low in sunny hours (docs/measurements.md "Glare with the shades
operated"); this isolates it. For each ``--variant`` of the office (``as_is``; ``matte_louvers``:
the louvers without their gloss; ``opaque_skylight``: the skylight panel opaque), each
``--states`` (``south``: the south group closed; ``both``: both groups) and each ``--hours``,
ours is the workflow's view path (a lightfield sampled with the shaded engine, each hour's sun
discs, :func:`rtvcore.steps.view_glare.operated_view_glare`) at the south desk looking at the window, the
reference ``rtrace -I -ab 9 -ad 2048 -aa 0`` averaged over ``--repeats`` traces
(:func:`rtvcore.validation.radiance_reference.rtrace_illuminance`) of the same scene with the
shaded glazing a Radiance ``trans`` (:func:`bench_shade_glare.shade_material`), on the study's
own patch sky.

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_shade_ev.py --variant as_is
matte_louvers --states south both --hours 1694 6614 37 [--view-sun-spacing 0.5] [--record shade_ev]``
(about 10 s per row).
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from bench_shade_glare import OFFICE, REPO, UP, shade_material

GLOSSY_LOUVERS = "void plastic louver_mat\n0\n0\n5 0.60 0.60 0.60 0.03 0.10"
SKYLIGHT = "void trans skylight_trans\n0\n0\n7 0.85 0.85 0.85 0 0 0.6 0"
GLASS_SOUTH = "void glass glass_south\n0\n0\n3 0.96 0.96 0.96"
GLASS_WEST = "void alias glass_west glass_south"


def variant_text(variant: str) -> str:
    text = OFFICE.read_text()
    for needed in (GLOSSY_LOUVERS, SKYLIGHT, GLASS_SOUTH, GLASS_WEST):
        if needed not in text:
            raise SystemExit(f"{OFFICE}: not the office this benchmark expects ({needed.splitlines()[0]})")
    if variant == "matte_louvers":
        text = text.replace(GLOSSY_LOUVERS, "void plastic louver_mat\n0\n0\n5 0.60 0.60 0.60 0 0")
    elif variant == "opaque_skylight":
        text = text.replace(SKYLIGHT, "void plastic skylight_trans\n0\n0\n5 0.5 0.5 0.5 0 0")
    elif variant != "as_is":
        raise SystemExit(f"unknown variant {variant}")
    return text


def reference_text(text: str, states: str) -> str:
    """The scene with the shaded groups' glazing a ``trans`` shade (the west one its own glass
    again where it stays open)."""
    west = shade_material("glass_west") if states == "both" else "void glass glass_west\n0\n0\n3 0.96 0.96 0.96"
    return text.replace(GLASS_SOUTH, shade_material("glass_south")).replace(GLASS_WEST, west)


#: the printed table's columns, the reference's standard error a column of its own
COLUMNS = ["office", "closed", "hour", "DNI [lx]", "ours Ev [lx]", "rtrace Ev [lx]",
           "rtrace standard error [lx]", "ours / ref"]


def _line(row: list) -> str:
    variant, states, h, dni, ev, ref, se, ratio = row
    return f"| {variant} | {states} | {h} | {dni:.0f} | {ev:.0f} | {ref:.0f} +- {se:.0f} | {ratio:.3f} |"


def default_notes(args, spacing: float) -> str:
    """What the recorded table compares (from the module's docstring)."""
    return ("View Ev at the default office's south desk looking at the window with closed "
            "diffusing shades: ours (the workflow's view path, `operated_view_glare`: a lightfield "
            f"sampled with the shaded engine, each hour's sun discs; view suns every {spacing:g} "
            "deg) against `rtrace -I -ab 9 -ad 2048 -aa 0` averaged over "
            f"{args.repeats} traces of the same scene with the shaded glazing a Radiance `trans`, "
            "on the study's own patch sky; office variants "
            f"{', '.join(args.variant)}, closed groups {', '.join(args.states)}.")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", nargs="+", default=["as_is"])
    ap.add_argument("--states", nargs="+", default=["south", "both"])
    ap.add_argument("--hours", nargs="+", type=int, default=[1694, 6614, 37])
    ap.add_argument("--view-sun-spacing", type=float, default=None)
    ap.add_argument("--repeats", type=int, default=24)
    from results import record_arguments
    record_arguments(ap)
    args = ap.parse_args()

    from rtvcore.engine import make_engine
    from rtvcore.settings.presets import accuracy_settings
    from rtvcore.sampling.lightfield import make_point_lightfield
    from rtvcore.sampling.samplers import sample_sky
    from rtvcore.scene.model import compile_scene
    from rtvcore.scene.radfile import radiance_bin_env
    from rtvcore.settings.jobs import engine_settings, lightfield_settings
    from rtvcore.shading import GroupShading, ShadeState, state_engine
    from rtvcore.sky.annual import build_sky
    from rtvcore.sky.radsky import write_hour_sky
    from rtvcore.sky.weather import read_epw
    from rtvcore.steps.view_glare import operated_view_glare
    from rtvcore.sampling.samplers import sample_sun_share
    from rtvcore.sky.annual import view_suns
    from rtvcore.validation.radiance_reference import rtrace_illuminance

    acc = {"preset": "default"}
    if args.view_sun_spacing:
        acc["view_sun_spacing"] = args.view_sun_spacing
    cfg = {"accuracy": acc, "sky": {"mf": 4}}
    sky = build_sky(read_epw(REPO / "config" / "weather" / "USA_NJ_McGuire.AFB.724096_TMY3.epw"), 4)
    sky.suns = view_suns(sky, accuracy_settings(cfg).view_sun_spacing)
    ls = lightfield_settings(cfg)
    hours = np.array(args.hours)
    need = np.unique(sky.suns.hour_sun[hours])
    need = need[need >= 0]
    p, vd = np.array([3.3, 1.2, 1.2]), np.array([0.0, -1.0, 0.0])
    shading = [GroupShading(f"g{g}", (ShadeState("closed", 0.05, 0.4),)) for g in range(2)]
    env = radiance_bin_env()
    print(f"view suns every {accuracy_settings(cfg).view_sun_spacing:g} deg, south desk looking "
          f"at the window, rtrace -I -ab 9 -ad 2048 -aa 0 x {args.repeats}\n")
    print("| office | closed | hour | DNI [lx] | ours Ev [lx] | rtrace Ev [lx] | ours / ref |")
    print("|---|---|---:|---:|---:|---:|---:|")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for variant in args.variant:
            text = variant_text(variant)
            (folder / "ours.rad").write_text(text)
            eng = make_engine("embree", compile_scene([str(folder / "ours.rad")]), engine_settings(cfg))
            eng.set_window_groups([["glass_south"], ["glass_west"]])
            for states in args.states:
                combo = np.array([1, 1 if states == "both" else 0])
                e = state_engine(eng, shading, combo)
                lf = make_point_lightfield("v", p, sample_sky(e, p, ls))
                sample_sun_share(e, lf, sky.suns, need, sky.mf, ls)
                name = "+".join(f"g{g}.1" for g in np.flatnonzero(combo))
                ours = operated_view_glare(eng, {"open": lf, name: lf}, shading,
                                           np.repeat(combo[:, None], len(hours), axis=1), sky, p,
                                           vd[None], UP, hours)["ev"][0]
                (folder / "ref.rad").write_text(reference_text(text, states))
                for h, ev in zip(hours, ours):
                    write_hour_sky(folder, "sky", sky.patch_luminance[h], sky.mf,
                                   sky.sun_direction[h], float(sky.direct_normal[h]))
                    with open(folder / "s.oct", "wb") as f:
                        subprocess.run(["oconv", str(folder / "ref.rad"), str(folder / "sky.rad")],
                                       stdout=f, env=env, check=True, cwd=folder)
                    m, se = rtrace_illuminance(folder / "s.oct", p[None], vd[None], ab=9, ad=2048,
                                               repeats=args.repeats,
                                               env={**env, "RAYPATH": f"{folder}:{env.get('RAYPATH', '.')}"})
                    ref = 179.0 * m[0]
                    rows.append([variant, states, int(h), float(sky.direct_normal[h]), ev, ref,
                                 179 * se[0], ev / ref])
                    print(_line(rows[-1]), flush=True)
    if args.record:
        from results import record, table
        spacing = accuracy_settings(cfg).view_sun_spacing
        record(args.record, "View Ev with closed diffusing shades against a converged rtrace -I",
               [table(f"south desk looking at the window, view suns every {spacing:g} deg",
                      COLUMNS, rows)],
               args.notes or default_notes(args, spacing))


if __name__ == "__main__":
    main()
