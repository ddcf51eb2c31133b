"""The sun's glossy lobes in rough planar surfaces seen from a view point, hour by hour.

A rough ``plastic`` or ``metal`` plane (a metal-like facade across the street, a satin desk
top) shows the sun as a glossy lobe about the sun's mirror image in its plane: Radiance's
``dirnorm`` lobe (:func:`~rtvcore.engine.surfaces.specular_lobe`), whose view-space width is
about 2 sqrt(a) rad, a = alpha^2 + omega_sun / 4 pi.  A rough ``trans`` pane with the sun
behind it (a frosted or rough translucent window) shows it as a lobe about the sun's own
direction (:func:`~rtvcore.engine.surfaces.transmission_lobe`, width about sqrt(a), a =
alpha^2 + omega_sun / pi).  A view's sun lightfields belong to representative suns
``view_sun_spacing`` apart; a lobe narrower than that spacing moves with the sun by more
than its own width between an hour's sun and its representative, so the highlight lands in
the wrong place (on a rough facade across the street, Ev then reads far high in the hours
whose sun is between representatives; docs/facades.md).  Such planes' lobes are therefore
traced for each hour's own sun, as the image discs of smooth planes are
(:mod:`rtvcore.engine.mirrors`):

- :func:`lobe_planes`: the rough planar reflectors and transmitters whose lobe is narrower
  than the spacing;
- :func:`glossy_lobes`: for one view point and many suns, a grid of directions over each
  lobe's cone, each traced to the plane through what a beam passes (the view's own window),
  shadow-tested towards the sun, valued by the lobe: small source samples of their own per
  hour, as the sun discs are;
- the sun lightfields leave these lobes out (the path tracer's ``hour_lobes`` mode: the
  sun's glossy estimate at a first, transmission-only view-path vertex on such a plane), so
  nothing is counted twice.  The sky's glossy reflection or transmission, the plane's
  diffuse reflection and transmission of the sun and everything after a bounce stay with
  the lightfields.
"""

from __future__ import annotations

import numpy as np

from rtvcore.engine.mirrors import (MAX_LAYERS_TO_PLANE, MAX_PLANES, MirrorPlanes, _planes,
                                    _reach_plane, reflect_about)
from rtvcore.engine.surfaces import SurfaceTable, glossy_sun
from rtvcore.geometry.mapping import cone_grid
from rtvcore.scene.materials import Material
from rtvcore.sky.solar import SUN_SOLID_ANGLE

#: the lobe's cone about the image direction, in half-vector tangents of sqrt(a): beyond 3
#: the lobe is below 1.2e-4 of its peak (exp(-9))
LOBE_REACH = 3.0
#: directions per side of the grid over a lobe's cone (10 x 10 per hour and plane: the grid
#: spacing about 0.85 of the lobe's standard deviation in view space, sqrt(2 a))
LOBE_SIDE = 10
#: widest cone traced per hour [rad]
MAX_LOBE_CONE = np.radians(45.0)


def lobe_width(alpha: np.ndarray, transmission: bool = False) -> np.ndarray:
    """View-space 1/e half width of the sun's glossy lobe of roughness ``alpha`` [rad]: in
    reflection 2 sqrt(alpha^2 + omega_sun / 4 pi), in rough transmission sqrt(alpha^2 +
    omega_sun / pi)."""
    a2 = np.asarray(alpha, dtype=np.float64) ** 2
    if transmission:
        return np.sqrt(a2 + SUN_SOLID_ANGLE / np.pi)
    return 2.0 * np.sqrt(a2 + SUN_SOLID_ANGLE / (4 * np.pi))


def lobe_cone(alpha: np.ndarray, transmission: bool = False) -> np.ndarray:
    """Half angle [rad] of the cone that holds the lobe, about the sun's image direction (in
    reflection) or about the sun's own direction (in transmission)."""
    a2 = np.asarray(alpha, dtype=np.float64) ** 2
    if transmission:
        return np.minimum(np.arctan(LOBE_REACH * np.sqrt(a2 + SUN_SOLID_ANGLE / np.pi)),
                          MAX_LOBE_CONE)
    return np.minimum(2.0 * np.arctan(LOBE_REACH * np.sqrt(a2 + SUN_SOLID_ANGLE / (4 * np.pi))),
                      MAX_LOBE_CONE)


def lobe_planes(vertices: np.ndarray, triangles: np.ndarray, normals: np.ndarray,
                material_index: np.ndarray, materials: list[Material], spacing: float,
                curved: np.ndarray | None = None) -> tuple[MirrorPlanes, np.ndarray, np.ndarray]:
    """The planes of rough ``plastic`` / ``metal`` (specular reflectance > 0, roughness > 0,
    no transmission) and rough ``trans`` (rough specular transmission > 0) whose lobe is
    narrower than the representative suns' ``spacing`` [deg] (:func:`lobe_width` < spacing,
    in reflection or in transmission), at most ``MAX_PLANES`` (the largest), tessellated
    curved surfaces (``curved`` (t,) bool) left out.

    Returns
    -------
    planes : MirrorPlanes (``reflectance``: the specular reflectance)
    alpha : (q,) float64, each plane's roughness
    transmission : (q,) float64, each plane's rough specular transmittance
    """
    table = SurfaceTable.from_materials(materials)
    narrow = np.radians(spacing)
    rough = (table.kind == 0) & (table.alpha > 0)
    reflector = (table.rs > 0) & (table.td == 0) & (table.ts == 0) & (lobe_width(table.alpha) < narrow)
    transmitter = (table.ts > 0) & (lobe_width(table.alpha, transmission=True) < narrow)
    planes = _planes(vertices, triangles, normals, material_index, materials,
                     rough & (reflector | transmitter), MAX_PLANES, table, curved)
    first = np.array([np.flatnonzero(planes.plane_of == j)[0] for j in range(planes.n)],
                     dtype=np.int64)
    mats = material_index[first] if planes.n else np.zeros(0, dtype=np.int64)
    return planes, table.alpha[mats], table.ts[mats]


def glossy_lobes(engine, origin_local: np.ndarray, suns: np.ndarray, planes: MirrorPlanes,
                 alpha: np.ndarray, transmission: np.ndarray | None = None,
                 dni: np.ndarray | None = None, side: int = LOBE_SIDE):
    """Each sun's glossy lobe in each of ``planes`` seen from one local point, as small source
    samples per sun (hour), packed: a sun's samples first, zeros after.  A plane shows the
    reflected lobe of a sun on the view's side of it and the transmitted lobe of a sun behind.

    Parameters
    ----------
    engine : EmbreeEngine (``intersect``, ``_transmittance``, ``_layer_transmittance``, ``eps``)
    origin_local : (3,) the view point, local coordinates [m]
    suns : (k, 3) unit sun directions (those below the horizon get none)
    planes, alpha, transmission : :func:`lobe_planes` (``transmission`` None: none)
    dni : (k,) direct-normal illuminance, optional: suns without any get none

    Returns
    -------
    directions : (k, m, 3) float64
    omega : (k, m) float64, each sample's solid angle [sr] (0: no sample)
    coefficient : (k, m) float64, each sample's luminance per unit direct-normal illuminance
        [cd/m2 per lx]: the view path's transmittance x the lobe (specular reflectance x
        :func:`~rtvcore.engine.surfaces.specular_lobe`, or rough transmittance x
        :func:`~rtvcore.engine.surfaces.transmission_lobe`) x the beam transmittance towards
        the sun
    plane : (k, m) int64, the plane of each sample (-1: no sample)
    """
    suns = np.asarray(suns, dtype=np.float64).reshape(-1, 3)
    k = len(suns)
    o = np.asarray(origin_local, dtype=np.float64).reshape(3)
    lit = suns[:, 2] > 0
    if dni is not None:
        lit &= np.asarray(dni) > 0
    tg = np.zeros(planes.n) if transmission is None else np.asarray(transmission, dtype=np.float64)
    parts = []
    for j in range(planes.n):       # vectorised over the suns and the lobe's directions
        for through in (False, True):
            if (tg[j] if through else planes.reflectance[j]) > 0:
                part = _plane_lobes(engine, o, suns, lit, planes, j, float(alpha[j]),
                                    float(tg[j]), through, side)
                if part is not None:
                    parts.append(part)
    if not parts:
        return np.zeros((k, 0, 3)), np.zeros((k, 0)), np.zeros((k, 0)), np.zeros((k, 0), np.int64)
    d, w, c, h, q = (np.concatenate(x) for x in zip(*parts))
    order = np.argsort(h, kind="stable")
    d, w, c, h, q = d[order], w[order], c[order], h[order], q[order]
    count = np.bincount(h, minlength=k)
    slot = np.arange(len(h)) - np.repeat(np.cumsum(count) - count, count)
    m = int(count.max())
    out_d, out_w, out_c = np.zeros((k, m, 3)), np.zeros((k, m)), np.zeros((k, m))
    out_q = np.full((k, m), -1, dtype=np.int64)
    out_d[h, slot], out_w[h, slot], out_c[h, slot], out_q[h, slot] = d, w, c, q
    return out_d, out_w, out_c, out_q


def _plane_lobes(engine, o: np.ndarray, suns: np.ndarray, lit: np.ndarray, planes: MirrorPlanes,
                 j: int, alpha: float, tg: float, through: bool, side: int):
    """The lobe samples of plane ``j`` for the suns in front of it (reflection) or, with
    ``through``, behind it (transmission): (directions, omega, coefficient, sun, plane) flat,
    or None."""
    nq, off = planes.normal[j], planes.offset[j]
    side_o = o @ nq - off
    s_n = suns @ nq
    ok = ((s_n * side_o < 0) if through else (s_n * side_o > 0)) & lit
    half = float(lobe_cone(alpha, through))
    # the lobe's centre: the sun's own direction through the plane, or its mirror image;
    # only the suns whose lobe cone meets the plane near its triangles' bounding box
    centre = suns if through else reflect_about(suns, nq)
    t_hit = np.where(ok, (-side_o if through else side_o) / np.where(ok, s_n, 1.0), 0.0)
    x = o + t_hit[:, None] * centre
    pad = (t_hit * np.tan(min(half * 1.5, 1.4)) + 10 * engine.eps)[:, None]
    ok &= np.all((x >= planes.lo[j] - pad) & (x <= planes.hi[j] + pad), axis=1)
    sel = np.flatnonzero(ok)
    if len(sel) == 0:
        return None
    dirs = cone_grid(centre[sel], half, side)
    omega = 2 * np.pi * (1 - np.cos(half)) / side ** 2
    flat = dirs.reshape(-1, 3)
    t1, dist = _reach_plane(engine, np.repeat(o[None], len(flat), 0), flat, planes, j,
                            MAX_LAYERS_TO_PLANE)
    hit = np.flatnonzero(t1 > 0)
    if len(hit) == 0:
        return None
    sun_of = np.repeat(sel, dirs.shape[1])[hit]
    nf = np.sign(side_o) * nq                   # the plane's normal facing the view
    n_hit = len(hit)
    lobe = glossy_sun(flat[hit], suns[sun_of], np.broadcast_to(nf, (n_hit, 3)),
                      np.full(n_hit, alpha), np.full(n_hit, planes.reflectance[j]),
                      np.full(n_hit, tg))
    live = np.flatnonzero(lobe > 0)
    if len(live) == 0:
        return None
    hit, sun_of, lobe = hit[live], sun_of[live], lobe[live]
    # the shadow ray towards the sun starts on the plane's sun side (a vertex's: narrow rough
    # transmitters beyond pass it)
    p = o + dist[hit, None] * flat[hit] + (-engine.eps if through else engine.eps) * nf
    t2 = engine._transmittance(p.astype(np.float32),
                               np.ascontiguousarray(suns[sun_of], dtype=np.float32),
                               through_narrow=True)
    c = t1[hit] * lobe * t2
    keep = c > 0
    n = int(keep.sum())
    return flat[hit[keep]], np.full(n, omega), c[keep], sun_of[keep], np.full(n, j)
