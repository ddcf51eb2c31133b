"""Sky daylight coefficients for the default grid: Embree engine against rcontrib at equal noise.

Usage: python benchmarks/bench_engine.py [--runs 3] [--samples 1024] [--bounces 3] [--mf 4]

Both engines compute illuminance coefficients (MF sky + ground) for the 212
points of the default study.  Noise is the mean absolute relative difference
of the illuminance under a CIE overcast sky from the same engine's own
reference with 16x the samples (so a small bias between the two renderers does
not count as noise).  rcontrib runs at ``--samples``; the Embree engine at a
ladder of sample counts around it, and its time at rcontrib's noise is
interpolated on that ladder (log time against log noise).  Times are medians of
``--runs`` runs with different seeds.  The last table compares the Embree
engine with the bare embreex intersection of the same number of rays (the
shading overhead).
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
from rtvcore.sky.skypatches import sky_patches  # noqa: E402


def overcast_vector(mf: int) -> np.ndarray:
    """CIE overcast patch luminances (zenith 1) with a 20 % ground, (p,)."""
    p = sky_patches(mf)
    v = (1 + 2 * np.sin(p.altitude)) / 3
    v[0] = 0.2 * 7 / 9
    return v


def run_once(name, scene, cfg, pos, nrm, settings, ref):
    """Time [s], noise and rays traced (Embree; 0 for rcontrib) of one run."""
    eng = make_engine(name, scene, settings, rad_files=cfg["scene"]["files"])
    t = time.perf_counter()
    c = eng.sensor_sky_coefficients(pos, nrm)
    t = time.perf_counter() - t
    rays = eng.rays_traced if name == "embree" else 0  # rcontrib counts its input rays only
    return t, np.mean(np.abs(c @ ref[1] / ref[0] - 1)), rays


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--samples", type=int, default=1024)
    ap.add_argument("--bounces", type=int, default=3)
    ap.add_argument("--mf", type=int, default=4)
    args = ap.parse_args()
    study = DefaultStudy()
    cfg, scene, grid = study.cfg, study.scene, study.grid
    pos, nrm = grid.positions, grid.normals
    sky = overcast_vector(args.mf)

    def settings(samples, seed=1):
        return EngineSettings(mf=args.mf, sensor_samples=samples, bounces=args.bounces, seed=seed)

    refs = {}
    for name in ("embree", "radiance"):
        eng = make_engine(name, scene, settings(16 * args.samples, seed=77),
                          rad_files=cfg["scene"]["files"])
        refs[name] = (eng.sensor_sky_coefficients(pos, nrm) @ sky, sky)
    bias = np.mean(refs["embree"][0] / refs["radiance"][0] - 1)
    ladder = [args.samples // 4, args.samples // 2, args.samples, 2 * args.samples]
    cases = [("radiance", args.samples)] + [("embree", k) for k in ladder]
    runs = {case: [] for case in cases}
    for run in range(args.runs):   # interleaved, so a busy spell of the machine hits all
        for name, k in cases:
            runs[(name, k)].append(run_once(name, scene, cfg, pos, nrm, settings(k, seed=1 + run),
                                            refs[name]))
    med = {case: (statistics.median(r[0] for r in rs), statistics.median(r[1] for r in rs), rs[0][2])
           for case, rs in runs.items()}
    rc = med[("radiance", args.samples)]
    emb = {k: med[("embree", k)] for k in ladder}

    print(f"sky coefficients, {len(pos)} points, MF {args.mf}, {args.bounces} bounces, median of "
          f"{args.runs} runs; noise against the engine's own {16 * args.samples}-sample reference "
          f"(Embree reference / Radiance reference: {100 * bias:+.2f} % mean)")
    print(f"{'engine':>10} {'samples':>8} {'time [s]':>9} {'rays':>9} {'Mrays/s':>8} {'noise':>7} "
          f"{'time x noise^2':>15}")
    rows = [("rcontrib", args.samples, *rc)] + [("embree", k, *emb[k]) for k in ladder]
    for name, k, t, nz, rays in rows:
        rate = f"{rays / t / 1e6:8.2f}" if rays else f"{'-':>8}"
        print(f"{name:>10} {k:>8} {t:>9.3f} {rays if rays else '-':>9} {rate} {100 * nz:>6.2f}% "
              f"{t * (100 * nz) ** 2:>15.1f}")
    ln = np.log([emb[k][1] for k in ladder])
    lt = np.log([emb[k][0] for k in ladder])
    order = np.argsort(ln)
    t_equal = float(np.exp(np.interp(np.log(rc[1]), ln[order], lt[order])))
    print(f"\nat rcontrib's noise ({100 * rc[1]:.2f} %): rcontrib {rc[0]:.3f} s, Embree engine "
          f"{t_equal:.3f} s (interpolated): {rc[0] / t_equal:.2f}x faster at equal noise; "
          f"{rc[0] / emb[args.samples][0]:.2f}x at equal samples")

    # bare intersection of the same number of rays from the same points
    eng = make_engine("embree", scene, settings(args.samples))
    t_engine, _, n = emb[args.samples]
    rng = np.random.default_rng(0)
    o = np.repeat(pos, n // len(pos) + 1, axis=0)[:n]
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o32, d32 = scene.to_local(o).astype(np.float32), d.astype(np.float32)
    step = eng.settings.batch_paths
    bare = []
    for _ in range(args.runs):
        t = time.perf_counter()
        for a in range(0, n, step):
            eng._embree.run(o32[a:a + step], d32[a:a + step], output=1)
        bare.append(time.perf_counter() - t)
    b = statistics.median(bare)
    print(f"bare embreex intersection of the same {n} rays: {b:.3f} s; engine total "
          f"{t_engine:.3f} s; shading overhead {(t_engine - b) / b:.2f}x the intersection time")


if __name__ == "__main__":
    main()
