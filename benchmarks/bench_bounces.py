"""Bounces: light lost to the bounce cap against converged Radiance, and what more bounces cost.

Usage: python benchmarks/bench_bounces.py [--bounces 3 4 5 6 8 12] [--ab 4 7 9 12]
       [--repeats 16] [--cost] [--preset default]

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
    for idx in np.array_split(reach, cfg["chunks"]["sun_jobs"]):
        sampling.sample_suns(eng, p, suns.directions[idx], s, ls)
    out["suns_cpu"] = time.process_time() - t
    out["view_rays"] = eng.rays_traced
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bounces", type=int, nargs="+", default=[3, 4, 5, 6, 8, 12])
    ap.add_argument("--ab", type=int, nargs="+", default=[4, 7, 9, 12])
    ap.add_argument("--repeats", type=int, default=16)
    ap.add_argument("--cost", action="store_true")
    ap.add_argument("--preset", default="default")
    ap.add_argument("--no-accuracy", action="store_true", help="only the --cost table")
    args = ap.parse_args()
    st = DefaultStudy()
    env = radiance_bin_env()
    v = overcast_vector(4)
    office_pos = st.grid.positions[::8]
    up = np.array([0.0, 0.0, 1.0])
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
                print(f"{name}: rtrace -ab {ab}: {time.perf_counter() - t:.1f} s, "
                      f"standard error {np.median(se / res[f'rtrace -ab {ab}']):.1%} (median)", flush=True)
            rows[name] = res
        for name, res in rows.items():
            ref = res[f"rtrace -ab {max(args.ab)}"]
            print(f"\n{name} (illuminance per unit zenith luminance; deviation from rtrace -ab {max(args.ab)})")
            print("| run | " + ("mean of points | dev |" if name == "office" else
                                " | ".join(f"y = {p[1]:g} m" for p in BOX_POINTS) + " |"))
            for key, e in res.items():
                if name == "office":
                    print(f"| {key} | {e.mean():.4f} | {e.mean() / ref.mean() - 1:+.1%} |")
                else:
                    print(f"| {key} | " + " | ".join(f"{x:.4g} ({x / r - 1:+.1%})" for x, r in zip(e, ref)) + " |")
    if args.cost:
        print("\n| bounces | grid chunk CPU [s] | grid rays | view sky CPU [s] | view suns CPU [s] | view rays |")
        for b in args.bounces:
            c = cost(DefaultStudy(), b, args.preset)
            print(f"| {b} | {c['grid_cpu']:.2f} | {c['grid_rays'] / 1e6:.1f} M | {c['sky_cpu']:.2f} | "
                  f"{c['suns_cpu']:.2f} | {c['view_rays'] / 1e6:.2f} M |", flush=True)


if __name__ == "__main__":
    main()
