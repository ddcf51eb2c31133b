"""View Ev under a CIE overcast sky: sky lightfield, the same engine's sensor, rtrace -I.

Usage: python benchmarks/bench_view_ev.py [--bounces 3] [--seeds 1 2 3 4] [--ab 4 5]
       [--repeats 64] [--scenes box office] [--gensky] [--record view_ev]

For view points of the side-lit box room (:mod:`rtvcore.validation.box_room`) and of
the default office, per view direction: Ev of the sky lightfield (``sample_sky`` with the
default preset's sampler, Voronoi solid angles, cosine about the view direction; one
lightfield per seed), Ev of the same engine's dense sensor (4 x 16384 paths) at the same
bounces, and the converged Radiance reference ``rtrace -I -ab N -aa 0 -as 0`` (mean of
``--repeats`` traces at -ad 2048) for each ``--ab``.  The sky is the CIE overcast formula with a
sharp horizon (``overcast_sky_description``: zenith 1, ground 0.2 x 7 / 9); ours the same
at the Reinhart patch centres (MF 4).
Printed: each value and the lightfield's deviation from the sensor per seed, and the
sensor's from each Radiance reference.  ``--gensky``: also the deepest ``--ab`` under
``gensky -c`` (skybright.cal blends sky and ground over about 10 deg either side of the
horizon) against the sharp horizon.  An engine's ``bounces`` are ``-ab bounces + 1``
for a sensor (its hemisphere is Radiance's first ambient level).
"""

from __future__ import annotations

import argparse
import dataclasses
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from bench_engine import overcast_vector
from rtvcore.validation.box_room import BOX_ROOM
from default_study import REPO, DefaultStudy

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.sampling.lightfield import voronoi_solid_angles
from rtvcore.settings.jobs import engine_settings, lightfield_settings
from rtvcore.scene.radfile import radiance_bin_env
from rtvcore.sampling.samplers import sample_sky
from rtvcore.scene.model import compile_scene
from rtvcore.validation.radiance_reference import overcast_sky_description, rtrace_illuminance

#: view points and directions: the box room's back (7 m from the window) and front (2 m),
#: the default study's workstation views
VIEWS = {
    "box": [((2.5, 7, 1.2), (0, 1, 0)), ((2.5, 7, 1.2), (0, -1, 0)), ((2.5, 2, 1.2), (1, 0, 0)),
            ((2.5, 2, 1.2), (0, -1, 0))],
    "office": [((3.3, 1.2, 1.2), (1, 0, 0)), ((3.3, 1.2, 1.2), (0, -1, 0)), ((1.2, 4, 1.2), (0, 1, 0)),
               ((6, 4, 1.2), (0, -1, 0)), ((11, 3.5, 1.2), (-1, 0, 0))],
}


def lightfield_ev(engine, point, direction, settings, sky_vector) -> float:
    """Ev of one sky lightfield under ``sky_vector`` (p,), per unit zenith luminance."""
    sky = sample_sky(engine, point, settings)
    d = sky.directions.astype(np.float64)
    cos = d @ direction
    om = voronoi_solid_angles(d)
    return float(np.sum(np.where(cos > 0, om * cos * (sky.coefficients @ sky_vector), 0.0)))


def columns(args) -> list[str]:
    """The views' table: the printed line's values, deviations and standard errors in %."""
    cols = ["scene", "point", "direction", "sensor", "sensor +- [%]"]
    cols += [f"lightfield - sensor, seed {seed} [%]" for seed in args.seeds]
    cols += ["lightfield - sensor, mean [%]", "lightfield time each [s]"]
    for ab in args.ab:
        cols += [f"rtrace -ab {ab}", f"rtrace -ab {ab} +- [%]", f"sensor - rtrace -ab {ab} [%]"]
    if args.gensky:
        cols += [f"gensky -c -ab {max(args.ab)}", "gensky -c +- [%]",
                 "gensky -c - sharp horizon [%]"]
    return cols


def _point(x: np.ndarray) -> str:
    """A point or direction as recorded: ``(2.5, 7.0, 1.2)``."""
    return str(tuple(float(v) for v in x))


def _view_line(view: str, row: list, args) -> str:
    """A row of :func:`columns` as printed, ``view`` its point and direction."""
    _, _, _, ref, sd, *rest = row
    n = len(args.seeds)
    dev, (mean, t), rest = rest[:n], rest[n:n + 2], rest[n + 2:]
    line = (f"  {view}: sensor {ref:.5g} (+-{sd:.1f}%), "
            f"lightfield - sensor {' '.join(f'{x:+.1f}%' for x in dev)} (mean {mean:+.1f}%, "
            f"{t:.2f} s each)")
    for ab in args.ab:
        m, se, d, rest = *rest[:3], rest[3:]
        line += f"; rtrace -ab {ab} {m:.5g} (+-{se:.1f}%): sensor {d:+.1f}%"
    if args.gensky:
        g, gse, d = rest
        line += f"; gensky -c {g:.5g} (+-{gse:.1f}%): {d:+.1f}% of the sharp horizon"
    return line


def default_notes(args) -> str:
    """What the recorded tables compare (from the module's docstring)."""
    scenes = {"box": "the side-lit box room of `rtvcore.validation.box_room`",
              "office": "the default office"}
    return ("View Ev under a CIE overcast sky with a sharp horizon at view points of "
            f"{' and '.join(scenes[s] for s in scenes if s in args.scenes)}, "
            f"{args.bounces} bounces: the sky lightfield (`sample_sky` with the default preset's "
            "sampler, Voronoi solid angles; one lightfield per seed) against the same engine's "
            "dense sensor (4 x 16384 paths), and that sensor against `rtrace -I -aa 0 -as 0` "
            f"(mean of {args.repeats} traces at -ad 2048) at -ab {', '.join(map(str, args.ab))}"
            + ("; also `gensky -c` against the sharp horizon" if args.gensky else "") + ".")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bounces", type=int, default=3)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    ap.add_argument("--ab", type=int, nargs="+", default=[4, 5])
    ap.add_argument("--repeats", type=int, default=64)
    ap.add_argument("--scenes", nargs="+", default=["box", "office"], choices=list(VIEWS))
    ap.add_argument("--gensky", action="store_true")
    from results import record_arguments
    record_arguments(ap)
    args = ap.parse_args()
    st = DefaultStudy()
    cfg = st.cfg
    sky_vector = overcast_vector(4)
    env = radiance_bin_env()
    devs, rows = [], []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "sky.rad").write_text(overcast_sky_description(0.2, tmp))
        for name in args.scenes:
            files = [str(REPO / f) for f in cfg["scene"]["files"]] if name == "office" else [str(tmp / "box.rad")]
            if name == "box":
                (tmp / "box.rad").write_text(BOX_ROOM)
            octree = tmp / f"{name}.oct"
            with open(octree, "wb") as f:
                subprocess.run(["oconv", *files, str(tmp / "sky.rad")], stdout=f, env=env, check=True)
            if args.gensky:
                gensky = subprocess.run(["gensky", "3", "21", "12", "-c", "-B", f"{7 * np.pi / 9:.9f}", "-g", "0.2"],
                                        capture_output=True, text=True, env=env, check=True).stdout
                (tmp / "gensky.rad").write_text(gensky + "\n".join(
                    (tmp / "sky.rad").read_text().splitlines()[4:]) + "\n")
                with open(tmp / f"{name}_gensky.oct", "wb") as f:
                    subprocess.run(["oconv", *files, str(tmp / "gensky.rad")], stdout=f, env=env, check=True)
            scene = compile_scene(files)
            dense = make_engine("embree", scene, EngineSettings(mf=4, bounces=args.bounces,
                                                                sensor_samples=16384))
            es = dataclasses.replace(engine_settings(cfg), bounces=args.bounces)
            print(f"{name}: bounces {args.bounces}")
            for pt, vd in VIEWS[name]:
                pt, vd = np.array(pt, dtype=float), np.array(vd, dtype=float)
                sens = dense.sensor_sky_coefficients(np.repeat(pt[None], 4, 0),
                                                     np.repeat(vd[None], 4, 0)).astype(np.float64) @ sky_vector
                ref = sens.mean()
                evs, t = [], time.perf_counter()
                for seed in args.seeds:
                    ls = lightfield_settings(cfg)
                    ls = dataclasses.replace(ls, sky=dataclasses.replace(ls.sky, seed=seed))
                    evs.append(lightfield_ev(make_engine("embree", scene, es), pt, vd, ls, sky_vector))
                t = (time.perf_counter() - t) / len(args.seeds)
                dev = np.array(evs) / ref - 1
                devs.append(dev)
                row = [name, _point(pt), _point(vd), ref, 100 * (sens.std(ddof=1) / 2 / ref),
                       *(100 * x for x in dev), 100 * dev.mean(), t]
                for ab in args.ab:
                    m, se = rtrace_illuminance(octree, pt[None], vd[None], ab, repeats=args.repeats, env=env)
                    row += [m[0], 100 * (se[0] / m[0]), 100 * (ref / m[0] - 1)]
                if args.gensky:
                    g, gse = rtrace_illuminance(tmp / f"{name}_gensky.oct", pt[None], vd[None], max(args.ab),
                                                repeats=args.repeats, env=env)
                    row += [g[0], 100 * (gse[0] / g[0]), 100 * (g[0] / m[0] - 1)]
                rows.append(row)
                print(_view_line(f"{tuple(pt)} -> {tuple(vd)}", row, args), flush=True)
    a = np.concatenate(devs)
    overall = [[100 * a.mean(), 100 * np.abs(a).mean()]]
    print("all views and seeds: lightfield - sensor mean {:+.2f}%, mean |.| {:.2f}%".format(*overall[0]))
    if args.record:
        from results import record, table
        record(args.record, "View Ev under a CIE overcast sky: sky lightfield, sensor, rtrace -I"
               + (" (and gensky -c)" if args.gensky else ""),
               [table(f"bounces {args.bounces}", columns(args), rows),
                table("all views and seeds", ["lightfield - sensor, mean [%]",
                                              "lightfield - sensor, mean abs. [%]"], overall)],
               args.notes or default_notes(args))


if __name__ == "__main__":
    main()
