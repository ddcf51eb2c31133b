"""Apertures: the straight-through transmitting triangles a path can see the sky through.

Most daylight inside a building reaches a wall or a desk through a window.
A path that leaves a diffuse surface in a cosine-weighted direction finds
the window only as often as the window's projected solid angle allows, so
the interreflected sky is noisy.  The Embree engine therefore also samples a
point on an aperture (next-event estimation towards the sky through glass)
and combines both estimates by multiple importance sampling (balance
heuristic, Veach 1997).  This module holds the sampling distribution: the
aperture triangles, uniform by area.

An aperture is any triangle whose lobes let light through undeflected:
``glass``, and opaque kinds with specular transmission (``trans`` with
``tspec``).  Diffuse transmitters (skylight diffusers, closed shades) are
not apertures: light through them is scattered, and the path tracer's
diffuse transmission lobe samples it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .surfaces import KIND_GLASS


@dataclass
class Apertures:
    """Area-uniform sampling of the aperture triangles of a compiled scene.

    Attributes
    ----------
    mask : (t,) bool
        Per scene triangle: is it an aperture.
    area : float
        Total aperture area [m2]; 0 when the scene has none.
    """

    mask: np.ndarray
    area: float
    _tri: np.ndarray        # (m,) triangle ids
    _cdf: np.ndarray        # (m,) cumulative area share, last 1
    _v0: np.ndarray         # (m, 3) local coordinates [m]
    _e1: np.ndarray
    _e2: np.ndarray

    @classmethod
    def from_lobes(cls, corners: np.ndarray, kind: np.ndarray, ts: np.ndarray) -> "Apertures":
        """Apertures from triangle corners (t, 3, 3) and per-triangle lobe kind and ``ts`` (t,)."""
        mask = (kind == KIND_GLASS) | ((kind == 0) & (ts > 0))
        tri = np.flatnonzero(mask)
        v = corners[tri].astype(np.float64)
        e1, e2 = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
        a = 0.5 * np.linalg.norm(np.cross(e1, e2), axis=1)
        total = float(a.sum())
        cdf = np.cumsum(a) / total if total > 0 else np.zeros(0)
        return cls(mask, total, tri, cdf, v[:, 0], e1, e2)

    @property
    def n(self) -> int:
        """Number of aperture triangles."""
        return len(self._tri)

    def sample(self, m: int, rng: np.random.Generator) -> np.ndarray:
        """``m`` points uniform over the aperture area, (m, 3) float64 local coordinates."""
        j = np.minimum(np.searchsorted(self._cdf, rng.random(m), side="right"), self.n - 1)
        u, v = rng.random(m), rng.random(m)
        flip = u + v > 1
        u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
        return self._v0[j] + u[:, None] * self._e1[j] + v[:, None] * self._e2[j]

    def density(self, distance: np.ndarray, cos_at_aperture: np.ndarray) -> np.ndarray:
        """Solid-angle density of :meth:`sample` seen from ``distance`` [m] away at an
        incidence ``cos_at_aperture`` on the aperture, (n,) [1/sr]."""
        return distance ** 2 / (self.area * np.maximum(np.abs(cos_at_aperture), 1e-9))
