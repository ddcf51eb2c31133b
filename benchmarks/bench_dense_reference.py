"""Is the trade-off study's dense reference converged for grouped glare sources?

The trade-off study (``snakemake tradeoff``, docs/tradeoff.md) judges every setting against a
dense uniform reference of the same engine: 2 x 512 x 512 directions per view point with
``DENSE_SKY_PATHS`` paths per direction for the sky and ``DENSE_SUN_PATHS`` for the reflected
sun (:func:`rtvcore.tradeoff.methods.dense_view`).  Since glare sources are grouped as
evalglare groups them, per-direction noise can enter the grouped sources (a noisy direction
above the 2000 cd/m2 threshold joins a source).  This script computes, at the study's test
hours and for the views given:

- the dense reference with the study's paths and again with ``--factor`` times the paths
  (sky and sun), and a second seed of the study's reference (its own noise);
- the default preset (the adaptive method) at the same hours;

and prints, per comparison, Ev rel MAD, DGP MAD / MSD and UGR MAD / MSD over views x
directions x hours.  If the default's error against the converged reference is smaller than
against the study's, the reference's noise (not the preset) made the study's DGP / UGR
errors.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_dense_reference.py --views south_desk west_desk
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np
import pandas as pd

from default_study import DefaultStudy

from rtvcore.sampling.samplers import LightfieldSettings
from rtvcore.steps.inputs import study_sky
from rtvcore.steps.inputs import study_engine
from rtvcore.settings.study import study_settings
from rtvcore.tradeoff import methods
from rtvcore.tradeoff.hours import select_test_hours
from rtvcore.tradeoff.settings import (DENSE_SKY_PATHS, DENSE_SUN_PATHS, render_key,
                                       render_study, setting_study)


def _view(views, name: str):
    i = views.names.index(name)
    sel = views.direction_view == i
    return (views.positions[i], views.up[i], views.directions[sel],
            [n for n, s in zip(views.direction_names, sel) if s])


def _dense(study, cfg, view, hours, sky_paths: int, sun_paths: int, seed: int):
    base = study_settings(cfg)
    run = render_study(base, render_key(setting_study(base, "default")))
    acc = dataclasses.replace(run.accuracy, ray_samples=sky_paths, sun_ray_samples=sun_paths)
    sky = study_sky(run)
    eng = study_engine(run, study.scene, acc, sky)
    ls = LightfieldSettings.from_accuracy(acc)
    t = time.perf_counter()
    rows, _ = methods.dense_view(eng, view, *_view(study.views, view), sky, hours, ls, seed=seed)
    return rows, time.perf_counter() - t


def _default(study, cfg, view, hours):
    run = setting_study(study_settings(cfg), "default")
    sky = study_sky(run)
    acc = run.accuracy
    eng = study_engine(run, study.scene, acc, sky)
    t = time.perf_counter()
    rows, _ = methods.adaptive_view(eng, view, *_view(study.views, view), sky, hours,
                                    LightfieldSettings.from_accuracy(acc), acc.view_sun_spacing,
                                    time_annual=False)
    return rows, time.perf_counter() - t


def _errors(a: pd.DataFrame, ref: pd.DataFrame) -> dict:
    m = a.merge(ref, on=["view", "direction", "hour"], suffixes=("", "_ref"))
    rel = (m.ev - m.ev_ref) / np.maximum(m.ev_ref, 1e-9)
    return {"n": len(m), "Ev rel MAD %": 100 * rel.abs().mean(), "Ev rel MSD %": 100 * rel.mean(),
            "DGP MAD": (m.dgp - m.dgp_ref).abs().mean(), "DGP MSD": (m.dgp - m.dgp_ref).mean(),
            "UGR MAD": (m.ugr - m.ugr_ref).abs().mean(), "UGR MSD": (m.ugr - m.ugr_ref).mean()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--views", nargs="+", default=["south_desk", "west_desk"])
    ap.add_argument("--factor", type=int, default=4, help="paths factor of the converged reference")
    ap.add_argument("--sky-factor", type=int, help="its factor on the sky paths only (default --factor)")
    ap.add_argument("--no-seed2", action="store_true", help="skip the second seed of the study's reference")
    ap.add_argument("--sun-factor", type=int, help="its factor on the sun paths only (default --factor)")
    a = ap.parse_args()
    f_sky = a.factor if a.sky_factor is None else a.sky_factor
    f_sun = a.factor if a.sun_factor is None else a.sun_factor
    study = DefaultStudy()
    cfg = study.cfg
    base_acc = setting_study(study_settings(cfg), "default").accuracy
    hrs = select_test_hours(study_engine(study_settings(cfg), study.scene), study.sky, study.views)
    hours = hrs["hour"].to_numpy()
    print(f"{len(hours)} test hours {hours.tolist()}, views {a.views}, default preset "
          f"{base_acc.bounces} bounces; dense paths {DENSE_SKY_PATHS}/{DENSE_SUN_PATHS} and "
          f"{f_sky * DENSE_SKY_PATHS}/{f_sun * DENSE_SUN_PATHS}", flush=True)
    runs: dict[str, list] = {"study": [], "study_seed2": [], "converged": [], "default": []}
    times: dict[str, float] = {k: 0.0 for k in runs}
    for v in a.views:
        todo = {"study": (DENSE_SKY_PATHS, DENSE_SUN_PATHS, 101),
                "study_seed2": (DENSE_SKY_PATHS, DENSE_SUN_PATHS, 202),
                "converged": (f_sky * DENSE_SKY_PATHS, f_sun * DENSE_SUN_PATHS, 303)}
        if a.no_seed2:
            del todo["study_seed2"]
        for key, (sp, up, seed) in todo.items():
            rows, t = _dense(study, cfg, v, hours, sp, up, seed)
            runs[key].append(rows)
            times[key] += t
            print(f"  {v} {key}: {t:.0f} s", flush=True)
        rows, t = _default(study, cfg, v, hours)
        runs["default"].append(rows)
        times["default"] += t
    r = {k: pd.concat(v, ignore_index=True) for k, v in runs.items() if v}
    table = pd.DataFrame([
        {"compared": "default vs study reference", **_errors(r["default"], r["study"])},
        {"compared": f"default vs converged ({f_sky * DENSE_SKY_PATHS}/{f_sun * DENSE_SUN_PATHS} paths)",
         **_errors(r["default"], r["converged"])},
        {"compared": "study reference vs converged", **_errors(r["study"], r["converged"])},
    ] + ([{"compared": "study reference: seed vs seed", **_errors(r["study_seed2"], r["study"])}]
         if not a.no_seed2 else []))
    print(table.to_markdown(index=False, floatfmt=".4g"))
    print("wall [s]: " + ", ".join(f"{k} {t:.0f}" for k, t in times.items()))


if __name__ == "__main__":
    main()
