"""The Embree engine's wavefront path tracer, in stages over a :class:`PathState`.

All paths of a batch advance one interaction per step; each step is

1. intersect the alive paths (Embree, the engine's ``intersect``);
2. :meth:`PathTracer.escape`: the paths that missed reach the sky (patch bins, a sky
   vector) or the sun disc along a specular chain;
3. :meth:`PathTracer.split`: paths that go on along both sides of a surface (diffuse
   transmitters, and glass on a view path) get a copy;
4. :meth:`PathTracer.surface`: the hit surfaces' lobes (:class:`Vertex`);
5. :meth:`PathTracer.estimate`: next-event estimates towards the sun at each vertex, or the
   vertices recorded for the callers that estimate many suns on one set of paths; with
   ``sky_portals`` also of the sky through the glazing (:mod:`rtvcore.engine.portals`; the
   sensor's own estimate is made by :meth:`PathTracer.run` before the first step);
6. :meth:`PathTracer.scatter`: the next event (diffuse / specular, reflection /
   transmission, pass), the new directions, weights and Russian roulette.

What a trace gathers and how it follows paths is a :class:`TraceMode`; the sums and sky
coefficients are gathered in a :class:`Tally`.  Coordinates are the scene's local ones.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np
from scipy import sparse

from rtvcore.engine.mirrors import REFLECTED_NONE, REFLECTED_OTHER, REFLECTED_VIRTUAL
from rtvcore.engine.portals import COVERED, COVERED_GLASS, COVERED_NONE, mis_weight, portal_rays
from rtvcore.engine.surfaces import (KIND_BSDF, KIND_FUNC, KIND_GLASS, KIND_PASS, cosine_sample, glass_fresnel, lobe_sample,
                                     narrow_transmitter, reflect, transmission_sample)
from rtvcore.sky.solar import COS_SUN, SUN_SOLID_ANGLE

#: transparent layers a path may cross on top of its bounces and specular events
MAX_LAYERS = 16
#: view_only paths split at surfaces with two smooth lobes up to this many specular events
#: (deeper, the transmission alone goes on: the reflections dropped there carry ~R^2)
VIEW_SPLIT_DEPTH = 2
#: what a trace records per vertex for later sun estimates (:attr:`TraceMode.record`)
VERTEX_FIELDS = ("p", "d", "nf", "w", "rid", "n_diff", "rd", "rs", "alpha", "td", "tg", "tri", "pg")


def take(arrays: tuple, idx: np.ndarray) -> tuple:
    """The rows ``idx`` of each array (a compaction, or a split when indices repeat)."""
    return tuple(a.take(idx, axis=0) for a in arrays)


@dataclass(frozen=True)
class TraceMode:
    """What a trace gathers and how it follows paths.

    Attributes
    ----------
    sky_coef : bool
        Gather sky coefficients: escaping weight binned by (ray [x group slot], patch).
    sky_vector : (p,) float or None
        Gather the radiance of escaping rays under these patch luminances.
    sun : (3,) unit float or None
        Next-event estimates towards this sun (and its mirror images) at every vertex, and
        its disc reached along specular chains.
    view_rays : bool
        The first segment is a view ray (it sees the sun disc if it points at it); sensor
        hemisphere samples are not (the sensor's own beam is ``direct_sun``).
    reflected_only : bool
        The sun disc counts only for specular chains with a reflection other than a
        first-hit mirror or, on view rays, a first reflection off any image plane along a
        smooth chain (the direct view is the view-cone sampler's, an image plane's
        image its virtual sun's).
    by_group : bool
        Sums and coefficients per (ray, window group slot): the first group a path crosses.
    split_view : bool
        Sums (n, 2): what is seen along specular events only, and the rest.
    view_only : bool
        Paths end at their first non-specular event (with ``split_view``: the first part).
    split_glass : bool
        Paths that were specular so far go on along both lobes of glass.
    record : list or None
        Receives per step the vertices where a sun would be estimated (:data:`VERTEX_FIELDS`;
        with ``split_view`` those off the specular view paths, or with ``record_view`` on them).
    record_view : bool
    escapes : list or None
        Receives (direction, weight, ray, group slot) of escaping rays that could see the sun
        disc along a reflecting specular path (with ``split_view`` a view path).
    portals : bool
        Next-event estimates of the sky through the glazing where the trace gathers sky
        (:mod:`rtvcore.engine.portals`; the engine decides, see ``EngineSettings.sky_portals``).
    hour_lobes : bool
        View paths: no glossy sun estimate at a vertex on one of the engine's lobe planes
        reached with transmissions only (each hour's own lobe there is
        :func:`rtvcore.engine.glossy_images.glossy_lobes`'); its diffuse estimate stays.
    """

    sky_coef: bool = False
    sky_vector: np.ndarray | None = None
    sun: np.ndarray | None = None
    view_rays: bool = True
    reflected_only: bool = False
    by_group: bool = False
    split_view: bool = False
    view_only: bool = False
    split_glass: bool = False
    record: list | None = None
    record_view: bool = False
    escapes: list | None = None
    portals: bool = False
    hour_lobes: bool = False


@dataclass
class PathState:
    """The per-path arrays of the alive paths (m rows)."""

    o: np.ndarray          # (m, 3) float32 origins (local)
    d: np.ndarray          # (m, 3) float32 unit directions
    w: np.ndarray          # (m,) float64 weights
    rid: np.ndarray        # (m,) int32 ray (or sensor) of each path
    n_diff: np.ndarray     # (m,) int32 diffuse bounces so far
    n_spec: np.ndarray     # (m,) int32 specular events so far
    delta: np.ndarray      # (m,) bool: smooth specular chain from the view ray or sensor
    seen: np.ndarray       # (m,) bool: every event specular so far (split_view)
    reflected: np.ndarray  # (m,) int8 REFLECTED_* code of the path so far
    pgroup: np.ndarray     # (m,) int32 window-group slot (last: none)
    path: np.ndarray       # (m,) int32 a path's index within its ray or sensor
    covered: np.ndarray    # (m,) int8 portal state (rtvcore.engine.portals COVERED_*)
    pdf_b: np.ndarray      # (m,) float64 covered: the cosine-lobe density of the direction [1/sr]
    pdf_l: np.ndarray      # (m,) float64 covered: the portal density of it so far [1/sr]
    travel: np.ndarray     # (m,) float64 covered: distance from the diffuse vertex [m]

    def smooth_chain(self) -> np.ndarray:
        """(m,) bool: a smooth specular chain from the view ray (``delta`` from the start) or
        from the sensor's own sample (its first event): any rough or diffuse event ends it."""
        return self.delta | ((self.n_spec == 0) & (self.n_diff == 0))

    def take(self, rows: np.ndarray) -> "PathState":
        """The rows ``rows`` (a compaction, or a split when rows repeat)."""
        return PathState(*take(tuple(getattr(self, f.name) for f in fields(self)), rows))


@dataclass
class Vertex:
    """The surfaces the alive paths hit, their lobes (glass by Fresnel at the incidence)."""

    p: np.ndarray       # (m, 3) hit points
    nf: np.ndarray      # (m, 3) normals facing the incoming ray
    tri: np.ndarray     # (m,) triangles
    kind: np.ndarray    # (m,) lobe kinds
    rd: np.ndarray      # (m,) diffuse reflectance
    rs: np.ndarray      # (m,) specular reflectance
    alpha: np.ndarray   # (m,) roughness (<= 0: smooth)
    td: np.ndarray      # (m,) diffuse transmittance
    ts: np.ndarray      # (m,) specular transmittance
    dist: np.ndarray    # (m,) length of the segment that reached the hit [m]

    @property
    def tg(self) -> np.ndarray:
        """(m,) the rough (glossy) part of the specular transmittance: ts where alpha > 0."""
        return np.where(self.alpha > 0, self.ts, 0.0)


class Tally:
    """What paths gather: weighted indices for the sums and bins for sky coefficients."""

    def __init__(self):
        self.bins, self.bin_w = [], []
        self.acc_i, self.acc_w = [], []
        self.view_i, self.view_w = [], []   # split_view: the specular-path part

    def result(self, mode: TraceMode, n_out: int, n_slots: int, npatch: int):
        """(sky coefficients (n_out [x n_slots], p) CSR or None, sums (n_out,) / (n_out,
        n_slots) / (n_out, 2))."""
        per_group = mode.by_group and mode.sun is not None
        n_acc = n_out * n_slots if per_group else n_out
        acc = np.zeros(n_acc)
        if self.acc_i:
            acc = np.bincount(np.concatenate(self.acc_i), weights=np.concatenate(self.acc_w),
                              minlength=n_acc)
        if per_group:
            acc = acc.reshape(n_out, n_slots)
        if mode.split_view:
            by_view = np.zeros(n_out)
            if self.view_i:
                by_view = np.bincount(np.concatenate(self.view_i),
                                      weights=np.concatenate(self.view_w), minlength=n_out)
            acc = np.stack([by_view, acc], axis=1)
        coef = None
        if mode.sky_coef:  # sparse: a ray's paths reach few patches
            flat = np.concatenate(self.bins) if self.bins else np.zeros(0, dtype=np.int64)
            wts = np.concatenate(self.bin_w) if self.bin_w else np.zeros(0)
            coef = sparse.coo_matrix((wts, (flat // npatch, flat % npatch)),
                                     shape=(n_out * n_slots, npatch)).tocsr()
            coef.sum_duplicates()
        return coef, acc


class PathTracer:
    """One trace of an :class:`~rtvcore.engine.embree.EmbreeEngine` (see the module docstring).

    Parameters
    ----------
    engine : EmbreeEngine
    mode : TraceMode
    n_out : int, rays (or sensors) the paths belong to
    weight : float, each path's start weight
    rng : numpy Generator
    sequence : PathSequence or None, the diffuse bounce directions of each ray's paths
    """

    def __init__(self, engine, mode: TraceMode, n_out: int, weight: float, rng, sequence=None):
        if mode.sun is not None:
            sun = np.asarray(mode.sun, dtype=np.float64)
            mode = replace(mode, sun=sun / np.linalg.norm(sun))
        self.eng, self.mode, self.n_out, self.weight = engine, mode, n_out, float(weight)
        self.rng, self.sequence = rng, sequence
        self.st = engine.settings
        self.lobes = engine._lobes
        self.npatch = engine.patches.n
        self.n_slots = engine.n_groups + 1 if mode.by_group else 1
        self.tally = Tally()
        lb = self.lobes
        # split at diffuse transmitters (skylight diffusers, closed shades): a path goes on
        # to each side instead of choosing reflection or transmission at random, as the
        # light on the two sides differs by orders of magnitude
        self.splittable = (lb["td"] > 0) & (lb["rd"] + lb["rs"] > 0)
        # view_only: a view path goes on along its smooth lobes only, and on both where a
        # surface has two (glass): no random choice, so one path per direction is exact
        self.smooth_both = (lb["kind"] == KIND_GLASS) | ((lb["ts"] > 0) & (lb["rs"] > 0) & (lb["alpha"] <= 0))
        # portal estimates of the sky through the glazing where the trace gathers sky and
        # paths may go on after a diffuse reflection (not view_only)
        gathers_sky = mode.sky_coef or mode.sky_vector is not None
        self.portals = engine._portals() if mode.portals and gathers_sky \
            and not mode.view_only else None

    def start(self, o: np.ndarray, d: np.ndarray, rid: np.ndarray,
              covered: bool = False) -> PathState:
        """Paths from origins (m, 3) along directions (m, 3) of rays ``rid`` (m,);
        ``covered``: the start has a portal estimate (a sensor's)."""
        m = len(o)
        path = np.zeros(m, dtype=np.int32)
        if self.sequence is not None:
            path = np.tile(np.arange(m // self.n_out, dtype=np.int32), self.n_out)
        return PathState(o, d, np.full(m, self.weight), rid, np.zeros(m, dtype=np.int32),
                         np.zeros(m, dtype=np.int32), np.full(m, self.mode.view_rays, dtype=bool),
                         np.full(m, self.mode.view_rays and self.mode.split_view, dtype=bool),
                         np.zeros(m, dtype=np.int8), np.full(m, self.n_slots - 1, dtype=np.int32),
                         path, np.full(m, COVERED if covered else COVERED_NONE, dtype=np.int8),
                         np.zeros(m), np.zeros(m), np.zeros(m))

    def run(self, o: np.ndarray, d: np.ndarray, rid: np.ndarray, normals: np.ndarray | None = None):
        """Follow the paths to their end; returns :meth:`Tally.result`.

        ``normals`` (m, 3): the sensor normal of each path (sensor paths, ``view_rays``
        False), for the sensor's own portal estimate; without it the sensor has none.
        """
        at_sensor = self.portals is not None and normals is not None and not self.mode.view_rays
        state = self.start(o, d, rid, covered=at_sensor)
        if at_sensor:   # the sensor's cosine lobe (its weight already has the 1 / pi of rd / pi)
            state.pdf_b = np.einsum("ij,ij->i", d, normals).astype(np.float64) / np.pi
            self.portal_estimate(state, np.arange(len(o)), o.astype(np.float64),
                                 np.asarray(normals, dtype=np.float64), np.ones(len(o)),
                                 np.zeros(len(o), dtype=np.int64))
        sel = np.arange(len(o))
        for _ in range(self.st.bounces + self.st.max_specular + 2 * MAX_LAYERS):
            if len(sel) == 0:
                break
            dist, tri = self.eng.intersect(state.o.take(sel, axis=0), state.d.take(sel, axis=0),
                                           local=True)
            miss = tri < 0
            if miss.any():
                self.escape(state.take(sel[miss]))
                hit = np.flatnonzero(~miss)
                sel, dist, tri = sel.take(hit), dist.take(hit), tri.take(hit)
                if len(sel) == 0:
                    break
            n_orig = len(sel)
            copies = self.split(state, sel, tri)
            if len(copies):   # the copies take the reflection side and go last
                sel = np.concatenate([sel, sel.take(copies)])
                dist = np.concatenate([dist, dist.take(copies)])
                tri = np.concatenate([tri, tri.take(copies)])
            state = state.take(sel)
            v = self.surface(state, dist, tri)
            self.estimate(state, v, n_orig)
            alive = self.scatter(state, v, copies, n_orig)
            sel = np.flatnonzero(alive)
        return self.tally.result(self.mode, self.n_out, self.n_slots, self.npatch)

    def escape(self, s: PathState) -> None:
        """Paths that left the scene: the sky they reach, the sun disc along specular chains."""
        mode, t = self.mode, self.tally
        rm = s.rid.astype(np.int64) * self.n_slots + s.pgroup
        if mode.escapes is not None:
            mirror = s.delta & (s.n_diff == 0) & (s.reflected == REFLECTED_OTHER)
            if mode.split_view:   # (sensor paths: every reflecting specular chain)
                mirror &= s.seen
            if mirror.any():
                mode.escapes.append((s.d[mirror], s.w[mirror], s.rid[mirror], s.pgroup[mirror]))
        if mode.sky_coef or mode.sky_vector is not None:
            w = s.w
            if self.portals is not None:   # what the portal estimates also carry: MIS weight
                w = np.where(s.covered == COVERED_GLASS, s.w * mis_weight(s.pdf_b, s.pdf_l), s.w)
            self.tally_sky(s.d, w, s.rid, rm, s.seen if mode.split_view else None)
        if mode.sun is not None:
            # the disc along a specular chain from the view ray or sensor; after a diffuse
            # bounce it is a caustic (the sun in a mirror, seen on a wall) that only a lucky
            # path would find: left out, as Radiance does
            disc = s.delta & (s.n_diff == 0) & (s.d @ mode.sun >= COS_SUN)
            if mode.reflected_only:   # the disc in a mirror plane is its virtual sun's
                disc &= s.reflected == REFLECTED_OTHER
            if disc.any():
                # the disc seen along a specular path (a mirror image) is "view"
                to_view = disc & s.seen if mode.split_view else np.zeros_like(disc)
                for part, li, lw in ((disc & ~to_view, t.acc_i, t.acc_w),
                                     (to_view, t.view_i, t.view_w)):
                    if part.any():
                        li.append(rm[part] if mode.by_group else s.rid[part])
                        lw.append(s.w[part] / SUN_SOLID_ANGLE)

    def tally_sky(self, d: np.ndarray, w: np.ndarray, rid: np.ndarray, row: np.ndarray,
                  view: np.ndarray | None) -> None:
        """Bin weights ``w`` (m,) reaching the sky along ``d`` (m, 3): coefficient rows ``row``
        (m,) (ray x group slot), sums of rays ``rid`` (m,); ``view`` (m,) bool (split_view):
        the sky seen along a specular chain, which is "view" too."""
        mode, t = self.mode, self.tally
        patch = self.eng.patches.index(d)
        if mode.sky_coef:
            t.bins.append(row * self.npatch + patch)
            t.bin_w.append(w)
        if mode.sky_vector is not None:
            to_view = np.zeros(len(rid), dtype=bool) if view is None else view
            for part, li, lw in ((~to_view, t.acc_i, t.acc_w), (to_view, t.view_i, t.view_w)):
                if part.any():
                    li.append(rid[part])
                    lw.append(w[part] * mode.sky_vector[patch[part]])

    def portal_estimate(self, s: PathState, rows: np.ndarray, p: np.ndarray, nf: np.ndarray,
                        rd: np.ndarray, dim: np.ndarray) -> None:
        """Portal estimates of the sky (:mod:`rtvcore.engine.portals`) from the diffuse
        reflection lobe ``rd / pi cos`` at points ``p`` (r, 3) with front normals ``nf``
        (r, 3) of paths ``rows`` (r,) of ``s``, one shadow ray each; ``dim`` (r,): the first
        of the two quasi-random dimensions that pick the glass point (those of the
        direction the path leaves in: the sensor's 0, bounce b's 2 + 2 b)."""
        w = s.w.take(rows)
        go = np.flatnonzero((rd > 0) & (w > 0))
        if len(go) == 0:
            return
        rows = rows.take(go)
        if self.sequence is not None:   # the dimensions of the vertex's own bounce
            uv = self.sequence.uniform(s.path.take(rows), s.rid.take(rows),
                                       dim.take(go), 2)
        else:
            uv = self.rng.random((2, len(go)))
        d, cos, trans, pdf, group = portal_rays(self.eng, self.portals, p[go], nf[go], uv,
                                                MAX_LAYERS)
        hit = np.flatnonzero(trans > 0)
        if len(hit) == 0:
            return
        rows, go = rows.take(hit), go.take(hit)
        slot = s.pgroup.take(rows)
        if self.mode.by_group:   # the path's group, else the first pane's the ray crossed
            g = group.take(hit)
            slot = np.where((slot == self.n_slots - 1) & (g >= 0), g, slot)
        rid = s.rid.take(rows)
        cos, pdf = cos.take(hit), pdf.take(hit)
        # f cos T / pdf with the power heuristic's MIS weight against the cosine lobe
        wt = w.take(go) * rd.take(go) / np.pi * cos * trans.take(hit) \
            * mis_weight(pdf, cos / np.pi) / pdf
        self.tally_sky(d.take(hit, axis=0), wt, rid, rid.astype(np.int64) * self.n_slots + slot,
                       np.zeros(len(rid), dtype=bool) if self.mode.split_view else None)

    def split(self, state: PathState, sel: np.ndarray, tri: np.ndarray) -> np.ndarray:
        """Positions in ``sel`` of the alive paths that go on along both sides of their hit."""
        split = self.splittable.take(tri) & (state.n_diff.take(sel) < self.st.bounces)
        if self.mode.view_only:
            split |= self.smooth_both.take(tri) & (state.n_spec.take(sel) < VIEW_SPLIT_DEPTH)
        elif self.mode.split_glass:
            split |= self.smooth_both.take(tri) & (state.n_spec.take(sel) < VIEW_SPLIT_DEPTH) \
                & state.seen.take(sel)
        return np.flatnonzero(split)

    def surface(self, s: PathState, dist: np.ndarray, tri: np.ndarray) -> Vertex:
        """The hit points and the lobes of the surfaces hit (glass by Fresnel, ``BRTDfunc`` by
        its expressions, ``BSDF`` by its matrices: rd and td its hemispherical reflectance and
        transmittance for the ray, which :meth:`scatter` draws from the matrix)."""
        eng, lb = self.eng, self.lobes
        p = s.o + dist[:, None] * s.d
        kind = lb["kind"].take(tri)
        n = eng.normals.take(tri, axis=0)
        cos_i = np.einsum("ij,ij->i", s.d, n)
        nf = n * np.where(cos_i < 0, np.float32(1), np.float32(-1))[:, None]
        rd, rs, alpha = lb["rd"].take(tri), lb["rs"].take(tri), lb["alpha"].take(tri)
        td, ts = lb["td"].take(tri), lb["ts"].take(tri)
        glass = kind == KIND_GLASS
        if glass.any():
            ig = np.flatnonzero(glass)
            mat = eng.material_index.take(tri.take(ig))
            rs[ig], ts[ig] = glass_fresnel(cos_i.take(ig), eng.surfaces.tn[mat], eng.surfaces.ior[mat])
        func = kind == KIND_FUNC
        if func.any():   # BRTDfunc: each ray's own lobes
            i = np.flatnonzero(func)
            rd[i], rs[i], td[i], ts[i] = eng._function_lobes(tri.take(i), s.d.take(i, axis=0),
                                                             p.take(i, axis=0))
        bsdf = kind == KIND_BSDF
        if bsdf.any():   # an aBSDF's through part passes straight (ts, a smooth lobe)
            i = np.flatnonzero(bsdf)
            rd[i], td[i] = eng._bsdf_albedo(tri.take(i), s.d.take(i, axis=0))
            j = i[ts.take(i) > 0]
            if len(j):
                ts[j] = eng._bsdf_through(tri.take(j), s.d.take(j, axis=0))
        back = eng._mirror_tri.take(tri) & (cos_i > 0)      # a mirror's back is black
        if back.any():
            rd[back] = rs[back] = td[back] = ts[back] = 0.0
        return Vertex(p, nf, tri, kind, rd, rs, alpha, td, ts, dist)

    def estimate(self, s: PathState, v: Vertex, n_orig: int) -> None:
        """Next-event estimates once per vertex, on the original rows (not the split copies),
        with all lobes; or the vertices recorded for the many-sun callers."""
        mode, t = self.mode, self.tally
        o = slice(0, n_orig)
        seen = s.seen[o]
        rs, rd, td = v.rs, v.rd, v.td
        bsdf = v.kind[o] == KIND_BSDF
        if bsdf.any():   # a BSDF's diffuse-looking albedos are no Lambertian lobes: its sun
            i = np.flatnonzero(bsdf)     # estimate is its function (lobe_sun), no portal one
            rd, td = v.rd.copy(), v.td.copy()
            rd[i] = td[i] = 0.0
        tg = v.tg
        # past a diffuse or rough event, the vertex before had the sun through a narrow rough
        # transmitter as a beam (its shadow ray passes it): not again through the pane's lobe
        beamed = narrow_transmitter(v.kind, tg, v.alpha) & ~s.smooth_chain()
        if beamed.any():
            tg = np.where(beamed, 0.0, tg)
        if mode.hour_lobes and mode.view_rays:
            own = np.flatnonzero(self.eng._lobe_first.take(v.tri[o]) & s.delta[o]
                                 & (s.reflected[o] == REFLECTED_NONE))
            if len(own):
                rs, tg = v.rs.copy(), tg.copy()
                rs[own] = tg[own] = 0.0
        if mode.record is not None:
            rows = np.flatnonzero(seen if mode.record_view else ~seen) if mode.split_view \
                else np.arange(n_orig)
            mode.record.append(take((v.p, s.d, v.nf, s.w, s.rid, s.n_diff, rd, rs, v.alpha, td,
                                     tg, v.tri, s.pgroup), rows))
        if self.portals is not None:   # the diffuse reflection lobe where a bounce may follow
            rows = np.flatnonzero((s.n_diff[o] < self.st.bounces) & (rd[o] > 0))
            if len(rows):
                self.portal_estimate(s, rows, v.p.take(rows, axis=0).astype(np.float64),
                                     v.nf.take(rows, axis=0).astype(np.float64), rd.take(rows),
                                     2 + 2 * s.n_diff.take(rows).astype(np.int64))
        if mode.sun is None:
            return
        fields_ = (v.p, s.d, v.nf, s.w, s.rid, s.n_diff, rd, rs, v.alpha, td, tg)
        if mode.split_view and seen.any():
            for rows, li, lw in ((np.flatnonzero(seen), t.view_i, t.view_w),
                                 (np.flatnonzero(~seen), t.acc_i, t.acc_w)):
                self.eng._sun_event(*take(fields_, rows), mode.sun, li, lw, tri=v.tri.take(rows))
        elif mode.by_group:
            self.eng._sun_event(*(a[o] for a in fields_), mode.sun, t.acc_i, t.acc_w,
                                slots=(self.n_slots, s.pgroup[o]), tri=v.tri[o])
        else:
            self.eng._sun_event(*(a[o] for a in fields_), mode.sun, t.acc_i, t.acc_w, tri=v.tri[o])

    def scatter(self, s: PathState, v: Vertex, copies: np.ndarray, n_orig: int) -> np.ndarray:
        """Choose each path's next event (0 diffuse reflection, 1 specular reflection, 2
        diffuse transmission, 3 specular transmission, 4 pass through), turn and weigh it, end
        paths by their caps and Russian roulette; updates ``s`` in place, returns alive (m,)."""
        st, mode, rng, eng = self.st, self.mode, self.rng, self.eng
        rd, rs, alpha, td, ts, nf = v.rd, v.rs, v.alpha, v.td, v.ts, v.nf
        passing = v.kind == KIND_PASS
        c1 = rd + rs
        if len(copies):  # the original keeps the transmission side, its copy the reflection side
            rd[copies] = rs[copies] = 0.0
            td[n_orig:] = ts[n_orig:] = 0.0
            c1 = rd + rs
        total = c1 + td + ts
        c2 = c1 + td
        u = rng.random(len(v.p)) * total
        ev = (u >= rd).astype(np.int8) + (u >= c1) + (u >= c2)
        if mode.view_only:   # the smooth lobe, transmission first (the split's originals)
            smooth_r = (rs > 0) & (alpha <= 0)
            smooth_t = (ts > 0) & (alpha <= 0)
            ev = np.where(smooth_t, 3, np.where(smooth_r, 1, 0)).astype(np.int8)
            total = np.where(smooth_t, ts, np.where(smooth_r, rs, 0.0))
        ev[passing] = 4
        w = np.where(passing, s.w, s.w * total)
        diffuse = (ev == 0) | (ev == 2)
        specular = (ev == 1) | (ev == 3)
        alive = ((total > 0) | passing) & ~(diffuse & (s.n_diff >= st.bounces)) \
            & ~(specular & (s.n_spec >= st.max_specular))
        e1, e2 = ev == 1, ev == 2
        smooth = e1 & (alpha <= 0)
        d = s.d
        bsdf = v.kind == KIND_BSDF
        if self.portals is not None:   # the portal density of the direction, pane by pane
            through_glass = (ev == 3) & (v.kind == KIND_GLASS)
            # an aBSDF's through part keeps the cover, as a pass does (the estimate's beam
            # crosses it with the same transmittance)
            straight_bsdf = (ev == 3) & bsdf
            on = (through_glass | passing | straight_bsdf) & (s.covered >= COVERED)
            if on.any():
                i = np.flatnonzero(on)
                s.travel[i] += v.dist.take(i)
                g = i[through_glass.take(i)]
                cos_g = np.abs(np.einsum("ij,ij->i", d.take(g, axis=0), nf.take(g, axis=0)))
                s.pdf_l[g] += s.travel.take(g) ** 2 / (self.portals.area * np.maximum(cos_g, 1e-12))
        i_diff = np.flatnonzero(diffuse & alive & ~bsdf)
        i_bsdf = np.flatnonzero(diffuse & alive & bsdf)
        if len(i_bsdf):  # drawn from the BSDF's matrix for the arriving direction
            d[i_bsdf] = eng._bsdf_sample(v.tri.take(i_bsdf), d.take(i_bsdf, axis=0),
                                         e2.take(i_bsdf), rng)
        if len(i_diff):  # cosine-weighted about the front (reflection) or back normal
            about = nf.take(i_diff, axis=0)
            about[e2.take(i_diff)] *= -1
            uv = None
            if self.sequence is not None:  # the path's own dimensions for this bounce
                uv = self.sequence.uniform(s.path.take(i_diff), s.rid.take(i_diff),
                                           2 + 2 * s.n_diff.take(i_diff), 2)
            d[i_diff] = cosine_sample(about, rng, uv)
        i_smooth = np.flatnonzero(smooth)
        if len(i_smooth):
            d[i_smooth] = reflect(d.take(i_smooth, axis=0), nf.take(i_smooth, axis=0))
        rough = e1 & ~smooth
        if rough.any():
            wo = reflect(d[rough], lobe_sample(nf[rough], alpha[rough], rng))
            d[rough] = wo
            alive[np.flatnonzero(rough)[(wo * nf[rough]).sum(1) <= 0]] = False
        straight = (ev == 3) & (alpha <= 0)
        rough_t = (ev == 3) & ~straight
        if rough_t.any():   # a Gaussian lobe about the straight-through direction
            wo = transmission_sample(d[rough_t], nf[rough_t], alpha[rough_t], rng)
            d[rough_t] = wo
            alive[np.flatnonzero(rough_t)[(wo * nf[rough_t]).sum(1) >= 0]] = False
        side = np.where(ev >= 2, np.float32(-eng.eps), np.float32(eng.eps))
        # a smooth chain (PathState.smooth_chain) ends for good at any rough or diffuse event,
        # so the sun along a rough lobe is its next-event estimate's alone
        chain = s.smooth_chain()
        before = s.delta
        s.delta = np.where(passing, s.delta, (straight | smooth) & chain)
        s.seen &= passing | straight | smooth
        if mode.view_only:
            alive &= s.seen
        # a mirror reflection reached along smooth transmissions only and followed by
        # transmissions only reaches the sun along that plane's virtual sun (whose beam
        # crosses them, mirrors.virtual_transmittance), and a view path's first reflection off any image
        # plane (after specular transmissions only) along that plane's image disc (both
        # counted exactly by the callers that ask for reflected_only); any other reflection
        # is counted along the path
        virt = e1 & smooth & (s.n_diff == 0) & (s.reflected == REFLECTED_NONE)
        if mode.view_rays:   # along a smooth chain (not behind a rough pane: no image there)
            virt &= before & eng._image_first.take(v.tri)
        else:   # (reached along smooth transmissions only: the virtual sun's beam crosses them)
            virt &= chain & eng._virtual_first.take(v.tri)
        s.reflected = np.where(e1, np.where(virt, REFLECTED_VIRTUAL, REFLECTED_OTHER),
                               s.reflected).astype(np.int8)
        if mode.by_group:
            tg = eng.tri_group.take(v.tri)
            through = ((ev == 2) | (ev == 3)) & (tg >= 0) & (s.pgroup == self.n_slots - 1)
            s.pgroup[through] = tg[through]
        if self.portals is not None:
            # a diffuse reflection had a portal estimate (where it may go on); glass
            # transmissions and passes keep the cover, any other event ends it
            if len(i_diff):   # a new diffuse vertex: its lobe's density of the new direction
                s.pdf_b[i_diff] = np.abs(np.einsum("ij,ij->i", d.take(i_diff, axis=0),
                                                   nf.take(i_diff, axis=0))) / np.pi
                s.pdf_l[i_diff] = 0.0
                s.travel[i_diff] = 0.0
            s.covered = np.where(passing | straight_bsdf, s.covered, np.where(
                through_glass, np.where(s.covered >= COVERED, COVERED_GLASS, COVERED_NONE),
                np.where((ev == 0) & ~bsdf, COVERED, COVERED_NONE))).astype(np.int8)
        s.n_diff += diffuse
        s.n_spec += specular
        s.o = v.p + side[:, None] * nf
        # Russian roulette on the path weight relative to its start
        rr = alive & (s.n_diff + s.n_spec >= st.rr_depth)
        if rr.any():
            idx = np.flatnonzero(rr)
            q = np.clip(w[idx] / self.weight, 0.05, 1.0)
            survive = rng.random(len(idx)) < q
            w[idx] = np.where(survive, w[idx] / q, 0.0)
            alive[idx[~survive]] = False
        s.w = w
        return alive
