"""Local frames: unit vectors perpendicular to an axis, the one home of both constructions.

Two conventions are in use and stay distinct, because the directions and meshes
built on them are stored (lightfield sample directions, tessellated scene
meshes and so the scene hash):

- :func:`orthonormal_basis`: many axes at once, branchless (Duff et al. 2017),
  for the engine's per-path sampling; (u, v, n) is right-handed.
- :func:`axis_frame`: one axis, from a helper axis (x, or y when the axis is
  within about 26 deg of x): u = axis x helper / |.|, v = axis x u, so (u, v, axis) is
  right-handed; the mappings about an axis (:mod:`rtvcore.geometry.mapping`) use it so, the
  tessellation (:mod:`rtvcore.scene.tessellate`) with ``helper_first`` (u = helper x axis: the
  same frame turned 180 deg about the axis, u and v negated).

For the same axis the two constructions give different (u, v): only the
axis they share.
"""

from __future__ import annotations

import numpy as np


def orthonormal_basis(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors (m, 3) perpendicular to unit vectors ``n`` (m, 3) and to each other.

    Branchless construction of Duff et al. (2017), "Building an orthonormal
    basis, revisited", JCGT 6(1); the dtype of ``n`` is kept.
    """
    x, y, z = n[:, 0], n[:, 1], n[:, 2]
    sign = np.where(z >= 0, 1.0, -1.0).astype(n.dtype)
    a = -1.0 / (sign + z)
    b = x * y * a
    u = np.stack([1.0 + sign * x * x * a, sign * b, -sign * x], axis=1)
    v = np.stack([b, sign + y * y * a, -y], axis=1)
    return u, v


def axis_frame(axis, helper_first: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Right-handed frame (u, v, w) about one axis (3,), each (3,) float64 unit, w the
    normalised axis: u = w x helper / |.| (``helper_first``: helper x w, the frame turned
    180 deg about w), v = w x u; the helper axis is x, or y when w is near x."""
    axis = np.asarray(axis, dtype=np.float64)
    axis = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.array([0, 1.0, 0])
    u = np.cross(helper, axis) if helper_first else np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    return u, v, axis
