"""The sun's glossy highlight in rough planar reflectors seen from a view point, hour by hour.

A rough ``plastic`` or ``metal`` plane (a metal-like facade across the street, a satin desk
top) shows the sun as a glossy lobe about the sun's mirror image in its plane: Radiance's
``dirnorm`` lobe (:func:`~rtvcore.engine.surfaces.specular_lobe`), whose view-space width is
about 2 sqrt(a) rad, a = alpha^2 + omega_sun / 4 pi.  A view's sun lightfields belong to
representative suns ``view_sun_spacing`` apart; a lobe narrower than that spacing moves with
the sun by more than its own width between an hour's sun and its representative, so the
highlight lands in the wrong place (measured on a rough facade: Ev +18 % at the worst hours).
Such planes' highlights are therefore traced for each hour's own sun, as the image discs of
smooth planes are (:mod:`rtvcore.engine.mirrors`):

- :func:`lobe_planes`: the rough planar reflectors whose lobe is narrower than the spacing;
- :func:`glossy_lobes`: for one view point and many suns, a grid of directions over each
  lobe's cone, each traced to the plane through what a beam passes (the view's own window),
  shadow-tested towards the sun, valued by the lobe: small source samples of their own per
  hour, as the sun discs are;
- the sun lightfields leave these highlights out (the path tracer's ``hour_lobes`` mode: the
  sun's glossy estimate at a first, transmission-only view-path vertex on such a plane), so
  nothing is counted twice.  The sky's reflection in the plane, its diffuse reflection of the
  sun and everything after a bounce stay with the lightfields.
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


def lobe_width(alpha: np.ndarray) -> np.ndarray:
    """View-space 1/e half width of the sun's glossy lobe of roughness ``alpha`` [rad],
    2 sqrt(alpha^2 + omega_sun / 4 pi)."""
    return 2.0 * np.sqrt(np.asarray(alpha, dtype=np.float64) ** 2 + SUN_SOLID_ANGLE / (4 * np.pi))


def lobe_cone(alpha: np.ndarray) -> np.ndarray:
    """Half angle [rad] of the cone about the image direction that holds the lobe."""
    a = np.asarray(alpha, dtype=np.float64) ** 2 + SUN_SOLID_ANGLE / (4 * np.pi)
    return np.minimum(2.0 * np.arctan(LOBE_REACH * np.sqrt(a)), MAX_LOBE_CONE)


def lobe_planes(vertices: np.ndarray, triangles: np.ndarray, normals: np.ndarray,
                material_index: np.ndarray, materials: list[Material], spacing: float,
                curved: np.ndarray | None = None) -> tuple[MirrorPlanes, np.ndarray]:
    """The planes of rough ``plastic`` / ``metal`` (specular reflectance > 0, roughness > 0)
    whose lobe is narrower than the representative suns' ``spacing`` [deg]
    (:func:`lobe_width` < spacing), at most ``MAX_PLANES`` (the largest), tessellated curved
    surfaces (``curved`` (t,) bool) left out.

    Returns
    -------
    planes : MirrorPlanes (``reflectance``: the specular reflectance)
    alpha : (q,) float64, each plane's roughness
    """
    table = SurfaceTable.from_materials(materials)
    rough = (table.kind == 0) & (table.rs > 0) & (table.alpha > 0) & (table.td == 0) \
        & (table.ts == 0) & (lobe_width(table.alpha) < np.radians(spacing))
    planes = _planes(vertices, triangles, normals, material_index, materials, rough, MAX_PLANES,
                     table, curved)
    first = np.array([np.flatnonzero(planes.plane_of == j)[0] for j in range(planes.n)],
                     dtype=np.int64)
    alpha = table.alpha[material_index[first]] if planes.n else np.zeros(0)
    return planes, alpha


def glossy_lobes(engine, origin_local: np.ndarray, suns: np.ndarray, planes: MirrorPlanes,
                 alpha: np.ndarray, dni: np.ndarray | None = None, side: int = LOBE_SIDE):
    """Each sun's glossy highlight in each of ``planes`` seen from one local point, as small
    source samples per sun (hour), packed: a sun's samples first, zeros after.

    Parameters
    ----------
    engine : EmbreeEngine (``intersect``, ``_transmittance``, ``_layer_transmittance``, ``eps``)
    origin_local : (3,) the view point, local coordinates [m]
    suns : (k, 3) unit sun directions (those below the horizon get none)
    planes, alpha : :func:`lobe_planes`
    dni : (k,) direct-normal illuminance, optional: suns without any get none

    Returns
    -------
    directions : (k, m, 3) float64
    omega : (k, m) float64, each sample's solid angle [sr] (0: no sample)
    coefficient : (k, m) float64, each sample's luminance per unit direct-normal illuminance
        [cd/m2 per lx]: the view path's transmittance x the lobe (specular reflectance x
        :func:`~rtvcore.engine.surfaces.specular_lobe`) x the beam transmittance towards the sun
    plane : (k, m) int64, the plane of each sample (-1: no sample)
    """
    suns = np.asarray(suns, dtype=np.float64).reshape(-1, 3)
    k = len(suns)
    o = np.asarray(origin_local, dtype=np.float64).reshape(3)
    lit = suns[:, 2] > 0
    if dni is not None:
        lit &= np.asarray(dni) > 0
    parts_d, parts_w, parts_c, parts_h, parts_q = [], [], [], [], []
    for j in range(planes.n):       # vectorised over the suns and the lobe's directions
        nq, off = planes.normal[j], planes.offset[j]
        side_o = o @ nq - off
        s_n = suns @ nq
        ok = (s_n * side_o > 0) & lit
        half = float(lobe_cone(alpha[j]))
        # only the suns whose lobe cone meets the plane near its triangles' bounding box
        t_hit = np.where(ok, side_o / np.where(ok, s_n, 1.0), 0.0)
        img = reflect_about(suns, nq)
        x = o + t_hit[:, None] * img
        pad = (t_hit * np.tan(min(half * 1.5, 1.4)) + 10 * engine.eps)[:, None]
        ok &= np.all((x >= planes.lo[j] - pad) & (x <= planes.hi[j] + pad), axis=1)
        sel = np.flatnonzero(ok)
        if len(sel) == 0:
            continue
        dirs = cone_grid(img[sel], half, side)
        omega = np.full(len(sel), 2 * np.pi * (1 - np.cos(half)) / side ** 2)
        flat = dirs.reshape(-1, 3)
        n_dir = dirs.shape[1]
        t1, dist = _reach_plane(engine, np.repeat(o[None], len(flat), 0), flat, planes, j,
                                MAX_LAYERS_TO_PLANE)
        hit = np.flatnonzero(t1 > 0)
        if len(hit) == 0:
            continue
        sun_of = np.repeat(sel, n_dir)[hit]
        nf = np.sign(side_o) * nq
        lobe = glossy_sun(flat[hit], suns[sun_of], np.broadcast_to(nf, (len(hit), 3)),
                          np.full(len(hit), alpha[j]), np.full(len(hit), planes.reflectance[j]),
                          np.zeros(len(hit)))
        live = np.flatnonzero(lobe > 0)
        if len(live) == 0:
            continue
        hit, sun_of, lobe = hit[live], sun_of[live], lobe[live]
        p = o + dist[hit, None] * flat[hit] + engine.eps * nf
        t2 = engine._transmittance(p.astype(np.float32),
                                   np.ascontiguousarray(suns[sun_of], dtype=np.float32))
        c = t1[hit] * lobe * t2
        keep = c > 0
        parts_d.append(flat[hit[keep]])
        parts_w.append(np.full(int(keep.sum()), omega[0]))
        parts_c.append(c[keep])
        parts_h.append(sun_of[keep])
        parts_q.append(np.full(int(keep.sum()), j))
    if not parts_h:
        return np.zeros((k, 0, 3)), np.zeros((k, 0)), np.zeros((k, 0)), np.zeros((k, 0), np.int64)
    d, w, c, h, q = (np.concatenate(x) for x in (parts_d, parts_w, parts_c, parts_h, parts_q))
    order = np.argsort(h, kind="stable")
    d, w, c, h, q = d[order], w[order], c[order], h[order], q[order]
    count = np.bincount(h, minlength=k)
    slot = np.arange(len(h)) - np.repeat(np.cumsum(count) - count, count)
    m = int(count.max())
    out_d, out_w, out_c = np.zeros((k, m, 3)), np.zeros((k, m)), np.zeros((k, m))
    out_q = np.full((k, m), -1, dtype=np.int64)
    out_d[h, slot], out_w[h, slot], out_c[h, slot], out_q[h, slot] = d, w, c, q
    return out_d, out_w, out_c, out_q
