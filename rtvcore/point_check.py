"""Analysis points that sit inside geometry, on a surface, or under the floor.

A point is probed with 26 rays (the directions of a cube's faces, edges and
corners).  It is *inside* closed geometry (a desk, a wall, below the floor)
when more than half of the rays that hit something hit a back face (the
surface's front normal points away from the point) — open rooms have their
surfaces facing the occupant; it is *on a surface* when the nearest hit is
closer than ``tolerance``.  Radiance surfaces are two-sided for light, so
this relies on the scene's normals facing the rooms, as Radiance models are
built; a point the check flags gets an error that names the grid, the point
and why, instead of a silent zero.
"""

from __future__ import annotations

import itertools

import numpy as np

from .errors import InputError

_DIRS = np.array([d for d in itertools.product((-1, 0, 1), repeat=3) if any(d)], dtype=np.float64)
_DIRS /= np.linalg.norm(_DIRS, axis=1, keepdims=True)


def probe_points(engine, positions: np.ndarray, tolerance: float = 1e-3):
    """Classify points.

    Returns
    -------
    inside : (n,) bool
    on_surface : (n,) bool
    nearest : (n,) float64, distance to the nearest surface along the probes [m]
    """
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    n, k = len(pos), len(_DIRS)
    o = np.repeat(pos, k, axis=0)
    d = np.tile(_DIRS, (n, 1))
    dist, tri = engine.intersect(o - engine.eps * d, d)  # start just behind: a surface at the point counts
    hit = tri >= 0
    back = np.zeros(len(tri), dtype=bool)
    back[hit] = (engine.normals[tri[hit]].astype(np.float64) * d[hit]).sum(1) > 0
    hits = hit.reshape(n, k).sum(1)
    backs = back.reshape(n, k).sum(1)
    inside = (hits > 0) & (backs > hits / 2)
    nearest = np.where(hit, dist - engine.eps, np.inf).reshape(n, k).min(1)
    return inside, nearest < tolerance, nearest


def check_points(engine, positions: np.ndarray, name: str, tolerance: float = 1e-3) -> None:
    """Raise InputError naming the points of ``name`` that are inside geometry or on a surface."""
    inside, on_surface, nearest = probe_points(engine, positions, tolerance)
    bad = np.flatnonzero(inside | on_surface)
    if len(bad):
        lines = [f"point {i} at ({positions[i][0]:.3f}, {positions[i][1]:.3f}, {positions[i][2]:.3f}): "
                 + ("inside geometry (most probe rays hit back faces)" if inside[i] else
                    f"on a surface ({nearest[i] * 1000:.2f} mm away)") for i in bad[:10]]
        more = f" and {len(bad) - 10} more" if len(bad) > 10 else ""
        raise InputError(f"'{name}': {len(bad)} analysis points are blocked: " + "; ".join(lines)
                         + more + ". Move them, or leave the object out of the grid with 'holes'.")
