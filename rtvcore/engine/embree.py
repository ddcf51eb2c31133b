"""The default engine: a batched wavefront Monte Carlo path tracer on embreex.

All rays of a batch advance one interaction per step (intersection by
Embree, shading with NumPy), so there is no Python loop per ray.  Paths are
followed through the lobes of :mod:`rtvcore.engine.surfaces`; the sky is
reached by escaping rays (binned into Reinhart patches, ground below the
horizon); the sun, a 0.533 deg disc, is reached by next-event estimation
from every non-delta interaction (shadow rays pass through glass, specular
transmission and ``illum`` surfaces with their transmittance) and by
escaping rays that reached it through delta lobes only (mirror, glass) from
the view ray or sensor; after a diffuse bounce such a path is a caustic that
only chance would find, and it is left out, as in Radiance.  Planar ``mirror``
surfaces are Radiance's virtual sources (:mod:`rtvcore.engine.mirrors`): every
next-event estimate and sensor beam also tries the sun's image in each mirror
plane, so the patch a mirror throws on a ceiling is exact, and the image seen
from a view is :meth:`EmbreeEngine.mirror_discs` (the sun layers leave it out).
Russian roulette ends low-weight paths after ``rr_depth`` interactions.
Coordinates in the public methods are world coordinates.
"""

from __future__ import annotations

import numpy as np
from embreex import rtcore_scene
from scipy import sparse
from embreex.mesh_construction import TriangleMesh

from rtvcore.scene.model import Scene
from rtvcore.sky.skypatches import sky_patches
from rtvcore.geometry.frames import orthonormal_basis
from rtvcore.geometry.mapping import jittered_grid, square_to_disk
from rtvcore.sky.solar import COS_SUN, SUN_SOLID_ANGLE
from rtvcore.engine.base import EngineSettings, disc_directions, disc_summary
from rtvcore.engine.mirrors import (REFLECTED_NONE, REFLECTED_OTHER, REFLECTED_VIRTUAL, image_discs,
                      mirror_planes, reflect_about, virtual_transmittance)
from rtvcore.engine.qmc import PathSequence
from rtvcore.engine.surfaces import (KIND_BLACK, KIND_GLASS, KIND_OPAQUE, KIND_PASS, SurfaceTable,
                       cosine_sample, glass_fresnel, lobe_pdf, lobe_sample, reflect)

MAX_LAYERS = 16
#: view_only paths split at surfaces with two smooth lobes up to this many specular events
#: (deeper, the transmission alone goes on: the reflections dropped there carry ~R^2)
VIEW_SPLIT_DEPTH = 2
#: what :meth:`EmbreeEngine._trace` records per vertex for later sun estimates
VERTEX_FIELDS = ("p", "d", "nf", "w", "rid", "n_diff", "rd", "rs", "alpha", "td", "tri", "pg")
#: the vertex fields :meth:`EmbreeEngine._own_sun_estimates` reads (besides ``rid``)
OWN_ESTIMATE_FIELDS = ("p", "d", "nf", "w", "n_diff", "rd", "rs", "alpha", "td")


def _cells(p: np.ndarray, tri: np.ndarray, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """Group points (n, 3) on triangles (n,) into cells of size ``cell`` [m] per triangle.

    Returns the first member of each group (g,) and each point's group (n,); with
    ``cell`` <= 0 every point is its own group.
    """
    n = len(p)
    if cell <= 0 or n == 0:
        return np.arange(n), np.arange(n)
    q = np.floor(p.astype(np.float64) / cell).astype(np.int64)
    q -= q.min(axis=0)
    cols = [tri.astype(np.int64) - int(tri.min()), q[:, 0], q[:, 1], q[:, 2]]
    bits = [max(1, int(c.max()).bit_length()) for c in cols]
    if sum(bits) > 62:   # too wide for one integer key: rows as keys
        _, rep, owner = np.unique(np.stack(cols, axis=1), axis=0, return_index=True,
                                  return_inverse=True)
        return rep, owner.ravel()
    key = np.zeros(n, dtype=np.int64)
    for c, b in zip(cols, bits):
        key = (key << b) | c
    _, rep, owner = np.unique(key, return_index=True, return_inverse=True)
    return rep, owner.ravel()


def _diffuse_sun(cs: np.ndarray, rd: np.ndarray, td: np.ndarray) -> np.ndarray:
    """The diffuse lobes towards a sun of cosine ``cs`` to the normal: reflected rd / pi on the
    side the normal faces, transmitted td / pi behind (arrays broadcast together)."""
    f = np.maximum(cs, 0) * (rd / np.float32(np.pi))
    if (np.asarray(td) > 0).any():
        f = f + np.maximum(-cs, 0) * (td / np.float32(np.pi))
    return f


def _take(arrays: tuple, idx: np.ndarray) -> tuple:
    """The rows ``idx`` of each array (a compaction, or a split when indices repeat)."""
    return tuple(a.take(idx, axis=0) for a in arrays)


def _per_group(value, n_groups: int, what: str) -> np.ndarray:
    """A shade property as one value per window group, (g,) float64."""
    v = np.asarray(value, dtype=np.float64)
    if v.ndim == 0:
        return np.full(n_groups, float(v))
    if v.shape != (n_groups,):
        raise ValueError(f"closed shades: {len(v)} {what} values for {n_groups} window groups")
    return v


def _per_pair(rid: np.ndarray, n_pair: np.ndarray, first_pair: np.ndarray):
    """Items of rays ``rid`` (n,) repeated once per (ray, sun) pair of their ray.

    ``n_pair`` (r,): pairs of each ray, ``first_pair`` (r,): its first pair's row.  Returns
    (the item each copy is of, the copy's pair row), each item's copies consecutive and the
    items in their order, so each pair gets its ray's items in the order they came.
    """
    reps = n_pair[rid]
    take = np.repeat(np.arange(len(rid)), reps)
    start = np.cumsum(reps) - reps
    return take, first_pair[rid[take]] + (np.arange(len(take)) - start[take])


class EmbreeEngine:
    """Path tracer over a compiled :class:`~rtvcore.scene.model.Scene`.

    Parameters
    ----------
    scene : Scene
    settings : EngineSettings
    """

    name = "embree"
    #: ``radiance(..., split=True)`` and ``first_surface`` exist (pictures smoothed per part)
    splits_view_paths = True

    def __init__(self, scene: Scene, settings: EngineSettings | None = None):
        self.scene = scene
        self.settings = settings or EngineSettings()
        self._embree = rtcore_scene.EmbreeScene()
        self._mesh = TriangleMesh(self._embree, scene.vertices[scene.triangles].astype(np.float32))
        self.normals = scene.normals.astype(np.float32)
        self.material_index = scene.material_index.astype(np.int64)
        self.surfaces = SurfaceTable.from_materials(scene.materials)
        # lobe parameters per triangle: one gather per interaction
        mi = self.material_index
        sf = self.surfaces
        self._lobes = {"kind": sf.kind[mi], "rd": sf.rd[mi], "rs": sf.rs[mi],
                       "alpha": sf.alpha[mi], "td": sf.td[mi], "ts": sf.ts[mi]}
        for key in ("rd", "rs", "td", "ts"):  # black and invisible surfaces scatter nothing
            self._lobes[key][np.isin(self._lobes["kind"], [KIND_BLACK, KIND_PASS])] = 0.0
        diag = float(np.linalg.norm(np.ptp(scene.vertices, axis=0))) if len(scene.vertices) else 1.0
        #: ray offset [m]: far above float32 rounding of local coordinates, far below a 1 mm gap
        self.eps = max(2e-6 * diag, 2e-5)
        self.patches = sky_patches(self.settings.mf)
        self.rays_traced = 0
        #: window group of each triangle (-1: none); see set_window_groups
        self.tri_group = np.full(len(scene.triangles), -1, dtype=np.int64)
        self.n_groups = 0
        self._blocker_scene = None
        #: planes of the mirror triangles, each a virtual sun (rtvcore.engine.mirrors)
        self.mirrors = mirror_planes(scene.vertices, scene.triangles, self.normals,
                                     self.material_index, scene.materials)
        self._virtual_first = self.mirrors.plane_of >= 0

    def set_window_groups(self, modifiers: list[list[str]]) -> None:
        """Window groups by their glazing modifiers: group g is every surface whose modifier
        is in ``modifiers[g]`` (both engines take the groups this way).

        Sensor coefficients are then split by the first group a path crosses
        (LM-83 blinds are operated per group); direct sun reports the group
        the beam enters through.
        """
        self.set_window_group_triangles([self.scene.triangles_of_modifiers(m) for m in modifiers])

    def set_window_group_triangles(self, masks: list[np.ndarray]) -> None:
        """Window groups by triangle: ``masks[g]`` (m,) bool for group g (groups that split
        one surface, which modifiers cannot express)."""
        self.tri_group[:] = -1
        for g, m in enumerate(masks):
            self.tri_group[np.asarray(m, dtype=bool)] = g
        self.n_groups = len(masks)

    def with_closed_shades(self, transmittance=0.05, reflectance=0.4) -> "EmbreeEngine":
        """A copy whose window-group glazing is a closed diffusing shade.

        LM-83 without shade data: 5 % diffuse transmittance; the shade's
        reflectance is taken as 0.4.  ``transmittance`` and ``reflectance``
        are one value for every group or one per group (in group order).
        """
        import copy
        other = copy.copy(self)
        other._lobes = {k: v.copy() for k, v in self._lobes.items()}
        g = self.tri_group >= 0
        t = _per_group(transmittance, self.n_groups, "transmittance")
        r = _per_group(reflectance, self.n_groups, "reflectance")
        other._lobes["kind"][g] = 0
        other._lobes["rd"][g], other._lobes["td"][g] = r[self.tri_group[g]], t[self.tri_group[g]]
        other._lobes["rs"][g] = other._lobes["ts"][g] = other._lobes["alpha"][g] = 0.0
        other._blocker_scene = None             # the closed shades stop the beam
        return other

    # ---- low level --------------------------------------------------------
    def intersect(self, origins: np.ndarray, directions: np.ndarray, local: bool = False):
        """First hits of rays.

        Returns
        -------
        distance : (n,) float64, inf for a miss
        triangle : (n,) int64, -1 for a miss
        """
        if local:
            o = np.asarray(origins, dtype=np.float32)
        else:
            o = self.scene.to_local(origins).astype(np.float32)
        d = np.asarray(directions, dtype=np.float32)
        hit = self._embree.run(o + np.float32(self.eps) * d, d, output=1)
        self.rays_traced += len(o)
        prim = hit["primID"].astype(np.int64)
        miss = hit["geomID"] < 0
        prim[miss] = -1
        dist = hit["tfar"] + np.float32(self.eps)
        dist[miss] = np.inf
        return dist, prim

    def _blockers(self):
        """An Embree scene of the triangles a beam cannot pass (factor 0 in :meth:`_transmittance`:
        opaque without specular transmission, black), made on first use per shading; None
        when there are none."""
        if self._blocker_scene is None:
            kind, ts = self._lobes["kind"], self._lobes["ts"]
            stop = ~((kind == KIND_GLASS) | (kind == KIND_PASS) | ((kind == 0) & (ts > 0)))
            scene = None
            if stop.any():
                scene = rtcore_scene.EmbreeScene()
                TriangleMesh(scene, self.scene.vertices[self.scene.triangles[stop]].astype(np.float32))
            self._blocker_scene = (scene,)
        return self._blocker_scene[0]

    def _transmittance(self, p: np.ndarray, s: np.ndarray, groups: bool = False):
        """Beam transmittance from local points ``p`` along directions ``s`` to the sky.

        With ``groups`` also the window group of the first transparent surface
        crossed (-1 for none), as a second array.
        """
        n = len(p)
        trans = np.ones(n)
        first_group = np.full(n, -1, dtype=np.int64)
        d = np.broadcast_to(s, (n, 3)) if s.ndim == 1 else s
        d = np.ascontiguousarray(d, dtype=np.float32)
        # one occlusion query against what stops a beam (opaque, black) settles most shadow rays;
        # the rest are followed through glass and pass-through surfaces layer by layer
        pf = np.asarray(p, dtype=np.float32)
        blockers = self._blockers()
        blocked = np.zeros(n, dtype=bool)
        if blockers is not None and n:
            blocked = blockers.run(pf + np.float32(self.eps) * d, d, query="OCCLUDED") == 0
            self.rays_traced += n
        trans[blocked] = 0.0
        idx = np.flatnonzero(~blocked)
        o = pf[idx]
        for _ in range(MAX_LAYERS):
            if len(idx) == 0:
                break
            dist, tri = self.intersect(o, d[idx], local=True)
            hit = tri >= 0
            if not hit.any():
                break
            idx, o, tri, dist = idx[hit], o[hit], tri[hit], dist[hit]
            mat = self.material_index[tri]
            kind = self._lobes["kind"][tri]
            tg = self.tri_group[tri]
            unset = first_group[idx] < 0
            first_group[idx[unset]] = tg[unset]
            dd = d[idx]
            factor = np.zeros(len(idx))
            glass = kind == KIND_GLASS
            if glass.any():
                cos_i = np.abs((dd[glass] * self.normals[tri[glass]]).sum(1))
                factor[glass] = glass_fresnel(cos_i, self.surfaces.tn[mat[glass]],
                                              self.surfaces.ior[mat[glass]])[1]
            factor[kind == KIND_PASS] = 1.0
            opaque = kind == 0
            factor[opaque] = self._lobes["ts"][tri[opaque]]
            trans[idx] *= factor
            go = factor > 0
            idx, o, dist, dd = idx[go], o[go], dist[go], dd[go]
            o = o + dist[:, None] * dd
        else:
            trans[idx] = 0.0  # too many layers: treat as blocked
        if groups:
            return trans, np.where(trans > 0, first_group, -1)
        return trans

    # ---- the path tracer --------------------------------------------------
    def _trace(self, o, d, rid, n_out, weight, rng, sky_coef=False, sky_vector=None, sun=None,
               view_rays=True, reflected_only=False, by_group=False, split_view=False,
               view_only=False, sequence=None, record=None, record_view=False, escapes=None,
               split_glass=False):
        """Follow paths of start ``weight`` each; returns (sky coefficients (n_out, p) or None,
        scalar sums (n_out,)).

        ``split_view``: the sums as (n_out, 2), the sun seen at the vertices a view ray
        reaches through specular events only (sunlit surfaces seen directly, through glass
        or in mirrors: next-event estimates without Monte Carlo scattering noise), and the
        rest (light scattered on the way).  ``view_only``: paths end at their first
        non-specular event (only the first part is wanted; much cheaper).  ``split_glass``:
        paths that were specular so far go on along both lobes of glass (transmission and
        reflection, up to ``VIEW_SPLIT_DEPTH`` events) instead of choosing one at random, so
        what a pixel sees through a window is not a k-of-n share of its paths.

        ``view_rays``: the first segment is a view ray (it sees the sun disc if it
        points at it); sensor hemisphere samples are not (the sensor's own beam is
        :meth:`direct_sun`).  ``reflected_only``: the sun disc counts only for
        delta paths with at least one reflection (the direct view, also through
        glass, is left to the view-cone sampler), and not for a first-hit ``mirror``
        reflection followed by transmissions only (that plane's virtual sun counts it
        exactly: :mod:`rtvcore.engine.mirrors`).  ``sequence``: a
        :class:`~rtvcore.engine.qmc.PathSequence` for the diffuse bounce directions of
        each ray's or sensor's (``rid``) paths, which are its rows in order.
        ``record``: a list that receives, per step, the vertices where a sun would be
        estimated (with ``split_view`` those off the specular view paths, or with
        ``record_view`` those on them) as :data:`VERTEX_FIELDS` arrays, for
        :meth:`scattered_sun` / :meth:`view_sun` / :meth:`sensor_suns` to estimate many suns
        on one set of paths; ``escapes`` receives (direction, weight, ray, window-group slot)
        of escaping rays that could see the sun disc along a reflecting specular path (with
        ``split_view`` a view path).
        """
        st = self.settings
        lobes = self._lobes
        npatch = self.patches.n
        bins, bin_w, acc_i, acc_w = [], [], [], []
        view_i, view_w = [], []            # split_view: the specular-path part
        w = np.full(len(o), float(weight))
        n_diff = np.zeros(len(o), dtype=np.int32)
        n_spec = np.zeros(len(o), dtype=np.int32)
        delta = np.full(len(o), view_rays, dtype=bool)
        seen = np.full(len(o), view_rays and split_view, dtype=bool)   # all events specular so far
        reflected = np.zeros(len(o), dtype=np.int8)   # REFLECTED_* code of the path so far
        n_slots = self.n_groups + 1 if by_group else 1
        pgroup = np.full(len(o), n_slots - 1, dtype=np.int32)  # last slot: no window group
        sun = None if sun is None else np.asarray(sun, dtype=np.float64) / np.linalg.norm(sun)
        # per-path state; rows ``sel`` of it are alive.  Compaction (and splitting) takes
        # the rows of every array at once with np.take, far cheaper than boolean indexing
        path = np.zeros(len(o), dtype=np.int32)  # a sensor path's index within its sensor
        if sequence is not None:
            path = np.tile(np.arange(len(o) // n_out, dtype=np.int32), n_out)
        state = (o, d, w, rid, n_diff, n_spec, delta, seen, reflected, pgroup, path)
        sel = np.arange(len(o))
        # split at diffuse transmitters (skylight diffusers, closed shades): a path goes on
        # to each side instead of choosing reflection or transmission at random, as the
        # light on the two sides differs by orders of magnitude
        splittable = (lobes["td"] > 0) & (lobes["rd"] + lobes["rs"] > 0)
        # view_only: a view path goes on along its smooth lobes only, and on both where a
        # surface has two (glass): no random choice, so one path per direction is exact
        smooth_both = (lobes["kind"] == KIND_GLASS) | (
            (lobes["ts"] > 0) & (lobes["rs"] > 0) & (lobes["alpha"] <= 0))
        for _ in range(st.bounces + st.max_specular + 2 * MAX_LAYERS):
            if len(sel) == 0:
                break
            dist, tri = self.intersect(state[0].take(sel, axis=0), state[1].take(sel, axis=0),
                                       local=True)
            miss = tri < 0
            if miss.any():
                _, dm, wm, rid_m, ndiff_m, _, delta_m, seen_m, refl_m, pg_m, _ = _take(
                    state, sel[miss])
                rm = rid_m.astype(np.int64) * n_slots + pg_m
                if escapes is not None:
                    mirror = delta_m & (ndiff_m == 0) & (refl_m == REFLECTED_OTHER)
                    if split_view:   # (sensor paths: every reflecting specular chain)
                        mirror &= seen_m
                    if mirror.any():
                        escapes.append((dm[mirror], wm[mirror], rid_m[mirror], pg_m[mirror]))
                if sky_coef or sky_vector is not None:
                    patch = self.patches.index(dm)
                    if sky_coef:
                        bins.append(rm * npatch + patch)  # row: ray x group slot
                        bin_w.append(wm)
                    if sky_vector is not None:
                        # split_view: the sky seen along a specular chain is "view" too
                        to_view = seen_m if split_view else np.zeros(len(rid_m), dtype=bool)
                        for part, li, lw in ((~to_view, acc_i, acc_w), (to_view, view_i, view_w)):
                            if part.any():
                                li.append(rid_m[part])
                                lw.append(wm[part] * sky_vector[patch[part]])
                if sun is not None:
                    # the disc along a specular chain from the view ray or sensor; after a
                    # diffuse bounce it is a caustic (the sun in a mirror, seen on a wall) that
                    # only a lucky path would find: left out, as Radiance does
                    disc = delta_m & (ndiff_m == 0) & (dm @ sun >= COS_SUN)
                    if reflected_only:   # the disc in a mirror plane is its virtual sun's
                        disc &= refl_m == REFLECTED_OTHER
                    if disc.any():
                        # the disc seen along a specular path (a mirror image) is "view"
                        to_view = disc & seen_m if split_view else np.zeros_like(disc)
                        for part, li, lw in ((disc & ~to_view, acc_i, acc_w),
                                             (to_view, view_i, view_w)):
                            if part.any():
                                li.append(rm[part] if by_group else rid_m[part])
                                lw.append(wm[part] / SUN_SOLID_ANGLE)
                hit = np.flatnonzero(~miss)
                sel, dist, tri = sel.take(hit), dist.take(hit), tri.take(hit)
                if len(sel) == 0:
                    break
            # the copies that take the reflection side of a split vertex go last
            n_orig = len(sel)
            n_diff_sel = state[4].take(sel)   # state[4]: diffuse bounces so far
            split = splittable.take(tri) & (n_diff_sel < st.bounces)
            if view_only:   # state[5]: specular events so far
                split |= smooth_both.take(tri) & (state[5].take(sel) < VIEW_SPLIT_DEPTH)
            elif split_glass:   # state[7]: all events specular so far
                split |= smooth_both.take(tri) & (state[5].take(sel) < VIEW_SPLIT_DEPTH) \
                    & state[7].take(sel)
            cl = np.flatnonzero(split)
            if len(cl):
                sel = np.concatenate([sel, sel.take(cl)])
                dist, tri = np.concatenate([dist, dist.take(cl)]), np.concatenate([tri, tri.take(cl)])
            state = _take(state, sel)
            sel = None
            o, d, w, rid, n_diff, n_spec, delta, seen, reflected, pgroup, path = state
            p = o + dist[:, None] * d
            kind = lobes["kind"].take(tri)
            n = self.normals.take(tri, axis=0)
            cos_i = np.einsum("ij,ij->i", d, n)
            nf = n * np.where(cos_i < 0, np.float32(1), np.float32(-1))[:, None]
            rd, rs, alpha = lobes["rd"].take(tri), lobes["rs"].take(tri), lobes["alpha"].take(tri)
            td, ts = lobes["td"].take(tri), lobes["ts"].take(tri)
            glass = kind == KIND_GLASS
            if glass.any():
                ig = np.flatnonzero(glass)
                mat = self.material_index.take(tri.take(ig))
                rs[ig], ts[ig] = glass_fresnel(cos_i.take(ig), self.surfaces.tn[mat],
                                               self.surfaces.ior[mat])
            passing = kind == KIND_PASS
            # next-event estimates once per vertex: on the original rows, with all lobes
            v = slice(0, n_orig)
            if record is not None:
                rows = np.flatnonzero(seen[v] if record_view else ~seen[v]) if split_view \
                    else np.arange(n_orig)
                record.append(_take((p, d, nf, w, rid, n_diff, rd, rs, alpha, td, tri, pgroup), rows))
            if sun is not None:
                if split_view and seen[v].any():
                    dl = np.flatnonzero(seen[v])
                    rest = np.flatnonzero(~seen[v])
                    for rows, li, lw in ((dl, view_i, view_w), (rest, acc_i, acc_w)):
                        self._sun_event(*_take((p, d, nf, w, rid, n_diff, rd, rs, alpha, td), rows),
                                        sun, li, lw)
                elif by_group:
                    self._sun_event(p[v], d[v], nf[v], w[v], rid[v], n_diff[v], rd[v], rs[v],
                                    alpha[v], td[v], sun, acc_i, acc_w,
                                    slots=(n_slots, pgroup[v]), tri=tri[v])
                else:
                    self._sun_event(p[v], d[v], nf[v], w[v], rid[v], n_diff[v], rd[v], rs[v],
                                    alpha[v], td[v], sun, acc_i, acc_w)
            # choose the next event: 0 diffuse reflection, 1 specular reflection,
            # 2 diffuse transmission, 3 specular transmission, 4 pass through
            c1 = rd + rs
            if len(cl):  # the original keeps the transmission side, its copy the reflection side
                rd[cl] = rs[cl] = 0.0
                td[n_orig:] = ts[n_orig:] = 0.0
                c1 = rd + rs
            total = c1 + td + ts
            c2 = c1 + td
            u = rng.random(len(p)) * total
            ev = (u >= rd).astype(np.int8) + (u >= c1) + (u >= c2)
            if view_only:   # the smooth lobe, transmission first (the split's originals)
                smooth_r = (rs > 0) & (alpha <= 0)
                ev = np.where(ts > 0, 3, np.where(smooth_r, 1, 0)).astype(np.int8)
                total = np.where(ts > 0, ts, np.where(smooth_r, rs, 0.0))
            ev[passing] = 4
            w = np.where(passing, w, w * total)
            diffuse = (ev == 0) | (ev == 2)
            specular = (ev == 1) | (ev == 3)
            alive = ((total > 0) | passing) & ~(diffuse & (n_diff >= st.bounces)) \
                & ~(specular & (n_spec >= st.max_specular))
            e1, e2 = ev == 1, ev == 2
            smooth = e1 & (alpha <= 0)
            i_diff = np.flatnonzero(diffuse & alive)
            if len(i_diff):  # cosine-weighted about the front (reflection) or back normal
                about = nf.take(i_diff, axis=0)
                about[e2.take(i_diff)] *= -1
                u = None
                if sequence is not None:  # the path's own dimensions for this bounce
                    u = sequence.uniform(path.take(i_diff), rid.take(i_diff),
                                         2 + 2 * n_diff.take(i_diff), 2)
                d[i_diff] = cosine_sample(about, rng, u)
            i_smooth = np.flatnonzero(smooth)
            if len(i_smooth):
                d[i_smooth] = reflect(d.take(i_smooth, axis=0), nf.take(i_smooth, axis=0))
            rough = e1 & ~smooth
            if rough.any():
                wo = reflect(d[rough], lobe_sample(nf[rough], alpha[rough], rng))
                d[rough] = wo
                alive[np.flatnonzero(rough)[(wo * nf[rough]).sum(1) <= 0]] = False
            side = np.where(ev >= 2, np.float32(-self.eps), np.float32(self.eps))
            delta = np.where(passing, delta, (ev == 3) | smooth)
            seen &= passing | (ev == 3) | smooth
            if view_only:
                alive &= seen
            # a first-hit mirror reflection followed by transmissions only reaches the sun
            # along that plane's virtual sun (counted exactly by the callers that ask for
            # reflected_only); any other reflection is counted along the path
            virt = e1 & smooth & (n_diff == 0) & (n_spec == 0) & (reflected == REFLECTED_NONE) \
                & self._virtual_first.take(tri)
            reflected = np.where(e1, np.where(virt, REFLECTED_VIRTUAL, REFLECTED_OTHER),
                                 reflected).astype(np.int8)
            if by_group:
                tg = self.tri_group.take(tri)
                through = ((ev == 2) | (ev == 3)) & (tg >= 0) & (pgroup == n_slots - 1)
                pgroup[through] = tg[through]
            n_diff += diffuse
            n_spec += specular
            o = p + side[:, None] * nf
            # Russian roulette on the path weight relative to its start
            rr = alive & (n_diff + n_spec >= st.rr_depth)
            if rr.any():
                idx = np.flatnonzero(rr)
                q = np.clip(w[idx] / weight, 0.05, 1.0)
                survive = rng.random(len(idx)) < q
                w[idx] = np.where(survive, w[idx] / q, 0.0)
                alive[idx[~survive]] = False
            state = (o, d, w, rid, n_diff, n_spec, delta, seen, reflected, pgroup, path)
            sel = np.flatnonzero(alive)
        n_acc = n_out * n_slots if (by_group and sun is not None) else n_out
        acc = np.zeros(n_acc)
        if acc_i:
            acc = np.bincount(np.concatenate(acc_i), weights=np.concatenate(acc_w), minlength=n_acc)
        if by_group and sun is not None:
            acc = acc.reshape(n_out, n_slots)
        if split_view:
            by_view = np.zeros(n_out)
            if view_i:
                by_view = np.bincount(np.concatenate(view_i), weights=np.concatenate(view_w),
                                      minlength=n_out)
            acc = np.stack([by_view, acc], axis=1)
        coef = None
        if sky_coef:  # sparse: a ray's paths reach few patches
            flat = np.concatenate(bins) if bins else np.zeros(0, dtype=np.int64)
            wts = np.concatenate(bin_w) if bin_w else np.zeros(0)
            coef = sparse.coo_matrix((wts, (flat // npatch, flat % npatch)),
                                     shape=(n_out * n_slots, npatch)).tocsr()
            coef.sum_duplicates()
        return coef, acc

    def _sun_images(self, sun: np.ndarray) -> list[tuple[np.ndarray, int]]:
        """The sun (plane -1) and its virtual sun in each mirror plane: (direction (3,), plane)."""
        return [(sun, -1)] + [(reflect_about(sun, self.mirrors.normal[q]), q)
                              for q in range(self.mirrors.n)]

    def _source_transmittance(self, start, sun, plane: int, groups: bool = False):
        """Beam transmittance from local ``start`` points to the sun (plane -1) or along the
        virtual sun of a mirror plane (reflectance included); see :meth:`_transmittance`."""
        if plane < 0:
            return self._transmittance(start, sun, groups=groups)
        return virtual_transmittance(self, start, sun, plane, groups=groups)

    def _sun_event(self, p, d, nf, w, rid, n_diff, rd, rs, alpha, td, sun, acc_i, acc_w,
                   slots=None, tri=None):
        """Next-event estimation towards the sun and its mirror images from the non-delta lobes.

        ``slots`` (n_slots, path group (m,)): accumulate per (ray, window group) instead of
        per ray: the path's group, else the group of the vertex itself (sun through a
        group's shade), else the group the shadow ray crosses (sun on an interior surface
        through that window).
        """
        for direction, plane in self._sun_images(sun):
            self._source_event(p, d, nf, w, rid, n_diff, rd, rs, alpha, td, sun, direction,
                               plane, acc_i, acc_w, slots, tri)

    def _source_event(self, p, d, nf, w, rid, n_diff, rd, rs, alpha, td, sun, direction, plane,
                      acc_i, acc_w, slots, tri):
        """:meth:`_sun_event` for one source: the sun seen in ``direction`` (its own, or its
        image in mirror ``plane``)."""
        can = n_diff <= self.settings.bounces
        cs = nf @ direction
        value = np.where(can, _diffuse_sun(cs, rd, td), 0.0)
        rough = can & (cs > 0) & (alpha > 0) & (rs > 0)
        if rough.any():
            sv = np.broadcast_to(direction, (int(rough.sum()), 3))
            value[rough] += rs[rough] * lobe_pdf(d[rough], sv, nf[rough], alpha[rough])
        go = value > 0
        if not go.any():
            return
        side = np.where(cs[go] > 0, 1.0, -1.0)
        start = p[go] + (self.eps * side)[:, None] * nf[go]
        if slots is None:
            t = self._source_transmittance(start, sun, plane)
            acc_i.append(rid[go])
        else:
            n_slots, pgroup = slots
            t, beam_group = self._source_transmittance(start, sun, plane, groups=True)
            g = pgroup[go]
            none = g == n_slots - 1
            own = self.tri_group[tri[go]]
            g = np.where(none & (own >= 0), own, g)
            none = g == n_slots - 1
            g = np.where(none & (beam_group >= 0), beam_group, g)
            acc_i.append(rid[go] * n_slots + g)
        acc_w.append(w[go] * value[go] * t)

    # ---- public interface -------------------------------------------------
    def _batches(self, n: int, k: int):
        per = max(1, self.settings.batch_paths // k)
        for s in range(0, n, per):
            yield s, min(n, s + per)

    def _rays(self, origins, directions, k, seed, **mode):
        o = self.scene.to_local(np.asarray(origins, dtype=np.float64).reshape(-1, 3))
        d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        d = d / np.linalg.norm(d, axis=1, keepdims=True)
        rng = np.random.default_rng(self.settings.seed if seed is None else seed)
        coefs, sums = [], []
        for a, b in self._batches(len(o), k):
            m = b - a
            rid = np.repeat(np.arange(m, dtype=np.int32), k)
            # a ray's k paths: a Sobol' net in the diffuse bounce directions (the first two
            # dimensions, a sensor's direction, are not used)
            seq = PathSequence(k, 2 + 2 * self.settings.bounces, m, rng) if self.settings.qmc else None
            c, s = self._trace(np.repeat(o[a:b], k, 0).astype(np.float32),
                               np.repeat(d[a:b], k, 0).astype(np.float32), rid, m,
                               1.0 / k, rng, sequence=seq, **mode)
            coefs.append(c)
            sums.append(s)
        return coefs, sums

    def sky_coefficients(self, origins, directions, seed: int | None = None,
                         as_sparse: bool = False, samples: int | None = None):
        """Radiance per unit patch luminance along rays, (n, p) float32.

        With ``as_sparse`` a scipy CSR matrix (a ray's paths reach few patches);
        ``samples`` overrides the paths per ray.
        """
        coefs, _ = self._rays(origins, directions, samples or self.settings.ray_samples, seed,
                              sky_coef=True)
        out = sparse.vstack(coefs, format="csr").astype(np.float32)
        return out if as_sparse else out.toarray()

    def sun_coefficients(self, origins, directions, sun, seed: int | None = None,
                         reflected_only: bool = False, samples: int | None = None,
                         split_view: bool = False, view_only: bool = False) -> np.ndarray:
        """Radiance per unit direct-normal illuminance of the sun, (n,) float32.

        With ``reflected_only`` the sun disc seen directly (also through glass) and
        its images in ``mirror`` planes (their virtual suns: :meth:`mirror_discs`, the
        sensor beam of :meth:`direct_sun`) do not count; other reflections of it and all
        scattered sun do.  With
        ``split_view`` (n, 2): the sunlit surfaces seen along specular paths
        (noise-free) and the scattered rest; their sum is the radiance.  ``view_only``
        (with ``split_view``): the first part only, the rest left at 0.
        """
        _, sums = self._rays(origins, directions, samples or self.settings.ray_samples, seed,
                             sun=sun, reflected_only=reflected_only, split_view=split_view,
                             view_only=view_only and split_view)
        return np.concatenate(sums).astype(np.float32)

    def scattered_sun(self, origins, directions, suns, seed: int | None = None,
                      samples: int | None = None, cell: float = 0.0) -> np.ndarray:
        """The scattered sun for many suns on one set of paths, (n, k) float32.

        The part of :meth:`sun_coefficients` with ``split_view`` that is not seen along a
        specular view path (light scattered on the way), per unit direct-normal
        illuminance, for each of ``suns`` (k, 3): the paths do not depend on the sun, so
        they are traced once and every vertex gets a next-event estimate per sun.  With
        ``cell`` > 0 [m], vertices on the same triangle within one cell of that size
        share one shadow ray per sun (the blur this gives a shadow edge is averaged out
        by the diffuse bounce that follows).
        """
        return self._sun_layer(origins, directions, suns, seed, samples, cell, view=False)

    def view_sun(self, origins, directions, suns, seed: int | None = None,
                 samples: int | None = None) -> np.ndarray:
        """The sun seen along specular view paths for many suns on one set of paths, (n, k).

        The ``view_only`` part of :meth:`sun_coefficients` with ``split_view`` and
        ``reflected_only`` (sunlit surfaces seen directly, through glass or in mirrors,
        and the sun's reflections other than its images in ``mirror`` planes, which are
        :meth:`mirror_discs`'), per unit direct-normal illuminance, for each of
        ``suns`` (k, 3).  Paths that reach the same point share its shadow ray.
        """
        return self._sun_layer(origins, directions, suns, seed, samples, 1e-5, view=True)

    def view_sun_rays(self, origins, directions, suns, ray_sun, seed: int | None = None,
                      samples: int | None = None, pair_ray: np.ndarray | None = None) -> np.ndarray:
        """:meth:`view_sun` with each ray's own sun, (n,) float32.

        ``ray_sun`` (n,) int indexes ``suns`` (k, 3): the rays of many suns' samplers traced
        together, each vertex estimated for its ray's sun only.  With ``pair_ray`` (m,) int
        (indices of the rays), the values of m (ray, sun) pairs, pair i being ray
        ``pair_ray[i]`` with sun ``ray_sun[i]``, (m,): a direction that several suns ask for
        is traced once and estimated for each of them (the same values as tracing it once
        per sun: view paths make no random choice).
        """
        pairs = (None if pair_ray is None else np.asarray(pair_ray, dtype=np.int64),
                 np.asarray(ray_sun, dtype=np.int64))
        return self._sun_layer(origins, directions, suns, seed, samples, 1e-5, view=True,
                               own=pairs)

    def _sun_layer(self, origins, directions, suns, seed, samples, cell, view: bool,
                   own: np.ndarray | None = None) -> np.ndarray:
        k = samples or self.settings.ray_samples
        o = self.scene.to_local(np.asarray(origins, dtype=np.float64).reshape(-1, 3))
        d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        d = d / np.linalg.norm(d, axis=1, keepdims=True)
        suns = np.asarray(suns, dtype=np.float64).reshape(-1, 3)
        suns = suns / np.linalg.norm(suns, axis=1, keepdims=True)
        rng = np.random.default_rng(self.settings.seed if seed is None else seed)
        single = own is not None and own[0] is None       # one pair per ray, in ray order
        if own is None:
            out = np.zeros((len(o), len(suns)))
        else:   # (ray, sun) pairs, ordered by ray: the pairs of rays a..b are rows pa[a]..pa[b]
            order = None if single else np.argsort(own[0], kind="stable")
            pair_sun = own[1] if single else own[1][order]
            pa = np.arange(len(o) + 1) if single else np.searchsorted(own[0][order], np.arange(len(o) + 1))
            out = np.zeros((len(pair_sun), 1))
        for a, b in self._batches(len(o), k):
            m = b - a
            rid = np.repeat(np.arange(m, dtype=np.int32), k)
            seq = PathSequence(k, 2 + 2 * self.settings.bounces, m, rng) if self.settings.qmc else None
            rec: list = []
            esc: list = []
            self._trace(np.repeat(o[a:b], k, 0).astype(np.float32),
                        np.repeat(d[a:b], k, 0).astype(np.float32), rid, m, 1.0 / k, rng,
                        sequence=seq, split_view=True, view_only=view, record=rec,
                        record_view=view, escapes=esc if view else None)
            rows = slice(a, b) if own is None else slice(pa[a], pa[b])
            if own is not None and not single:  # each ray's pairs: its vertices once per pair
                n_pair = np.diff(pa[a:b + 1])
                first_pair = pa[a:b] - pa[a]
            if rec:
                v = dict(zip(VERTEX_FIELDS, (np.concatenate(x) for x in zip(*rec))))
                if own is None:
                    out[rows] = self._sun_estimates(v, suns, m, cell)
                else:
                    if not single:
                        # only vertices with a lobe towards a sun add anything (the others,
                        # e.g. on glass, add exact zeros): those copied once per pair
                        live = np.flatnonzero(((v["rd"] > 0) | (v["td"] > 0) | ((v["alpha"] > 0) & (v["rs"] > 0)))
                                              & (self._vertex_weights(v) > 0))
                        take, rid = _per_pair(v["rid"][live], n_pair, first_pair)
                        take = live[take]
                        v = {key: v[key][take] for key in OWN_ESTIMATE_FIELDS}
                        v["rid"] = rid
                    out[rows] = self._own_sun_estimates(v, suns, pair_sun[rows], len(pair_sun[rows]))
            if esc:
                # the sun disc along a reflecting specular chain (a mirror image)
                ed, ew, er, _ = (np.concatenate(x) for x in zip(*esc))
                if own is None:
                    ri, sj = np.nonzero((ed.astype(np.float64) @ suns.T) >= COS_SUN)
                else:
                    if not single:
                        take, er = _per_pair(er, n_pair, first_pair)
                        ed, ew = ed[take], ew[take]
                    ri = np.flatnonzero(np.einsum("ij,ij->i", ed.astype(np.float64),
                                                  suns[pair_sun[rows][er]]) >= COS_SUN)
                    sj = np.zeros(len(ri), dtype=np.int64)
                np.add.at(out[rows], (er[ri], sj), ew[ri] / SUN_SOLID_ANGLE)
        if own is None or single:
            return (out if own is None else out[:, 0]).astype(np.float32)
        back = np.empty(len(pair_sun))
        back[order] = out[:, 0]
        return back.astype(np.float32)

    def _sun_estimates(self, v: dict, suns: np.ndarray, m: int, cell: float) -> np.ndarray:
        """Next-event estimates of recorded vertices for each sun, summed per ray, (m, k).

        Vertices on one side of one triangle within one ``cell`` share the cosine, the
        diffuse lobes and the shadow ray of each sun (their path weights add up); rough
        specular lobes, which depend on each vertex's incoming direction, are added per
        vertex with the shared shadow ray.
        """
        # the side of the triangle a vertex is on (nf is its normal flipped towards the ray)
        side = np.einsum("ij,ij->i", v["nf"], self.normals[v["tri"]]) > 0
        rep, owner = _cells(v["p"], v["tri"] * 2 + side, cell)
        out = self._source_estimates(v, rep, owner, suns, suns, m, -1)
        for q in range(self.mirrors.n):     # the virtual sun of each mirror plane
            out += self._source_estimates(v, rep, owner, reflect_about(suns, self.mirrors.normal[q]),
                                          suns, m, q)
        return out

    def _source_estimates(self, v: dict, rep, owner, dirs: np.ndarray, suns: np.ndarray, m: int,
                          plane: int) -> np.ndarray:
        """:meth:`_sun_estimates` of one source per sun: the suns seen in ``dirs`` (k, 3), their
        own directions (plane -1) or their images in mirror ``plane``, (m, k)."""
        nf = v["nf"][rep]
        cs = nf @ dirs.astype(np.float32).T                # (g, k) cosines at the cells
        f = _diffuse_sun(cs, v["rd"][rep][:, None], v["td"][rep][:, None])
        w = self._vertex_weights(v)
        rough = np.flatnonzero((v["alpha"] > 0) & (v["rs"] > 0) & (w > 0))
        need = f > 0
        if len(rough):
            need[owner[rough]] |= cs[owner[rough]] > 0
        ri, sj = np.nonzero(need)
        trans = np.zeros((len(rep), len(suns)), dtype=np.float32)
        trans[ri, sj] = self._shadow(v["p"][rep[ri]], nf[ri], cs[ri, sj], suns[sj], plane)
        weights = sparse.csr_matrix((w, (v["rid"], owner)), shape=(m, len(rep)))
        out = weights @ (f * trans).astype(np.float64)
        if len(rough):
            lobe = np.zeros((len(rough), len(suns)))
            oc = owner[rough]
            # every (rough vertex, sun) pair in front at once (the lobe is per pair)
            fi, fj = np.nonzero((cs[oc] > 0) & (trans[oc] > 0))
            if len(fi):
                rows = rough[fi]
                lobe[fi, fj] = v["rs"][rows] * lobe_pdf(v["d"][rows], dirs[fj], v["nf"][rows],
                                                        v["alpha"][rows]) * trans[oc[fi], fj]
            per_ray = sparse.csr_matrix((w[rough], (v["rid"][rough], np.arange(len(rough)))),
                                        shape=(m, len(rough)))
            out += per_ray @ lobe
        return out

    def _own_sun_estimates(self, v: dict, suns: np.ndarray, own: np.ndarray, m: int) -> np.ndarray:
        """Next-event estimates of recorded vertices, each for its ray's sun ``suns[own]``
        (own: (m,) int), summed per ray, (m, 1): the lobes of :meth:`_sun_estimates`, one
        shadow ray per vertex."""
        w = self._vertex_weights(v)
        s = suns[own[v["rid"]]]                            # (n, 3) each vertex's sun
        val = self._own_source_values(v, w, s, s, -1)
        for q in range(self.mirrors.n):     # the virtual sun of each mirror plane
            val += self._own_source_values(v, w, reflect_about(s, self.mirrors.normal[q]), s, q)
        return np.bincount(v["rid"], weights=w * val, minlength=m)[:, None]

    def _own_source_values(self, v: dict, w, dirs, s, plane: int) -> np.ndarray:
        """:meth:`_own_sun_estimates` of one source per vertex: its sun ``s`` (n, 3) seen in
        ``dirs`` (n, 3), its own direction (plane -1) or its image in mirror ``plane``; the
        lobe values times transmittance, (n,)."""
        cs = np.einsum("ij,ij->i", v["nf"].astype(np.float64), dirs)
        f = _diffuse_sun(cs, v["rd"], v["td"])
        rough = (v["alpha"] > 0) & (v["rs"] > 0) & (cs > 0)
        idx = np.flatnonzero(((f > 0) | rough) & (w > 0))
        trans = np.zeros(len(w))
        trans[idx] = self._shadow(v["p"][idx], v["nf"][idx], cs[idx], s[idx], plane)
        val = f * trans
        r = np.flatnonzero(rough & (trans > 0))
        if len(r):
            val[r] += v["rs"][r] * lobe_pdf(v["d"][r], dirs[r], v["nf"][r], v["alpha"][r]) * trans[r]
        return val

    def _vertex_weights(self, v: dict) -> np.ndarray:
        """Path weights of recorded vertices, 0 past the configured bounces, (n,) float64."""
        return np.where(v["n_diff"] > self.settings.bounces, 0, v["w"]).astype(np.float64)

    def _shadow(self, p, nf, cs, s, plane: int = -1, groups: bool = False):
        """Transmittance towards suns ``s`` (n, 3) from surface points ``p`` (n, 3) with normals
        ``nf`` (n, 3), offset to the side ``cs`` (n,) (cosine to the sun, or to its image in
        mirror ``plane``) points to, in batches (:meth:`_source_transmittance`).  With
        ``groups`` also the window group the shadow ray crosses first, (n,) int64 (-1 none)."""
        out = np.zeros(len(p), dtype=np.float32)
        grp = np.full(len(p), -1, dtype=np.int64)
        step = max(1, self.settings.batch_paths)
        for a in range(0, len(p), step):
            sl = slice(a, a + step)
            off = np.where(cs[sl] > 0, np.float32(self.eps), np.float32(-self.eps))
            t = self._source_transmittance(p[sl] + off[:, None] * nf[sl], s[sl], plane,
                                           groups=groups)
            if groups:
                t, grp[sl] = t
            out[sl] = t
        return (out, grp) if groups else out

    def radiance(self, origins, directions, sky_vector, sun=None, dni: float = 0.0,
                 seed: int | None = None, samples: int | None = None,
                 direct_disc: bool = True, split: bool = False) -> np.ndarray:
        """Luminance [cd/m2] under patch luminances ``sky_vector`` (p,) and a sun, (n,) float32.

        ``samples`` paths per ray (default ``ray_samples``), sky and sun on the same paths.
        Without ``direct_disc`` the sun disc seen directly (also through glass) does not
        count (a picture draws it from :meth:`sun_disc_radiance`); its mirror images do.
        With ``split`` (n, 2): what the ray sees along specular events only (sky, sunlit
        surfaces by their next-event estimate, glass followed along both lobes: no scattering
        noise) and the rest (light scattered on the way, the Monte Carlo part); their sum is
        the luminance.
        """
        sky = np.asarray(sky_vector, dtype=np.float64)
        k = samples or self.settings.ray_samples
        lit = sun is not None and dni > 0
        # one trace: with a sun the sky in units of the direct-normal illuminance, scaled back
        scale = float(dni) if lit else 1.0
        _, sums = self._rays(origins, directions, k, seed, sky_vector=sky / scale,
                             sun=sun if lit else None, reflected_only=not direct_disc,
                             split_view=split, split_glass=split)
        out = scale * np.concatenate(sums)
        return out.astype(np.float32)

    def first_surface(self, origins, directions) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """What rays hit first: distance, normal and whether the surface is matte.

        Returns
        -------
        distance : (n,) float64 [m], inf for a miss
        normal : (n, 3) float32, the triangle's normal turned towards the ray (0 for a miss)
        matte : (n,) bool, an opaque surface without a smooth specular lobe (plastic,
            rough metal, diffusers that transmit nothing specular)
        """
        o = self.scene.to_local(np.asarray(origins, dtype=np.float64).reshape(-1, 3))
        d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        d = d / np.linalg.norm(d, axis=1, keepdims=True)
        dist, tri = self.intersect(o, d, local=True)
        hit = tri >= 0
        t = np.where(hit, tri, 0)
        n = self.normals[t].copy()
        n[(np.einsum("ij,ij->i", n, d.astype(np.float32)) > 0)] *= -1
        n[~hit] = 0
        lb = self._lobes
        matte = hit & (lb["kind"][t] == KIND_OPAQUE) & (lb["ts"][t] == 0) \
            & ~((lb["rs"][t] > 0) & (lb["alpha"][t] <= 0)) & (lb["rd"][t] + lb["td"][t] > 0)
        return dist.astype(np.float64), n, matte

    def _sensor_paths(self, positions, normals, k, seed):
        pos = self.scene.to_local(np.asarray(positions, dtype=np.float64).reshape(-1, 3))
        nrm = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
        nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
        rng = np.random.default_rng(self.settings.seed if seed is None else seed)
        # stratified: the sensor's k paths are k points of a Sobol' net in the sensor
        # direction (on the Shirley-Chiu square) and every diffuse bounce direction;
        # without qmc a jittered grid of sensor directions
        dims = 2 + 2 * self.settings.bounces
        if not self.settings.qmc:
            nu = max(1, int(round(np.sqrt(k))))
            nv = max(1, k // nu)
            k = nu * nv
        for a, b in self._batches(len(pos), k):
            m = b - a
            rid = np.repeat(np.arange(m, dtype=np.int32), k)
            if self.settings.qmc:
                seq = PathSequence(k, dims, m, rng)
                pidx = np.tile(np.arange(k), m)
                uv = seq.uniform(pidx, rid, 0, 2).T
            else:
                seq = None
                uv = jittered_grid(nu, nv, rng, count=m)
            xy = square_to_disk(uv).reshape(m, k, 2)
            z = np.sqrt(np.maximum(0.0, 1.0 - (xy * xy).sum(2)))
            n = nrm[a:b]
            u, v = orthonormal_basis(n)   # per sensor, broadcast over its k paths
            d = (xy[..., :1] * u[:, None] + xy[..., 1:] * v[:, None]
                 + z[..., None] * n[:, None]).reshape(m * k, 3)
            yield rid, np.repeat(pos[a:b], k, 0).astype(np.float32), d.astype(np.float32), m, rng, k, seq

    def sensor_sky_coefficients(self, positions, normals, seed: int | None = None,
                                by_group: bool = False) -> np.ndarray:
        """Illuminance per unit patch luminance, (n, p) float32 (cosine-weighted sampling).

        With ``by_group``: (n, groups + 1, p), split by the first window group
        each path crosses (last slot: light that crosses no window group).
        """
        k = self.settings.sensor_samples
        out = []
        for rid, o, d, m, rng, kk, seq in self._sensor_paths(positions, normals, k, seed):
            c, _ = self._trace(o, d, rid, m, np.pi / kk, rng, sky_coef=True,
                               view_rays=False, by_group=by_group, sequence=seq)
            c = c.toarray().astype(np.float32)
            out.append(c.reshape(m, self.n_groups + 1, -1) if by_group else c)
        return np.concatenate(out)

    def sensor_sun(self, positions, normals, sun, seed: int | None = None,
                   by_group: bool = False, beam: bool = True, samples: int | None = None) -> np.ndarray:
        """Illuminance per unit direct-normal sun illuminance at full depth, (n,) float32.

        Without ``beam`` the sensor's own zero-bounce beam is left out (reflected and
        scattered sun only).  With ``by_group`` (n, g + 1): split by the window group the
        sun comes through (the path's, else the shadow ray's; last slot none).
        """
        k = samples or self.settings.sensor_samples
        out = []
        for rid, o, d, m, rng, kk, seq in self._sensor_paths(positions, normals, k, seed):
            # reflected_only: a path that leaves straight through glass into the disc is the
            # sensor's own beam, counted exactly below (not by the rare path that finds it)
            _, s = self._trace(o, d, rid, m, np.pi / kk, rng, sun=sun,
                               view_rays=False, by_group=by_group, reflected_only=True,
                               sequence=seq)
            out.append(s)
        res = np.concatenate(out)
        if beam:
            # the primary "bounce" is the sensor itself: add its own direct beam
            e, g = self.direct_sun(positions, normals, np.asarray(sun)[None], with_groups=True)
            if by_group:
                slot = np.where(g[:, 0] >= 0, g[:, 0], self.n_groups)
                res[np.arange(len(res)), slot] += e[:, 0]
            else:
                res = res + e[:, 0]
        return res.astype(np.float32)

    def sensor_suns(self, positions, normals, suns, seed: int | None = None,
                    by_group: bool = False, samples: int | None = None,
                    cell: float = 0.0) -> np.ndarray:
        """:meth:`sensor_sun` without the beam for many suns (k, 3) on one set of paths,
        (n, k) float32 or with ``by_group`` (n, g + 1, k); vertices within ``cell`` [m] on one
        triangle side share a shadow ray per sun (:mod:`rtvcore.engine.sensor_suns`)."""
        from rtvcore.engine.sensor_suns import sensor_suns
        return sensor_suns(self, positions, normals, suns, seed, by_group, samples, cell)

    def sun_disc_radiance(self, origin, directions, sun) -> np.ndarray:
        """Radiance of the directly seen sun disc per unit direct-normal illuminance, (n,) float32.

        Zero outside the 0.533 deg disc; inside, the beam transmittance along
        the direction over the disc's solid angle (zero-bounce, so exact).
        """
        d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        d = d / np.linalg.norm(d, axis=1, keepdims=True)
        s = np.asarray(sun, dtype=np.float64) / np.linalg.norm(sun)
        out = np.zeros(len(d), dtype=np.float32)
        inside = d @ s >= COS_SUN
        if inside.any():
            o = np.repeat(self.scene.to_local(np.asarray(origin, dtype=np.float64).reshape(1, 3)),
                          int(inside.sum()), 0)
            out[inside] = self._transmittance(o, d[inside]) / SUN_SOLID_ANGLE
        return out

    def disc_view(self, origin, suns, rays: int = 64) -> tuple[np.ndarray, np.ndarray]:
        """The sun disc as seen from one point, for many sun directions (zero-bounce, exact).

        ``rays`` stratified directions over each 0.533 deg disc are traced.

        Returns
        -------
        transmittance : (k,) float64, mean beam transmittance over the disc's visible part
        visible : (k,) float64, visible share of the disc (0 below the horizon)
        """
        suns, up, d = disc_directions(suns, rays)
        t = np.zeros((len(suns), d.shape[1]))
        if len(up):
            o = np.repeat(self.scene.to_local(np.asarray(origin, dtype=np.float64).reshape(1, 3)),
                          d.shape[0] * d.shape[1], 0)
            t[up] = self._transmittance(o, d.reshape(-1, 3)).reshape(len(up), -1)
        return disc_summary(t)

    def direct_sun(self, positions, normals, suns, with_groups: bool = False):
        """Zero-bounce beam illuminance per unit direct-normal illuminance, (n, k) float32.

        E = T(path) max(0, n . s), T the product of the transmittances of the
        glass, specular transmission and illum surfaces the beam crosses, plus the
        beam of each mirror plane's virtual sun, R T max(0, n . s') (as Radiance's direct
        component).  With ``with_groups`` also (n, k) int8: the window group the beam
        enters through (-1: none or no beam).
        """
        pos = self.scene.to_local(np.asarray(positions, dtype=np.float64).reshape(-1, 3))
        nrm = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
        nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
        suns = np.asarray(suns, dtype=np.float64).reshape(-1, 3)
        suns = suns / np.linalg.norm(suns, axis=1, keepdims=True)
        out = np.zeros((len(pos), len(suns)), dtype=np.float32)
        grp = np.full((len(pos), len(suns)), -1, dtype=np.int8)
        cos = nrm @ suns.T
        pi, si = np.nonzero((cos > 0) & (suns[:, 2] > 0)[None, :])
        step = max(1, self.settings.batch_paths)
        for a in range(0, len(pi), step):
            p_, s_ = pi[a:a + step], si[a:a + step]
            t, g = self._transmittance(pos[p_], suns[s_], groups=True)
            out[p_, s_] = (t * cos[p_, s_]).astype(np.float32)
            grp[p_, s_] = g
        for q in range(self.mirrors.n):
            self._virtual_beam(pos, nrm, suns, q, out, grp)
        return (out, grp) if with_groups else out

    def _virtual_beam(self, pos, nrm, suns, plane: int, out, grp) -> None:
        """Add the beam of mirror ``plane``'s virtual suns to ``out`` (n, k) (and its window
        group to ``grp`` where the direct beam has none), in place."""
        cos = nrm @ reflect_about(suns, self.mirrors.normal[plane]).T
        pi, si = np.nonzero((cos > 0) & (suns[:, 2] > 0)[None, :])
        step = max(1, self.settings.batch_paths)
        for a in range(0, len(pi), step):
            p_, s_ = pi[a:a + step], si[a:a + step]
            t, g = virtual_transmittance(self, pos[p_], suns[s_], plane, groups=True)
            out[p_, s_] += (t * cos[p_, s_]).astype(np.float32)
            grp[p_, s_] = np.where(grp[p_, s_] >= 0, grp[p_, s_], np.where(t > 0, g, -1))

    def mirror_discs(self, origin, suns, rays: int = 64):
        """The sun discs seen in the mirrors from one point, for many suns (zero-bounce, exact).

        The counterpart of :meth:`disc_view` for the sun's images in the mirror planes
        (:func:`rtvcore.engine.mirrors.image_discs`); the sun layers leave them out.

        Returns
        -------
        directions : (k, q, 3) float64, transmittance : (k, q) float64 (reflectance x
        beam transmittance, mean over the visible part), visible : (k, q) float64
        """
        return image_discs(self, self.scene.to_local(np.asarray(origin, dtype=np.float64)),
                           suns, rays)
