"""Planar mirrors as virtual suns, as Radiance treats its ``mirror`` material, and the sun's
images in every smooth planar reflector seen from a view point.

A flat mirror shows the sun at the sun's mirror image: from a point on the sun's side
of the mirror plane the image lies in the direction ``s' = s - 2 (s . n) n``.  Radiance
makes such a *virtual source* per mirror polygon and tests it with shadow rays (one
relay here, Radiance's ``-dr`` goes to 2); so does this module:

- :func:`mirror_planes`: the planes of the scene's ``mirror`` triangles (one per
  polygon, or per flat part of a mesh);
- :func:`virtual_transmittance`: the shadow test of a virtual sun (and of an image plane's
  sun seen from a view, through what a beam passes on the way): the ray from the
  point along ``s'`` must hit a mirror triangle of that plane first, and the ray from
  the hit along ``s`` must escape; the value is the mirror's reflectance times the beam
  transmittance of that second leg (glass and ``illum`` surfaces pass it).

The engine adds these virtual suns to every next-event estimate (diffuse vertices, the
sunlit patch a mirror throws on a ceiling), to a sensor's own beam, and to the disc seen
from a view point (:func:`image_discs`, the sun seen *in* the mirror); the paths that
reach the disc through that one mirror by chance are not counted again
(:data:`REFLECTED_VIRTUAL`).  Other perfectly specular surfaces (``metal`` or ``plastic``
with roughness 0, glass reflections) get no virtual suns, as in Radiance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtvcore.scene.materials import Material
from rtvcore.engine.surfaces import KIND_GLASS, SurfaceTable, glass_fresnel

#: codes of a path's ``reflected`` state: no reflection yet; one reflection, off a mirror
#: at the path's first interaction (a view path's: off any image plane, with only specular
#: transmissions before it), and only transmissions since (the virtual suns and image discs
#: count the sun along such a path exactly); any other reflection
REFLECTED_NONE, REFLECTED_VIRTUAL, REFLECTED_OTHER = 0, 1, 2
#: mirror triangles whose normals [rad] and offsets [m] agree within these make one plane
#: (a plane split at a rounding boundary stays exact: each part tests its own triangles)
PLANE_ANGLE, PLANE_OFFSET = 1e-4, 1e-4
#: at most this many planes get virtual suns (the largest by area; the others reflect the
#: sun only along the paths that happen to find it, as other specular surfaces do)
MAX_PLANES = 32


@dataclass
class MirrorPlanes:
    """The planes of a scene's smooth reflecting triangles (local coordinates).

    Attributes
    ----------
    normal : (q, 3) float64, unit plane normals
    offset : (q,) float64, ``normal . x`` of the plane's points [m]
    reflectance : (q,) float64, photopic specular reflectance of the plane's material (glass:
        at normal incidence; :meth:`reflectance_at` gives it at an angle)
    plane_of : (t,) int64, the plane of each scene triangle (-1: none)
    tn, ior : (q,) float64, glass planes' transmissivity and refractive index (0, 1 else)
    lo, hi : (q, 3) float64, the bounding box of each plane's triangles [m]
    fresnel : (q,) bool, the reflectance rises towards grazing incidence as Radiance's smooth
        ``plastic``, ``metal`` and ``trans`` do (:func:`smooth_fresnel`)
    specularity : (q,) float64, those planes' specularity argument
    metal_colour : (q,) float64, metal planes' photopic colour (0: not metal)
    """

    normal: np.ndarray
    offset: np.ndarray
    reflectance: np.ndarray
    plane_of: np.ndarray
    tn: np.ndarray | None = None
    ior: np.ndarray | None = None
    lo: np.ndarray | None = None
    hi: np.ndarray | None = None
    fresnel: np.ndarray | None = None
    specularity: np.ndarray | None = None
    metal_colour: np.ndarray | None = None

    @property
    def n(self) -> int:
        return len(self.offset)

    def reflectance_at(self, plane: int, cos_i: np.ndarray) -> np.ndarray:
        """Specular reflectance of ``plane`` at incidence cosines ``cos_i`` (m,), (m,) float64
        (glass by Fresnel, :func:`~rtvcore.engine.surfaces.glass_fresnel`; else constant)."""
        c = np.abs(np.asarray(cos_i, dtype=np.float64))
        if self.tn is not None and self.tn[plane] > 0:
            return glass_fresnel(c, np.full(len(c), self.tn[plane]), np.full(len(c), self.ior[plane]))[0]
        if self.fresnel is None or not self.fresnel[plane]:
            return np.full(len(c), self.reflectance[plane])
        f = smooth_fresnel(c)
        spec = self.specularity[plane]
        if self.metal_colour[plane] > 0:     # metal (normal.c): fest + colour spec (1 - fest)
            return f + self.metal_colour[plane] * spec * (1 - f)
        return spec + f * (1 - spec)          # plastic, trans: rspec + fest (1 - rspec)


#: Radiance's smallest specularity that gets the Fresnel increase (normal.c, FRESTHRESH)
FRESNEL_THRESHOLD = 0.018


def smooth_fresnel(cos_i: np.ndarray) -> np.ndarray:
    """Radiance's estimate of the Fresnel rise of a smooth ``plastic`` / ``metal`` / ``trans``
    reflection at incidence cosines ``cos_i`` (m,) (normal.c of Radiance 5.4 and later, FRESNE:
    exp(-5.85 cos) - 0.00202943064; checked against pyradiance's rtrace within 1e-6); the
    specular reflectance is then rs + F (1 - rs), (m,) float64."""
    return np.exp(-5.85 * np.asarray(cos_i, dtype=np.float64)) - 0.00202943064


def mirror_planes(vertices: np.ndarray, triangles: np.ndarray, normals: np.ndarray,
                  material_index: np.ndarray, materials: list[Material]) -> MirrorPlanes:
    """Group the triangles of ``mirror`` materials into planes (coplanar polygons of one
    material share theirs; a curved mesh gets one per flat part): Radiance's virtual sources.

    Parameters
    ----------
    vertices : (v, 3) local coordinates [m]; triangles : (t, 3) int; normals : (t, 3) unit
    material_index : (t,) int, each triangle's material
    materials : the scene's materials
    """
    return _planes(vertices, triangles, normals, material_index, materials, _is_mirror(materials))


def mirror_triangles(material_index: np.ndarray, materials: list[Material]) -> np.ndarray:
    """(t,) bool: the triangles of reflecting ``mirror`` materials, whose back is black (as
    Radiance's ``m_mirror``: no reflection and no virtual source from behind)."""
    is_mirror = _is_mirror(materials)
    return is_mirror[material_index] if len(is_mirror) else np.zeros(len(material_index), dtype=bool)


def _is_mirror(materials: list[Material]) -> np.ndarray:
    """(materials,) bool: ``mirror`` materials that reflect (Radiance's virtual sources)."""
    return np.array([m.mtype == "mirror" and m.reflectance > 0 for m in materials], dtype=bool)


def image_planes(vertices: np.ndarray, triangles: np.ndarray, normals: np.ndarray,
                 material_index: np.ndarray, materials: list[Material],
                 curved: np.ndarray | None = None) -> MirrorPlanes:
    """The planes that show a view the sun's image: those of :func:`mirror_planes` first (in
    their order), then those of glass and of ``plastic``, ``metal`` and ``trans`` with
    roughness 0 and a specular reflectance > 0 (parameters as :func:`mirror_planes`).

    ``curved`` (t,) bool: triangles that only approximate a curved surface (a polished
    column's facets would show flat-mirror discs where Radiance's true cylinder shows a
    thin streak): none of their planes beyond the mirrors' (their reflections stay with the
    view paths and the specular search)."""
    table = SurfaceTable.from_materials(materials)
    is_mirror = _is_mirror(materials)
    smooth = (table.kind == KIND_GLASS) | ((table.kind == 0) & (table.rs > 0) & (table.alpha <= 0))
    mirrors = _planes(vertices, triangles, normals, material_index, materials, is_mirror)
    others = _planes(vertices, triangles, normals, material_index, materials, smooth & ~is_mirror,
                     MAX_PLANES - mirrors.n, table, curved)
    shift = np.where(others.plane_of >= 0, others.plane_of + mirrors.n, -1)
    return MirrorPlanes(*(np.concatenate([getattr(mirrors, f), getattr(others, f)])
                          for f in ("normal", "offset", "reflectance")),
                        np.where(mirrors.plane_of >= 0, mirrors.plane_of, shift),
                        *(np.concatenate([getattr(mirrors, f), getattr(others, f)])
                          for f in ("tn", "ior", "lo", "hi", "fresnel", "specularity",
                                    "metal_colour")))


def _planes(vertices, triangles, normals, material_index, materials, selected: np.ndarray,
            max_planes: int = MAX_PLANES, table: SurfaceTable | None = None,
            excluded: np.ndarray | None = None) -> MirrorPlanes:
    """The planes of the triangles of the ``selected`` (materials,) bool materials (but the
    ``excluded`` (t,) bool triangles), at most ``max_planes`` (the largest by area);
    reflectances from ``table`` (else the materials' colour), glass planes with their
    transmissivity and index."""
    plane_of = np.full(len(triangles), -1, dtype=np.int64)
    take = selected[material_index] if len(materials) else np.zeros(len(triangles), dtype=bool)
    if excluded is not None:
        take = take & ~excluded
    tri = np.flatnonzero(take)
    if len(tri) == 0 or max_planes <= 0:
        z = np.zeros(0)
        return MirrorPlanes(np.zeros((0, 3)), z, z, plane_of, z, z, np.zeros((0, 3)),
                            np.zeros((0, 3)), np.zeros(0, dtype=bool), z, z)
    n = normals[tri].astype(np.float64)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    off = np.einsum("ij,ij->i", n, vertices[triangles[tri, 0]].astype(np.float64))
    # one orientation per plane: the largest component positive
    flip = np.take_along_axis(n, np.abs(n).argmax(axis=1)[:, None], axis=1)[:, 0] < 0
    n[flip] *= -1
    off[flip] *= -1
    key = np.column_stack([material_index[tri], np.round(n / PLANE_ANGLE),
                           np.round(off / PLANE_OFFSET)])
    _, first, group = np.unique(key, axis=0, return_index=True, return_inverse=True)
    group = group.ravel()
    if len(first) > max_planes:     # the largest planes get virtual suns, the rest none
        v = vertices[triangles[tri]].astype(np.float64)
        area = 0.5 * np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1)
        keep = np.argsort(-np.bincount(group, weights=area))[:max_planes]
        new = np.full(len(first), -1)
        new[keep] = np.arange(len(keep))
        group, first = new[group], first[keep]
    plane_of[tri] = group
    mats = material_index[tri[first]]
    fresnel = np.array([materials[i].mtype in ("plastic", "metal", "trans")
                        and materials[i].params[3] >= FRESNEL_THRESHOLD for i in mats], dtype=bool)
    spec = np.array([materials[i].params[3] for i in mats], dtype=np.float64)
    metal = np.array([materials[i].reflectance if materials[i].mtype == "metal" else 0.0
                      for i in mats], dtype=np.float64)
    if table is None:
        refl = np.array([materials[i].reflectance for i in mats])
        tn, ior = np.zeros(len(first)), np.ones(len(first))
    else:
        glass = table.kind[mats] == KIND_GLASS
        tn = np.where(glass, np.maximum(table.tn[mats], 1e-12), 0.0)   # > 0: a glass plane
        ior = np.where(glass, table.ior[mats], 1.0)
        refl = np.where(glass, glass_fresnel(np.ones(len(mats)), np.maximum(tn, 1e-12), ior)[0],
                        table.rs[mats])
    inside = group >= 0
    v = vertices[triangles[tri[inside]]].astype(np.float64)          # (m, 3, 3)
    lo = np.full((len(first), 3), np.inf)
    hi = np.full((len(first), 3), -np.inf)
    np.minimum.at(lo, group[inside], v.min(axis=1))
    np.maximum.at(hi, group[inside], v.max(axis=1))
    return MirrorPlanes(n[first], off[first], refl, plane_of, tn, ior, lo, hi, fresnel, spec, metal)


def reflect_about(directions: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Mirror images of ``directions`` (..., 3) about a plane of unit ``normal`` (3,)."""
    d = np.asarray(directions, dtype=np.float64)
    return d - 2.0 * (d @ normal)[..., None] * normal


def virtual_transmittance(engine, points: np.ndarray, suns: np.ndarray, plane: int,
                          groups: bool = False, planes: MirrorPlanes | None = None,
                          through: bool = False, through_narrow: bool = False):
    """Shadow test of the virtual sun of one reflecting plane from local ``points``.

    Parameters
    ----------
    engine : EmbreeEngine (its ``mirrors``, ``intersect``, ``_transmittance``,
        ``_layer_transmittance``, ``eps``)
    points : (m, 3) float, local start points (already off their surface)
    suns : (3,) or (m, 3) float, unit directions towards the real sun
    plane : index into ``planes``
    groups : also return the window group the second leg crosses first, (m,) int64
    planes : the planes (default ``engine.mirrors``)
    through : the leg from the point to the plane may cross what a beam passes (glass,
        specular transmission, ``illum``) with its transmittance; else the plane must be
        the first surface hit
    through_narrow : both legs also pass narrow rough transmitters (the shadow rays of path
        vertices, ``EmbreeEngine.blocker_parts``)

    Returns
    -------
    (m,) float64: reflectance (at the image's incidence) x the beam transmittance of both
    legs (0 where the sun is on the other side of the plane, or the ray along the image
    direction does not reach the plane's triangles)
    """
    mp = engine.mirrors if planes is None else planes
    nq, off = mp.normal[plane], mp.offset[plane]
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    s = np.broadcast_to(np.asarray(suns, dtype=np.float64), p.shape)
    out = np.zeros(len(p))
    grp = np.full(len(p), -1, dtype=np.int64)
    s_n = s @ nq
    side = p @ nq - off
    ok = np.flatnonzero((s_n * side > 0) & (np.abs(s_n) > 1e-9))
    if len(ok):
        img = reflect_about(s[ok], nq)
        first, dist = _reach_plane(engine, p[ok], img, mp, plane,
                                   MAX_LAYERS_TO_PLANE if through else 1, through_narrow)
        idx = np.flatnonzero(first > 0)
        if len(idx):
            rows = ok[idx]
            x = p[rows] + dist[idx, None] * img[idx]
            start = x + (engine.eps * np.sign(side[rows]))[:, None] * nq
            t, g = engine._transmittance(start.astype(np.float32),
                                         np.ascontiguousarray(s[rows], dtype=np.float32), groups=True,
                                         through_narrow=through_narrow)
            out[rows] = mp.reflectance_at(plane, s_n[rows]) * first[idx] * t
            grp[rows] = g
    return (out, grp) if groups else out


#: surfaces a beam passes that the leg from a view point to an image plane may cross (the
#: path tracer's transparent layers, path_tracer.MAX_LAYERS)
MAX_LAYERS_TO_PLANE = 16


def _reach_plane(engine, p: np.ndarray, d: np.ndarray, mp: MirrorPlanes, plane: int, layers: int,
                 through_narrow: bool = False):
    """Follow rays from local points ``p`` (m, 3) along ``d`` (m, 3) to the first triangle of
    ``plane``, through at most ``layers - 1`` surfaces a beam passes (``through_narrow``: also
    narrow rough transmitters).

    Returns
    -------
    transmittance : (m,) float64, of what was crossed (0: the ray hit something else first)
    distance : (m,) float64, from ``p`` to the plane's triangle [m]
    """
    m = len(p)
    trans, total = np.zeros(m), np.zeros(m)
    live = np.arange(m)
    o, w = p.astype(np.float32), np.ones(m)
    dd = d.astype(np.float32)
    for layer in range(layers):
        dist, tri = engine.intersect(o, dd[live], local=True)
        hit = tri >= 0
        on = np.zeros(len(live), dtype=bool)
        on[hit] = mp.plane_of[tri[hit]] == plane
        # a mirror reflects from its front only (its back is black: the ray ends there)
        th = tri[on]
        back = engine._mirror_tri[th] & (np.einsum("ij,ij->i", dd[live[on]], engine.normals[th]) > 0)
        on[np.flatnonzero(on)[back]] = False
        trans[live[on]] = w[on]
        total[live[on]] = total[live[on]] + dist[on]
        go = hit & ~on
        if layer + 1 == layers or not go.any():
            break
        f = engine._layer_transmittance(tri[go], dd[live[go]], None, through_narrow)
        keep = f > 0
        go_i = np.flatnonzero(go)[keep]
        total[live[go_i]] += dist[go_i]
        o = o[go_i] + dist[go_i, None].astype(np.float32) * dd[live[go_i]]
        w = w[go_i] * f[keep]
        live = live[go_i]
    return trans, total


def image_discs(engine, origin_local: np.ndarray, suns: np.ndarray, rays: int = 64):
    """The sun discs seen in the image planes (``engine.images``) from one point, for many suns.

    A disc whose centre and 8 rim probes all see the image is taken whole (their mean
    reflectance x transmittance); one whose probes disagree is traced with ``rays`` rays (an
    occluder narrower than the gaps between probes, inside the disc's footprint, goes unseen).

    Returns
    -------
    directions : (k, q, 3) float64, the image of each sun in each plane
    transmittance : (k, q) float64, mean reflectance x transmittance over the image's
        visible part
    visible : (k, q) float64, visible share of each image disc
    """
    from rtvcore.engine.base import disc_directions, disc_summary
    planes = engine.images
    suns, up, d = disc_directions(suns, rays)
    k, q = len(suns), planes.n
    dirs = np.zeros((k, q, 3))
    trans, vis = np.zeros((k, q)), np.zeros((k, q))
    if q == 0:
        return dirs, trans, vis
    o = np.asarray(origin_local, dtype=np.float64).reshape(3)
    # the disc's spread on a plane at distance t: t x its half angle (with a margin)
    spread = np.tan(np.radians(0.6))
    for j in range(q):          # one shadow test per plane, vectorised over suns and rays
        nq = planes.normal[j]
        dirs[:, j] = reflect_about(suns, nq)
        if len(up) == 0:
            continue
        # only the suns whose image ray meets the plane near its triangles' bounding box
        s_n = suns[up] @ nq
        side = o @ nq - planes.offset[j]
        ok = (s_n * side > 0) & (np.abs(s_n) > 1e-9)
        t_hit = np.where(ok, side / np.where(ok, s_n, 1.0), 0.0)
        x = o + t_hit[:, None] * dirs[up, j]
        pad = (t_hit * spread + 10 * engine.eps)[:, None]
        ok &= np.all((x >= planes.lo[j] - pad) & (x <= planes.hi[j] + pad), axis=1)
        sel = np.flatnonzero(ok)
        if len(sel) == 0:
            continue
        # probes first (the centre and 8 points on the rim): a disc they see whole, or not
        # at all, is settled by them; the rest is traced with all of its rays
        pr = _probe_directions(suns[up[sel]])
        tp = virtual_transmittance(engine, np.repeat(o[None], pr.shape[0] * pr.shape[1], 0),
                                   pr.reshape(-1, 3), j, planes=planes, through=True).reshape(len(sel), -1)
        whole = np.all(tp > 0, axis=1)
        trans[up[sel[whole]], j], vis[up[sel[whole]], j] = tp[whole].mean(axis=1), 1.0
        part = sel[~whole & np.any(tp > 0, axis=1)]
        if len(part):
            flat = d[part].reshape(-1, 3)
            t = virtual_transmittance(engine, np.repeat(o[None], len(flat), 0), flat, j,
                                      planes=planes, through=True)
            trans[up[part], j], vis[up[part], j] = disc_summary(t.reshape(len(part), -1))
    return dirs, trans, vis


#: the probes' distance from the disc's centre, in disc radii
PROBE_RIM = 0.95


def _probe_directions(suns: np.ndarray) -> np.ndarray:
    """The centre and 8 rim directions of each sun's disc, (k, 9, 3) float64."""
    from rtvcore.geometry.frames import orthonormal_basis
    from rtvcore.sky.solar import SUN_DIAMETER_DEG
    u, v = orthonormal_basis(suns)
    r = np.tan(np.radians(SUN_DIAMETER_DEG / 2) * PROBE_RIM)
    a = np.arange(8) * np.pi / 4
    off = np.concatenate([[0.0], np.cos(a)])[None, :, None] * u[:, None] \
        + np.concatenate([[0.0], np.sin(a)])[None, :, None] * v[:, None]
    d = suns[:, None] + r * off
    return d / np.linalg.norm(d, axis=2, keepdims=True)
