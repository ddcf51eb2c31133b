"""Is the sun lightfield unbiased?  Reflected-sun illuminance over seeds against a dense rendering.

Usage: python benchmarks/bench_sun_bias.py [--seeds 6] [--view 0]

At a workstation view point of the default study and two sunny test hours, the
reflected and scattered sun's vertical illuminance (per unit direct-normal
illuminance, towards +x) held by the adaptive sun lightfield (default preset,
6 seeds; the sun sampler guided by the noise-free view part, the scattered
part on its uniform grid) against a dense 1024 x 512 jittered rendering of the
same engine.  Prints per-seed ratios, their mean and spread, and the time.
A biased sampler shows a mean away from 1 that more seeds do not fix.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np


from default_study import DefaultStudy

from rtvcore.sampling.lightfield import make_point_lightfield
from rtvcore.geometry.mapping import jittered_grid, square_to_sphere
from rtvcore.settings.jobs import lightfield_settings
from rtvcore.sampling.samplers import sample_sky, sample_sun
from rtvcore.steps.inputs import study_engine
from rtvcore.settings.study import study_settings

HOURS = (1812, 3345)       # 17 March 13:00 and 20 May 10:00, clear (the trade-off study's test hours)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=6)
    ap.add_argument("--view", type=int, default=0)
    args = ap.parse_args()
    study = DefaultStudy()
    cfg, sky, views = study.cfg, study.sky, study.views
    eng = study_engine(study_settings(cfg), study.scene)
    ls = lightfield_settings(cfg)
    p, vd = views.positions[args.view], np.array([1.0, 0.0, 0.0])
    lf = make_point_lightfield("v", p, sample_sky(eng, p, ls))
    d = square_to_sphere(jittered_grid(1024, 512, np.random.default_rng(5), width=2))
    cos = np.maximum(d @ vd, 0)
    print(f"view point {views.names[args.view]}, towards +x, default preset, {args.seeds} seeds")
    print(f"{'hour':>5} {'dense':>9} {'mean ratio':>10} {'spread':>7} {'time/sun':>9}  ratios")
    for h in HOURS:
        s = sky.sun_direction[h]
        dense = eng.reflected_sun_coefficients(np.repeat(p[None], len(d), 0), d, s, samples=4)
        ref = float(dense @ cos) * 4 * np.pi / len(d)
        ratios, times = [], []
        for seed in range(args.seeds):
            ls = dataclasses.replace(ls, sun=dataclasses.replace(ls.sun, seed=10 + seed))
            t = time.perf_counter()
            lf.suns = {0: sample_sun(eng, p, s, lf.sky, ls)}
            times.append(time.perf_counter() - t)
            dd, om, _, sval = lf.view_sphere(0, direct=False)
            ratios.append(float((sval * np.maximum(dd @ vd, 0) * om).sum()) / ref)
        r = np.array(ratios)
        print(f"{h:>5} {ref:>9.5f} {r.mean():>10.3f} {r.std():>7.3f} {np.median(times):>8.2f}s  "
              + " ".join(f"{x:.3f}" for x in r))


if __name__ == "__main__":
    main()
