"""The scattered sun layer's shadow-ray cells: cost against accuracy, on two scenes.

Usage: python benchmarks/bench_scatter_cell.py [--views 2 -1 -2] [--cells 0.1 0.2 0.3]

For a view point of the default study (or of the side-lit box room of
``bench_lightfield_point.py`` for negative ``--views``), the scattered layer of
every view sun that reaches the point (``EmbreeEngine.scattered_sun`` on the
default preset's grid, 16 paths per direction) is computed with vertices
sharing shadow rays within cells of each size, and compared with a reference of
exact shadow rays (cell 0) and 8x the paths (two seeds of 64).  Printed per
cell: CPU time (median of two seeds), the mean signed and absolute error of
each sun's total (weighted by the totals) and the rms per direction, the last
two on the reference's noise scale (cell 0.0 is its own setting, measured the
same way).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np


from default_study import DefaultStudy

from rtvcore.sampling import samplers as sampling
from rtvcore.validation.box_room import BOX_POINTS, BOX_ROOM
from rtvcore.engine import make_engine
from rtvcore.settings.presets import accuracy_settings
from rtvcore.settings.jobs import engine_settings, lightfield_settings
from rtvcore.scene.model import compile_scene
from rtvcore.sky.annual import view_suns


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--views", type=int, nargs="+", default=[2, -1, -2])
    ap.add_argument("--cells", type=float, nargs="+", default=[0.0, 0.1, 0.2, 0.3])
    args = ap.parse_args()
    st = DefaultStudy()
    cfg = st.cfg
    ls = lightfield_settings(cfg)
    suns = view_suns(st.sky, accuracy_settings(cfg).view_sun_spacing)
    dirs = sampling.scatter_directions(ls)
    print(f"scattered sun layer, {len(dirs)} directions x {ls.scatter_samples} paths; reference: "
          f"cell 0, 2 x 64 paths")
    print(f"{'view':>4} {'cell m':>6} {'cpu s':>6} {'bias':>7} {'|err|':>6} {'rms/mean':>8}")
    with tempfile.TemporaryDirectory() as tmp:
        room = Path(tmp) / "box_room.rad"
        room.write_text(BOX_ROOM)
        for view in args.views:
            if view < 0:
                scene, p = compile_scene([str(room)]), np.array(BOX_POINTS[-view - 1])
            else:
                scene, p = st.scene, st.views.positions[view]
            eng = make_engine("embree", scene, engine_settings(cfg))
            sky = sampling.sample_sky(eng, p, ls)
            reach = [j for j in range(suns.n)
                     if sampling.sun_reaches(sky, suns.directions[j], st.sky.mf)]
            s_dirs = suns.directions[reach]
            origins = np.repeat(p[None], len(dirs), 0)

            def run(cell, samples, seed):
                c = time.process_time()
                v = eng.scattered_sun(origins, dirs, s_dirs, seed=seed, samples=samples, cell=cell)
                return v, time.process_time() - c

            ref = np.mean([run(0.0, 64, 100 + k)[0] for k in range(2)], axis=0)
            tot = ref.sum(axis=0)
            w = tot / tot.sum()
            for cell in args.cells:
                errs, cpu = [], []
                for seed in (1, 2):
                    v, t = run(cell, ls.scatter_samples, seed)
                    cpu.append(t)
                    errs.append((v.sum(axis=0) - tot) / np.maximum(tot, 1e-12))
                e = np.array(errs)
                rms = np.sqrt(np.mean((v - ref) ** 2)) / np.mean(ref)
                print(f"{view:>4} {cell:6.2f} {np.median(cpu):6.2f} {np.sum(w * e.mean(0)):+7.2%} "
                      f"{np.sum(w * np.abs(e).mean(0)):6.2%} {rms:8.3f}")


if __name__ == "__main__":
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    main()
