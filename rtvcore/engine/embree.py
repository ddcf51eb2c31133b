"""The default engine: a batched wavefront Monte Carlo path tracer on embreex.

All rays of a batch advance one interaction per step (intersection by
Embree, shading with NumPy), so there is no Python loop per ray.  Paths are
followed through the lobes of :mod:`rtvcore.engine.surfaces`; the sky is
reached by escaping rays (binned into Reinhart patches, ground below the
horizon); the sun, a 0.533 deg disc, is reached by next-event estimation
from every non-delta interaction (shadow rays pass through glass, smooth specular
transmission and ``illum`` surfaces with their transmittance, those from path vertices
also narrow rough transmitters, :func:`~rtvcore.engine.surfaces.narrow_transmitter`; rough
lobes are Radiance's source lobes) and by escaping rays that reached it through smooth
delta lobes only (mirror, glass) from the view ray or sensor; after a diffuse or
rough event such a path is a caustic that only chance would find, and it is left
out, as in Radiance.  Planar ``mirror`` surfaces are Radiance's virtual sources
(:mod:`rtvcore.engine.mirrors`): every next-event estimate and sensor beam also
tries the sun's image in each mirror plane, so the patch a mirror throws on a
ceiling is exact; the sun's image seen from a view in any smooth planar reflector
(mirrors, glass, polished plastic and metal) is :meth:`EmbreeEngine.mirror_discs`
(the sun layers of view paths leave it out).
Russian roulette ends low-weight paths after ``rr_depth`` interactions.
With ``EngineSettings.sky_portals`` the sky through the glazing is also reached by next-event
estimates towards the glass (:mod:`rtvcore.engine.portals`).
Coordinates in the public methods are world coordinates, except the named hooks that the
many-suns sensor estimator (:mod:`rtvcore.engine.sensor_suns`) is built on, which work in the
engine's local frame: ``sensor_paths``, ``trace_paths``, ``vertex_weights``,
``blocker_parts``, ``shadow_transmittance``, ``directional_lobes``, ``lobe_sun``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from embreex import rtcore_scene
from scipy import sparse
from embreex.mesh_construction import TriangleMesh

from rtvcore.errors import InputError
from rtvcore.scene.model import Scene
from rtvcore.sky.skypatches import sky_patches
from rtvcore.geometry.frames import orthonormal_basis
from rtvcore.geometry.mapping import jittered_grid, square_to_disk
from rtvcore.sky.solar import COS_SUN, SUN_SOLID_ANGLE
from rtvcore.engine.base import EngineQueries, EngineSettings, disc_directions, disc_summary
from rtvcore.engine.glossy_images import glossy_lobes, lobe_planes
from rtvcore.engine.mirrors import (image_discs, image_planes, mirror_planes, mirror_triangles,
                                   reflect_about, virtual_transmittance)
from rtvcore.engine.path_tracer import MAX_LAYERS, VERTEX_FIELDS, PathTracer, TraceMode
from rtvcore.engine.portals import PILOT_SAMPLES, PORTAL_SAMPLE_FRACTION, Portals, choose_portals
from rtvcore.engine.qmc import PathSequence
from rtvcore.engine.shadow_regions import convex_pieces, shadow_cells
from rtvcore.engine.surfaces import (KIND_BLACK, KIND_BSDF, KIND_FUNC, KIND_GLASS, KIND_OPAQUE, KIND_PASS,
                                     SurfaceTable, diffuse_sun, glass_fresnel, glossy_side, glossy_sun,
                                     narrow_transmitter, passes_beam)
from rtvcore.scene.function_materials import FunctionMaterial
from rtvcore.scene.klems import KlemsMaterial

#: the vertex fields :meth:`EmbreeEngine._own_sun_estimates` reads (besides ``rid``)
OWN_ESTIMATE_FIELDS = ("p", "d", "nf", "w", "n_diff", "rd", "rs", "alpha", "td", "tg", "tri")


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


class EmbreeEngine(EngineQueries):
    """Path tracer over a compiled :class:`~rtvcore.scene.model.Scene`.

    Parameters
    ----------
    scene : Scene
    settings : EngineSettings
    geometry_only : bool
        For ray queries only (point checks): a scene with primitives only Radiance renders
        (``Scene.foreign``) is accepted; else refused, naming them.
    """

    name = "embree"
    #: ``radiance_parts`` and ``first_surface`` exist (pictures smoothed per part)
    splits_view_paths = True

    def __init__(self, scene: Scene, settings: EngineSettings | None = None,
                 geometry_only: bool = False):
        if scene.foreign and not geometry_only:
            more = f" and {len(scene.foreign) - 3} more" if len(scene.foreign) > 3 else ""
            raise InputError(f"the Embree engine cannot render {'; '.join(scene.foreign[:3])}{more}: "
                             "set engine: radiance (Radiance renders every primitive oconv "
                             "accepts), or replace them with the materials the Embree engine "
                             "knows (plastic, metal, trans, glass, mirror, glow, light, illum)")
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
        #: BRTDfunc materials by material index, evaluated per ray (world coordinates)
        self._functions = {i: FunctionMaterial(m.function, scene.origin, m.name)
                           for i, m in enumerate(scene.materials) if m.mtype == "BRTDfunc"}
        #: triangles of a BRTDfunc with a directional-diffuse function towards sources
        self._brtd_tri = np.zeros(len(mi), dtype=bool)
        for i, f in self._functions.items():
            if f.spec.has_brtd:
                self._brtd_tri[mi == i] = True
        #: Klems BSDF materials by material index (world directions), and their triangles
        self._bsdfs = {i: KlemsMaterial(m.bsdf, f"BSDF '{m.name}'")
                       for i, m in enumerate(scene.materials) if m.bsdf is not None}
        self._bsdf_tri = np.isin(mi, list(self._bsdfs))
        for i, b in self._bsdfs.items():      # an up vector along a normal is refused here
            b.frames(self.normals[mi == i].astype(np.float64))
        diag = float(np.linalg.norm(np.ptp(scene.vertices, axis=0))) if len(scene.vertices) else 1.0
        #: ray offset [m]: far above float32 rounding of local coordinates, far below a 1 mm gap
        self.eps = max(2e-6 * diag, 2e-5)
        self.patches = sky_patches(self.settings.mf)
        self.rays_traced = 0
        #: window group of each triangle (-1: none); see set_window_groups
        self.tri_group = np.full(len(scene.triangles), -1, dtype=np.int64)
        self.n_groups = 0
        self._blocker_scenes = {}    # blocker_parts(through_narrow): made on first use
        self._portal_set = False     # _portals(): not made yet
        #: planes of the mirror triangles, each a virtual sun (rtvcore.engine.mirrors)
        self.mirrors = mirror_planes(scene.vertices, scene.triangles, self.normals,
                                     self.material_index, scene.materials)
        self._virtual_first = self.mirrors.plane_of >= 0
        self._mirror_tri = mirror_triangles(self.material_index, scene.materials)
        #: planes of every smooth reflector (mirrors first): the sun images a view sees
        self.images = image_planes(scene.vertices, scene.triangles, self.normals,
                                   self.material_index, scene.materials, scene.curved_triangles())
        self._image_first = self.images.plane_of >= 0
        #: planes of rough reflectors whose sun lobe each hour's own sun traces for views
        self.lobe_planes, self.lobe_alpha, self.lobe_transmission = lobe_planes(
            scene.vertices, scene.triangles, self.normals, self.material_index, scene.materials,
            self.settings.view_sun_spacing, scene.curved_triangles())
        self._lobe_first = self.lobe_planes.plane_of >= 0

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

    def with_group_materials(self, materials: dict[int, str]) -> "EmbreeEngine":
        """A new engine whose window group g's surfaces are of the scene material
        ``materials[g]`` (a shade state given as a material: a ``BSDF`` or ``BRTDfunc`` shade,
        a fritted or tinted pane), the groups as in this one.

        Raises
        ------
        InputError
            Naming a material the scene does not define, and those it does.
        """
        names = [m.name for m in self.scene.materials]
        index = self.scene.material_index.copy()
        for g, name in materials.items():
            if name not in names:
                raise InputError(f"shade state material '{name}' is not defined in the scene; "
                                 f"its materials: {', '.join(names)}")
            index[self.tri_group == g] = names.index(name)
        other = EmbreeEngine(dataclasses.replace(self.scene, material_index=index), self.settings)
        other.set_window_group_triangles([self.tri_group == g for g in range(self.n_groups)])
        return other

    def with_closed_shades(self, transmittance=0.05, reflectance=0.4) -> "EmbreeEngine":
        """A copy whose window-group glazing is a closed diffusing shade.

        LM-83 without shade data: 5 % diffuse transmittance; the shade's
        reflectance is taken as 0.4.  ``transmittance`` and ``reflectance``
        are one value for every group or one per group (in group order); a group whose
        transmittance is NaN keeps its glazing (its blinds open).
        """
        import copy
        other = copy.copy(self)
        other._lobes = {k: v.copy() for k, v in self._lobes.items()}
        t = _per_group(transmittance, self.n_groups, "transmittance")
        r = _per_group(reflectance, self.n_groups, "reflectance")
        g = (self.tri_group >= 0) & ~np.isnan(np.append(t, np.nan)[self.tri_group])
        other._lobes["kind"][g] = 0
        other._lobes["rd"][g], other._lobes["td"][g] = r[self.tri_group[g]], t[self.tri_group[g]]
        other._lobes["rs"][g] = other._lobes["ts"][g] = other._lobes["alpha"][g] = 0.0
        other._brtd_tri = self._brtd_tri & ~g
        other._bsdf_tri = self._bsdf_tri & ~g
        other.images = dataclasses.replace(self.images, plane_of=np.where(g, -1, self.images.plane_of))
        other._image_first = other.images.plane_of >= 0     # a shade shows no sun image
        other.lobe_planes = dataclasses.replace(self.lobe_planes,
                                                plane_of=np.where(g, -1, self.lobe_planes.plane_of))
        other._lobe_first = other.lobe_planes.plane_of >= 0
        other._blocker_scenes = {}              # the closed shades stop the beam
        other._portal_set = False               # and are no portals
        other.portal_choice = None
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
        return self._first_hits(self._embree, None, o, np.asarray(directions, dtype=np.float32))

    def _first_hits(self, embree, tri: np.ndarray | None, o: np.ndarray, d: np.ndarray):
        """:meth:`intersect` of local float32 rays ``o``, ``d`` (n, 3) in an Embree scene whose
        primitive i is scene triangle ``tri[i]`` (None: the whole scene's)."""
        hit = embree.run(o + np.float32(self.eps) * d, d, output=1)
        self.rays_traced += len(o)
        prim = hit["primID"].astype(np.int64)
        if tri is not None:
            prim = tri[prim]
        miss = hit["geomID"] < 0
        prim[miss] = -1
        dist = hit["tfar"] + np.float32(self.eps)
        dist[miss] = np.inf
        return dist, prim

    def _blockers(self):
        """An Embree scene of the triangles a beam cannot pass (factor 0 in :meth:`_transmittance`:
        opaque without specular transmission, black), made on first use per shading; None
        when there are none."""
        return self.blocker_parts()[0]

    def blocker_parts(self, through_narrow: bool = False):
        """The blockers' Embree scene (or None) and, per primitive of it, the scene triangle
        (k,) int64 and its convex piece (:func:`~rtvcore.engine.shadow_regions.convex_pieces`);
        then the same Embree scene and triangles of the rest, what a beam passes.

        A rough transmitter (``trans`` of roughness > 0) stops a beam, as Radiance's shadow
        rays: an eye or a sensor gets the sun through its lobe
        (:func:`~rtvcore.engine.surfaces.transmission_lobe`).  With ``through_narrow`` (the
        shadow rays of path vertices) a narrow one
        (:func:`~rtvcore.engine.surfaces.narrow_transmitter`) passes it.
        """
        kind, ts, alpha = self._lobes["kind"], self._lobes["ts"], self._lobes["alpha"]
        if through_narrow and through_narrow not in self._blocker_scenes \
                and not narrow_transmitter(kind, ts, alpha).any():   # the same scene
            self._blocker_scenes[True] = self.blocker_parts(False)
        if through_narrow not in self._blocker_scenes:
            stop = ~passes_beam(kind, ts, alpha, through_narrow)
            parts = []
            for mask in (stop, ~stop):
                scene = None
                if mask.any():
                    scene = rtcore_scene.EmbreeScene()
                    TriangleMesh(scene, self.scene.vertices[self.scene.triangles[mask]].astype(np.float32))
                parts += [scene, np.flatnonzero(mask)]
            self._blocker_scenes[through_narrow] = (*parts[:2], convex_pieces(self.scene, parts[1]),
                                                    *parts[2:])
        return self._blocker_scenes[through_narrow]

    def _transmittance(self, p: np.ndarray, s: np.ndarray, groups: bool = False,
                       through_narrow: bool = False):
        """Beam transmittance from local points ``p`` along directions ``s`` to the sky.

        With ``groups`` also the window group of the first transparent surface
        crossed (-1 for none), as a second array; ``through_narrow``: narrow rough
        transmitters pass the beam (:meth:`blocker_parts`).
        """
        n = len(p)
        trans = np.ones(n)
        first_group = np.full(n, -1, dtype=np.int64)
        d = np.broadcast_to(s, (n, 3)) if s.ndim == 1 else s
        d = np.ascontiguousarray(d, dtype=np.float32)
        # one occlusion query against what stops a beam (opaque, black) settles most shadow rays;
        # the rest are followed through glass and pass-through surfaces layer by layer
        # (the rays not stopped are followed among what a beam passes, where every hit is a layer)
        pf = np.asarray(p, dtype=np.float32)
        blockers, _, _, passers, pass_tri = self.blocker_parts(through_narrow)
        blocked = np.zeros(n, dtype=bool)
        if blockers is not None and n:
            blocked = blockers.run(pf + np.float32(self.eps) * d, d, query="OCCLUDED") == 0
            self.rays_traced += n
        trans[blocked] = 0.0
        idx = np.flatnonzero(~blocked)
        if passers is None:
            idx = idx[:0]      # nothing a beam passes: the rays not stopped reach the sky
        o = pf[idx]
        for _ in range(MAX_LAYERS):
            if len(idx) == 0:
                break
            dist, tri = self._first_hits(passers, pass_tri, o, d[idx])
            hit = tri >= 0
            if not hit.any():
                break
            idx, o, tri, dist = idx[hit], o[hit], tri[hit], dist[hit]
            tg = self.tri_group[tri]
            unset = first_group[idx] < 0
            first_group[idx[unset]] = tg[unset]
            dd = d[idx]
            factor = self._layer_transmittance(tri, dd, o + dist[:, None] * dd, through_narrow)
            trans[idx] *= factor
            go = factor > 0
            idx, o, dist, dd = idx[go], o[go], dist[go], dd[go]
            o = o + dist[:, None] * dd
        else:
            trans[idx] = 0.0  # too many layers: treat as blocked
        if groups:
            return trans, np.where(trans > 0, first_group, -1)
        return trans

    def _layer_transmittance(self, tri: np.ndarray, d: np.ndarray,
                             p: np.ndarray | None = None, through_narrow: bool = False) -> np.ndarray:
        """Beam transmittance of crossing triangles ``tri`` (n,) along directions ``d`` (n, 3)
        at local points ``p`` (n, 3; None: the origin, for expressions of the point): glass
        by Fresnel at the incidence, ``illum`` 1, a ``BRTDfunc`` its specular transmission
        expression for the beam, an ``aBSDF`` its through part, other surfaces their smooth
        specular transmission (0: a blocker) and, ``through_narrow``, a narrow rough
        transmitter's (:meth:`blocker_parts`), (n,) float64."""
        mat = self.material_index[tri]
        kind = self._lobes["kind"][tri]
        factor = np.zeros(len(tri))
        glass = kind == KIND_GLASS
        if glass.any():
            cos_i = np.abs((d[glass] * self.normals[tri[glass]]).sum(1))
            factor[glass] = glass_fresnel(cos_i, self.surfaces.tn[mat[glass]],
                                          self.surfaces.ior[mat[glass]])[1]
        factor[kind == KIND_PASS] = 1.0
        func = np.flatnonzero(kind == KIND_FUNC)
        if len(func):
            at = np.zeros((len(func), 3)) if p is None else p[func]
            factor[func] = self._function_lobes(tri[func], d[func], at)[3]
        bsdf = np.flatnonzero(kind == KIND_BSDF)
        if len(bsdf):
            factor[bsdf] = self._bsdf_through(tri[bsdf], d[bsdf])
        opaque = kind == KIND_OPAQUE
        ts, alpha = self._lobes["ts"][tri[opaque]], self._lobes["alpha"][tri[opaque]]
        factor[opaque] = np.where(passes_beam(KIND_OPAQUE, ts, alpha, through_narrow), ts, 0.0)
        return factor

    def _function_lobes(self, tri: np.ndarray, d: np.ndarray, p: np.ndarray):
        """The lobes of ``BRTDfunc`` triangles ``tri`` (m,) for rays ``d`` (m, 3) hitting them at
        local points ``p`` (m, 3): (rd, rs, td, ts) (m,) float64 each, rd the side's diffuse
        reflectance, rs / ts the specular expressions' values."""
        out = [np.zeros(len(tri)) for _ in range(4)]
        for f, rows in self._by_material(self._functions, tri):
            n = self.normals[tri[rows]].astype(np.float64)
            dd = np.asarray(d, dtype=np.float64)[rows]
            out[0][rows] = f.diffuse_reflectance(dd, n)
            out[1][rows], out[3][rows] = f.specular(dd, n, np.asarray(p, dtype=np.float64)[rows])
            out[2][rows] = f.td
        return tuple(out)

    def directional_lobes(self, alpha, rs, tg, tri) -> np.ndarray:
        """Vertices with a lobe towards a source that depends on the incoming direction: rough
        reflection or transmission, a ``BRTDfunc``'s directional-diffuse function or a
        ``BSDF``, (m,) bool."""
        return ((alpha > 0) & ((rs > 0) | (tg > 0))) | self._source_lobe_tri(tri)

    def _source_lobe_tri(self, tri) -> np.ndarray:
        """Triangles whose lobe towards a source is a function of both directions on either
        side (a ``BRTDfunc``'s directional-diffuse function, a ``BSDF``), (m,) bool."""
        return self._brtd_tri[tri] | self._bsdf_tri[tri]

    def _by_material(self, table: dict, tri: np.ndarray):
        """(material, rows of ``tri``) for the triangles of each material in ``table``."""
        mat = self.material_index[tri]
        for i in np.unique(mat):
            yield table[int(i)], np.flatnonzero(mat == i)

    def _bsdf_albedo(self, tri: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Hemispherical reflectance and transmittance of ``BSDF`` triangles ``tri`` (m,) for
        rays ``d`` (m, 3) hitting them, (m,) float64 each."""
        rd, td = np.zeros(len(tri)), np.zeros(len(tri))
        for b, rows in self._by_material(self._bsdfs, tri):
            rd[rows], td[rows] = b.albedo(-np.asarray(d, dtype=np.float64)[rows],
                                          self.normals[tri[rows]].astype(np.float64))
        return rd, td

    def _bsdf_through(self, tri: np.ndarray, d: np.ndarray) -> np.ndarray:
        """What passes an ``aBSDF`` (triangles ``tri`` (m,)) straight along rays ``d`` (m, 3):
        its through transmittance for the direction back along the ray (0 for a plain BSDF),
        (m,) float64."""
        out = np.zeros(len(tri))
        for b, rows in self._by_material(self._bsdfs, tri):
            out[rows] = b.through(-np.asarray(d, dtype=np.float64)[rows],
                                  self.normals[tri[rows]].astype(np.float64))[0]
        return out

    def _bsdf_sample(self, tri, d, transmit, rng) -> np.ndarray:
        """Directions paths leave ``BSDF`` triangles ``tri`` (m,) in, for rays ``d`` (m, 3)
        arriving: on the far side where ``transmit`` (m,), drawn from the matrix, (m, 3) float32."""
        out = np.zeros((len(tri), 3), dtype=np.float32)
        for b, rows in self._by_material(self._bsdfs, tri):
            out[rows] = b.sample(-np.asarray(d, dtype=np.float64)[rows],
                                 self.normals[tri[rows]].astype(np.float64), transmit[rows],
                                 rng.random((len(rows), 3)))
        return out

    def lobe_sun(self, d, wo, nf, alpha, rs, tg, tri, p) -> np.ndarray:
        """The direction-dependent lobes of vertices towards sources ``wo`` ((m, 3) or (3,)):
        :func:`~rtvcore.engine.surfaces.glossy_sun` plus a ``BRTDfunc``'s directional-diffuse
        function times |cos| (as Radiance's ``dirbrdf``), (m,) float64 [1/sr]."""
        out = glossy_sun(d, wo, nf, alpha, rs, tg)
        f = np.flatnonzero(self._brtd_tri[tri])
        if len(f):
            wo_f = np.broadcast_to(np.asarray(wo, dtype=np.float64), (len(d), 3))[f]
            n = self.normals[tri[f]].astype(np.float64)
            dd = np.asarray(d, dtype=np.float64)[f]
            pp = np.asarray(p, dtype=np.float64)[f]
            cos = np.abs(np.einsum("ij,ij->i", wo_f, n))
            val = np.zeros(len(f))
            for fm, r in self._by_material(self._functions, tri[f]):
                val[r] = fm.brtd(dd[r], n[r], pp[r], wo_f[r], SUN_SOLID_ANGLE)
            out[f] += np.maximum(val, 0.0) * cos
        k = np.flatnonzero(self._bsdf_tri[tri])
        if len(k):      # a BSDF's tabulated function times |cos|, as m_bsdf.c's dir_bsdf
            wo_k = np.broadcast_to(np.asarray(wo, dtype=np.float64), (len(d), 3))[k]
            dd = np.asarray(d, dtype=np.float64)[k]
            n = self.normals[tri[k]].astype(np.float64)
            val = np.zeros(len(k))
            for b, rows in self._by_material(self._bsdfs, tri[k]):
                val[rows] = b.value(wo_k[rows], -dd[rows], n[rows], SUN_SOLID_ANGLE)
            out[k] += val * np.abs(np.einsum("ij,ij->i", wo_k, n))
        return out

    # ---- the path tracer --------------------------------------------------
    def trace_paths(self, o, d, rid, n_out, weight, rng, sequence=None, normals=None, **mode):
        """Follow paths of start ``weight`` from local origins ``o`` (m, 3) along ``d`` (m, 3),
        path i belonging to ray ``rid[i]`` of ``n_out``; ``mode``: the fields of
        :class:`~rtvcore.engine.path_tracer.TraceMode`; ``normals`` (m, 3): sensor paths'
        sensor normals (the sensor's portal estimate).  Returns (sky coefficients (n_out
        [x group slots], p) or None, sums): :class:`~rtvcore.engine.path_tracer.PathTracer`."""
        mode.setdefault("portals", self.settings.sky_portals == "on")
        return PathTracer(self, TraceMode(**mode), n_out, weight, rng, sequence).run(o, d, rid,
                                                                                   normals)

    def _sensor_portals(self, positions, normals, k: int) -> tuple[bool, int]:
        """Whether sensor sky coefficients at these points use portal estimates, and with how
        many samples per sensor: ``settings.sky_portals`` with ``k``; ``"auto"`` as a pilot
        decides, with ``k / PORTAL_SAMPLE_FRACTION`` samples when portals are chosen (the
        pilot found them at least as precise so, :func:`~rtvcore.engine.portals.choose_portals`).
        ``self.portal_choice`` keeps the last decision: (on, gain)."""
        mode = self.settings.sky_portals
        if mode != "auto":
            return mode == "on", k
        if self._portals() is None:
            return False, k
        on, gain = choose_portals(self, positions, normals)
        self.portal_choice = (on, gain)
        return on, (max(PILOT_SAMPLES, k // PORTAL_SAMPLE_FRACTION) if on else k)

    def _portals(self):
        """The glass triangles as portals of the sky (:class:`~rtvcore.engine.portals.Portals`,
        None without glass), made on first use per shading."""
        if self._portal_set is False:
            self._portal_set = Portals.of_engine(self)
        return self._portal_set

    def _sun_images(self, sun: np.ndarray) -> list[tuple[np.ndarray, int]]:
        """The sun (plane -1) and its virtual sun in each mirror plane: (direction (3,), plane)."""
        return [(sun, -1)] + [(reflect_about(sun, self.mirrors.normal[q]), q)
                              for q in range(self.mirrors.n)]

    def _source_transmittance(self, start, sun, plane: int, groups: bool = False):
        """Beam transmittance from local ``start`` points of path vertices to the sun (plane
        -1) or along the virtual sun of a mirror plane (reflectance included; the leg to the
        mirror through what a beam passes, as Radiance's shadow rays towards a virtual source),
        narrow rough transmitters passing it; see :meth:`_transmittance`."""
        if plane < 0:
            return self._transmittance(start, sun, groups=groups, through_narrow=True)
        return virtual_transmittance(self, start, sun, plane, groups=groups, through=True,
                                     through_narrow=True)

    def _sun_event(self, p, d, nf, w, rid, n_diff, rd, rs, alpha, td, tg, sun, acc_i, acc_w,
                   slots=None, tri=None):
        """Next-event estimation towards the sun and its mirror images from the non-delta lobes.

        ``slots`` (n_slots, path group (m,)): accumulate per (ray, window group) instead of
        per ray: the path's group, else the group of the vertex itself (sun through a
        group's shade), else the group the shadow ray crosses (sun on an interior surface
        through that window).
        """
        for direction, plane in self._sun_images(sun):
            self._source_event(p, d, nf, w, rid, n_diff, rd, rs, alpha, td, tg, sun, direction,
                               plane, acc_i, acc_w, slots, tri)

    def _source_event(self, p, d, nf, w, rid, n_diff, rd, rs, alpha, td, tg, sun, direction, plane,
                      acc_i, acc_w, slots, tri):
        """:meth:`_sun_event` for one source: the sun seen in ``direction`` (its own, or its
        image in mirror ``plane``)."""
        can = n_diff <= self.settings.bounces
        cs = nf @ direction
        value = np.where(can, diffuse_sun(cs, rd, td), 0.0)
        rough = can & (((alpha > 0) & glossy_side(cs, rs, tg)) | self._source_lobe_tri(tri))
        if rough.any():
            value[rough] += self.lobe_sun(d[rough], direction, nf[rough], alpha[rough], rs[rough],
                                           tg[rough], tri[rough], p[rough])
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
            c, s = self.trace_paths(np.repeat(o[a:b], k, 0).astype(np.float32),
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

    def _sun_coefficients(self, origins, directions, sun, seed: int | None = None,
                         reflected_only: bool = False, samples: int | None = None,
                         split_view: bool = False, view_only: bool = False) -> np.ndarray:
        """Radiance per unit direct-normal illuminance of the sun, (n,) float32.

        With ``reflected_only`` the sun disc seen directly (also through glass) and
        its images (view rays: in every smooth planar reflector, :meth:`mirror_discs`; the
        sensor beam of :meth:`direct_sun`: in ``mirror`` planes) do not count; other
        reflections of it and all scattered sun do.  With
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
        and the sun's reflections other than its images in smooth planar reflectors, which
        are :meth:`mirror_discs`'), per unit direct-normal illuminance, for each of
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
            self.trace_paths(np.repeat(o[a:b], k, 0).astype(np.float32),
                        np.repeat(d[a:b], k, 0).astype(np.float32), rid, m, 1.0 / k, rng,
                        sequence=seq, split_view=True, view_only=view, record=rec,
                        record_view=view, escapes=esc if view else None, hour_lobes=view)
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
                        live = np.flatnonzero(((v["rd"] > 0) | (v["td"] > 0)
                                               | self.directional_lobes(v["alpha"], v["rs"], v["tg"], v["tri"]))
                                              & (self.vertex_weights(v) > 0))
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
        rep, owner = shadow_cells(v["p"], v["tri"] * 2 + side, cell)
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
        f = diffuse_sun(cs, v["rd"][rep][:, None], v["td"][rep][:, None])
        w = self.vertex_weights(v)
        rough = np.flatnonzero(self.directional_lobes(v["alpha"], v["rs"], v["tg"], v["tri"]) & (w > 0))
        need = f > 0
        if len(rough):
            need[owner[rough]] |= glossy_side(cs[owner[rough]], v["rs"][rough][:, None],
                                              v["tg"][rough][:, None]) \
                | self._source_lobe_tri(v["tri"][rough])[:, None]
        ri, sj = np.nonzero(need)
        trans = np.zeros((len(rep), len(suns)), dtype=np.float32)
        trans[ri, sj] = self.shadow_transmittance(v["p"][rep[ri]], nf[ri], cs[ri, sj], suns[sj], plane)
        weights = sparse.csr_matrix((w, (v["rid"], owner)), shape=(m, len(rep)))
        out = weights @ (f * trans).astype(np.float64)
        if len(rough):
            lobe = np.zeros((len(rough), len(suns)))
            oc = owner[rough]
            # every (rough vertex, sun) pair in front at once (the lobe is per pair)
            fi, fj = np.nonzero((cs[oc] != 0) & (trans[oc] > 0))
            if len(fi):
                rows = rough[fi]
                lobe[fi, fj] = self.lobe_sun(v["d"][rows], dirs[fj], v["nf"][rows],
                                              v["alpha"][rows], v["rs"][rows], v["tg"][rows],
                                              v["tri"][rows], v["p"][rows]) * trans[oc[fi], fj]
            per_ray = sparse.csr_matrix((w[rough], (v["rid"][rough], np.arange(len(rough)))),
                                        shape=(m, len(rough)))
            out += per_ray @ lobe
        return out

    def _own_sun_estimates(self, v: dict, suns: np.ndarray, own: np.ndarray, m: int) -> np.ndarray:
        """Next-event estimates of recorded vertices, each for its ray's sun ``suns[own]``
        (own: (m,) int), summed per ray, (m, 1): the lobes of :meth:`_sun_estimates`, one
        shadow ray per vertex."""
        w = self.vertex_weights(v)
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
        f = diffuse_sun(cs, v["rd"], v["td"])
        rough = ((v["alpha"] > 0) & glossy_side(cs, v["rs"], v["tg"])) | self._source_lobe_tri(v["tri"])
        idx = np.flatnonzero(((f > 0) | rough) & (w > 0))
        trans = np.zeros(len(w))
        trans[idx] = self.shadow_transmittance(v["p"][idx], v["nf"][idx], cs[idx], s[idx], plane)
        val = f * trans
        r = np.flatnonzero(rough & (trans > 0))
        if len(r):
            val[r] += self.lobe_sun(v["d"][r], dirs[r], v["nf"][r], v["alpha"][r], v["rs"][r],
                                     v["tg"][r], v["tri"][r], v["p"][r]) * trans[r]
        return val

    def vertex_weights(self, v: dict) -> np.ndarray:
        """Path weights of recorded vertices, 0 past the configured bounces, (n,) float64."""
        return np.where(v["n_diff"] > self.settings.bounces, 0, v["w"]).astype(np.float64)

    def shadow_transmittance(self, p, nf, cs, s, plane: int = -1, groups: bool = False):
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

    def _radiance(self, origins, directions, sky_vector, sun=None, dni: float = 0.0,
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

    def radiance(self, origins, directions, sky_vector, sun=None, dni: float = 0.0,
                 seed: int | None = None, samples: int | None = None,
                 direct_disc: bool = True) -> np.ndarray:
        """Luminance [cd/m2] under patch luminances (p,) and a sun, (n,) float32 (see
        :meth:`_radiance`)."""
        return self._radiance(origins, directions, sky_vector, sun, dni, seed, samples, direct_disc)

    def radiance_parts(self, origins, directions, sky_vector, sun=None, dni: float = 0.0,
                       seed: int | None = None, samples: int | None = None,
                       direct_disc: bool = True) -> np.ndarray:
        """:meth:`radiance` in two parts, (n, 2) float32: what the ray sees along specular
        events only (no scattering noise) and the light scattered on the way."""
        return self._radiance(origins, directions, sky_vector, sun, dni, seed, samples, direct_disc,
                              split=True)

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

    def seen_group(self, origin, directions) -> np.ndarray:
        """(n,) int64: the window group whose glazing each ray from ``origin`` (3,) [m] along
        ``directions`` (n, 3) hits first, -1 for any other surface or a miss."""
        o = self.scene.to_local(np.asarray(origin, dtype=np.float64).reshape(1, 3))
        d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        _, tri = self.intersect(np.repeat(o, len(d), axis=0), d, local=True)
        return np.where(tri >= 0, self.tri_group[np.maximum(tri, 0)], -1)

    def sensor_paths(self, positions, normals, k, seed):
        """Hook: the first segments of ``k`` cosine-distributed paths per sensor, in batches:
        (ray ids (m k,), local origins (m k, 3) float32, directions (m k, 3) float32, sensors m
        of the batch, rng, k, the paths' Sobol' sequence or None); ``seed`` None: the settings'."""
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

    def _sensor_sky_coefficients(self, positions, normals, seed: int | None = None,
                                by_group: bool = False, portals: bool | None = None,
                                samples: int | None = None) -> np.ndarray:
        """Illuminance per unit patch luminance, (n, p) float32 (cosine-weighted sampling).

        With ``by_group``: (n, groups + 1, p), split by the first window group
        each path crosses (last slot: light that crosses no window group).  ``portals``:
        with portal estimates of the sky (None: as ``settings.sky_portals`` says, ``"auto"``
        by :func:`~rtvcore.engine.portals.choose_portals`); ``samples``: per sensor instead
        of ``settings.sensor_samples``.
        """
        k = samples or self.settings.sensor_samples
        if portals is None:
            portals, k = self._sensor_portals(positions, normals, k)
        nrm = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
        nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
        out, a = [], 0
        for rid, o, d, m, rng, kk, seq in self.sensor_paths(positions, normals, k, seed):
            nf = np.repeat(nrm[a:a + m], kk, 0) if portals else None
            a += m
            c, _ = self.trace_paths(o, d, rid, m, np.pi / kk, rng, sky_coef=True, portals=portals,
                               view_rays=False, by_group=by_group, sequence=seq, normals=nf)
            c = c.toarray().astype(np.float32)
            out.append(c.reshape(m, self.n_groups + 1, -1) if by_group else c)
        return np.concatenate(out)

    def _sensor_sun(self, positions, normals, sun, seed: int | None = None,
                   by_group: bool = False, beam: bool = True, samples: int | None = None) -> np.ndarray:
        """Illuminance per unit direct-normal sun illuminance at full depth, (n,) float32.

        Without ``beam`` the sensor's own zero-bounce beam is left out (reflected and
        scattered sun only).  With ``by_group`` (n, g + 1): split by the window group the
        sun comes through (the path's, else the shadow ray's; last slot none).
        """
        k = samples or self.settings.sensor_samples
        out = []
        for rid, o, d, m, rng, kk, seq in self.sensor_paths(positions, normals, k, seed):
            # reflected_only: a path that leaves straight through glass into the disc is the
            # sensor's own beam, counted exactly below (not by the rare path that finds it)
            _, s = self.trace_paths(o, d, rid, m, np.pi / kk, rng, sun=sun,
                               view_rays=False, by_group=by_group, reflected_only=True,
                               sequence=seq)
            out.append(s)
        res = np.concatenate(out)
        if beam:
            # the primary "bounce" is the sensor itself: add its own direct beam
            e, g = self._direct_sun(positions, normals, np.asarray(sun)[None], with_groups=True)
            if by_group:
                slot = np.where(g[:, 0] >= 0, g[:, 0], self.n_groups)
                res[np.arange(len(res)), slot] += e[:, 0]
            else:
                res = res + e[:, 0]
        return res.astype(np.float32)

    def _sensor_suns(self, positions, normals, suns, seed: int | None = None,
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

    def sun_image_rays(self, origin, directions, sun) -> list[tuple[np.ndarray, np.ndarray]]:
        """The sun's images from one point in the planes of ``self.images``, for rays over the
        disc: per plane with any, (the rays' image directions (m, 3), reflectance x beam
        transmittance of each (m,)) float64 (zero-bounce, exact; a picture draws them)."""
        d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        d = d / np.linalg.norm(d, axis=1, keepdims=True)
        o = np.repeat(self.scene.to_local(np.asarray(origin, dtype=np.float64).reshape(1, 3)), len(d), 0)
        out = []
        for q in range(self.images.n):
            t = virtual_transmittance(self, o, d, q, planes=self.images, through=True)
            if t.max(initial=0.0) > 0:
                out.append((reflect_about(d, self.images.normal[q]), t))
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

    def _direct_sun(self, positions, normals, suns, with_groups: bool = False):
        """Zero-bounce beam illuminance per unit direct-normal illuminance, (n, k) float32.

        E = T(path) max(0, n . s), T the product of the transmittances of the
        glass, smooth specular transmission and illum surfaces the beam crosses, plus the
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
            t, g = virtual_transmittance(self, pos[p_], suns[s_], plane, groups=True, through=True)
            out[p_, s_] += (t * cos[p_, s_]).astype(np.float32)
            grp[p_, s_] = np.where(grp[p_, s_] >= 0, grp[p_, s_], np.where(t > 0, g, -1))

    def mirror_discs(self, origin, suns, rays: int = 64):
        """The sun discs seen from one point in every smooth planar reflector (mirrors, glass,
        polished plastic and metal), for many suns (zero-bounce, exact).

        The counterpart of :meth:`disc_view` for the sun's images in the planes of
        ``self.images`` (:func:`rtvcore.engine.mirrors.image_discs`), mirrors first; the sun
        layers of view paths leave them out.

        Returns
        -------
        directions : (k, q, 3) float64, transmittance : (k, q) float64 (reflectance x
        beam transmittance, mean over the visible part), visible : (k, q) float64
        """
        return image_discs(self, self.scene.to_local(np.asarray(origin, dtype=np.float64)),
                           suns, rays)

    def glossy_lobes(self, origin, suns, dni=None):
        """Each sun's glossy lobe in the rough planar surfaces of ``self.lobe_planes`` seen
        from one point, as source samples (:func:`rtvcore.engine.glossy_images.glossy_lobes`):
        directions (k, m, 3), solid angles (k, m) [sr], luminance per unit direct-normal
        illuminance (k, m) [cd/m2 per lx], plane (k, m); the sun layers of view paths leave
        them out.
        ``dni`` (k,): suns without direct-normal illuminance get none."""
        return glossy_lobes(self, self.scene.to_local(np.asarray(origin, dtype=np.float64)),
                            suns, self.lobe_planes, self.lobe_alpha, self.lobe_transmission,
                            dni)
