"""Integration: lightfields x annual skies, against the float32 matrix-product bound.

Usage: python benchmarks/bench_integration.py [--runs 3]

(1) one view point's sky lightfield (default preset) over the 3650 LM-83 hours
for 4 view directions, sky only (the sun adds one scaled vector per hour);
(2) the default grid's illuminance over 8760 hours from sensor coefficients.
Each is timed next to a bare float32 matrix product of the same shapes (dense
and, for the sparse lightfield, the same sparse product), median of runs; peak
resident memory of the process is reported at the end.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time

import numpy as np


from default_study import DefaultStudy

from rtvcore.metrics.annual_glare import annual_view_glare
from rtvcore.engine import make_engine
from rtvcore.sampling.lightfield import make_point_lightfield
from rtvcore.settings.jobs import engine_settings, lightfield_settings
from rtvcore.sampling.samplers import sample_sky



def median_time(fn, runs):
    out = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return statistics.median(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    study = DefaultStudy()
    cfg, scene, sky = study.cfg, study.scene, study.sky
    eng = make_engine("embree", scene, engine_settings(cfg))
    views = study.views
    lf = make_point_lightfield("v", views.positions[0], sample_sky(eng, views.positions[0],
                                                                    lightfield_settings(cfg)))
    dirs = np.array([[1, 0, 0], [0, -1, 0], [-1, 0, 0], [0, 1, 0.0]])
    hours = sky.analysis_hours
    sky.suns.hour_sun[:] = -1  # sky only
    t_ours = median_time(lambda: annual_view_glare(lf, sky, dirs, np.array([0, 0, 1.0])), args.runs)
    coef = lf.sky.coefficients
    lum = np.ascontiguousarray(sky.patch_luminance[hours].T)
    t_sparse = median_time(lambda: coef @ lum, args.runs)
    dense = coef.toarray()
    t_dense = median_time(lambda: dense @ lum, args.runs)
    n, p = coef.shape
    print(f"(1) view lightfield: {n} samples x {p} patches x {len(hours)} hours, 4 directions")
    print(f"{'ours (Ev, DGP, DGPs, UGR)':>34} {'sparse product':>15} {'dense f32 GEMM':>15} "
          f"{'ours/sparse':>12} {'ours/dense':>11}")
    print(f"{t_ours:>33.3f}s {t_sparse:>14.3f}s {t_dense:>14.3f}s {t_ours / t_sparse:>12.1f} "
          f"{t_ours / t_dense:>11.2f}")
    grid = study.grid
    c = eng.sensor_sky_coefficients(grid.positions, grid.normals).astype(np.float32)
    lum_all = np.ascontiguousarray(sky.patch_luminance.T)
    out = np.empty((len(c), lum_all.shape[1]), dtype=np.float32)
    t_grid = median_time(lambda: np.matmul(c, lum_all, out=out), args.runs)
    flops = 2.0 * c.shape[0] * c.shape[1] * lum_all.shape[1]
    print(f"\n(2) grid illuminance: {c.shape[0]} points x {c.shape[1]} patches x 8760 hours: "
          f"{t_grid:.3f} s = {flops / t_grid / 1e9:.1f} GFLOP/s (the product is the whole step)")
    print(f"\npeak resident memory: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()
