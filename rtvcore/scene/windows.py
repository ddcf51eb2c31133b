"""The windows of a window group as the scene holds them: each glazing surface's plane, width
and height, and the reference point EN 17037's exposure to sunlight is assessed at."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtvcore.errors import InputError
from rtvcore.scene.model import Scene

#: the reference point lies this far inside the glazing's inner face [m]
INSIDE_OFFSET = 0.01
#: EN 17037 exposure to sunlight: the reference point is at least this high above the floor
#: and above the sill [m]
REFERENCE_ABOVE_FLOOR, REFERENCE_ABOVE_SILL = 1.2, 0.3


@dataclass(frozen=True)
class Window:
    """One glazing surface of a window group.

    Attributes
    ----------
    group, surface : the group's name and the surface's (its Radiance identifier)
    centre : (3,) float64, the middle of its width and height [m]
    inward : (3,) float64, unit normal pointing into the room
    width, sill, head : its horizontal extent, its lowest and highest z [m]
    reference : (3,) float64, the point at the middle of its width, ``max(sill + 0.3, floor +
        1.2)`` high (at most its head), :data:`INSIDE_OFFSET` inside the glazing [m]
    note : why the reference point is not where EN 17037 puts it ('' when it is)
    """

    group: str
    surface: str
    centre: np.ndarray
    inward: np.ndarray
    width: float
    sill: float
    head: float
    reference: np.ndarray
    note: str = ""


def group_windows(scene: Scene, group: str, modifiers, inside: np.ndarray,
                  floor_z: float = 0.0) -> list[Window]:
    """The vertical glazing surfaces of a window group (whose modifier is in ``modifiers``),
    each with its EN 17037 reference point.

    ``inside``: (3,) a point in the room the group lights (its grid's points' mean): the side of
    each window it lies on is the room's.  Glazing tilted more than 45 deg from vertical (roof
    lights) is left out: the assessment is of windows.

    Raises
    ------
    InputError
        The group has no vertical glazing surface.
    """
    mods = set(modifiers)
    out = []
    for s, name in enumerate(scene.surfaces):
        if scene.surface_modifier[s] not in mods:
            continue
        tris = np.flatnonzero(scene.surface_index == s)
        if len(tris) == 0:
            continue
        v = scene.vertices[scene.triangles[tris]].reshape(-1, 3).astype(np.float64) + scene.origin
        n = scene.normals[tris].astype(np.float64).mean(axis=0)
        n /= np.linalg.norm(n)
        if abs(n[2]) > np.sqrt(0.5):
            continue
        centre_all = v.mean(axis=0)
        inward = n if np.dot(np.asarray(inside) - centre_all, n) > 0 else -n
        across = np.cross([0.0, 0.0, 1.0], inward)
        across /= np.linalg.norm(across)
        u = v @ across
        sill, head = float(v[:, 2].min()), float(v[:, 2].max())
        z = max(sill + REFERENCE_ABOVE_SILL, floor_z + REFERENCE_ABOVE_FLOOR)
        note = ""
        if z > head:
            z, note = head - INSIDE_OFFSET, (f"the window's head ({head:.2f} m) is below "
                                             f"{z:.2f} m: the point is at its head")
        mid_u = 0.5 * (u.min() + u.max())
        on_plane = centre_all + across * (mid_u - centre_all @ across)
        centre = np.array([on_plane[0], on_plane[1], 0.5 * (sill + head)])
        ref = np.array([on_plane[0], on_plane[1], z]) + INSIDE_OFFSET * inward
        out.append(Window(group, name, centre, inward, float(u.max() - u.min()), sill, head, ref,
                          note))
    if not out:
        raise InputError(f"window group '{group}' has no vertical glazing surface (modifiers "
                         f"{', '.join(sorted(mods))}): EN 17037 exposure to sunlight is assessed "
                         "at windows")
    return out
