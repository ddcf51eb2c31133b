"""Analysis points that sit inside geometry, on a surface, or under the floor.

Each point is probed with 64 rays: 32 lines (the three axes and 29 spread
over the upper hemisphere) in both of their directions.

A point is *on a surface* when the nearest hit is closer than ``tolerance``.

A point whose probe rays mostly hit *front* faces is in a room (or outside):
Radiance models whose rooms face their occupants pass at once.  A point
whose probe rays mostly hit *back* faces is either inside a closed object
(desk, column, the solid of a wall, below a floor) or inside a room whose
surfaces face *out*, the way ``genbox mat room 5 10 3`` builds it.  Radiance
renders both orientations alike, so the two are told apart by where the
point lies, not by the normals alone:

* the **winding number** along the upward probe rays: following a ray out
  to the sky, every surface it crosses counts +1 when the ray leaves
  through the back (the normal points along the ray) and -1 when it enters
  through the front.  Inside one outward-facing shell (a ``genbox`` room)
  the count is 1; below the floor of an inward-facing room, or in a desk of
  such a room, the count is 0 (the ray leaves the desk, then enters the
  room's ceiling from the front); in a desk inside an outward-facing room it
  is 2.  The most common count over the rays that hit something is taken, so
  an open surface crossed by a few rays (a partition, an overhang) does not
  decide; the lower hemisphere is left out because open ground planes lie
  there.
* with a count of 1 the shell is a room unless it is **thin and closed to
  light**: an opaque free-standing object (a wall box, a column) has no
  window, so no probe ray reaches the sky or a transmitting surface, and
  its shortest chord through the point between back faces that face
  opposite ways (across it; a chord cutting a room's corner ends on faces
  at an angle) is below :data:`MIN_ROOM_SIZE`.
* with any other count the shell is an object in a room (or the point is
  below a floor), unless it is a **room in a room**: closed around the
  point (every probe hits), glazed (a probe meets a transmitting surface)
  and at least :data:`MIN_ROOM_SIZE` thick, like a meeting box with a glass
  front built as an outward ``genbox``.  A windowless box inside a room (a
  core, a cupboard) is refused.

Windows and openings are looked for with :data:`LIGHT_PROBES` more rays (a
far window covers a small share of the sphere).  Known limit: a surface that
coincides with another (the top of a floor-to-ceiling core on the ceiling of
an outward-facing room) is crossed once, not twice; near such faces a
windowless box 1 m or more across in an outward-facing room counts as a
windowless room, and its points pass.

A point the check flags gets an error (or, with ``point_check: warn``, a
warning) that names the grid, the point and why, instead of a silent zero.
"""

from __future__ import annotations

import sys

import numpy as np

from rtvcore.errors import InputError

#: a shell of outward-facing surfaces thinner than this [m] through the point,
#: seen with no window, is a closed object; a thicker one (or one with a window) is a room
MIN_ROOM_SIZE = 1.0
#: the two ends of a thickness chord face opposite ways: their normals' dot product is below -this
OPPOSITE_COS = 0.7
#: surfaces followed along a winding-number ray before it counts as undecided
MAX_CROSSINGS = 256
#: rays per point that look for a window, an opening or the sky (only for points that see back faces)
LIGHT_PROBES = 1024
#: what ``point_check`` may be set to
POINT_CHECK_MODES = ("error", "warn", "off")


def _probe_lines(n_hemi: int = 29) -> np.ndarray:
    """Unit line directions: the 3 axes, then ``n_hemi`` spread over z > 0 (Fibonacci).

    The Fibonacci set is turned by an irrational angle so that no probe runs
    along the edges or diagonals of axis-aligned boxes.
    """
    i = np.arange(n_hemi) + 0.5
    z = 1.0 - i / n_hemi                       # uniform in z over (0, 1): uniform on the hemisphere
    phi = i * np.pi * (3.0 - np.sqrt(5.0)) + 0.37
    r = np.sqrt(1.0 - z * z)
    fib = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)
    return np.vstack([np.eye(3), fib])


_LINES = _probe_lines()
#: probe directions: the lines, then their opposites (row i + len(_LINES) is -row i)
_DIRS = np.vstack([_LINES, -_LINES])
#: the probes used for the winding number (z >= 0)
_UP = np.flatnonzero(_DIRS[:, 2] >= 0)


def _transmitting(engine) -> np.ndarray:
    """(materials,) bool: light passes the material (glass, trans with transmission, illum)."""
    return np.array([m.transmits for m in engine.scene.materials] + [False], dtype=bool)


def _fibonacci_sphere(n: int) -> np.ndarray:
    """``n`` unit directions spread evenly over the sphere, turned off the axes."""
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    phi = i * np.pi * (3.0 - np.sqrt(5.0)) + 0.37
    r = np.sqrt(1.0 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


#: directions that look for windows, openings and the sky
_LIGHT_DIRS = _fibonacci_sphere(LIGHT_PROBES)


def _light(engine, pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each point: does a ray reach the sky or a transmitting surface first; does none escape.

    Returns
    -------
    sees_light, enclosed : (n,) bool
    """
    n, k = len(pos), len(_LIGHT_DIRS)
    _, tri = engine.intersect(np.repeat(pos, k, axis=0), np.tile(_LIGHT_DIRS, (n, 1)))
    tri = tri.reshape(n, k)
    through = _transmitting(engine)[np.where(tri >= 0, engine.scene.material_index[np.maximum(tri, 0)], -1)]
    return (through | (tri < 0)).any(1), (tri >= 0).all(1)


def _winding(engine, pos: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """Signed crossings from each ``pos`` along each of ``dirs`` out to the sky.

    Parameters
    ----------
    pos : (n, 3) float64, world coordinates
    dirs : (k, 3) float64, unit directions

    Returns
    -------
    (n, k) int64
        +1 per surface left through its back, -1 per surface entered through
        its front; ``MAX_CROSSINGS + 1`` where the ray did not reach the sky.
    """
    n, k = len(pos), len(dirs)
    o = np.repeat(engine.scene.to_local(pos), k, axis=0)
    d = np.tile(dirs, (n, 1))
    w = np.zeros(n * k, dtype=np.int64)
    alive = np.arange(n * k)
    for _ in range(MAX_CROSSINGS):
        if len(alive) == 0:
            break
        dist, tri = engine.intersect(o[alive], d[alive], local=True)
        hit = tri >= 0
        alive, dist, tri = alive[hit], dist[hit], tri[hit]
        w[alive] += np.where((engine.normals[tri].astype(np.float64) * d[alive]).sum(1) > 0, 1, -1)
        o[alive] += dist[:, None] * d[alive]
    w[alive] = MAX_CROSSINGS + 1
    return w.reshape(n, k)


def probe_points(engine, positions: np.ndarray, tolerance: float = 1e-3, details: bool = False):
    """Classify points as inside closed geometry, on a surface, or clear.

    Parameters
    ----------
    engine : EmbreeEngine
        Anything with ``intersect``, ``normals``, ``eps`` and ``scene``.
    positions : (n, 3) array_like
        World coordinates [m].
    tolerance : float
        Closer than this to a surface [m] is *on* it.
    details : bool
        Also return a dict of per-point diagnostics: ``backs`` (fraction of
        hits on back faces), ``winding`` (most common count, see the module
        docstring; 0 where not needed), ``thickness`` (the shortest chord
        through the point between back faces that face opposite ways [m],
        inf if none), ``light``
        (a probe reached the sky or a transmitting surface), ``outward_room``
        (mostly back faces, but inside a room whose surfaces face out) and
        ``dark`` (such a room in which no probe found a window, an opening or
        the sky).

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
    light = _transmitting(engine)[np.where(hit, engine.scene.material_index[np.maximum(tri, 0)], -1)]
    light |= ~hit
    dist = np.where(hit, dist - engine.eps, np.inf).reshape(n, k)
    hit, back, light = hit.reshape(n, k), back.reshape(n, k), light.reshape(n, k)
    hits, backs = hit.sum(1), back.sum(1)
    mostly_back = (hits > 0) & (backs > hits / 2)
    nearest = dist.min(1)

    # thickness: the shortest chord through the point between two back faces that face opposite
    # ways (across a wall, a column, a desk); a chord that cuts a room's corner ends on faces at
    # an angle and does not count
    m = len(_LINES)
    nrm = engine.normals[np.maximum(tri, 0)].astype(np.float64).reshape(n, k, 3)
    opposite = (nrm[:, :m] * nrm[:, m:]).sum(2) < -OPPOSITE_COS
    pair_back = back[:, :m] & back[:, m:] & opposite
    thickness = np.where(pair_back, dist[:, :m] + dist[:, m:], np.inf).min(1)
    winding = np.zeros(n, dtype=np.int64)
    cand = np.flatnonzero(mostly_back)
    if len(cand):
        w = _winding(engine, pos[cand], _DIRS[_UP])
        valid = hit[cand][:, _UP] & (w <= MAX_CROSSINGS)  # rays that met a surface and left
        shifted = np.where(valid, w + MAX_CROSSINGS, 2 * MAX_CROSSINGS + 1)
        counts = np.zeros((len(cand), 2 * MAX_CROSSINGS + 2), dtype=np.int64)
        np.add.at(counts, (np.repeat(np.arange(len(cand)), shifted.shape[1]), shifted.ravel()), 1)
        counts[:, -1] = 0
        winding[cand] = np.where(counts.any(1), counts.argmax(1) - MAX_CROSSINGS, 0)
    # light: a window, an opening or the sky, looked for with many more rays (a window far off
    # covers a small share of the sphere); enclosed: no ray leaves straight to the sky
    sees_light = light.any(1)
    enclosed = hit.all(1)
    if len(cand):
        ls, le = _light(engine, pos[cand])
        sees_light[cand] |= ls
        enclosed[cand] &= le
    big = thickness >= MIN_ROOM_SIZE
    glazed = sees_light & enclosed   # a room in a room shows its glazing and lets no ray out
    outward_room = mostly_back & np.where(winding == 1, sees_light | big, glazed & big)
    inside = mostly_back & ~outward_room
    on_surface = nearest < tolerance
    if details:
        info = {"backs": np.where(hits > 0, backs / np.maximum(hits, 1), 0.0), "winding": winding,
                "thickness": thickness, "light": sees_light, "outward_room": outward_room,
                "dark": outward_room & ~sees_light}
        return inside, on_surface, nearest, info
    return inside, on_surface, nearest


def _why(i: int, inside, nearest, info) -> str:
    if not inside[i]:
        return f"on a surface ({nearest[i] * 1000:.2f} mm away)"
    w, t = int(info["winding"][i]), info["thickness"][i]
    if w >= 2:
        return f"inside geometry (inside a closed object within a room whose surfaces face out; " \
               f"crossing count {w}; a glazed room-in-room {MIN_ROOM_SIZE} m or more across passes)"
    if w == 1:
        return f"inside geometry (inside a closed object {t:.2f} m thick with no window; rooms " \
               f"whose surfaces face out pass when thicker than {MIN_ROOM_SIZE} m or lit)"
    return "inside geometry (most probe rays hit back faces: inside a closed object, a wall " \
           f"or below a floor; a glazed room-in-room {MIN_ROOM_SIZE} m or more across passes)"


def check_points(engine, positions: np.ndarray, name: str, tolerance: float = 1e-3,
                 mode: str = "error") -> np.ndarray:
    """Refuse (or warn about) the points of ``name`` that are inside geometry or on a surface.

    Parameters
    ----------
    engine : EmbreeEngine
    positions : (n, 3) array_like
        World coordinates [m].
    name : str
        What the points are, for the message (``"grid open_office"``).
    tolerance : float
        Closer than this to a surface [m] is *on* it.
    mode : {'error', 'warn', 'off'} or False
        ``error`` raises, ``warn`` prints the same message to stderr as a
        warning and keeps the points, ``off`` (or False, what YAML makes
        of a bare ``off``) checks nothing.

    Returns
    -------
    (b,) int64
        Indices of the flagged points (empty with ``off``).

    Raises
    ------
    InputError
        With ``mode='error'``: names ``name``, up to 10 points with their
        coordinates and why each is blocked; or an unknown ``mode``.
    """
    if mode is False:  # YAML 1.1 reads a bare ``off`` as false
        mode = "off"
    if mode not in POINT_CHECK_MODES:
        raise InputError(f"'{name}': point_check '{mode}' is not allowed; allowed: "
                         f"{', '.join(POINT_CHECK_MODES)}")
    if mode == "off":
        return np.zeros(0, dtype=np.int64)
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    inside, on_surface, nearest, info = probe_points(engine, positions, tolerance, details=True)
    bad = np.flatnonzero(inside | on_surface)
    if len(bad):
        lines = [f"point {i} at ({positions[i][0]:.3f}, {positions[i][1]:.3f}, "
                 f"{positions[i][2]:.3f}): {_why(i, inside, nearest, info)}" for i in bad[:10]]
        more = f" and {len(bad) - 10} more" if len(bad) > 10 else ""
        msg = (f"'{name}': {len(bad)} analysis points are blocked: " + "; ".join(lines) + more
               + ". Move them, or leave the object out of the grid with 'holes'")
        if mode == "error":
            raise InputError(msg + ", or set point_check: warn (or off) for this grid if the "
                             "check is wrong.")
        print(f"rtv: warning: {msg}; kept because point_check is 'warn'.", file=sys.stderr)
    return bad
