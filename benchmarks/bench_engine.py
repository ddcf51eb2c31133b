"""Sky daylight coefficients for the default grid: Embree engine against rcontrib.

Usage: python benchmarks/bench_engine.py [--runs 3] [--samples 1024] [--bounces 3] [--mf 4]

Both engines compute illuminance coefficients (MF sky + ground) for the 212
points of the default study with the same sample count and bounces.  For each
the table gives the median wall time, the rays per second, and the noise: the
mean absolute relative difference of the illuminance under an overcast sky
from a reference made by the Embree engine with 16x the samples.  The last
table compares the Embree engine with the bare embreex intersection of the
same number of rays (the shading overhead).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from default_study import DefaultStudy  # noqa: E402

from rtvcore.engine import EngineSettings, make_engine  # noqa: E402
from rtvcore.skypatches import sky_patches  # noqa: E402



def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--samples", type=int, default=1024)
    ap.add_argument("--bounces", type=int, default=3)
    ap.add_argument("--mf", type=int, default=4)
    ap.add_argument("--rr-depth", type=int, default=3)
    args = ap.parse_args()
    study = DefaultStudy()
    cfg, scene, grid = study.cfg, study.scene, study.grid
    pos, nrm = grid.positions, grid.normals
    p = sky_patches(args.mf)
    overcast = (1 + 2 * np.sin(p.altitude)) / 3
    overcast[0] = 0.2 * 7 / 9
    st = EngineSettings(mf=args.mf, sensor_samples=args.samples, bounces=args.bounces,
                        rr_depth=args.rr_depth)
    ref_st = EngineSettings(mf=args.mf, sensor_samples=16 * args.samples, bounces=args.bounces, seed=77)
    ref = make_engine("embree", scene, ref_st).sensor_sky_coefficients(pos, nrm) @ overcast
    rows = []
    for name in ("embree", "radiance"):
        times, noise, rays = [], [], 0
        for run in range(args.runs):
            st.seed = 1 + run
            eng = make_engine(name, scene, st, rad_files=cfg["scene"]["files"])
            t = time.perf_counter()
            c = eng.sensor_sky_coefficients(pos, nrm)
            times.append(time.perf_counter() - t)
            noise.append(np.mean(np.abs(c @ overcast / ref - 1)))
            rays = eng.rays_traced
        rows.append((name, statistics.median(times), rays, statistics.median(noise)))
    print(f"sky coefficients, {len(pos)} points, MF {args.mf}, {args.samples} samples, "
          f"{args.bounces} bounces, median of {args.runs} runs")
    print(f"{'engine':>10} {'time [s]':>10} {'rays':>10} {'Mrays/s':>9} {'noise':>7}")
    for name, t, rays, nz in rows:
        print(f"{name:>10} {t:>10.3f} {rays if name == 'embree' else '-':>10} "
              f"{(rays / t / 1e6 if name == 'embree' else float('nan')):>9.2f} {100 * nz:>6.2f}%")
    print(f"{'ratio rcontrib / embree':>34}: {rows[1][1] / rows[0][1]:.2f}")
    # bare intersection of the same number of rays from the same points
    eng = make_engine("embree", scene, st)
    n = rows[0][2]
    rng = np.random.default_rng(0)
    o = np.repeat(pos, n // len(pos) + 1, axis=0)[:n]
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o32, d32 = scene.to_local(o).astype(np.float32), d.astype(np.float32)
    bare = []
    for _ in range(args.runs):
        t = time.perf_counter()
        for a in range(0, n, st.batch_paths):
            eng._embree.run(o32[a:a + st.batch_paths], d32[a:a + st.batch_paths], output=1)
        bare.append(time.perf_counter() - t)
    b = statistics.median(bare)
    print(f"\nbare embreex intersection of the same {n} rays: {b:.3f} s; engine total "
          f"{rows[0][1]:.3f} s; shading overhead {(rows[0][1] - b) / b:.2f}x the intersection time")


if __name__ == "__main__":
    main()
