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
(:func:`rtvcore.metrics.glare.hourly_source_sums`): on a coarse angular fisheye of the
view (0.067 rad pixels, touching source pixels one source,
:class:`rtvcore.metrics.glare.SourceRaster`) by default, or on the exact sample graph
(Voronoi neighbours and samples within half evalglare's 0.2 rad search radius
joined); ``sources="samples"`` counts each sample above the threshold as its
own source.
"""

from __future__ import annotations

import sys

import numpy as np

from rtvcore.metrics.glare import (PEAK_LUMINANCE, hourly_source_sums, layered_graph, sample_graph,
                                   source_raster)
from rtvcore.sampling.lightfield import PointLightfield, add_sun
from rtvcore.metrics.glare_indices import SOURCE_THRESHOLD, glare_indices
from rtvcore.sky.annual import AnnualSky
from rtvcore.sky.solar import SUN_SOLID_ANGLE
from rtvcore.geometry.view_geometry import view_basis

#: how the annual path groups evalglare's sources (:func:`annual_view_glare`)
GROUPINGS = ("raster", "graph")


def hourly_view_metrics(d, omega, lum, vd, vu, threshold=SOURCE_THRESHOLD, low_light=False,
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
        per hour (the sun and its images in smooth planar reflectors): (a, q, 3), (a, q), (a, q).
    sources : ``"evalglare"`` (evalglare's grouping and peak extraction) or ``"samples"``
        (every sample above the threshold a source), :func:`rtvcore.metrics.glare.hourly_source_sums`.
    graph : rtvcore.metrics.glare.SampleGraph, optional
        :func:`rtvcore.metrics.glare.sample_graph` of ``d`` (all n samples, a whole view sphere), to
        build it once per sample set; built here when needed and not given.
    peak_groups : bool
        Group the extracted peaks as evalglare does.  Off by default: the sky samples next to
        the sun carry patch-averaged luminance over cells 15-20x the disc's solid angle (a
        1.45e-3 sr sample of 52700 cd/m2 0.9 deg from a 7.3e8 cd/m2 disc), so grouping dilutes
        the disc far more than evalglare's pixels do (measured against evalglare on rendered
        fisheyes, docs/measurements.md "Annual glare sources against evalglare": UGR MAD 1.20
        ungrouped, 2.27 grouped).
    raster : :class:`rtvcore.metrics.glare.SourceRaster` of the view, optional: group on it

    Returns
    -------
    dict of (a,) float64 arrays: ev, dgp, dgps, ugr (0 without source, NaN when Ev = 0 or
    Lb <= 0), avg_lum, max_lum, source_lum (NaN without source), source_omega [sr], n_sources
    """
    out = views_metrics(d, omega, lum, np.reshape(vd, (1, 3)), vu, threshold, low_light,
                        task_angle, disc, sources, graph, peak_groups,
                        None if raster is None else [raster])
    return {key: v[0] for key, v in out.items()}


def views_metrics(d, omega, lum, directions, vu, threshold=SOURCE_THRESHOLD, low_light=False,
                  task_angle: float | None = None, disc=None, sources: str = "evalglare",
                  graph=None, peak_groups: bool = False, rasters=None) -> dict:
    """:func:`hourly_view_metrics` of k view directions (k, 3) of one view sphere at once.

    What does not depend on the direction is done once: the products of all directions'
    weights with the luminances are one matrix product each, and with a fixed threshold
    (> 100 cd/m2) the source mask is shared; the grouping runs per direction on the
    samples in front that are ever sources.  ``rasters``: one
    :class:`rtvcore.metrics.glare.SourceRaster` per direction, or None.

    Returns
    -------
    dict of (k, a) arrays, the keys of :func:`hourly_view_metrics`
    """
    d = np.asarray(d, dtype=np.float64)
    omega = np.asarray(omega, dtype=np.float64)
    fwd = np.array([view_basis(vd, vu)[2] for vd in np.asarray(directions, dtype=np.float64)])
    k = len(fwd)
    cos = d @ fwd.T                                         # (n, k)
    front = (cos > 0) & (omega > 0)[:, None]
    w0 = np.where(front, omega[:, None], 0.0)               # solid angles in front (n, k)
    w1 = w0 * cos                                           # ... times the cosine
    L = np.asarray(lum, dtype=np.float64)
    a = L.shape[1]
    wsum = np.maximum(w0.sum(axis=0), 1e-30)[:, None]       # (k, 1)
    ev = w1.T @ L                                           # (k, a)
    avg = w0.T @ L / wsum
    if disc is not None:      # (a, q): q discs per hour
        sd = np.asarray(disc[0], dtype=np.float64).reshape(a, -1, 3)
        q = sd.shape[1]
        scos = np.moveaxis(sd @ fwd.T, 2, 0)                # (k, a, q)
        sw = np.where(scos > 0, np.asarray(disc[1], dtype=np.float64).reshape(1, a, q), 0.0)
        sl = np.asarray(disc[2], dtype=np.float64).reshape(1, a, q)
        ev = ev + (sw * sl * scos).sum(axis=2)
        avg = avg + (sw * sl).sum(axis=2) / wsum
    if threshold > 100:
        thr = np.full((k, a), float(threshold))
    elif task_angle is not None:
        wt = np.where(cos >= np.cos(np.radians(task_angle)), w0, 0.0)
        thr = threshold * (wt.T @ L) / np.maximum(wt.sum(axis=0), 1e-30)[:, None]
    else:
        thr = threshold * avg
    shared = threshold > 100
    if shared:                      # one mask for every direction
        mask = L > threshold
        lm = np.where(mask, L, 0.0)
        edir, src_w, src_lw = w1.T @ lm, w0.T @ mask, w0.T @ lm
        ever = mask.any(axis=1)
    else:
        edir, src_w, src_lw = np.zeros((k, a)), np.zeros((k, a)), np.zeros((k, a))
    s, n_src = np.zeros((k, a)), np.zeros((k, a), dtype=np.int64)
    max_lum = _front_maxima(L, front)
    for j in range(k):
        fj = front[:, j]
        if not shared:
            mask = L > thr[j][None, :]
            lm = np.where(mask, L, 0.0)
            edir[j], src_w[j], src_lw[j] = w1[:, j] @ lm, w0[:, j] @ mask, w0[:, j] @ lm
            ever = mask.any(axis=1)
        hour_disc = None
        if disc is not None:
            smask = (sw[j] > 0) & (sl[0] > thr[j][:, None])
            hour_disc = (sd, sw[j], sl[0], smask)
            edir[j] += np.where(smask, sw[j] * sl[0] * scos[j], 0.0).sum(axis=1)
            src_w[j] += np.where(smask, sw[j], 0.0).sum(axis=1)
            src_lw[j] += np.where(smask, sw[j] * sl[0], 0.0).sum(axis=1)
            max_lum[j] = np.maximum(max_lum[j], np.where(sw[j] > 0, sl[0], 0.0).max(axis=1, initial=0.0))
        rows = np.flatnonzero(fj & ever)                    # in front, ever a source
        g = graph
        if sources == "evalglare" and g is None and rasters is None:
            g = sample_graph(d, fwd[j])    # safe for samples of the front hemisphere only, too
        s[j], n_src[j] = hourly_source_sums(
            d[rows], omega[rows], L[rows], mask[rows], directions[j], vu, g, sources,
            disc=hour_disc, index=rows, peak_groups=peak_groups,
            raster=None if rasters is None else rasters[j])
    dgp, dgps, ugr = glare_indices(ev, s, edir, n_src, low_light)
    with np.errstate(invalid="ignore", divide="ignore"):
        src_l = np.where(src_w > 0, src_lw / src_w, np.nan)
    return {"ev": ev, "dgp": dgp, "dgps": dgps, "ugr": ugr, "avg_lum": avg,
            "max_lum": max_lum, "source_lum": src_l, "source_omega": src_w, "n_sources": n_src}


def _front_maxima(L: np.ndarray, front: np.ndarray) -> np.ndarray:
    """The largest luminance in front of each direction per hour, (k, a) (0 with none in front).

    The samples are grouped by the set of directions they are in front of (at most 2^k
    sets): one maximum per group and hour, then per direction over its groups.

    Parameters
    ----------
    L : (n, a) luminances; front : (n, k) bool
    """
    k, a = front.shape[1], L.shape[1]
    out = np.zeros((k, a))
    if k > 16:                  # too many sets: one masked maximum per direction
        for j in np.flatnonzero(front.any(axis=0)):
            out[j] = np.max(L, axis=0, where=front[:, j, None], initial=-np.inf)
        return out
    code = front.astype(np.int64) @ (1 << np.arange(k))
    order = np.argsort(code, kind="stable")
    groups, start = np.unique(code[order], return_index=True)
    if not len(L):
        return out
    top = np.maximum.reduceat(L[order], start, axis=0)          # (groups, a)
    for j in range(k):
        sel = (groups >> j) & 1 == 1
        if sel.any():
            out[j] = top[sel].max(axis=0)
    return out


def hour_discs(suns: np.ndarray, dni: np.ndarray, disc=None, images=None, lobes=None):
    """The sun discs of a block of hours as ``hourly_view_metrics`` takes them, or None.

    Parameters
    ----------
    suns : (a, 3) sun directions; dni : (a,) direct-normal illuminance [lx]
    disc : (transmittance (a,), visible share (a,)) of the directly seen disc, optional
    images : (directions (a, q, 3), transmittance (a, q), visible share (a, q)) of its
        images in glass, polished surfaces and mirrors, optional
    lobes : (directions (a, m, 3), solid angles (a, m) [sr], luminance per unit
        direct-normal illuminance (a, m) [cd/m2 per lx], plane (a, m) int) of its glossy
        lobes, optional: a plane's samples at or above evalglare's peak luminance in one hour
        are one source sample (:func:`merge_lobe_peaks`)

    Returns
    -------
    (directions (a, m, 3), solid angles (a, m) [sr], luminances (a, m) [cd/m2]) or None
    """
    dni = np.asarray(dni, dtype=np.float64)
    parts = []
    if disc is not None:
        parts.append((np.asarray(suns, dtype=np.float64)[:, None], np.asarray(disc[1])[:, None],
                      np.asarray(disc[0])[:, None]))
    if images is not None and np.shape(images[1])[-1] > 0:
        parts.append((np.asarray(images[0], dtype=np.float64), np.asarray(images[2]),
                      np.asarray(images[1])))
    if parts:
        d, vis, t = (np.concatenate(x, axis=1) for x in zip(*parts))
        parts = [(d, vis * SUN_SOLID_ANGLE, dni[:, None] * t / SUN_SOLID_ANGLE)]
    if lobes is not None and np.shape(lobes[1])[-1] > 0:
        parts.append(merge_lobe_peaks(np.asarray(lobes[0], dtype=np.float64),
                                      np.asarray(lobes[1], dtype=np.float64),
                                      dni[:, None] * np.asarray(lobes[2]), np.asarray(lobes[3])))
    if not parts:
        return None
    return tuple(np.concatenate(x, axis=1) for x in zip(*parts))


def merge_lobe_peaks(d: np.ndarray, omega: np.ndarray, lum: np.ndarray, plane: np.ndarray,
                     peak: float = PEAK_LUMINANCE):
    """A glossy lobe's samples at or above ``peak`` [cd/m2] as one source sample per plane and
    hour, as evalglare groups a highlight's extracted peak pixels into one source (its mean
    luminance over its solid angle, not each sample's own: each kept apart read the lobe's
    L^2 omega term 45 % higher on a satin facade); the samples below stay as they are.

    Parameters
    ----------
    d : (a, m, 3) directions; omega : (a, m) [sr]; lum : (a, m) [cd/m2]; plane : (a, m) int

    Returns
    -------
    directions (a, m + q, 3), solid angles (a, m + q), luminances (a, m + q): q merged
    samples per hour appended (zero solid angle where a plane has no peak that hour), the
    merged samples' own solid angles zeroed
    """
    omega = omega.copy()
    extra_d, extra_w, extra_l = [], [], []
    for j in np.unique(plane[plane >= 0]):
        m = (plane == j) & (lum >= peak) & (omega > 0)
        if not m.any():
            continue
        w = np.where(m, omega, 0.0)
        lw = w * lum
        wsum = w.sum(axis=1)
        dd = (lw[:, :, None] * d).sum(axis=1)
        dd /= np.maximum(np.linalg.norm(dd, axis=1, keepdims=True), 1e-300)
        extra_d.append(dd)
        extra_w.append(wsum)
        extra_l.append(lw.sum(axis=1) / np.maximum(wsum, 1e-300))
        omega[m] = 0.0
    if not extra_w:
        return d, omega, lum
    return (np.concatenate([d, np.stack(extra_d, axis=1)], axis=1),
            np.concatenate([omega, np.stack(extra_w, axis=1)], axis=1),
            np.concatenate([lum, np.stack(extra_l, axis=1)], axis=1))


def annual_view_glare(lf: PointLightfield, sky: AnnualSky, directions: np.ndarray, up: np.ndarray,
                      hours: np.ndarray | None = None, threshold: float = SOURCE_THRESHOLD,
                      low_light: bool = False, chunk: int = 512,
                      task_angle: float | None = None, progress: bool = False,
                      disc: tuple[np.ndarray, np.ndarray] | None = None,
                      sources: str = "evalglare", grouping: str = "raster",
                      images: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
                      lobes: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> dict:
    """Metrics for every view direction (k, 3) and hour, each (k, a) float64.

    Hours whose representative sun was skipped or not sampled get the sky
    only (a skipped sun cannot reach the point).  With ``disc``, the
    (transmittance, visible share) of each hour's own sun disc from the point
    (``EmbreeEngine.disc_view``, (a,) each), the directly seen sun is that
    hour's exact disc instead of the representative sun's view cone: the
    representative sun then stands in for reflected and scattered sun only.
    ``images``: each hour's sun discs seen in glass, polished surfaces and mirrors, (directions (a, q, 3),
    transmittance (a, q), visible share (a, q)) (``EmbreeEngine.mirror_discs``), discs of
    their own as the direct one (the sun layers of that engine leave them out).
    ``lobes``: each hour's glossy lobes of rough planar reflectors as source samples
    (directions (a, m, 3), solid angles (a, m) [sr], luminance per unit direct-normal
    illuminance (a, m), plane (a, m): ``EmbreeEngine.glossy_lobes``), likewise.
    ``sources``: the glare-source definition, see :func:`hourly_view_metrics`.
    ``grouping`` (``sources="evalglare"``): ``"raster"`` groups the source samples on a coarse
    angular fisheye of each direction (:class:`rtvcore.metrics.glare.SourceRaster`, 3-5x faster),
    ``"graph"`` on the exact sample graph (:func:`rtvcore.metrics.glare.layered_graph`); they agree
    within DGP 0.0002 and UGR 0.03 on average (docs/measurements.md "Annual glare sources against
    evalglare").
    """
    hours = sky.analysis_hours if hours is None else np.asarray(hours)
    k = len(directions)
    keys = ("ev", "dgp", "dgps", "ugr", "avg_lum", "max_lum", "source_lum", "source_omega")
    out = {key: np.full((k, len(hours)), np.nan) for key in keys}
    rep = sky.suns.hour_sun[hours]
    iv = sky.direct_normal[hours].astype(np.float64)
    # the hours ordered by their representative sun (each sun's hours one contiguous block);
    # the sky part of a block's samples is one small product per block (the sparse
    # coefficients times the block's patch luminances: no (n_sky, hours) matrix)
    order = np.argsort(rep, kind="stable")
    suns, first = np.unique(rep[order], return_index=True)
    # evalglare's grouping: on a coarse fisheye of each direction over the sky samples, made
    # once; or on the sky samples' Voronoi graph, each sun's pieces joined (layered_graph)
    if grouping not in GROUPINGS:
        raise ValueError(f"grouping '{grouping}': one of {GROUPINGS}")
    n_sky = len(lf.sky.directions)
    evalglare = sources == "evalglare"
    sky_graph = sample_graph(lf.sky.directions.astype(np.float64)) if evalglare and grouping == "graph" else None
    rasters = ([source_raster(lf.sky_tree, directions[j], up) for j in range(k)]
               if evalglare and grouping == "raster" else None)
    from tqdm import tqdm
    ends = np.append(first[1:], len(order))
    for sun, b0, b1 in tqdm(zip(suns, first, ends), total=len(suns), desc="integrating suns",
                            unit="sun", mininterval=5, disable=not progress, file=sys.stderr):
        use_sun = sun >= 0 and int(sun) in lf.suns
        d, om, si, sval = lf.sun_layer(int(sun) if use_sun else None, direct=disc is None)
        graph = layered_graph(sky_graph, si[n_sky:]) if sky_graph is not None else None
        for a in range(b0, b1, chunk):
            c = order[a:min(a + chunk, b1)]
            lum = lf.sky_luminance(sky, hours[c], np.float32)[si].astype(np.float64)
            if use_sun:
                add_sun(lum, sval, iv[c])
            hour_disc = hour_discs(sky.sun_direction[hours[c]], iv[c],
                                   None if disc is None else (disc[0][c], disc[1][c]),
                                   None if images is None else tuple(x[c] for x in images),
                                   None if lobes is None else tuple(x[c] for x in lobes))
            m = views_metrics(d, om, lum, directions, up, threshold, low_light, task_angle,
                              hour_disc, sources, graph, rasters=rasters)
            for key in out:
                out[key][:, c] = m[key]
    return out


def most_open_state(dgp: np.ndarray, limit: float) -> np.ndarray:
    """The glare rule's state per hour: the most open state in which every view direction
    that sees the group has DGP at most ``limit`` (a dark hour, NaN, passes), the last state
    when none is.

    Parameters
    ----------
    dgp : (s + 1, m, a) float, DGP of the m view directions that see the group, in each of the
        group's states (0 open, then the states from the most open), over a hours
    limit : float, the DGP limit (0.40 by default: disturbing glare above it)

    Returns
    -------
    (a,) int8, state index per hour (0 without a direction that sees the group)
    """
    dgp = np.asarray(dgp, dtype=np.float64)
    if dgp.shape[1] == 0:
        return np.zeros(dgp.shape[2], dtype=np.int8)
    ok = ~(np.nan_to_num(dgp, nan=0.0) > limit).any(axis=1)          # (s + 1, a)
    return np.where(ok.any(axis=0), ok.argmax(axis=0), dgp.shape[0] - 1).astype(np.int8)


def sun_discs(eng, position: np.ndarray, suns: np.ndarray, dni: np.ndarray | None = None) -> dict:
    """Each hour's sun discs seen from a point, as ``annual_view_glare`` takes them.

    ``disc``: the directly seen disc (``disc_view``); ``images``: its images in glass,
    polished surfaces and mirrors (``mirror_discs``: the Embree engine's sun layers leave them
    out, the Radiance engine's hold them and it reports none), the planes that show the
    point no image in any hour left out; ``lobes``: the glossy lobes of rough planar
    reflectors narrower than the representative suns' spacing (``glossy_lobes``, likewise;
    ``dni`` (k,): the hours without direct-normal illuminance get none).
    """
    d, t, vis = eng.mirror_discs(position, suns)
    seen = np.flatnonzero(vis.max(axis=0, initial=0.0) > 0)
    return {"disc": eng.disc_view(position, suns), "images": (d[:, seen], t[:, seen], vis[:, seen]),
            "lobes": eng.glossy_lobes(position, suns, dni)}
