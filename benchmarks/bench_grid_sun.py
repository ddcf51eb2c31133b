"""The grid step's reflected sun: one set of paths for all suns against one trace per sun.

Usage: python benchmarks/bench_grid_sun.py [--scene office|box] [--code DIR] [--out FILE.json]

Two measurements on the default study's year (TMY3 weather, 6 deg representative suns,
the ``default`` preset: 3 bounces, 256 paths per point for the reflected sun, MF 4):

- the whole grid step (``grid_components`` + ``grid_metrics``: sky coefficients, reflected
  sun, beam, blinds open and closed) of the rtvcore found first on ``sys.path`` (``--code``
  puts another checkout first, e.g. the last commit before ``sensor_suns``), its wall time,
  sDA, ASE and blinds hours;
- with ``--accuracy`` the reflected sun alone (blinds open), per representative sun ``(n, k)``:
  ``sensor_sun`` one sun at a time (256 paths, the old grid step), ``sensor_suns`` on one set
  of paths with 10 cm shared shadow cells (256 paths, the new one), and a dense reference
  (``sensor_suns`` without cells, 4096 paths, i.e. ``sensor_sun``'s estimator); the hourly
  error of each against the reference, of the reflected sun and of the hourly total
  (sky + beam of the grid step added to each).

Scenes: ``office`` (config/scene/office.rad, the study grid's 212 points, groups south and
west) and ``box`` (a genbox-style 5 x 10 x 3 m side-lit room, walls facing out, one south
window, its pane one window group; 0.61 m grid 0.3 m from the walls).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", choices=("office", "box"), default="office")
    ap.add_argument("--code", help="a checkout of rtvcore to measure (default: this one)")
    ap.add_argument("--accuracy", action="store_true", help="also the reflected sun's hourly error")
    ap.add_argument("--out", help="write the numbers to this JSON file")
    args = ap.parse_args()
    # that checkout's benchmarks/default_study.py puts its rtvcore first on sys.path
    sys.path.insert(0, str(Path(args.code).resolve() / "benchmarks") if args.code else str(HERE))
    from rtvcore.validation.box_room import BOX_ROOM
    from default_study import DefaultStudy

    import rtvcore
    from rtvcore.engine import make_engine
    from rtvcore.metrics.grid import grid_components, grid_metrics, grid_suns
    from rtvcore.scene.points import floor_grid
    from rtvcore.settings.presets import accuracy_settings
    from rtvcore.settings.jobs import engine_settings
    from rtvcore.scene.model import compile_scene

    study = DefaultStudy()
    cfg, sky = study.cfg, study.sky
    settings = engine_settings(cfg)
    with tempfile.TemporaryDirectory() as tmp:
        if args.scene == "office":
            scene = study.scene
            groups = [g["modifiers"] for g in cfg["window_groups"]]
            pos, nrm = study.grid.positions, study.grid.normals
        else:
            path = Path(tmp) / "box.rad"
            path.write_text(BOX_ROOM)
            scene = compile_scene([str(path)])
            groups = [["pane"]]
            pos = floor_grid([[0, 0], [5, 0], [5, 10], [0, 10]], 0.61, 0.76, 0.0, 0.3)
            nrm = np.tile([0, 0, 1.0], (len(pos), 1))
    eng = make_engine("embree", scene, settings)
    eng.set_window_groups(groups)
    sun_samples = accuracy_settings(cfg).grid_sun_samples
    t0, c0 = time.perf_counter(), time.process_time()
    comp = grid_components(eng, eng.with_closed_shades(0.05), pos, nrm, sky, sun_samples=sun_samples)
    m = grid_metrics(comp)
    res = {"code": str(Path(rtvcore.__file__).parent), "scene": args.scene, "points": len(pos),
           "grid_step_s": time.perf_counter() - t0, "grid_step_cpu_s": time.process_time() - c0,
           "sda": 100 * m.sda, "ase": 100 * m.ase,
           "blinds_closed_hours": [int(x) for x in m.blinds_closed.sum(axis=1)],
           "mean_illuminance": float(m.illuminance.mean())}
    print(json.dumps(res))
    if args.accuracy:
        res.update(accuracy(eng, pos, nrm, sky, sun_samples, grid_suns(sky)))
        print(json.dumps({k: v for k, v in res.items() if k.startswith("acc_")}, indent=1))
    if args.out:
        Path(args.out).write_text(json.dumps(res, indent=1))


def accuracy(eng, pos, nrm, sky, sun_samples, suns) -> dict:
    """Times and hourly errors of the reflected sun (blinds open), see the module docstring."""
    from rtvcore.metrics.grid import GRID_SUN_CELL
    hours = sky.analysis_hours
    rep = suns.hour_sun[hours]
    lit = rep >= 0
    dni = sky.direct_normal[hours][lit]
    t0 = time.perf_counter()
    old = np.stack([eng.reflected_sensor_sun(pos, nrm, s, samples=sun_samples,
                                   seed=eng.settings.seed + 1000 + j)
                    for j, s in enumerate(suns.directions)], axis=1)
    t_old = time.perf_counter() - t0
    t0 = time.perf_counter()
    new = eng.sensor_suns(pos, nrm, suns.directions, samples=sun_samples, cell=GRID_SUN_CELL,
                          seed=eng.settings.seed + 1000)
    t_new = time.perf_counter() - t0
    ref = eng.sensor_suns(pos, nrm, suns.directions, samples=4096, seed=eng.settings.seed + 77)
    sky_e = eng.sensor_sky_coefficients(pos, nrm).astype(np.float64) \
        @ sky.patch_luminance[hours][lit].astype(np.float64).T
    beam = eng.direct_sun(pos, nrm, sky.sun_direction[hours][lit]) * dni
    base = sky_e + beam

    def hourly(s):
        return s[:, rep[lit]].astype(np.float64) * dni

    e_ref = hourly(ref)
    out = {"acc_suns": int(suns.n), "acc_sun_hours": int(lit.sum()),
           "acc_old_s": t_old, "acc_new_s": t_new,
           "acc_reflected_ref_mean_lx": float(e_ref.mean())}
    for name, s in (("old", old), ("new", new)):
        e = hourly(s)
        out[f"acc_{name}_reflected_bias"] = float(e.mean() / e_ref.mean() - 1)
        out[f"acc_{name}_reflected_rms"] = float(np.sqrt(((e - e_ref) ** 2).mean()) / e_ref.mean())
        tot = np.abs(e - e_ref) / (base + e_ref)
        out[f"acc_{name}_total_mean_abs"] = float(tot.mean())
        out[f"acc_{name}_total_p99"] = float(np.quantile(tot, 0.99))
    return out


if __name__ == "__main__":
    main()
