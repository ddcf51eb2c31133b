"""Lightfield sampling per point: adaptive against dense uniform at the same finest resolution.

Usage: python benchmarks/bench_sampling.py [--view 0] [--suns 3]

For one workstation view point of the default study, prints for the sky
lightfield and for sun lightfields (the first ``--suns`` representative suns
that reach the point): samples, rays traced, rays per steradian, wall time and
bytes stored, next to a dense uniform sampling of the same sphere at the
sampler's finest level (timed on a 1/16 subset and scaled, since the full
dense sky is 524288 directions).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np


from default_study import DefaultStudy

from rtvcore.engine import make_engine
from rtvcore.sampling.lightfield import make_point_lightfield, write_lightfields
from rtvcore.geometry.mapping import jittered_grid, square_to_sphere
from rtvcore.settings.jobs import engine_settings, lightfield_settings
from rtvcore.sampling.samplers import sample_sky, sample_sun, sun_reaches
from rtvcore.settings.presets import PRESETS
from rtvcore.sky.annual import view_suns



def stored_bytes(lf) -> int:
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        write_lightfields(Path(d) / "lf.h5", [lf], {})
        return (Path(d) / "lf.h5").stat().st_size


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--view", type=int, default=0)
    ap.add_argument("--suns", type=int, default=3)
    args = ap.parse_args()
    study = DefaultStudy()
    cfg, scene, views, sky = study.cfg, study.scene, study.views, study.sky
    eng = make_engine("embree", scene, engine_settings(cfg))
    ls = lightfield_settings(cfg)
    point = views.positions[args.view]
    rows = []
    eng.rays_traced = 0
    t = time.perf_counter()
    s = sample_sky(eng, point, ls)
    t_sky = time.perf_counter() - t
    lf = make_point_lightfield(views.names[args.view], point, s)
    rows.append(("sky adaptive", len(s.directions), s.rays, t_sky, stored_bytes(lf)))
    fine = ls.sky.max_resolution()
    uv = jittered_grid(2 * fine, fine, np.random.default_rng(0), width=2)
    sub = uv[::16]
    d = square_to_sphere(sub)
    eng.rays_traced = 0
    t = time.perf_counter()
    eng.sky_coefficients(np.repeat(point[None], len(d), 0), d, as_sparse=True,
                         samples=ls.ray_samples)
    rows.append(("sky dense uniform", len(uv), eng.rays_traced * 16, (time.perf_counter() - t) * 16,
                 int(len(uv) * (12 + 4 + 8 * ls.ray_samples))))
    suns = view_suns(sky, PRESETS["default"].view_sun_spacing)
    done = 0
    for j in range(suns.n):
        if done >= args.suns:
            break
        if not sun_reaches(s, suns.directions[j], sky.mf):
            continue
        eng.rays_traced = 0
        t = time.perf_counter()
        sf = sample_sun(eng, point, suns.directions[j], s, ls)
        lf.suns = {j: sf}
        rows.append((f"sun {j} adaptive", len(sf.values), sf.rays, time.perf_counter() - t,
                     stored_bytes(lf) - rows[0][4]))
        done += 1
    fine = ls.sun.max_resolution()
    n_dense = 2 * fine * fine
    d = square_to_sphere(jittered_grid(2 * fine, fine, np.random.default_rng(1), width=2)[::16])
    eng.rays_traced = 0
    t = time.perf_counter()
    eng.reflected_sun_coefficients(np.repeat(point[None], len(d), 0), d, suns.directions[0],
                                   samples=ls.sun_ray_samples)
    rows.append(("sun dense uniform", n_dense, eng.rays_traced * 16, (time.perf_counter() - t) * 16,
                 n_dense * 20))
    print(f"view point {views.names[args.view]} {point}, default preset")
    print(f"{'lightfield':>20} {'samples':>9} {'rays':>11} {'samples/sr':>10} {'time [s]':>9} {'bytes':>11}")
    for name, n, rays, t, b in rows:
        print(f"{name:>20} {n:>9} {rays:>11} {n / (4 * np.pi):>10.0f} {t:>9.2f} {b:>11}")
    print(f"sky: adaptive/dense rays {rows[0][2] / rows[1][2]:.3f}, time {rows[0][3] / rows[1][3]:.3f}")


if __name__ == "__main__":
    main()
