"""The reflected and scattered sun at sensors for many suns on one set of paths.

The sensor paths of :meth:`~rtvcore.engine.embree.EmbreeEngine.sensor_sun` do not depend
on the sun, so they are traced once (their vertices recorded) and every vertex gets a
next-event estimate for each sun and for the sun's image in each mirror plane.  Vertices
on one side of one triangle within one ``cell`` [m] share one shadow ray per sun, across
all sensors of a call (the cell grid is global: the paths of neighbouring sensors land on
the same room surfaces).  With ``by_group`` the light is split by window group as
``sensor_sun`` splits it: the path's group, else the vertex's own group (sun through a
group's shade), else the group the shadow ray crosses first (sun on an interior surface
through that window).  Rough specular lobes depend on each vertex's incoming direction
and are added per vertex, with the cell's shadow ray.  The sun disc found along a
reflecting specular chain from the sensor (no diffuse event) is counted per sun as
``sensor_sun`` counts it; the sensor's own zero-bounce beam is left out (it is
:meth:`~rtvcore.engine.embree.EmbreeEngine.direct_sun`'s).

It works through the Embree engine's named hooks (public methods documented on the engine):
``sensor_paths``, ``trace_paths``, ``vertex_weights``, ``blocker_parts``,
``shadow_transmittance``, ``directional_lobes`` and ``lobe_sun``.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse

from rtvcore.sky.solar import COS_SUN, SUN_SOLID_ANGLE
from rtvcore.engine import shadow_regions
from rtvcore.engine.mirrors import reflect_about
from rtvcore.engine.surfaces import diffuse_sun

#: recorded path vertices held at once (about 80 bytes each) before their suns are estimated
MAX_VERTICES = 1 << 22
#: (cell or rough vertex) x sun values per chunk of suns
CHUNK_VALUES = 1 << 21


def sensor_suns(engine, positions, normals, suns, seed: int | None = None,
                by_group: bool = False, samples: int | None = None,
                cell: float = 0.0) -> np.ndarray:
    """Reflected and scattered sun illuminance per unit direct-normal illuminance.

    Parameters
    ----------
    engine : EmbreeEngine
    positions, normals : (n, 3) float, sensor points [m] (world) and their normals
    suns : (k, 3) float, directions towards the suns
    seed : random seed of the paths (the engine's by default)
    by_group : split by window group (the engine's ``set_window_groups``)
    samples : paths per sensor (the engine's ``sensor_samples`` by default)
    cell : size [m] of the cells whose vertices share a shadow ray; 0: one per vertex

    Returns
    -------
    (n, k) float32, or (n, g + 1, k) with ``by_group`` (last slot: no window group);
    each sun's column equals ``sensor_sun(..., beam=False)`` in expectation (with
    ``cell`` 0 and the same seed, the same paths and numbers).
    """
    from rtvcore.engine.path_tracer import VERTEX_FIELDS

    suns = np.asarray(suns, dtype=np.float64).reshape(-1, 3)
    suns = suns / np.linalg.norm(suns, axis=1, keepdims=True)
    k = samples or engine.settings.sensor_samples
    n_slots = engine.n_groups + 1 if by_group else 1
    n = len(np.asarray(positions).reshape(-1, 3))
    out = np.zeros((n, n_slots, len(suns)))
    held, n_held, start = [], 0, 0

    rid_field = VERTEX_FIELDS.index("rid")

    def flush():   # one concatenation of every recorded piece
        v = {f: np.concatenate([h[i] for h in held]) for i, f in enumerate(VERTEX_FIELDS)}
        _estimate(engine, v, suns, out, n_slots, cell, shadow_regions.shadow_cells)
        held.clear()

    for rid, o, d, m, rng, kk, seq in engine.sensor_paths(positions, normals, k, seed):
        rec, esc = [], []
        engine.trace_paths(o, d, rid, m, np.pi / kk, rng, view_rays=False, by_group=by_group,
                      reflected_only=True, sequence=seq, record=rec, escapes=esc)
        for piece in rec:   # sensor indices of the call
            piece = list(piece)
            piece[rid_field] = piece[rid_field].astype(np.int64) + start
            held.append(piece)
            n_held += len(piece[rid_field])
        if esc:   # the disc along a reflecting specular chain: per sun it points into
            ed, ew, er, eg = (np.concatenate(x) for x in zip(*esc))
            ri, sj = np.nonzero(ed.astype(np.float64) @ suns.T >= COS_SUN)
            np.add.at(out, (er[ri] + start, eg[ri] if by_group else 0, sj),
                      ew[ri] / SUN_SOLID_ANGLE)
        start += m
        if n_held >= MAX_VERTICES:
            flush()
            n_held = 0
    if held:
        flush()
    return (out if by_group else out[:, 0]).astype(np.float32)


def _estimate(engine, v: dict, suns: np.ndarray, out: np.ndarray, n_slots: int, cell: float,
              cells) -> None:
    """Add the next-event estimates of recorded vertices ``v`` for every sun to ``out``
    (n, n_slots, k), in chunks of suns."""
    n = out.shape[0]
    side = np.einsum("ij,ij->i", v["nf"], engine.normals[v["tri"]]) > 0
    key = v["tri"].astype(np.int64) * 2 + side
    rep, owner = cells(v["p"], key, cell)
    w = engine.vertex_weights(v)
    # the slot a vertex's light goes to when it does not depend on the sun: the path's
    # window group, else the vertex's own; -1: the group the shadow ray crosses
    slot = np.zeros(len(w), dtype=np.int64)
    if n_slots > 1:
        own = engine.tri_group[v["tri"]]
        slot = np.where(v["pg"] < n_slots - 1, v["pg"], own)
    fixed = slot >= 0
    row = v["rid"] * n_slots + np.maximum(slot, 0)
    w_fixed = sparse.csr_matrix((w[fixed], (row[fixed], owner[fixed])),
                                shape=(n * n_slots, len(rep)))
    free = np.flatnonzero(~fixed & (w > 0))
    w_free = sparse.csr_matrix((w[free], (v["rid"][free], owner[free])), shape=(n, len(rep)))
    rough = np.flatnonzero(engine.directional_lobes(v["alpha"], v["rs"], v["tg"], v["tri"]) & (w > 0))
    brtd = engine._source_lobe_tri(v["tri"][rough])  # a BRTDfunc's function, a BSDF: both sides
    cell_v = {f: v[f][rep] for f in ("p", "nf", "rd", "td")}
    # cells in nested regions whose shadow rays towards one sun four corner rays settle
    regions = shadow_regions.cell_regions(cell_v["p"], key[rep], cell_v["nf"], cells,
                                          engine.eps)
    sc = regions.side_cell
    sides = {"nf": cell_v["nf"][sc], "rd": cell_v["rd"][sc][:, None],
             "td": cell_v["td"][sc][:, None],
             "rough_r": np.bincount(regions.side[owner[rough]], weights=(v["rs"][rough] > 0) | brtd,
                                    minlength=len(sc))[:, None] > 0,
             "rough_t": np.bincount(regions.side[owner[rough]], weights=(v["tg"][rough] > 0) | brtd,
                                    minlength=len(sc))[:, None] > 0}
    by_cell = np.argsort(owner[rough], kind="stable")
    count = np.bincount(owner[rough], minlength=len(rep))
    rough_cells = (rough[by_cell], np.cumsum(count) - count, count)
    ctx = (engine, v, cell_v, sides, regions, w, rough_cells, slot, row, w_fixed, w_free, n_slots)
    flat = out.reshape(n * n_slots, -1)
    step = max(1, CHUNK_VALUES // max(len(rep), 1))
    for a in range(0, len(suns), step):
        s = suns[a:a + step]
        part = np.zeros((n * n_slots, len(s)))
        sources = [(s, -1)] + [(reflect_about(s, engine.mirrors.normal[q]), q)
                               for q in range(engine.mirrors.n)]
        for dirs, plane in sources:
            _add_source(ctx, dirs, s, plane, part)
        flat[:, a:a + step] += part


def _add_source(ctx, dirs, s, plane, part) -> None:
    """One source per sun of a chunk: the suns ``s`` (c, 3) seen in ``dirs`` (their own
    directions, plane -1, or their images in mirror ``plane``); adds to ``part``
    (n * n_slots, c).  The sun's own shadow rays are first settled region by region
    (:mod:`rtvcore.engine.shadow_regions`); every array here is per (cell, sun) pair left."""
    engine, v, cv, sides, regions, w, (rough, r_start, r_count), slot, row, w_fixed, w_free, \
        n_slots = ctx
    d32 = dirs.astype(np.float32)
    cs = sides["nf"] @ d32.T                                 # (sides, c) cosines
    want = (diffuse_sun(cs, sides["rd"], sides["td"]) > 0) | (sides["rough_r"] & (cs > 0)) \
        | (sides["rough_t"] & (cs < 0))
    blockers, _, pieces = engine.blocker_parts(through_narrow=True)[:3] if plane < 0 \
        else (None, None, None)
    ci, sj, rays = shadow_regions.candidate_pairs(regions, want, s, blockers, engine.eps, pieces)
    engine.rays_traced += rays
    cs = np.einsum("ij,ij->i", cv["nf"][ci], d32[sj])
    trans, bgroup = engine.shadow_transmittance(cv["p"][ci], cv["nf"][ci], cs, s[sj], plane, groups=True)
    lit = np.flatnonzero(trans > 0)
    ci, sj, cs, trans, bgroup = ci[lit], sj[lit], cs[lit], trans[lit], bgroup[lit]
    val = (diffuse_sun(cs, cv["rd"][ci], cv["td"][ci]) * trans).astype(np.float64)
    shape = (w_fixed.shape[1], len(s))
    part += (w_fixed @ sparse.csr_matrix((val, (ci, sj)), shape=shape)).toarray()
    bslot = np.where(bgroup >= 0, bgroup, n_slots - 1)
    if w_free.nnz:
        for g in range(n_slots):
            q = bslot == g
            if q.any():
                vg = sparse.csr_matrix((val[q], (ci[q], sj[q])), shape=shape)
                part[g::n_slots] += (w_free @ vg).toarray()
    # rough lobes per vertex, with its cell's shadow ray
    q = np.flatnonzero((cs != 0) & (r_count[ci] > 0))
    if not len(q):
        return
    cnt = r_count[ci[q]]
    pair = np.repeat(q, cnt)
    first = np.repeat(r_start[ci[q]] - (np.cumsum(cnt) - cnt), cnt)
    verts = rough[first + np.arange(len(pair))]
    batch = max(1, engine.settings.batch_paths)
    c = len(s)
    for b in range(0, len(pair), batch):
        x, pr = verts[b:b + batch], pair[b:b + batch]
        j = sj[pr]
        lobe = engine.lobe_sun(v["d"][x], dirs[j], v["nf"][x], v["alpha"][x], v["rs"][x],
                                v["tg"][x], v["tri"][x], v["p"][x]) * trans[pr]
        target = np.where(slot[x] >= 0, row[x], v["rid"][x] * n_slots + bslot[pr])
        part += np.bincount(target * c + j, weights=w[x] * lobe,
                            minlength=part.size).reshape(part.shape)
