"""EN 17037 exposure to sunlight: the hours of possible direct sun on one day at the reference
point of every window of the window groups (``sunlight_exposure.csv``)."""

from __future__ import annotations

import numpy as np

from rtvcore.h5store import write_csv_atomic
from rtvcore.metrics.compliance import en17037_sunlight_level
from rtvcore.scene.model import Scene, group_modifiers
from rtvcore.scene.points import read_points
from rtvcore.scene.windows import group_windows
from rtvcore.settings.jobs import SunlightJob
from rtvcore.sky.solar import sun_path
from rtvcore.sky.weather import read_weather
from rtvcore.steps.inputs import step_engine

#: minutes between the sun positions of the day
STEP_MINUTES = 1.0
#: the sun counts as seen when at least this share of its disc is (its centre, in effect)
SEEN_SHARE = 0.5


def run_sunlight_exposure(job: SunlightJob, scene_path, points_path, out) -> list[dict]:
    """One row per window: its group and surface, reference point, the hours of possible
    direct sun on the day (the sun above ``min_altitude`` and seen from the reference point
    through the window, every obstruction and reveal in the way; cloudless), the first and
    last minute of it and the EN 17037 level.

    The room side of each window is the side of the study's grid points; the engine's window
    glazing passes the sun (its transmittance does not count: the standard counts possible
    sun, not its amount).
    """
    import pandas as pd
    scene = Scene.read(scene_path)
    grids, _ = read_points(points_path)
    inside = np.concatenate([g.positions for g in grids]).mean(axis=0)
    w = read_weather(job.weather_file)
    s = job.sunlight
    clock, pos = sun_path(s.month, s.day, w.latitude, w.longitude, w.timezone, w.elevation,
                          STEP_MINUTES)
    up = pos.altitude >= s.min_altitude
    suns = pos.directions(job.north_rotation)[up]
    eng = step_engine(scene, job.engine, job.groups)
    rows = []
    for g in job.groups:
        for win in group_windows(scene, g.name, group_modifiers(g), inside, s.floor_z):
            seen = (eng.disc_view(win.reference, suns)[1] >= SEEN_SHARE) if len(suns) else \
                np.zeros(0, dtype=bool)
            t = clock[up][seen]
            hours = float(seen.sum() * STEP_MINUTES / 60.0)
            rows.append({"group": g.name, "window": win.surface, "x": win.reference[0],
                         "y": win.reference[1], "z": win.reference[2],
                         "date": f"{s.month:02d}-{s.day:02d}", "min_altitude": s.min_altitude,
                         "sun_hours": hours,
                         "first_sun": _clock(t.min() - STEP_MINUTES / 120) if len(t) else "",
                         "last_sun": _clock(t.max() + STEP_MINUTES / 120) if len(t) else "",
                         "en17037_sunlight_level": en17037_sunlight_level(hours),
                         "note": win.note})
    write_csv_atomic(pd.DataFrame(rows), out, "%.3f")
    return rows


def _clock(h: float) -> str:
    """hh:mm of a time of day [h]."""
    m = int(round(h * 60))
    return f"{m // 60:02d}:{m % 60:02d}"
