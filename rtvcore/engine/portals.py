"""Next-event estimates of the sky through the glazing ("portals") for the path tracer.

In a side-lit room most of a point's skylight comes through a small window solid angle
that cosine-sampled paths rarely find.  With ``EngineSettings.sky_portals`` every diffuse
reflection where a diffuse continuation is allowed (and the sensor itself) also sends one
shadow ray towards a point drawn uniformly (by area) on the union of the glass triangles.
The ray is followed through glass (Fresnel transmittance, as the sun's shadow rays) and
pass-through surfaces; anything else stops it.  If it escapes, its weight is binned into
the sky patch of its direction like an escaping path.

The solid-angle density of a direction is the sum over the glass crossings along the ray
of ``dist^2 / (A |cos|)`` (A the total glass area, dist the distance from the vertex, cos
at the glass), so a direction that crosses two panes (double glazing) is counted once.
The paths the cosine lobe samples carry the same light where they escape after a diffuse
reflection (or the sensor) followed only by glass transmissions and pass-throughs, at least
one through glass (:data:`COVERED_GLASS`): both are weighted by multiple importance
sampling (the power heuristic, :func:`mis_weight`), the path tracer tracking the portal
density along such a path pane by pane.  Measured (``--scene box --bounces 5`` / office,
time x noise^2 at 256 samples): dropping those paths instead (the portal alone) 0.98 / 11.8,
the balance heuristic 1.24 / 9.0, the power heuristic 0.95 / 9.2; the portal alone is
unbounded near the glass (a sill or jamb next to a pane), which the office has.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtvcore.engine.surfaces import KIND_GLASS, KIND_PASS, glass_fresnel

#: portal state of a path: not covered by a portal estimate (its escape always counts)
COVERED_NONE = 0
#: covered: a diffuse reflection (or the sensor) with a portal estimate, then passes only
COVERED = 1
#: covered and through glass since: its escape is the portal estimate's, not tallied
COVERED_GLASS = 2

#: sky_portals "auto": the pilot's points (spread evenly over the call's), samples per point
PILOT_POINTS, PILOT_SAMPLES = 32, 64
#: CPU per sample with portal estimates against without (measured, bench_engine.py --portals:
#: 3.4x on the box room, 2.7x on the office)
PORTAL_COST = 3.0
#: with portals chosen by "auto", the sensors take this fraction of their samples
PORTAL_SAMPLE_FRACTION = 8
#: portals are chosen when the pilot says they lower time x noise^2 by at least this factor:
#: then an eighth of the samples with portals (3/8 of the time) is at most as noisy as all of
#: them without (8 / PORTAL_COST); it is also a margin for the pilot's own noise (over 10
#: seeds the office's grid gave gains of 0.6-1.8, where the full benchmark measures 0.7-0.8;
#: the box room's 6-37, measured 5-6), so that where both are about equal the cosine lobe
#: alone is kept
PORTAL_MARGIN = PORTAL_SAMPLE_FRACTION / PORTAL_COST


def mis_weight(pdf: np.ndarray, other: np.ndarray) -> np.ndarray:
    """The power heuristic's (exponent 2) weight of a strategy of density ``pdf`` against one
    of density ``other`` for the same directions, (n,) float64 (0 where both are 0)."""
    a, b = np.square(pdf, dtype=np.float64), np.square(other, dtype=np.float64)
    return a / np.maximum(a + b, 1e-300)


@dataclass(frozen=True)
class Portals:
    """The glass triangles of an engine as one area-weighted light-source-like set.

    Attributes
    ----------
    tri : (g,) int64
        The glass triangles (scene triangle indices).
    cdf : (g,) float64
        Cumulative areas divided by the total, the last 1.
    area : float
        Total glass area [m2].
    v0, e1, e2 : (g, 3) float64
        Each triangle's first vertex and two edges (local coordinates) [m].
    """

    tri: np.ndarray
    cdf: np.ndarray
    area: float
    v0: np.ndarray
    e1: np.ndarray
    e2: np.ndarray

    @classmethod
    def of_engine(cls, engine) -> "Portals | None":
        """The glass triangles of ``engine`` (its current lobes: closed shades are not glass),
        None when it has none."""
        tri = np.flatnonzero(engine._lobes["kind"] == KIND_GLASS)
        if len(tri) == 0:
            return None
        v = engine.scene.vertices[engine.scene.triangles[tri]].astype(np.float64)  # (g, 3, 3)
        e1, e2 = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
        a = 0.5 * np.linalg.norm(np.cross(e1, e2), axis=1)
        if a.sum() <= 0:
            return None
        cdf = np.cumsum(a) / a.sum()
        cdf[-1] = 1.0
        return cls(tri, cdf, float(a.sum()), v[:, 0], e1, e2)

    def points(self, uv: np.ndarray) -> np.ndarray:
        """Points uniform by area on the glass from numbers ``uv`` (2, m) in [0, 1), (m, 3).

        The first number picks the triangle (by area) and is reused, rescaled, inside it, so
        stratified numbers give stratified points.
        """
        u, v = uv
        t = np.minimum(np.searchsorted(self.cdf, u, side="right"), len(self.cdf) - 1)
        lo = np.where(t > 0, self.cdf[t - 1], 0.0)
        u1 = np.clip((u - lo) / np.maximum(self.cdf[t] - lo, 1e-300), 0.0, 1.0)
        su = np.sqrt(u1)
        b1, b2 = su * (1.0 - v), su * v     # uniform on the triangle (Shirley's map)
        return self.v0[t] + b1[:, None] * self.e1[t] + b2[:, None] * self.e2[t]


def portal_rays(engine, portals: Portals, p: np.ndarray, nf: np.ndarray, uv: np.ndarray,
                max_layers: int):
    """One portal shadow ray from each point ``p`` (m, 3) with front normal ``nf`` (m, 3).

    Parameters
    ----------
    engine : EmbreeEngine
    portals : Portals
    p : (m, 3) float, local points [m]
    nf : (m, 3) float, unit normals of the side the estimate is for
    uv : (2, m) float, numbers in [0, 1) that pick the glass point
    max_layers : int, glass and pass-through surfaces a ray may cross (more: blocked)

    Returns
    -------
    d : (m, 3) float32, unit directions towards the glass points
    cos : (m,) float64, cosine of ``d`` to ``nf``
    trans : (m,) float64, the Fresnel transmittance of the glass crossed for the rays that
        escape to the sky through at least one pane, else 0
    pdf : (m,) float64, the solid-angle density [1/sr] of ``d`` (where ``trans`` > 0)
    group : (m,) int64, the window group of the first pane crossed (-1 none)
    """
    m = len(p)
    d = portals.points(uv) - p
    d /= np.maximum(np.sqrt(np.einsum("ij,ij->i", d, d)), 1e-12)[:, None]
    d = d.astype(np.float32)
    cos_v = np.einsum("ij,ij->i", d, nf.astype(np.float32)).astype(np.float64)
    t_out = np.zeros(m)
    pdf_out = np.zeros(m)
    group = np.full(m, -1, dtype=np.int64)
    rows = np.flatnonzero(cos_v > 0)     # the rays still followed
    o = (p.take(rows, axis=0) + engine.eps * nf.take(rows, axis=0)).astype(np.float32)
    dd = d.take(rows, axis=0)
    n = len(rows)
    trans, pdf, travelled = np.ones(n), np.zeros(n), np.zeros(n)
    first = np.full(n, -1, dtype=np.int64)
    kinds, tn, ior = engine._lobes["kind"], engine.surfaces.tn, engine.surfaces.ior
    # first hits in the whole scene, layer by layer (one query to the first pane and one
    # from each pane: 2 for single glazing; an occlusion query against what stops a beam
    # first, as the sun's shadow rays do, would make it 3: measured 9 % slower in all)
    for _ in range(max_layers + 1):
        if len(rows) == 0:
            break
        dist, tri = engine.intersect(o, dd, local=True)
        hit = tri >= 0
        esc = np.flatnonzero(~hit)
        esc = esc[pdf.take(esc) > 0]     # escaped after at least one pane
        if len(esc):
            r = rows.take(esc)
            t_out[r], pdf_out[r], group[r] = trans.take(esc), pdf.take(esc), first.take(esc)
        kind = kinds.take(np.where(hit, tri, 0))
        glass = hit & (kind == KIND_GLASS)
        travelled += dist
        gi = np.flatnonzero(glass)
        if len(gi):
            tg = tri.take(gi)
            cos_g = np.abs(np.einsum("ij,ij->i", dd.take(gi, axis=0),
                                     engine.normals.take(tg, axis=0))).astype(np.float64)
            mat = engine.material_index.take(tg)
            trans[gi] *= glass_fresnel(cos_g, tn.take(mat), ior.take(mat))[1]
            pdf[gi] += np.square(travelled.take(gi)) / (portals.area * np.maximum(cos_g, 1e-12))
            grp = engine.tri_group.take(tg)
            unset = (first.take(gi) < 0) & (grp >= 0)
            first[gi[unset]] = grp[unset]
        keep = np.flatnonzero(glass | (hit & (kind == KIND_PASS)))   # anything else stops it
        rows, dist, dd = rows.take(keep), dist.take(keep), dd.take(keep, axis=0)
        o = o.take(keep, axis=0) + dist[:, None].astype(np.float32) * dd
        trans, pdf, travelled, first = (a.take(keep) for a in (trans, pdf, travelled, first))
    return d, cos_v, t_out, pdf_out, group


def choose_portals(engine, positions: np.ndarray, normals: np.ndarray) -> tuple[bool, float]:
    """``sky_portals: auto`` for sensors: whether portal estimates pay at these points.

    Both estimators run on up to :data:`PILOT_POINTS` of the points (spread evenly over
    them; fewer points are each taken more often) with :data:`PILOT_SAMPLES` samples, two
    seeds at a time; the noise of each is the squared mean relative difference of two seeds'
    illuminance under a uniform sky (every patch and the ground of luminance 1).  Portals are
    chosen when ``noise_off / noise_on / PORTAL_COST`` (the gain in time x noise^2) is at least
    :data:`PORTAL_MARGIN`: then :data:`PORTAL_SAMPLE_FRACTION` times fewer samples with
    portals are at most as noisy as all of them without.  Deterministic for a seed: the pilot's seeds derive from the
    engine's, and the call's own paths use the call's seed as without a pilot.

    Parameters
    ----------
    engine : EmbreeEngine
    positions, normals : (n, 3) world coordinates, the call's sensors

    Returns
    -------
    (on, gain) : bool, float (inf when the portal estimates have no noise at all)
    """
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    nrm = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    idx = np.unique(np.linspace(0, len(pos) - 1, min(len(pos), PILOT_POINTS)).round().astype(np.int64))
    idx = np.tile(idx, -(-PILOT_POINTS // len(idx)))        # few points: each several times
    base = 7919 * int(engine.settings.seed) + 17
    noise = []
    for on in (False, True):
        e = [engine._sensor_sky_coefficients(pos[idx], nrm[idx], seed=base + s, portals=on,
                                             samples=PILOT_SAMPLES).astype(np.float64).sum(axis=1)
             for s in (0, 1)]
        total = e[0] + e[1]
        lit = total > 0
        # the squared mean relative difference (not the mean square: a few dark points would rule)
        noise.append(np.mean(np.abs(e[0] - e[1])[lit] / total[lit]) ** 2 if lit.any() else 0.0)
    off, on_ = noise
    if off == 0.0:
        return False, 0.0
    gain = np.inf if on_ == 0.0 else off / on_ / PORTAL_COST
    return bool(gain >= PORTAL_MARGIN), float(gain)
