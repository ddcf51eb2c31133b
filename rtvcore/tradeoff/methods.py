"""Ev, DGP and UGR at the test hours by the adaptive method and its comparison methods.

Every method returns rows (one per view direction and test hour) and a dict
of costs: rays traced (paths), samples, wall times [s] and bytes stored.
All of them evaluate the metrics with the same function
(:func:`rtvcore.metrics.annual_glare.hourly_view_metrics`, sources above
:data:`rtvcore.metrics.glare_indices.SOURCE_THRESHOLD`), so
that the differences are the sampling (and, for ``ill``, the metric).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from rtvcore.metrics.annual_glare import annual_view_glare, hour_discs, hourly_view_metrics
from rtvcore.sampling.lightfield import make_point_lightfield, write_lightfields
from rtvcore.geometry.mapping import jittered_grid, square_to_cone, square_to_sphere
from rtvcore.metrics.glare_indices import SOURCE_THRESHOLD, simplified_dgp
from rtvcore.sampling.samplers import CONE_RADII, LightfieldSettings, sample_sky, sample_sun, sun_reaches
from rtvcore.sky.annual import AnnualSky
from rtvcore.sky.solar import SUN_DIAMETER_DEG
from rtvcore.metrics.annual_glare import sun_discs
from rtvcore.sky.annual import view_suns

#: resolution (cells along v of the double square) of the dense reference: every cell of the
#: default preset's finest sky level, 2 x 512 x 512 = 524288 directions
DENSE_RESOLUTION = 512
#: cells along each side of the dense grid inside the direct-sun cone (2 sun radii)
DENSE_CONE = 48


def _rows(view: str, names, hours, metrics: list[dict]) -> pd.DataFrame:
    """metrics[i] holds (k,) arrays for hour i; rows per (direction, hour)."""
    out = []
    for i, h in enumerate(hours):
        m = metrics[i]
        for j, name in enumerate(names):
            out.append({"view": view, "direction": name, "hour": int(h), "ev": m["ev"][j],
                        "dgp": m["dgp"][j], "ugr": m["ugr"][j]})
    return pd.DataFrame(out)


def _metrics(d, omega, lum, dirs, up, disc=None) -> dict:
    """(k,) metric arrays for one hour's luminance (n,) over k view directions (``disc``: the
    hour's sun discs, the directly seen one and its images, as (directions (m, 3), omega (m,),
    luminance (m,)) samples)."""
    if disc is not None:
        disc = (np.reshape(disc[0], (-1, 3)), np.atleast_1d(disc[1]), np.atleast_1d(disc[2]))
    per = [hourly_view_metrics(d, omega, lum[:, None], vd, up, SOURCE_THRESHOLD, disc=disc)
           for vd in dirs]
    return {key: np.array([p[key][0] for p in per]) for key in ("ev", "dgp", "ugr")}


def _point_rays(point, n):
    return np.repeat(np.asarray(point, dtype=np.float64).reshape(1, 3), n, 0)


def dense_view(engine, view: str, point, up, dirs, names, sky: AnnualSky, hours,
               ls: LightfieldSettings, resolution: int = DENSE_RESOLUTION, seed: int = 101):
    """The dense uniform reference of one view point at the test hours (hour's exact sun)."""
    rng = np.random.default_rng(seed)
    d = square_to_sphere(jittered_grid(2 * resolution, resolution, rng, width=2))
    omega = np.full(len(d), 4 * np.pi / len(d))
    r0 = engine.rays_traced
    t = time.perf_counter()
    coef = engine.sky_coefficients(_point_rays(point, len(d)), d, as_sparse=True,
                                   samples=ls.ray_samples, seed=seed)
    cost = {"t_sky": time.perf_counter() - t, "rays_sky": engine.rays_traced - r0,
            "samples_sky": len(d), "t_sun": [], "rays_sun": [], "t_integrate": []}
    half = np.radians(SUN_DIAMETER_DEG / 2) * CONE_RADII
    cone_uv = jittered_grid(DENSE_CONE, DENSE_CONE, rng, width=1)
    metrics = []
    sunny = sky.sun_hours()
    for h in hours:
        lum = sky.sky_product(coef, h)
        dd, om = d, omega
        if sunny[h]:
            s = sky.sun_direction[h].astype(np.float64)
            r0, t = engine.rays_traced, time.perf_counter()
            lum = lum + sky.direct_normal[h] * engine.reflected_sun_coefficients(
                _point_rays(point, len(d)), d, s, samples=ls.sun_ray_samples, seed=seed + h)
            cd = square_to_cone(cone_uv, s, half)
            disc = engine.sun_disc_radiance(point, cd, s)
            cost["t_sun"].append(time.perf_counter() - t)
            cost["rays_sun"].append(engine.rays_traced - r0)
            if np.any(disc > 0):
                # the cone's dense directions are replaced by the cone grid (same sky and
                # reflected sun, nearest dense direction; plus the directly seen disc)
                inside = d @ s >= np.cos(half)
                near = np.argmax(cd @ d[inside].T, axis=1) if inside.any() else None
                base = lum[inside][near] if near is not None else np.zeros(len(cd))
                cone_om = 2 * np.pi * (1 - np.cos(half)) / len(cd)
                dd = np.concatenate([d[~inside], cd])
                om = np.concatenate([omega[~inside], np.full(len(cd), cone_om)])
                lum = np.concatenate([lum[~inside], base + sky.direct_normal[h] * disc])
        # the sun's images in glass, polished surfaces and mirrors: exact discs of their own
        # (the reflected sun coefficients leave them out)
        images = hour_discs(sky.sun_direction[h][None], sky.direct_normal[h][None], None,
                            engine.mirror_discs(point, sky.sun_direction[h][None])) \
            if sunny[h] else None
        t = time.perf_counter()
        metrics.append(_metrics(dd, om, lum, dirs, up, None if images is None else
                                tuple(x[0] for x in images)))
        cost["t_integrate"].append(time.perf_counter() - t)
    return _rows(view, names, hours, metrics), cost


def _stored_bytes(lf) -> int:
    with tempfile.TemporaryDirectory() as tmp:
        write_lightfields(Path(tmp) / "lf.h5", [lf], {})
        return (Path(tmp) / "lf.h5").stat().st_size


def adaptive_view(engine, view: str, point, up, dirs, names, sky: AnnualSky, hours,
                  ls: LightfieldSettings, sun_spacing: float, time_annual: bool = True):
    """The lightfield method at the test hours, each hour with its representative view sun
    for the reflected and scattered sun and its own sun disc for the direct view (as the
    workflow's view-glare step integrates).

    Besides the test-hour costs, the annual cost per point is measured: the
    sky sampling, the mean sun sampling time times the number of view suns
    that reach the point, and the annual integration of every analysis hour
    and direction, timed with the sampled sun fields standing in for the
    unsampled ones (same sizes, so the same work).
    """
    r0, t = engine.rays_traced, time.perf_counter()
    lf = make_point_lightfield(view, point, sample_sky(engine, point, ls))
    cost = {"t_sky": time.perf_counter() - t, "rays_sky": engine.rays_traced - r0,
            "samples_sky": len(lf.sky.directions), "t_sun": [], "rays_sun": [], "samples_sun": []}
    suns = view_suns(sky, sun_spacing)
    for j in np.unique(suns.hour_sun[hours]):
        if j < 0 or not sun_reaches(lf.sky, suns.directions[j], sky.mf):
            continue
        r0, t = engine.rays_traced, time.perf_counter()
        lf.suns[int(j)] = sample_sun(engine, point, suns.directions[j], lf.sky, ls)
        cost["t_sun"].append(time.perf_counter() - t)
        cost["rays_sun"].append(engine.rays_traced - r0)
        cost["samples_sun"].append(len(lf.suns[int(j)].values))
    bytes_all = _stored_bytes(lf)
    sampled = dict(lf.suns)
    lf.suns = {}
    cost["bytes_sky"] = _stored_bytes(lf)
    lf.suns = sampled
    cost["bytes_sun"] = (bytes_all - cost["bytes_sky"]) / max(len(sampled), 1)
    metrics = []
    discs = sun_discs(engine, point, sky.sun_direction[hours], sky.direct_normal[hours])
    for i, h in enumerate(hours):
        j = int(suns.hour_sun[h])
        key = j if j in lf.suns else None
        dd, om, lum = lf.evaluate(sky, [h], key, direct=False)
        disc = hour_discs(sky.sun_direction[h][None], sky.direct_normal[h][None],
                          (discs["disc"][0][i:i + 1], discs["disc"][1][i:i + 1]),
                          tuple(x[i:i + 1] for x in discs["images"]))
        metrics.append(_metrics(dd, om, np.asarray(lum).ravel(), dirs, up,
                                tuple(x[0] for x in disc)))
    reach = [j for j in range(suns.n) if sun_reaches(lf.sky, suns.directions[j], sky.mf)]
    cost["view_suns"], cost["suns_reaching"] = int(suns.n), len(reach)
    cost["analysis_hours"] = int(len(sky.analysis_hours))
    if not time_annual:
        return _rows(view, names, hours, metrics), cost
    if sampled:
        stand_in = list(sampled.values())
        lf.suns = {j: stand_in[i % len(stand_in)] for i, j in enumerate(reach)}
    annual_sky = AnnualSky(**{**sky.__dict__, "suns": suns})
    t = time.perf_counter()
    annual_view_glare(lf, annual_sky, dirs, up, threshold=SOURCE_THRESHOLD,
                      **sun_discs(engine, point, sky.sun_direction[sky.analysis_hours],
                                  sky.direct_normal[sky.analysis_hours]))
    cost["t_integrate_annual"] = time.perf_counter() - t
    return _rows(view, names, hours, metrics), cost


def low_view(engine, view: str, point, up, dirs, names, sky: AnnualSky, hours,
             ls: LightfieldSettings, n_samples: int, seed: int = 202):
    """The paper's LOW: a uniform sampling with as many directions as the adaptive method used.

    The sun is rendered like any light along the uniform rays (full sun,
    disc included where a ray hits it), as a uniform image would.
    """
    res = max(2, int(round(np.sqrt(n_samples / 2))))
    rng = np.random.default_rng(seed)
    d = square_to_sphere(jittered_grid(2 * res, res, rng, width=2))
    omega = np.full(len(d), 4 * np.pi / len(d))
    r0, t = engine.rays_traced, time.perf_counter()
    coef = engine.sky_coefficients(_point_rays(point, len(d)), d, as_sparse=True,
                                   samples=ls.ray_samples, seed=seed)
    cost = {"t_sky": time.perf_counter() - t, "rays_sky": engine.rays_traced - r0,
            "samples_sky": len(d), "t_sun": [], "rays_sun": []}
    metrics = []
    sunny = sky.sun_hours()
    for h in hours:
        lum = sky.sky_product(coef, h)
        if sunny[h]:
            r0, t = engine.rays_traced, time.perf_counter()
            lum = lum + sky.direct_normal[h] * engine.sun_coefficients(
                _point_rays(point, len(d)), d, sky.sun_direction[h], samples=ls.sun_ray_samples,
                seed=seed + h)
            cost["t_sun"].append(time.perf_counter() - t)
            cost["rays_sun"].append(engine.rays_traced - r0)
        metrics.append(_metrics(d, omega, lum, dirs, up))
    return _rows(view, names, hours, metrics), cost


def ill_view(engine, view: str, point, up, dirs, names, sky: AnnualSky, hours):
    """The paper's ILL: an illuminance sensor per view direction and the simplified DGPs."""
    t = time.perf_counter()
    r0 = engine.rays_traced
    pos = _point_rays(point, len(dirs))
    coef = engine.sensor_sky_coefficients(pos, dirs).astype(np.float64)       # (k, p)
    cost = {"t_sky": time.perf_counter() - t, "t_sun": [], "rays_sky": engine.rays_traced - r0}
    metrics = []
    sunny = sky.sun_hours()
    for h in hours:
        ev = sky.sky_product(coef, h)
        if sunny[h]:
            t = time.perf_counter()
            ev = ev + sky.direct_normal[h] * engine.sensor_sun(pos, dirs, sky.sun_direction[h])
            cost["t_sun"].append(time.perf_counter() - t)
        metrics.append({"ev": ev, "dgp": simplified_dgp(ev),
                        "ugr": np.full(len(ev), np.nan)})
    return _rows(view, names, hours, metrics), cost
