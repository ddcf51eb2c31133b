"""The test hours of the trade-off study: the situations glare and daylight studies hinge on.

Chosen from the study's own weather, geometry and views, each with a label:

==================== =============================================================
sun in view          the sun disc visible from a view point within 50 deg of one of
                     its view directions (the two views where it is brightest)
low sun              sun below 10 deg altitude reaching a view point
sun on desk          the beam reaching the desk in front of a view point, the eye not
                     sunlit
specular reflection  the brightest reflected sun (a mirror image of the disc, e.g. on
                     the metal column) seen from any view point
overcast             the brightest sky without beam
intermediate         the brightest sky with a weak beam (100 - 400 W/m2 equivalent)
clear morning /      the clearest sunny hour before 11:00 / after 14:00
clear afternoon
==================== =============================================================

An hour is used once; a category without candidates is left out (and says so).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from rtvcore.sampling.fields import KIND_REFLECTED
from rtvcore.sampling.lightfield import make_point_lightfield
from rtvcore.scene.points import Views
from rtvcore.settings.presets import PRESETS
from rtvcore.sampling.samplers import LightfieldSettings, sample_sky, sample_sun
from rtvcore.sky.annual import AnnualSky

#: direct-normal illuminance [lx] of a weak beam (about 100 - 400 W/m2 at ~100 lm/W)
WEAK_BEAM = (10000.0, 40000.0)
#: hours searched for the brightest specular reflection
SPECULAR_CANDIDATES = 24


def _beam_transmittance(engine, points: np.ndarray, suns: np.ndarray) -> np.ndarray:
    """Transmittance of the sun's beam to points, (n, k) (0: shaded)."""
    up = np.tile([0.0, 0.0, 1.0], (len(points), 1))
    e = engine.direct_sun(points, up, suns)
    return e / np.maximum(suns[:, 2], 1e-9)[None, :]


def select_test_hours(engine, sky: AnnualSky, views: Views) -> pd.DataFrame:
    """Test hours with their label and the view each was chosen for.

    Returns
    -------
    DataFrame with columns hour (row of the sky), month, day, clock (hour ending), label, view,
    altitude [deg], dni and dhi (direct-normal and diffuse-horizontal illuminance) [lx]
    """
    hrs = sky.analysis_hours
    dni = sky.direct_normal
    sunny = hrs[sky.sun_hours(hrs)]
    suns = sky.sun_direction[sunny].astype(np.float64)
    eye_t = _beam_transmittance(engine, views.positions, suns)           # (v, k)
    front = np.full((len(views.names), len(sunny)), -1.0)
    desk = np.zeros((len(views.names), 3))
    for v in range(len(views.names)):
        dirs = views.directions[views.direction_view == v]
        front[v] = (dirs @ suns.T).max(axis=0)
        h = dirs.mean(axis=0) * np.array([1.0, 1.0, 0.0])
        h = h / max(np.linalg.norm(h), 1e-9)
        desk[v] = views.positions[v] + 0.6 * h - np.array([0.0, 0.0, 0.45])
    desk_t = _beam_transmittance(engine, desk, suns)
    chosen: list[dict] = []

    def take(label: str, pool: np.ndarray, cand: np.ndarray, score: np.ndarray, view: str) -> None:
        """The best-scoring candidate of ``pool`` not yet chosen."""
        used = [c["hour"] for c in chosen]
        ok = np.flatnonzero(cand & ~np.isin(pool, used))
        if len(ok):
            chosen.append({"hour": int(pool[ok[np.argmax(score[ok])]]), "label": label, "view": view})

    score_view = []
    for v, name in enumerate(views.names):
        cand = (eye_t[v] > 0.1) & (front[v] > np.cos(np.radians(50)))
        if cand.any():
            score_view.append(((dni[sunny] * eye_t[v])[cand].max(), v))
    for _, v in sorted(score_view, reverse=True)[:2]:
        take("sun in view", sunny, (eye_t[v] > 0.1) & (front[v] > np.cos(np.radians(50))),
             dni[sunny] * eye_t[v], views.names[v])
    seen = eye_t.max(axis=0)
    take("low sun", sunny, (sky.sun_altitude[sunny] < 10) & (seen > 0), dni[sunny] * seen,
         views.names[int(np.argmax(eye_t.sum(axis=1)))])
    lit = (desk_t > 0.1) & (eye_t == 0)
    v_desk = int(np.argmax((lit * dni[sunny]).max(axis=1)))
    take("sun on desk", sunny, lit[v_desk], dni[sunny] * desk_t[v_desk], views.names[v_desk])
    _take_specular(engine, sky, views, sunny, chosen)
    no_beam = dni[hrs] <= 0
    take("overcast", hrs, no_beam, sky.diffuse_horizontal[hrs], "")
    weak = (dni[hrs] >= WEAK_BEAM[0]) & (dni[hrs] <= WEAK_BEAM[1])
    take("intermediate", hrs, weak, sky.diffuse_horizontal[hrs], "")
    take("clear morning", hrs, (dni[hrs] > 0) & (sky.hour[hrs] <= 11), dni[hrs], "")
    take("clear afternoon", hrs, (dni[hrs] > 0) & (sky.hour[hrs] >= 15), dni[hrs], "")
    rows = pd.DataFrame(chosen)
    h = rows["hour"].to_numpy()
    rows.insert(1, "month", sky.month[h])
    rows.insert(2, "day", sky.day[h])
    rows.insert(3, "clock", sky.hour[h])
    rows["altitude"] = np.round(sky.sun_altitude[h], 2)
    rows["dni"] = np.round(dni[h], 0)
    rows["dhi"] = np.round(sky.diffuse_horizontal[h], 1)
    return rows


def _take_specular(engine, sky, views, sunny, chosen) -> None:
    """The hour and view with the brightest reflected sun among clear hours spread over the year."""
    used = {c["hour"] for c in chosen}
    clear = sunny[sky.direct_normal[sunny] > np.percentile(sky.direct_normal[sunny], 50)]
    clear = np.array([h for h in clear if h not in used])
    if len(clear) == 0:
        return
    cand = clear[np.linspace(0, len(clear) - 1, min(SPECULAR_CANDIDATES, len(clear))).astype(int)]
    ls = LightfieldSettings.from_accuracy(replace(PRESETS["quick"], seed=11))
    best = (0.0, -1, -1)
    for v, p in enumerate(views.positions):
        lf = make_point_lightfield("probe", p, sample_sky(engine, p, ls))
        for h in cand:
            sf = sample_sun(engine, p, sky.sun_direction[h], lf.sky, ls)
            refl = sf.values[sf.kind == KIND_REFLECTED]
            peak = float(refl.max() * sky.direct_normal[h]) if len(refl) else 0.0
            if peak > best[0]:
                best = (peak, int(h), v)
    if best[1] >= 0:
        chosen.append({"hour": best[1], "label": "specular reflection", "view": views.names[best[2]]})
