"""Triangulation of Radiance surfaces.

Polygons (convex, concave, and with holes joined by seams as Radiance models
have them) are triangulated with mapbox-earcut in the polygon's own plane;
the triangles keep the polygon's orientation (right-hand rule on the vertex
order gives the front side, as in Radiance).  Spheres, cones, cylinders and
rings are tessellated so that no point of the true surface lies further than
``tolerance`` metres from the triangles.
"""

from __future__ import annotations

import math

import mapbox_earcut
import numpy as np

from rtvcore.errors import InputError
from rtvcore.geometry.frames import axis_frame
from rtvcore.scene.radfile import Primitive

SURFACE_TYPES = ("polygon", "sphere", "bubble", "cone", "cup", "cylinder", "tube", "ring")
#: the surface types whose triangles only approximate a curved surface
CURVED_TYPES = ("sphere", "bubble", "cone", "cup", "cylinder", "tube")


def newell_normal(verts: np.ndarray) -> np.ndarray:
    """Area-weighted normal of a closed polygon (Newell's method).

    Parameters
    ----------
    verts : (n, 3) float64

    Returns
    -------
    (3,) float64
        Normal whose length is twice the polygon's (signed) area.
    """
    nxt = np.roll(verts, -1, axis=0)
    return np.cross(verts, nxt).sum(axis=0)


def _plane_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """In-plane unit vectors (u, v) (3,) of a plane with ``normal``: :func:`rtvcore.geometry.frames.axis_frame`
    with ``helper_first`` (this module's convention, u = helper x normal, kept so that the
    meshes and the scene hash stay the same)."""
    u, v, _ = axis_frame(normal, helper_first=True)
    return u, v


def triangle_areas(verts: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Areas of triangles.

    Parameters
    ----------
    verts : (n, 3) float
    tris : (m, 3) int

    Returns
    -------
    (m,) float64, square metres
    """
    v = verts.astype(np.float64)
    a, b, c = v[tris[:, 0]], v[tris[:, 1]], v[tris[:, 2]]
    return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)


def triangulate_polygon(verts: np.ndarray, where: str = "polygon") -> np.ndarray:
    """Triangulate one planar polygon.

    Parameters
    ----------
    verts : (n, 3) float64
        Vertices in order; holes may be joined to the outline by seams
        (the seam edge appears twice, in opposite directions).
    where : str
        Name for error messages.

    Returns
    -------
    (m, 3) int64
        Triangles indexing ``verts``, oriented like the polygon.  A zero-area
        polygon gives a triangle fan of zero-area triangles, which the scene
        compiler drops and counts as degenerate.
    """
    if len(verts) < 3:
        raise InputError(f"{where}: a polygon needs at least 3 vertices, got {len(verts)}")
    normal = newell_normal(verts)
    area = 0.5 * np.linalg.norm(normal)
    scale = float(np.ptp(verts, axis=0).max())
    if area <= 1e-12 * max(scale, 1e-9) ** 2:
        k = np.arange(1, len(verts) - 1)
        return np.stack([np.zeros_like(k), k, k + 1], axis=1)
    if len(verts) == 3:
        return np.array([[0, 1, 2]], dtype=np.int64)
    u, v = _plane_basis(normal)
    rel = verts - verts.mean(axis=0)
    xy = np.stack([rel @ u, rel @ v], axis=1)
    tris = mapbox_earcut.triangulate_float64(xy, np.array([len(xy)], dtype=np.uint32))
    tris = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    if len(tris) == 0:
        return tris
    a, b, c = verts[tris[:, 0]], verts[tris[:, 1]], verts[tris[:, 2]]
    flip = (np.cross(b - a, c - a) @ normal) < 0
    tris[flip] = tris[flip][:, [0, 2, 1]]
    got = triangle_areas(verts, tris).sum()
    if abs(got - area) > 1e-6 * area + 1e-9:
        raise InputError(f"{where}: polygon could not be triangulated consistently "
                         f"(self-intersecting or not planar: triangles cover {got:.6g} m2, "
                         f"polygon area {area:.6g} m2)")
    return tris


def circle_segments(radius: float, tolerance: float, minimum: int = 6,
                    maximum: int = 1024) -> int:
    """Number of chords for a circle so that the sagitta is at most ``tolerance``."""
    if radius <= tolerance:
        return minimum
    half = math.acos(1.0 - tolerance / radius)
    return int(min(maximum, max(minimum, math.ceil(math.pi / half))))


def _sphere(center, radius, tolerance, inward):
    # a cell's triangles span the cell diagonal: their sagitta is about twice a
    # chord's, so the chords are made for half the tolerance
    n_lon = circle_segments(radius, tolerance / 2)
    n_lat = max(3, n_lon // 2)
    theta = np.linspace(0, np.pi, n_lat + 1)[:, None]
    phi = np.linspace(0, 2 * np.pi, n_lon, endpoint=False)[None, :]
    pts = np.stack(np.broadcast_arrays(np.sin(theta) * np.cos(phi),
                                       np.sin(theta) * np.sin(phi), np.cos(theta)), axis=-1)
    verts = center + radius * pts.reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n_lat), np.arange(n_lon), indexing="ij")
    a = i * n_lon + j
    b = i * n_lon + (j + 1) % n_lon
    c = a + n_lon
    d = b + n_lon
    upper = np.stack([a, c, b], axis=-1)[1:].reshape(-1, 3)    # skip the north pole row
    lower = np.stack([b, c, d], axis=-1)[:-1].reshape(-1, 3)   # skip the south pole row
    tris = np.concatenate([upper, lower]).astype(np.int64)
    if inward:
        tris = tris[:, [0, 2, 1]]
    return verts, tris


def _cone(p0, p1, r0, r1, tolerance, inward):
    axis = p1 - p0
    length = np.linalg.norm(axis)
    if length == 0:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    u, v = _plane_basis(axis / length)
    n = circle_segments(max(r0, r1), tolerance)
    phi = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v
    verts = np.concatenate([p0 + r0 * ring, p1 + r1 * ring])
    j = np.arange(n)
    jn = (j + 1) % n
    t1 = np.stack([j, jn, n + j], axis=1)
    t2 = np.stack([jn, n + jn, n + j], axis=1)
    tris = np.concatenate([t1, t2])
    if r0 == 0:
        tris = t2
    elif r1 == 0:
        tris = t1
    if inward:
        tris = tris[:, [0, 2, 1]]
    return verts, tris


def _ring(center, normal, r0, r1, tolerance):
    nl = np.linalg.norm(normal)
    if nl == 0:
        raise InputError("ring normal has zero length")
    w = normal / nl
    u, v = _plane_basis(w)
    n = circle_segments(r1, tolerance)
    phi = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v
    j = np.arange(n)
    jn = (j + 1) % n
    if r0 <= 0:
        verts = np.concatenate([center[None], center + r1 * ring])
        tris = np.stack([np.zeros(n, dtype=np.int64), 1 + j, 1 + jn], axis=1)
    else:
        verts = np.concatenate([center + r0 * ring, center + r1 * ring])
        tris = np.concatenate([np.stack([j, n + j, n + jn], 1), np.stack([j, n + jn, jn], 1)])
    return verts, tris


def tessellate(prim: Primitive, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Triangles for one surface primitive.

    Parameters
    ----------
    prim : Primitive
        A primitive whose type is in :data:`SURFACE_TYPES`.
    tolerance : float
        Largest distance [m] between a curved surface and its triangles.

    Returns
    -------
    verts : (n, 3) float64
    tris : (m, 3) int64

    Raises
    ------
    InputError
        Wrong argument count or invalid values (file and line named).
    """
    r = np.asarray(prim.rargs, dtype=np.float64)
    t = prim.ptype
    need = {"sphere": 4, "bubble": 4, "cone": 8, "cup": 8, "cylinder": 7, "tube": 7,
            "ring": 8}
    try:
        if not np.all(np.isfinite(r)):
            raise InputError(f"{t} '{prim.ident}': arguments must be finite numbers")
        if t == "polygon":
            if len(r) < 9 or len(r) % 3:
                raise InputError(f"polygon '{prim.ident}' needs 3n real arguments (n >= 3), "
                                 f"got {len(r)}")
            verts = r.reshape(-1, 3)
            return verts, triangulate_polygon(verts, f"polygon '{prim.ident}'")
        if len(r) != need[t]:
            raise InputError(f"{t} '{prim.ident}' needs {need[t]} real arguments, got {len(r)}")
        if t in ("sphere", "bubble"):
            if r[3] <= 0:
                raise InputError(f"{t} '{prim.ident}': radius must be > 0, got {r[3]}")
            return _sphere(r[:3], r[3], tolerance, inward=(t == "bubble"))
        if t in ("cone", "cup"):
            if r[6] < 0 or r[7] < 0 or (r[6] == 0 and r[7] == 0):
                raise InputError(f"{t} '{prim.ident}': radii must be >= 0 and not both 0")
            return _cone(r[:3], r[3:6], r[6], r[7], tolerance, inward=(t == "cup"))
        if t in ("cylinder", "tube"):
            if r[6] <= 0:
                raise InputError(f"{t} '{prim.ident}': radius must be > 0, got {r[6]}")
            return _cone(r[:3], r[3:6], r[6], r[6], tolerance, inward=(t == "tube"))
        if t == "ring":
            if r[6] < 0 or r[7] <= r[6]:
                raise InputError(f"ring '{prim.ident}': need 0 <= inner radius < outer radius, "
                                 f"got {r[6]} and {r[7]}")
            return _ring(r[:3], r[3:6], r[6], r[7], tolerance)
    except InputError as exc:
        if exc.path is None:
            raise InputError(exc.reason, prim.path, prim.line) from None
        raise
    raise InputError(f"'{t}' is not a surface type", prim.path, prim.line)
