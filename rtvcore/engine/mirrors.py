"""Planar mirrors as virtual suns, as Radiance treats its ``mirror`` material.

A flat mirror shows the sun at the sun's mirror image: from a point on the sun's side
of the mirror plane the image lies in the direction ``s' = s - 2 (s . n) n``.  Radiance
makes such a *virtual source* per mirror polygon and tests it with shadow rays (one
relay here, Radiance's ``-dr`` goes to 2); so does this module:

- :func:`mirror_planes`: the planes of the scene's ``mirror`` triangles (one per
  polygon, or per flat part of a mesh);
- :func:`virtual_transmittance`: the shadow test of a virtual sun: the ray from the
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

#: codes of a path's ``reflected`` state: no reflection yet; one reflection, off a mirror
#: at the path's first interaction and only transmissions since (the virtual suns count
#: the sun along such a path exactly); any other reflection
REFLECTED_NONE, REFLECTED_VIRTUAL, REFLECTED_OTHER = 0, 1, 2
#: mirror triangles whose normals [rad] and offsets [m] agree within these make one plane
#: (a plane split at a rounding boundary stays exact: each part tests its own triangles)
PLANE_ANGLE, PLANE_OFFSET = 1e-4, 1e-4
#: at most this many planes get virtual suns (the largest by area; the others reflect the
#: sun only along the paths that happen to find it, as other specular surfaces do)
MAX_PLANES = 32


@dataclass
class MirrorPlanes:
    """The planes of a scene's mirror triangles (local coordinates).

    Attributes
    ----------
    normal : (q, 3) float64, unit plane normals
    offset : (q,) float64, ``normal . x`` of the plane's points [m]
    reflectance : (q,) float64, photopic reflectance of the plane's mirror material
    plane_of : (t,) int64, the plane of each scene triangle (-1: not a mirror)
    """

    normal: np.ndarray
    offset: np.ndarray
    reflectance: np.ndarray
    plane_of: np.ndarray

    @property
    def n(self) -> int:
        return len(self.offset)


def mirror_planes(vertices: np.ndarray, triangles: np.ndarray, normals: np.ndarray,
                  material_index: np.ndarray, materials: list[Material]) -> MirrorPlanes:
    """Group the triangles of ``mirror`` materials into planes (coplanar polygons of one
    material share theirs; a curved mesh gets one per flat part).

    Parameters
    ----------
    vertices : (v, 3) local coordinates [m]; triangles : (t, 3) int; normals : (t, 3) unit
    material_index : (t,) int, each triangle's material
    materials : the scene's materials
    """
    is_mirror = np.array([m.mtype == "mirror" and m.reflectance > 0 for m in materials], dtype=bool)
    plane_of = np.full(len(triangles), -1, dtype=np.int64)
    tri = np.flatnonzero(is_mirror[material_index]) if len(materials) else np.zeros(0, np.int64)
    if len(tri) == 0:
        return MirrorPlanes(np.zeros((0, 3)), np.zeros(0), np.zeros(0), plane_of)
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
    if len(first) > MAX_PLANES:     # the largest planes get virtual suns, the rest none
        v = vertices[triangles[tri]].astype(np.float64)
        area = 0.5 * np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1)
        keep = np.argsort(-np.bincount(group, weights=area))[:MAX_PLANES]
        new = np.full(len(first), -1)
        new[keep] = np.arange(len(keep))
        group, first = new[group], first[keep]
    plane_of[tri] = group
    refl = np.array([materials[i].reflectance for i in material_index[tri[first]]])
    return MirrorPlanes(n[first], off[first], refl, plane_of)


def reflect_about(directions: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Mirror images of ``directions`` (..., 3) about a plane of unit ``normal`` (3,)."""
    d = np.asarray(directions, dtype=np.float64)
    return d - 2.0 * (d @ normal)[..., None] * normal


def virtual_transmittance(engine, points: np.ndarray, suns: np.ndarray, plane: int,
                          groups: bool = False):
    """Shadow test of the virtual sun of one mirror plane from local ``points``.

    Parameters
    ----------
    engine : EmbreeEngine (its ``mirrors``, ``intersect``, ``_transmittance``, ``eps``)
    points : (m, 3) float, local start points (already off their surface)
    suns : (3,) or (m, 3) float, unit directions towards the real sun
    plane : index into ``engine.mirrors``
    groups : also return the window group the second leg crosses first, (m,) int64

    Returns
    -------
    (m,) float64: reflectance x beam transmittance of the leg from the mirror to the sun
    (0 where the sun is on the other side of the plane, or the ray along the image
    direction does not reach the plane's mirror triangles first)
    """
    mp = engine.mirrors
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
        dist, tri = engine.intersect(p[ok].astype(np.float32), img.astype(np.float32), local=True)
        hit = tri >= 0
        hit[hit] = mp.plane_of[tri[hit]] == plane      # a triangle of this plane, first
        if hit.any():
            idx = np.flatnonzero(hit)
            rows = ok[idx]
            x = p[rows] + dist[idx, None] * img[idx]
            start = x + (engine.eps * np.sign(side[rows]))[:, None] * nq
            t, g = engine._transmittance(start.astype(np.float32),
                                         np.ascontiguousarray(s[rows], dtype=np.float32), groups=True)
            out[rows] = mp.reflectance[plane] * t
            grp[rows] = g
    return (out, grp) if groups else out


def image_discs(engine, origin_local: np.ndarray, suns: np.ndarray, rays: int = 64):
    """The sun discs seen in the mirrors from one point, for many suns.

    Returns
    -------
    directions : (k, q, 3) float64, the image of each sun in each mirror plane
    transmittance : (k, q) float64, mean reflectance x transmittance over the image's
        visible part
    visible : (k, q) float64, visible share of each image disc
    """
    from rtvcore.engine.base import disc_directions, disc_summary
    suns, up, d = disc_directions(suns, rays)
    k, q = len(suns), engine.mirrors.n
    dirs = np.zeros((k, q, 3))
    trans, vis = np.zeros((k, q)), np.zeros((k, q))
    if q == 0:
        return dirs, trans, vis
    o = np.asarray(origin_local, dtype=np.float64).reshape(1, 3)
    for j in range(q):          # one shadow test per plane, vectorised over suns and rays
        nq = engine.mirrors.normal[j]
        dirs[:, j] = reflect_about(suns, nq)
        if len(up) == 0:
            continue
        flat = d.reshape(-1, 3)
        t = virtual_transmittance(engine, np.repeat(o, len(flat), 0), flat, j)
        trans[up, j], vis[up, j] = disc_summary(t.reshape(len(up), -1))
    return dirs, trans, vis
