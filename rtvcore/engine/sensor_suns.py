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
"""

from __future__ import annotations

import numpy as np
from scipy import sparse

from rtvcore.sky.solar import COS_SUN, SUN_SOLID_ANGLE
from rtvcore.engine.mirrors import reflect_about
from rtvcore.engine.surfaces import lobe_pdf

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
    from rtvcore.engine.embree import VERTEX_FIELDS, _cells

    suns = np.asarray(suns, dtype=np.float64).reshape(-1, 3)
    suns = suns / np.linalg.norm(suns, axis=1, keepdims=True)
    k = samples or engine.settings.sensor_samples
    n_slots = engine.n_groups + 1 if by_group else 1
    n = len(np.asarray(positions).reshape(-1, 3))
    out = np.zeros((n, n_slots, len(suns)))
    held, n_held, start = [], 0, 0

    def flush():
        v = {f: np.concatenate([h[f] for h in held]) for f in VERTEX_FIELDS}
        _estimate(engine, v, suns, out, n_slots, cell, _cells)
        held.clear()

    for rid, o, d, m, rng, kk, seq in engine._sensor_paths(positions, normals, k, seed):
        rec, esc = [], []
        engine._trace(o, d, rid, m, np.pi / kk, rng, view_rays=False, by_group=by_group,
                      reflected_only=True, sequence=seq, record=rec, escapes=esc)
        if rec:
            v = dict(zip(VERTEX_FIELDS, (np.concatenate(x) for x in zip(*rec))))
            v["rid"] = v["rid"].astype(np.int64) + start
            held.append(v)
            n_held += len(v["rid"])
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
    rep, owner = cells(v["p"], v["tri"] * 2 + side, cell)
    w = engine._vertex_weights(v)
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
    rough = np.flatnonzero((v["alpha"] > 0) & (v["rs"] > 0) & (w > 0))
    flat = out.reshape(n * n_slots, -1)
    step = max(1, CHUNK_VALUES // max(len(rep), len(rough), 1))
    for a in range(0, len(suns), step):
        s = suns[a:a + step]
        part = np.zeros((n * n_slots, len(s)))
        sources = [(s, -1)] + [(reflect_about(s, engine.mirrors.normal[q]), q)
                               for q in range(engine.mirrors.n)]
        for dirs, plane in sources:
            _add_source(engine, v, rep, owner, w, rough, slot, row, w_fixed, w_free, dirs, s,
                        plane, n_slots, part)
        flat[:, a:a + step] += part


def _add_source(engine, v, rep, owner, w, rough, slot, row, w_fixed, w_free, dirs, s, plane,
                n_slots, part) -> None:
    """One source per sun of a chunk: the suns ``s`` (c, 3) seen in ``dirs`` (their own
    directions, plane -1, or their images in mirror ``plane``); adds to ``part``
    (n * n_slots, c)."""
    from rtvcore.engine.embree import _diffuse_sun

    nf = v["nf"][rep]
    cs = nf @ dirs.astype(np.float32).T                    # (cells, c) cosines
    f = _diffuse_sun(cs, v["rd"][rep][:, None], v["td"][rep][:, None])
    need = f > 0
    if len(rough):
        need[owner[rough]] |= cs[owner[rough]] > 0
    ci, sj = np.nonzero(need)
    trans = np.zeros(cs.shape, dtype=np.float32)
    bgroup = np.full(cs.shape, -1, dtype=np.int64)
    trans[ci, sj], bgroup[ci, sj] = engine._shadow(v["p"][rep[ci]], nf[ci], cs[ci, sj], s[sj],
                                                   plane, groups=True)
    val = (f * trans).astype(np.float64)
    part += w_fixed @ val
    bslot = np.where(bgroup >= 0, bgroup, n_slots - 1)
    if w_free.nnz:
        for g in range(n_slots):
            part[g::n_slots] += w_free @ np.where(bslot == g, val, 0.0)
    if not len(rough):
        return
    oc = owner[rough]
    ri, sj = np.nonzero((cs[oc] > 0) & (trans[oc] > 0))
    batch = max(1, engine.settings.batch_paths)
    c = len(s)
    for b in range(0, len(ri), batch):
        r, j = ri[b:b + batch], sj[b:b + batch]
        x = rough[r]
        lobe = v["rs"][x] * lobe_pdf(v["d"][x], dirs[j], v["nf"][x], v["alpha"][x]) \
            * trans[oc[r], j]
        target = np.where(slot[x] >= 0, row[x], v["rid"][x] * n_slots + bslot[oc[r], j])
        part += np.bincount(target * c + j, weights=w[x] * lobe,
                            minlength=part.size).reshape(part.shape)
