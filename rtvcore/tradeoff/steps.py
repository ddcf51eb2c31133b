"""The trade-off study's workflow steps: read the study's files, run one method, write atomically.

Outputs (under ``results/<study>/tradeoff/``): ``hours.csv``; per method and
view point a CSV of (direction, hour) rows and a JSON of costs; per grid run
an HDF5 of hourly illuminance; the report (:mod:`.report`).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from rtvcore.engine import EngineSettings, make_engine
from rtvcore.errors import InputError
from rtvcore.metrics.grid import open_illuminance
from rtvcore.h5store import atomic_h5, open_checked, write_csv_atomic, write_text_atomic
from rtvcore.scene.points import read_points
from rtvcore.sampling.settings import LightfieldSettings
from rtvcore.scene.model import Scene
from rtvcore.settings.study import StudySettings
from rtvcore.sky.annual import AnnualSky
from rtvcore.steps.inputs import study_engine, study_sky
from rtvcore.sky.weather import read_weather
from rtvcore.tradeoff import methods
from rtvcore.tradeoff.hours import select_test_hours
from rtvcore.validation.radiance_reference import radiance_view
from rtvcore.tradeoff.settings import (COMPARISON_METHODS, TIMED_SETTINGS, TRADEOFF_SETTINGS, grid_runs,
                                      render_study, setting_study)

GRID_SCHEMA = "rtv-tradeoff-grid"


def _view(points_path, view: str):
    _, views = read_points(points_path)
    if view not in views.names:
        raise InputError(f"view '{view}' is not in the points file", str(points_path))
    i = views.names.index(view)
    sel = views.direction_view == i
    names = [n for n, s in zip(views.direction_names, sel) if s]
    return views.positions[i], views.up[i], views.directions[sel], names


def read_hours(path) -> pd.DataFrame:
    rows = pd.read_csv(path)
    if "hour" not in rows or "label" not in rows:
        raise InputError("not a trade-off hours table (needs hour and label columns)", str(path))
    return rows


def run_hours(study: StudySettings, scene_path, sky_path, points_path, out) -> pd.DataFrame:
    scene = Scene.read(scene_path)
    _, views = read_points(points_path)
    rows = select_test_hours(study_engine(study, scene), AnnualSky.read(sky_path), views)
    write_csv_atomic(rows, out, "%.2f")
    return rows


def _write(rows: pd.DataFrame, cost: dict, method: str, out_csv, out_json) -> None:
    rows.insert(0, "method", method)
    write_csv_atomic(rows, out_csv, "%.6g")
    write_text_atomic(out_json, json.dumps({"method": method, **cost}, indent=1))


def run_method(study: StudySettings, method: str, scene_path, points_path, hours_path, view: str,
               out_csv, out_json, adaptive_costs=None) -> None:
    """One method at the test hours for one view point.

    ``method``: a name of :data:`TRADEOFF_SETTINGS`, ``dense_<render key>`` (e.g.
    ``dense_b3_mf4``), or one of :data:`COMPARISON_METHODS`; ``low`` needs
    ``adaptive_costs``, the default setting's cost JSON of the same view (its sample count).
    """
    if method.startswith("dense_"):
        run = render_study(study, method[len("dense_"):])
    elif method in COMPARISON_METHODS:
        run = setting_study(study, "default")
    elif method in TRADEOFF_SETTINGS:
        run = setting_study(study, method)
    else:
        raise InputError(f"unknown trade-off method '{method}'; known: dense_b<bounces>_mf<mf>, "
                         f"{', '.join(COMPARISON_METHODS)}, {', '.join(TRADEOFF_SETTINGS)}")
    scene = Scene.read(scene_path)
    sky = study_sky(run)
    hours = read_hours(hours_path)["hour"].to_numpy()
    point, up, dirs, names = _view(points_path, view)
    acc = run.accuracy
    eng = study_engine(run, scene, sky=sky)
    ls = LightfieldSettings.from_accuracy(acc)
    args = (eng, view, point, up, dirs, names, sky, hours)
    if method.startswith("dense_"):
        rows, cost = methods.dense_view(*args, ls)
    elif method == "low":
        n = _adaptive_mean_samples(adaptive_costs)
        rows, cost = methods.low_view(*args, ls, n)
    elif method == "ill":
        rows, cost = methods.ill_view(*args)
    else:
        rows, cost = methods.adaptive_view(*args, ls, acc.view_sun_spacing,
                                           time_annual=method in TIMED_SETTINGS)
    _write(rows, cost, method, out_csv, out_json)


def _adaptive_mean_samples(path) -> int:
    """Samples per hour (sky + mean sun) of an adaptive run, from its cost JSON."""
    if path is None:
        raise InputError("LOW needs the default setting's cost file (--adaptive-costs)")
    c = json.loads(Path(path).read_text())
    return int(c["samples_sky"] + (np.mean(c["samples_sun"]) if c["samples_sun"] else 0))


def run_radiance(study: StudySettings, points_path, hours_path, view: str, out_csv,
                 out_json) -> None:
    sky = study_sky(study)
    w = read_weather(study.weather_file)
    hours = read_hours(hours_path)["hour"].to_numpy()
    point, up, dirs, names = _view(points_path, view)
    sky_rows = [(sky.sun_direction[h], float(w.dni[h]), float(w.dhi[h])) for h in hours]
    rows, cost = radiance_view(list(study.scene.files), view, point, up, dirs, names, hours,
                               sky_rows, study.accuracy.bounces, study.site.ground_reflectance)
    _write(rows, cost, "radiance", out_csv, out_json)


def run_grid(study: StudySettings, run: str, scene_path, points_path, out) -> None:
    """Blinds-open hourly illuminance of the study's first grid for one grid run."""
    import dataclasses
    import time
    runs = grid_runs(study)
    if run not in runs:
        raise InputError(f"unknown grid run '{run}'; known: {', '.join(runs)}")
    rc = runs[run]
    scene = Scene.read(scene_path)
    grids, _ = read_points(points_path)
    g = grids[0]
    sky = study_sky(rc)
    acc = rc.accuracy
    t = time.perf_counter()
    eng = make_engine(rc.engine, scene, EngineSettings.from_accuracy(acc, sky.mf),
                      rad_files=list(rc.scene.files))
    total, beam = open_illuminance(eng, g.positions, g.normals, sky, sun_samples=acc.grid_sun_samples)
    elapsed = time.perf_counter() - t
    with atomic_h5(out, GRID_SCHEMA, 1, {"run": run, "grid": g.name, "seconds": elapsed,
                                         "accuracy": json.dumps(dataclasses.asdict(acc)),
                                         "engine": rc.engine, "mf": rc.sky.mf}) as f:
        f.create_dataset("total", data=total.astype(np.float32), compression="gzip")
        f.create_dataset("beam", data=beam.astype(np.float32), compression="gzip")


def read_grid(path) -> tuple[np.ndarray, np.ndarray, dict]:
    with open_checked(path, GRID_SCHEMA, 1) as f:
        return f["total"][()], f["beam"][()], dict(f.attrs)
