"""Shirley-Chiu square <-> disk <-> hemisphere, and the double square <-> sphere.

The concentric map of Shirley and Chiu (1997) takes the unit square to the
unit disk preserving area (fractional area) and adjacency; lifting the disk
to the hemisphere with z = 1 - r^2 keeps it area preserving (equal-area
solid angle), so uniform samples on the square are uniform directions.  Two
squares side by side (u in [0, 2)) map to the two hemispheres: u < 1 the
upper (+axis) half, u >= 1 the lower.  Lifting with z = sqrt(1 - r^2)
instead gives cosine-weighted directions (Malley's method).

All functions are vectorised; coordinates are float64 arrays.

References
----------
.. [1] P. Shirley, K. Chiu (1997), A low distortion map between disk and
   square, Journal of Graphics Tools 2(3), 45-52.
"""

from __future__ import annotations

import numpy as np

from rtvcore.geometry.frames import axis_frame


def square_to_disk(uv: np.ndarray) -> np.ndarray:
    """Unit square (n, 2) in [0, 1]^2 to the unit disk (n, 2), concentric map."""
    uv = np.asarray(uv, dtype=np.float64)
    a = 2.0 * uv[:, 0] - 1.0
    b = 2.0 * uv[:, 1] - 1.0
    first = np.abs(a) > np.abs(b)
    r = np.where(first, a, b)
    with np.errstate(divide="ignore", invalid="ignore"):
        phi = np.where(first, (np.pi / 4) * (b / a), np.pi / 2 - (np.pi / 4) * (a / b))
    phi = np.where((a == 0) & (b == 0), 0.0, phi)
    return np.stack([r * np.cos(phi), r * np.sin(phi)], axis=1)


def disk_to_square(xy: np.ndarray) -> np.ndarray:
    """Unit disk (n, 2) to the unit square (n, 2), inverse of :func:`square_to_disk`."""
    xy = np.asarray(xy, dtype=np.float64)
    x, y = xy[:, 0], xy[:, 1]
    r = np.hypot(x, y)
    phi = np.arctan2(y, x)
    phi = np.where(phi < -np.pi / 4, phi + 2 * np.pi, phi)
    # four sectors: right, top, left, bottom
    a = np.empty_like(r)
    b = np.empty_like(r)
    s1 = phi < np.pi / 4
    s2 = ~s1 & (phi < 3 * np.pi / 4)
    s3 = ~s1 & ~s2 & (phi < 5 * np.pi / 4)
    s4 = ~(s1 | s2 | s3)
    a[s1], b[s1] = r[s1], phi[s1] * r[s1] / (np.pi / 4)
    b[s2], a[s2] = r[s2], -(phi[s2] - np.pi / 2) * r[s2] / (np.pi / 4)
    a[s3], b[s3] = -r[s3], -(phi[s3] - np.pi) * r[s3] / (np.pi / 4)
    b[s4], a[s4] = -r[s4], (phi[s4] - 3 * np.pi / 2) * r[s4] / (np.pi / 4)
    return np.stack([(a + 1) / 2, (b + 1) / 2], axis=1)


def square_to_hemisphere(uv: np.ndarray, axis=(0, 0, 1)) -> np.ndarray:
    """Unit square to the hemisphere about ``axis`` (equal area), (n, 3) unit vectors."""
    xy = square_to_disk(uv)
    r2 = np.minimum((xy * xy).sum(1), 1.0)
    s = np.sqrt(np.maximum(0.0, 2.0 - r2))
    u, v, w = axis_frame(axis)
    return (xy[:, 0] * s)[:, None] * u + (xy[:, 1] * s)[:, None] * v + (1.0 - r2)[:, None] * w


def hemisphere_to_square(d: np.ndarray, axis=(0, 0, 1)) -> np.ndarray:
    """Inverse of :func:`square_to_hemisphere` for directions with d . axis >= 0."""
    u, v, w = axis_frame(axis)
    d = np.asarray(d, dtype=np.float64)
    z = np.clip(d @ w, 0.0, 1.0)
    r2 = 1.0 - z
    x, y = d @ u, d @ v
    s = np.sqrt(np.maximum(x * x + y * y, 1e-300))
    r = np.sqrt(r2)
    return disk_to_square(np.stack([x / s * r, y / s * r], axis=1))


def square_to_cosine_hemisphere(uv: np.ndarray, axis=(0, 0, 1)) -> np.ndarray:
    """Unit square to cosine-weighted directions about ``axis`` (Malley's method)."""
    xy = square_to_disk(uv)
    r2 = np.minimum((xy * xy).sum(1), 1.0)
    u, v, w = axis_frame(axis)
    return xy[:, 0][:, None] * u + xy[:, 1][:, None] * v + np.sqrt(1.0 - r2)[:, None] * w


def square_to_sphere(uv: np.ndarray, axis=(0, 0, 1)) -> np.ndarray:
    """Double square [0, 2) x [0, 1) to the sphere: u < 1 upper, u >= 1 lower hemisphere.

    The lower square is mirrored (u -> 2 - u) so that the two squares meet
    along u = 1 where the hemispheres meet at the horizon... in the sense of
    adjacency along that edge; the map is area preserving: each square
    covers 2 pi sr.
    """
    uv = np.asarray(uv, dtype=np.float64)
    lower = uv[:, 0] >= 1.0
    local = uv.copy()
    local[lower, 0] = 2.0 - uv[lower, 0]
    d = square_to_hemisphere(np.clip(local, 0.0, 1.0), axis)
    w = axis_frame(axis)[2]
    d[lower] -= 2.0 * (d[lower] @ w)[:, None] * w
    return d


def sphere_to_square(d: np.ndarray, axis=(0, 0, 1)) -> np.ndarray:
    """Inverse of :func:`square_to_sphere`, (n, 2) with u in [0, 2)."""
    d = np.asarray(d, dtype=np.float64)
    w = axis_frame(axis)[2]
    lower = d @ w < 0
    m = d.copy()
    m[lower] -= 2.0 * (m[lower] @ w)[:, None] * w
    uv = hemisphere_to_square(m, axis)
    uv[lower, 0] = 2.0 - uv[lower, 0]
    uv[lower, 0] = np.minimum(uv[lower, 0], np.nextafter(2.0, 0))
    uv[~lower, 0] = np.minimum(uv[~lower, 0], np.nextafter(1.0, 0))
    return uv


def jittered_grid(nu: int, nv: int, rng: np.random.Generator, width: float = 1.0,
                  count: int = 1) -> np.ndarray:
    """One random point in each cell of an nu x nv grid over [0, width) x [0, 1), (nu nv, 2);
    ``count`` independent grids one after the other, (count nu nv, 2)."""
    iu, iv = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    n = count * nu * nv
    uv = np.stack([(np.tile(iu.ravel(), count) + rng.random(n)) / nu * width,
                   (np.tile(iv.ravel(), count) + rng.random(n)) / nv], axis=1)
    return uv


def square_to_cone(uv: np.ndarray, axis, half_angle: float) -> np.ndarray:
    """Unit square to directions within ``half_angle`` [rad] of ``axis``, equal area.

    cos(theta) = 1 - r^2 (1 - cos(half_angle)) with r and the azimuth from the
    concentric disk map.
    """
    xy = square_to_disk(uv)
    r2 = np.minimum((xy * xy).sum(1), 1.0)
    cos_t = 1.0 - r2 * (1.0 - np.cos(half_angle))
    sin_t = np.sqrt(np.maximum(0.0, 1.0 - cos_t * cos_t))
    r = np.sqrt(np.maximum(r2, 1e-300))
    u, v, w = axis_frame(axis)
    return ((xy[:, 0] / r * sin_t)[:, None] * u + (xy[:, 1] / r * sin_t)[:, None] * v
            + cos_t[:, None] * w)


def cone_grid(axes: np.ndarray, half: np.ndarray, side: int) -> np.ndarray:
    """A ``side`` x ``side`` equal-area grid of directions over cones about unit ``axes``
    (k, 3) of half angles ``half`` (k,) [rad], (k, side^2, 3) float64 (the sun's disc, a glossy
    lobe's cone)."""
    from rtvcore.geometry.frames import orthonormal_basis
    axes = np.asarray(axes, dtype=np.float64).reshape(-1, 3)
    half = np.broadcast_to(np.asarray(half, dtype=np.float64), (len(axes),))
    g = (np.arange(side) + 0.5) / side
    uv = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    z = np.array([0.0, 0.0, 1.0])
    out = np.empty((len(axes), len(uv), 3))
    for h in np.unique(half):   # one grid per cone size
        rows = np.flatnonzero(half == h)
        local = square_to_cone(uv, z, float(h))
        u, v = orthonormal_basis(axes[rows])
        out[rows] = (local[None, :, :1] * u[:, None] + local[None, :, 1:2] * v[:, None]
                     + local[None, :, 2:] * axes[rows][:, None])
    return out
