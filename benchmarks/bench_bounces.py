"""Bounces: light lost to the bounce cap against converged Radiance, and what more bounces cost.

Usage: python benchmarks/bench_bounces.py [--bounces 3 4 5 6 8 12] [--ab 4 7 9 12]
       [--repeats 16] [--cost] [--preset default] [--record bounces]

Under a CIE overcast sky (``overcast_sky_description``, ground 0.2), horizontal work-plane sensors (0.76 m):
every 8th point of the default office grid (27 points) and a line through the side-lit
``genbox`` room of rtvcore/validation/box_room.py (5 x 10 x 3 m, one 3 x 1.5 m south window,
points 1 to 9 m from it), by the Embree engine (16384 paths per office sensor, 131072 in the
darker room) at each ``--bounces`` and by ``rtrace -I -aa 0 -as 0 -ad 1024`` (mean of
``--repeats`` traces, 4 x as many in the room) at each ``--ab`` (a sensor's ``-ab`` is the engine's bounces + 1).  Printed: the mean of each
over the office points, each box point, and the deviation from the deepest ``--ab``.
``--cost``: CPU time and rays of the main job's parts at each bounce count (``--preset``
otherwise): one grid chunk of 64 points (sky, reflected sun, blinds closed and open) and one
view point's sky and sun lightfields (the centre view, 166 view suns).
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
from bench_engine import overcast_vector
from default_study import REPO, DefaultStudy

from rtvcore.validation.box_room import genbox_room

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.job_plan import sun_jobs
from rtvcore.scene.radfile import radiance_bin_env
from rtvcore.scene.model import compile_scene
from rtvcore.validation.radiance_reference import overcast_sky_description, rtrace_illuminance

BOX_POINTS = np.array([[2.5, y, 0.76] for y in (1.0, 3.0, 5.0, 7.0, 9.0)])


def cost(st: DefaultStudy, bounces: int, preset: str = "default") -> dict:
    """CPU seconds and rays of one grid chunk and one view point at ``bounces``."""
    from rtvcore.sampling import samplers as sampling
    from rtvcore.metrics.grid import grid_components
    from rtvcore.settings.presets import accuracy_settings
    from rtvcore.settings.jobs import engine_settings, lightfield_settings
    from rtvcore.sky.annual import view_suns
    cfg = st.cfg
    cfg["accuracy"] = {**cfg.get("accuracy", {}), "preset": preset, "bounces": bounces}
    eng = make_engine("embree", st.scene, engine_settings(cfg))
    g = st.grid
    t = time.process_time()
    grid_components(eng, eng.with_closed_shades(0.05), g.positions[:64], g.normals[:64], st.sky,
                    sun_samples=accuracy_settings(cfg).grid_sun_samples)
    out = {"grid_cpu": time.process_time() - t, "grid_rays": eng.rays_traced}
    eng.rays_traced = 0
    ls, p = lightfield_settings(cfg), st.views.positions[2]
    t = time.process_time()
    s = sampling.sample_sky(eng, p, ls)
    out["sky_cpu"] = time.process_time() - t
    suns = view_suns(st.sky, accuracy_settings(cfg).view_sun_spacing)
    reach = np.array([j for j in range(suns.n) if sampling.sun_reaches(s, suns.directions[j], st.sky.mf)])
    t = time.process_time()
    # one process: the suns split as the workflow splits one point's on one worker
    for idx in np.array_split(reach, sun_jobs(cfg["chunks"]["sun_jobs"], 1, 1)):
        sampling.sample_suns(eng, p, suns.directions[idx], s, ls)
    out["suns_cpu"] = time.process_time() - t
    out["view_rays"] = eng.rays_traced
    return out


#: the rtrace references' runs
RTRACE_COLUMNS = ["scene", "rtrace -ab", "time [s]", "standard error (median) [%]"]
#: the cost table's columns (rays in millions, as printed)
COST_COLUMNS = ["bounces", "grid chunk CPU [s]", "grid rays [M]", "view sky CPU [s]",
                "view suns CPU [s]", "view rays [M]"]


def scene_table(name: str, res: dict[str, np.ndarray], ab: int) -> tuple[str, list[str], list[list]]:
    """(title, columns, rows) of one scene's illuminances against rtrace at ``-ab ab``: the office's
    mean of points, each box point; deviations in %."""
    ref = res[f"rtrace -ab {ab}"]
    title = f"{name} (illuminance per unit zenith luminance; deviation from rtrace -ab {ab})"
    if name == "office":
        return title, ["run", "mean of points", "dev [%]"], [
            [key, e.mean(), 100 * (e.mean() / ref.mean() - 1)] for key, e in res.items()]
    columns = ["run"] + [c for p in BOX_POINTS for c in (f"y = {p[1]:g} m", f"y = {p[1]:g} m dev [%]")]
    return title, columns, [[key, *(v for x, r in zip(e, ref) for v in (x, 100 * (x / r - 1)))]
                            for key, e in res.items()]


def _scene_lines(title: str, columns: list[str], rows: list[list]) -> list[str]:
    """The printed lines of :func:`scene_table`'s table."""
    office = columns[1] == "mean of points"
    lines = [f"\n{title}", "| run | " + ("mean of points | dev |" if office else
                                         " | ".join(columns[1::2]) + " |")]
    for key, *v in rows:
        if office:
            lines.append(f"| {key} | {v[0]:.4f} | {v[1]:+.1f}% |")
        else:
            lines.append(f"| {key} | " + " | ".join(f"{x:.4g} ({d:+.1f}%)"
                                                   for x, d in zip(v[::2], v[1::2])) + " |")
    return lines


def default_notes(args) -> str:
    """What the recorded tables compare (from the module's docstring)."""
    cost = (f"CPU time and rays of one grid chunk of 64 points and one view point's sky and sun "
            f"lightfields at bounces {', '.join(map(str, args.bounces))} (preset {args.preset})")
    if args.no_accuracy:
        return cost + "."
    return ("Horizontal work-plane sensors (0.76 m) under a CIE overcast sky (ground 0.2): every "
            "8th point of the default office grid and a line through the side-lit `genbox` room "
            "of `rtvcore/validation/box_room.py` (1 to 9 m from its window), by the Embree engine "
            f"(16384 paths per office sensor, 131072 in the room) at bounces "
            f"{', '.join(map(str, args.bounces))} against `rtrace -I -aa 0 -as 0 -ad 1024` (mean "
            f"of {args.repeats} traces, 4 x as many in the room) at -ab "
            f"{', '.join(map(str, args.ab))}, deviations from the deepest -ab"
            + (f"; and the {cost}" if args.cost else "") + ".")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bounces", type=int, nargs="+", default=[3, 4, 5, 6, 8, 12])
    ap.add_argument("--ab", type=int, nargs="+", default=[4, 7, 9, 12])
    ap.add_argument("--repeats", type=int, default=16)
    ap.add_argument("--cost", action="store_true")
    ap.add_argument("--preset", default="default")
    ap.add_argument("--no-accuracy", action="store_true", help="only the --cost table")
    from results import record_arguments
    record_arguments(ap)
    args = ap.parse_args()
    st = DefaultStudy()
    env = radiance_bin_env()
    v = overcast_vector(4)
    office_pos = st.grid.positions[::8]
    up = np.array([0.0, 0.0, 1.0])
    tables, rtrace_rows = [], []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "sky.rad").write_text(overcast_sky_description(0.2, tmp))
        (tmp / "room.rad").write_text(genbox_room(outward=True, glass=True))
        scenes = {} if args.no_accuracy else {
            "office": ([str(REPO / f) for f in st.cfg["scene"]["files"]], office_pos),
            "box": ([str(tmp / "room.rad")], BOX_POINTS)}
        rows: dict[str, dict[str, np.ndarray]] = {}
        for name, (files, pos) in scenes.items():
            with open(tmp / f"{name}.oct", "wb") as f:
                subprocess.run(["oconv", *files, str(tmp / "sky.rad")], stdout=f, env=env, check=True)
            nrm = np.tile(up, (len(pos), 1))
            scene = compile_scene(files)
            res = {}
            n = 16384 if name == "office" else 131072
            repeats = args.repeats if name == "office" else 4 * args.repeats
            for b in args.bounces:
                eng = make_engine("embree", scene, EngineSettings(mf=4, bounces=b, sensor_samples=n))
                res[f"bounces {b}"] = eng.sensor_sky_coefficients(pos, nrm).astype(np.float64) @ v
            for ab in args.ab:
                t = time.perf_counter()
                res[f"rtrace -ab {ab}"], se = rtrace_illuminance(tmp / f"{name}.oct", pos, nrm, ab,
                                                                 ad=1024, repeats=repeats, env=env)
                rtrace_rows.append([name, ab, time.perf_counter() - t,
                                    100 * np.median(se / res[f"rtrace -ab {ab}"])])
                print("{}: rtrace -ab {}: {:.1f} s, standard error {:.1f}% (median)".format(
                    *rtrace_rows[-1]), flush=True)
            rows[name] = res
        for name, res in rows.items():
            tables.append(scene_table(name, res, max(args.ab)))
            print("\n".join(_scene_lines(*tables[-1])))
    if rtrace_rows:
        tables.insert(0, ("rtrace -I references", RTRACE_COLUMNS, rtrace_rows))
    if args.cost:
        print("\n| bounces | grid chunk CPU [s] | grid rays | view sky CPU [s] | view suns CPU [s] | view rays |")
        cost_rows = []
        for b in args.bounces:
            c = cost(DefaultStudy(), b, args.preset)
            cost_rows.append([b, c["grid_cpu"], c["grid_rays"] / 1e6, c["sky_cpu"], c["suns_cpu"],
                              c["view_rays"] / 1e6])
            print("| {} | {:.2f} | {:.1f} M | {:.2f} | {:.2f} | {:.2f} M |".format(*cost_rows[-1]),
                  flush=True)
        tables.append((f"cost per bounce count (preset {args.preset})", COST_COLUMNS, cost_rows))
    if args.record:
        from results import record, table
        record(args.record, "Bounces: light lost to the bounce cap against converged Radiance",
               [table(*t) for t in tables], args.notes or default_notes(args))


if __name__ == "__main__":
    main()
