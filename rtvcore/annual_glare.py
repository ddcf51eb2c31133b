"""Annual glare per view direction from a point's lightfields (paper section 2.2).

For each hour the sky lightfield's coefficients are multiplied by the hour's
patch luminances and, when the hour has sun, the sun lightfield of its
representative sun (merged with the sky samples into one view sphere with
Voronoi solid angles) scaled by the hour's direct-normal illuminance.  Hours
are processed per representative sun, as float32 matrix products into
(samples x hours) blocks; sums are accumulated in float64.

Glare sources: ``sources="evalglare"`` (default, ``outputs.glare_sources``)
groups the samples above the threshold as evalglare groups pixels and
extracts the samples >= 50000 cd/m2 (the sun disc) as sources of their own
(each one alone: see ``peak_groups``), for all hours of a block at once
(:func:`rtvcore.glare.hourly_source_sums`): on a coarse angular fisheye of the
view (0.067 rad pixels, touching source pixels one source,
:class:`rtvcore.glare.SourceRaster`) by default, or on the exact sample graph
(Voronoi neighbours and samples within half evalglare's 0.2 rad search radius
joined); ``sources="samples"`` counts each sample above the threshold as its
own source.
"""

from __future__ import annotations

import sys

import numpy as np

from .engine.base import SUN_SOLID_ANGLE
from .glare import glare_indices, hourly_source_sums, layered_graph, sample_graph, source_raster
from .hdr import view_basis
from .lightfield import PointLightfield
from .sky import AnnualSky

#: how the annual path groups evalglare's sources (:func:`annual_view_glare`)
GROUPINGS = ("raster", "graph")


def hourly_view_metrics(d, omega, lum, vd, vu, threshold=2000.0, low_light=False,
                        task_angle: float | None = None, disc=None, sources: str = "evalglare",
                        graph=None, peak_groups: bool = False, raster=None):
    """Glare metrics of one view direction for many hours at once.

    Parameters
    ----------
    d : (n, 3) float64, omega : (n,) float64 [sr]
    lum : (n, a) float32/64 luminance [cd/m2] for a hours
    threshold : float
        Source threshold [cd/m2], or (<= 100) a factor on the mean luminance of the
        view, or of the task area within ``task_angle`` [deg] of the view direction.
    disc : tuple of (a, 3) directions, (a,) solid angles [sr], (a,) luminances [cd/m2], optional
        Each hour's directly seen sun disc, one more sample per hour (its own
        direction); the samples ``d`` then hold no direct view of the sun.  Several discs
        per hour (the sun and its images in mirrors): (a, q, 3), (a, q), (a, q).
    sources : ``"evalglare"`` (evalglare's grouping and peak extraction) or ``"samples"``
        (every sample above the threshold a source), :func:`rtvcore.glare.hourly_source_sums`.
    graph : rtvcore.glare.SampleGraph, optional
        :func:`rtvcore.glare.sample_graph` of ``d`` (all n samples, a whole view sphere), to
        build it once per sample set; built here when needed and not given.
    peak_groups : bool
        Group the extracted peaks as evalglare does.  Off by default: the sky samples next to
        the sun carry patch-averaged luminance over cells 15-20x the disc's solid angle (a
        1.45e-3 sr sample of 52700 cd/m2 0.9 deg from a 7.3e8 cd/m2 disc), so grouping dilutes
        the disc far more than evalglare's pixels do (measured against evalglare on rendered
        fisheyes, README "Annual glare sources": UGR MAD 1.20 ungrouped, 2.27 grouped).

    Returns
    -------
    dict of (a,) float64 arrays: ev, dgp, dgps, ugr (0 without source, NaN when Ev = 0 or
    Lb <= 0), avg_lum, max_lum, source_lum (NaN without source), source_omega [sr], n_sources
    """
    fwd = view_basis(vd, vu)[2]
    cos = d @ fwd
    front = (cos > 0) & (omega > 0)
    if sources == "evalglare" and graph is None and raster is None:
        graph = sample_graph(d, fwd)      # safe for samples of the front hemisphere only, too
    d, om, cos = d[front], omega[front], cos[front]
    L = np.asarray(lum, dtype=np.float64)[front]
    ev = (om * cos) @ L
    avg = om @ L / max(om.sum(), 1e-30)
    a = L.shape[1]
    if disc is not None:      # (a, q): q discs per hour
        sd = np.asarray(disc[0], dtype=np.float64).reshape(a, -1, 3)
        q = sd.shape[1]
        scos = sd @ fwd
        sw = np.where(scos > 0, np.asarray(disc[1], dtype=np.float64).reshape(a, q), 0.0)
        sl = np.asarray(disc[2], dtype=np.float64).reshape(a, q)
        ev = ev + (sw * sl * scos).sum(axis=1)
        avg = avg + (sw * sl).sum(axis=1) / max(om.sum(), 1e-30)
    if threshold > 100:
        thr = np.full(a, threshold)
    elif task_angle is not None:
        task = cos >= np.cos(np.radians(task_angle))
        thr = threshold * (om[task] @ L[task]) / max(om[task].sum(), 1e-30)
    else:
        thr = threshold * avg
    mask = L > thr[None, :]
    lm = np.where(mask, L, 0.0)
    edir = (om * cos) @ lm
    src_w = om @ mask
    src_lw = om @ lm
    hour_disc = None
    if disc is not None:
        smask = (sw > 0) & (sl > thr[:, None])
        hour_disc = (sd, sw, sl, smask)
        edir = edir + np.where(smask, sw * sl * scos, 0.0).sum(axis=1)
        src_w = src_w + np.where(smask, sw, 0.0).sum(axis=1)
        src_lw = src_lw + np.where(smask, sw * sl, 0.0).sum(axis=1)
    s, n_src = hourly_source_sums(d, om, L, mask, vd, vu, graph, sources, disc=hour_disc,
                                  index=np.flatnonzero(front), peak_groups=peak_groups, raster=raster)
    dgp, dgps, ugr = glare_indices(ev, s, edir, n_src, low_light)
    with np.errstate(invalid="ignore", divide="ignore"):
        src_l = np.where(src_w > 0, src_lw / src_w, np.nan)
    max_lum = L.max(axis=0) if len(L) else np.zeros(a)
    if disc is not None:
        max_lum = np.maximum(max_lum, np.where(sw > 0, sl, 0.0).max(axis=1, initial=0.0))
    return {"ev": ev, "dgp": dgp, "dgps": dgps, "ugr": ugr, "avg_lum": avg,
            "max_lum": max_lum, "source_lum": src_l, "source_omega": src_w, "n_sources": n_src}


def hour_discs(suns: np.ndarray, dni: np.ndarray, disc=None, images=None):
    """The sun discs of a block of hours as ``hourly_view_metrics`` takes them, or None.

    Parameters
    ----------
    suns : (a, 3) sun directions; dni : (a,) direct-normal illuminance [lx]
    disc : (transmittance (a,), visible share (a,)) of the directly seen disc, optional
    images : (directions (a, q, 3), transmittance (a, q), visible share (a, q)) of its
        images in mirrors, optional

    Returns
    -------
    (directions (a, m, 3), solid angles (a, m) [sr], luminances (a, m) [cd/m2]) or None
    """
    parts = []
    if disc is not None:
        parts.append((np.asarray(suns, dtype=np.float64)[:, None], np.asarray(disc[1])[:, None],
                      np.asarray(disc[0])[:, None]))
    if images is not None and np.shape(images[1])[-1] > 0:
        parts.append((np.asarray(images[0], dtype=np.float64), np.asarray(images[2]),
                      np.asarray(images[1])))
    if not parts:
        return None
    d, vis, t = (np.concatenate(x, axis=1) for x in zip(*parts))
    return d, vis * SUN_SOLID_ANGLE, np.asarray(dni, dtype=np.float64)[:, None] * t / SUN_SOLID_ANGLE


def annual_view_glare(lf: PointLightfield, sky: AnnualSky, directions: np.ndarray, up: np.ndarray,
                      hours: np.ndarray | None = None, threshold: float = 2000.0,
                      low_light: bool = False, chunk: int = 512,
                      task_angle: float | None = None, progress: bool = False,
                      disc: tuple[np.ndarray, np.ndarray] | None = None,
                      sources: str = "evalglare", grouping: str = "raster",
                      images: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> dict:
    """Metrics for every view direction (k, 3) and hour, each (k, a) float64.

    Hours whose representative sun was skipped or not sampled get the sky
    only (a skipped sun cannot reach the point).  With ``disc``, the
    (transmittance, visible share) of each hour's own sun disc from the point
    (``EmbreeEngine.disc_view``, (a,) each), the directly seen sun is that
    hour's exact disc instead of the representative sun's view cone: the
    representative sun then stands in for reflected and scattered sun only.
    ``images``: each hour's sun discs seen in the mirror planes, (directions (a, q, 3),
    transmittance (a, q), visible share (a, q)) (``EmbreeEngine.mirror_discs``), discs of
    their own as the direct one (the sun layers of that engine leave them out).
    ``sources``: the glare-source definition, see :func:`hourly_view_metrics`.
    ``grouping`` (``sources="evalglare"``): ``"raster"`` groups the source samples on a coarse
    angular fisheye of each direction (:class:`rtvcore.glare.SourceRaster`, 3-5x faster),
    ``"graph"`` on the exact sample graph (:func:`rtvcore.glare.layered_graph`); they agree
    within DGP 0.0002 and UGR 0.03 on average (README "Annual glare sources").
    """
    hours = sky.analysis_hours if hours is None else np.asarray(hours)
    k = len(directions)
    keys = ("ev", "dgp", "dgps", "ugr", "avg_lum", "max_lum", "source_lum", "source_omega")
    out = {key: np.full((k, len(hours)), np.nan) for key in keys}
    rep = sky.suns.hour_sun[hours]
    iv = sky.direct_normal[hours].astype(np.float64)
    # the sky part of every sample and hour in one product: (n_sky, hours)
    sky_lum = np.asarray(lf.sky.coefficients @ sky.patch_luminance[hours].T.astype(np.float32),
                         dtype=np.float32)
    # evalglare's grouping: on a coarse fisheye of each direction over the sky samples, made
    # once; or on the sky samples' Voronoi graph, each sun's pieces joined (layered_graph)
    if grouping not in GROUPINGS:
        raise ValueError(f"grouping '{grouping}': one of {GROUPINGS}")
    n_sky = len(lf.sky.directions)
    evalglare = sources == "evalglare"
    sky_graph = sample_graph(lf.sky.directions.astype(np.float64)) if evalglare and grouping == "graph" else None
    rasters = ([source_raster(lf.sky_tree, directions[j], up) for j in range(k)]
               if evalglare and grouping == "raster" else [None] * k)
    from tqdm import tqdm
    for sun in tqdm(np.unique(rep), desc="integrating suns", unit="sun", mininterval=5,
                    disable=not progress, file=sys.stderr):
        cols = np.flatnonzero(rep == sun)
        use_sun = sun >= 0 and int(sun) in lf.suns
        d, om, si, sval = lf.sun_layer(int(sun) if use_sun else None, direct=disc is None)
        graph = layered_graph(sky_graph, si[n_sky:]) if sky_graph is not None else None
        for a in range(0, len(cols), chunk):
            c = cols[a:a + chunk]
            lum = sky_lum[np.ix_(si, c)].astype(np.float64)
            if use_sun:
                lum += sval[:, None] * iv[c][None, :]
            hour_disc = hour_discs(sky.sun_direction[hours[c]], iv[c],
                                   None if disc is None else (disc[0][c], disc[1][c]),
                                   None if images is None else tuple(x[c] for x in images))
            for j in range(k):
                m = hourly_view_metrics(d, om, lum, directions[j], up, threshold, low_light,
                                        task_angle, hour_disc, sources, graph, raster=rasters[j])
                for key in out:
                    out[key][j, c] = m[key]
    return out
