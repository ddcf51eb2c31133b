"""Analysis points: LM-83 floor grids, Radiance ``.pts`` files and view points.

The points file (schema ``rtv-points`` version 1) holds, in world
coordinates [m]:

- ``grids/<name>/positions`` (n, 3) float64 and ``normals`` (n, 3) float32,
  attribute ``mode`` (``illuminance`` or ``lightfield``);
- ``views/names`` (v,) str, ``views/positions`` (v, 3) float64,
  ``views/up`` (v, 3) float64, ``views/directions`` (d, 3) float64 unit
  vectors, ``views/direction_view`` (d,) int32 (row of the view each
  direction belongs to) and ``views/direction_names`` (d,) str.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import h5py
import numpy as np

from rtvcore.errors import InputError
from rtvcore.h5store import atomic_h5, open_checked

SCHEMA = "rtv-points"
SCHEMA_VERSION = 1


@dataclass
class Grid:
    """A set of illuminance sensor points.

    Attributes
    ----------
    name : str
    positions : (n, 3) float64, world coordinates [m]
    normals : (n, 3) float32, unit sensor normals
    mode : str
        ``illuminance`` (cosine-weighted sensor coefficients only) or
        ``lightfield`` (a 360-degree lightfield per point).
    """

    name: str
    positions: np.ndarray
    normals: np.ndarray
    mode: str = "illuminance"


@dataclass
class Views:
    """View points, each with one or more view directions.

    Attributes
    ----------
    names : list of str
    positions : (v, 3) float64 [m]
    up : (v, 3) float64, unit up vectors
    directions : (d, 3) float64, unit view directions
    direction_view : (d,) int32, view row of each direction
    direction_names : list of str
    """

    names: list[str] = field(default_factory=list)
    positions: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    up: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    directions: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    direction_view: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int32))
    direction_names: list[str] = field(default_factory=list)


def segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from each 2-D point to the nearest of a set of segments.

    Parameters
    ----------
    points : (n, 2) float64
    a, b : (e, 2) float64, segment end points

    Returns
    -------
    (n,) float64
    """
    ab = b - a
    ap = points[:, None, :] - a[None]
    denom = np.maximum((ab * ab).sum(-1), 1e-300)
    t = np.clip((ap * ab[None]).sum(-1) / denom, 0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    return np.sqrt(((points[:, None, :] - closest) ** 2).sum(-1)).min(axis=1)


def _polygon_edges(poly: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return poly, np.roll(poly, -1, axis=0)


def floor_grid(outline, spacing: float = 0.61, height: float = 0.76, floor_z: float = 0.0,
               margin: float = 0.3, holes=None, name: str = "grid") -> np.ndarray:
    """Grid points over a floor polygon.

    Parameters
    ----------
    outline : (k, 2) array_like
        Floor polygon in plan [m] (convex or concave).
    spacing : float
        Grid spacing [m] (LM-83: 0.61 m = 2 ft).
    height : float
        Height of the work plane above the floor [m] (LM-83: 0.76 m = 30 in).
    floor_z : float
        Floor level [m].
    margin : float
        Smallest distance between a point and any edge of the outline or a
        hole [m].
    holes : list of (k, 2) array_like, optional
        Areas to leave out (cores, columns).
    name : str
        Name used in error messages.

    Returns
    -------
    (n, 3) float64
        Points, in rows of constant y, increasing x.  The grid is centred on
        the outline's bounding box.
    """
    from matplotlib.path import Path as MplPath
    poly = np.asarray(outline, dtype=np.float64)
    if poly.ndim != 2 or poly.shape[1] != 2 or len(poly) < 3:
        raise InputError(f"grid '{name}': floor outline needs at least 3 [x, y] vertices")
    if spacing <= 0:
        raise InputError(f"grid '{name}': spacing must be > 0, got {spacing}")
    lo, hi = poly.min(0), poly.max(0)
    counts = np.floor((hi - lo) / spacing).astype(int) + 1
    extent = (counts - 1) * spacing
    start = (lo + hi) / 2 - extent / 2
    xs = start[0] + spacing * np.arange(counts[0])
    ys = start[1] + spacing * np.arange(counts[1])
    gx, gy = np.meshgrid(xs, ys)
    xy = np.stack([gx.ravel(), gy.ravel()], axis=1)
    inside = MplPath(poly).contains_points(xy)
    a, b = _polygon_edges(poly)
    edges_a, edges_b = [a], [b]
    for hole in holes or []:
        h = np.asarray(hole, dtype=np.float64)
        if h.ndim != 2 or h.shape[1] != 2 or len(h) < 3:
            raise InputError(f"grid '{name}': each hole needs at least 3 [x, y] vertices")
        inside &= ~MplPath(h).contains_points(xy)
        ha, hb = _polygon_edges(h)
        edges_a.append(ha)
        edges_b.append(hb)
    xy = xy[inside]
    if margin > 0 and len(xy):
        d = segment_distance(xy, np.concatenate(edges_a), np.concatenate(edges_b))
        xy = xy[d >= margin - 1e-9]
    if len(xy) == 0:
        raise InputError(f"grid '{name}' is empty: no point of a {spacing} m grid lies inside "
                         f"the floor outline at least {margin} m from its edges")
    return np.column_stack([xy, np.full(len(xy), floor_z + height)])


def read_pts(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a Radiance points file (``x y z dx dy dz`` per line).

    Returns
    -------
    positions : (n, 3) float64 [m]
    normals : (n, 3) float32, normalised

    Raises
    ------
    InputError
        Naming the file and line of a malformed row, a zero direction, or
        an empty file.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError("points file not found", str(p))
    rows = []
    for lineno, line in enumerate(p.read_text().splitlines(), start=1):
        body = line.split("#", 1)[0].strip()
        if not body:
            continue
        fields = body.split()
        if len(fields) != 6:
            raise InputError(f"expected 6 numbers 'x y z dx dy dz', got {len(fields)} fields",
                             str(p), lineno)
        try:
            vals = [float(x) for x in fields]
        except ValueError:
            raise InputError(f"not a number in '{body}'", str(p), lineno) from None
        if not np.all(np.isfinite(vals)):
            raise InputError("coordinates must be finite", str(p), lineno)
        if np.linalg.norm(vals[3:]) == 0:
            raise InputError("direction (dx dy dz) has zero length", str(p), lineno)
        rows.append(vals)
    if not rows:
        raise InputError("points file has no points", str(p))
    arr = np.array(rows)
    normals = arr[:, 3:] / np.linalg.norm(arr[:, 3:], axis=1, keepdims=True)
    return arr[:, :3], normals.astype(np.float32)


def write_pts(path: str | Path, positions: np.ndarray, normals: np.ndarray) -> None:
    """Write a Radiance points file."""
    np.savetxt(path, np.column_stack([positions, normals]), fmt="%.6f")


@dataclass(frozen=True)
class NamedDirection:
    """A named view direction (config ``views[].directions[]``, ``grids[].directions[]``)."""

    name: str
    direction: tuple[float, float, float]


def named_directions(entries) -> tuple[NamedDirection, ...]:
    """A config list of directions, each ``[dx, dy, dz]`` (named ``d0``, ``d1``, ...) or
    ``{name, direction}``, as :class:`NamedDirection` (the names the outputs use)."""
    out = []
    for j, d in enumerate(entries):
        vec = d["direction"] if isinstance(d, dict) else d
        name = d.get("name", f"d{j}") if isinstance(d, dict) else f"d{j}"
        out.append(NamedDirection(str(name), tuple(float(x) for x in vec)))
    return tuple(out)


@dataclass(frozen=True)
class ViewSpec:
    """A view point (config ``views[]``): eye ``position`` [m], ``up`` and its directions."""

    name: str
    position: tuple[float, float, float]
    directions: tuple[NamedDirection, ...]
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    point_check: str = "error"


@dataclass(frozen=True)
class GridSpec:
    """A grid (config ``grids[]``): a ``floor`` outline in plan (minus ``holes``) filled at
    ``spacing`` [m], ``height`` above ``floor_z``, ``margin`` from the walls, or a ``pts``
    file; ``mode`` ``illuminance`` or ``lightfield``; a lightfield grid's ``shades``
    (``open`` or ``operated``), view directions (``directions``, else ``view_directions``
    horizontal ones) and ``glare_sources`` (None: the study's); the BREEAM space type."""

    name: str
    floor: tuple[tuple[float, float], ...] | None = None
    holes: tuple[tuple[tuple[float, float], ...], ...] | None = None
    pts: str | None = None
    floor_z: float = 0.0
    spacing: float = 0.61
    height: float = 0.76
    margin: float = 0.3
    mode: str = "illuminance"
    shades: str = "open"
    view_directions: int | None = None
    directions: tuple[NamedDirection, ...] | None = None
    glare_sources: str | None = None
    breeam_space_type: str = "office/occupied_spaces"
    point_check: str = "error"


def make_views(specs: Sequence[ViewSpec]) -> Views:
    """Build :class:`Views` from view specs (unit up vectors and directions).

    Raises
    ------
    InputError
        A zero-length up vector or direction, or a direction parallel to the up vector.
    """
    v = Views()
    pos, ups, dirs, dview, dnames = [], [], [], [], []
    for i, spec in enumerate(specs):
        name = spec.name
        up = np.asarray(spec.up, dtype=np.float64)
        if np.linalg.norm(up) == 0:
            raise InputError(f"view '{name}': up vector has zero length")
        up = up / np.linalg.norm(up)
        for j, d in enumerate(spec.directions):
            vec = np.asarray(d.direction, dtype=np.float64)
            norm = np.linalg.norm(vec)
            if norm == 0:
                raise InputError(f"view '{name}' direction {j}: zero length")
            vec = vec / norm
            if abs(vec @ up) > 0.999:
                raise InputError(f"view '{name}' direction {j}: parallel to the up vector")
            dirs.append(vec)
            dview.append(i)
            dnames.append(d.name)
        pos.append(spec.position)
        ups.append(up)
        v.names.append(name)
    if specs:
        v.positions = np.asarray(pos, dtype=np.float64)
        v.up = np.asarray(ups)
        v.directions = np.asarray(dirs)
        v.direction_view = np.asarray(dview, dtype=np.int32)
        v.direction_names = dnames
    return v


def make_grids(specs: Sequence[GridSpec], base: Path | None = None) -> list[Grid]:
    """Build grids from grid specs (``floor`` polygon or ``pts`` file, relative to ``base``)."""
    grids = []
    for spec in specs:
        if spec.pts is not None:
            path = Path(spec.pts)
            if base is not None and not path.is_absolute():
                path = base / path
            pos, nrm = read_pts(path)
        else:
            pos = floor_grid(spec.floor, spec.spacing, spec.height, spec.floor_z, spec.margin,
                             spec.holes, spec.name)
            nrm = np.tile(np.array([0, 0, 1], dtype=np.float32), (len(pos), 1))
        grids.append(Grid(spec.name, pos, nrm, spec.mode))
    return grids


def write_points(path: str | Path, grids: list[Grid], views: Views, attrs: dict | None = None) -> None:
    """Write grids and views atomically (layout in the module docstring)."""
    sdt = h5py.string_dtype()
    with atomic_h5(path, SCHEMA, SCHEMA_VERSION, attrs) as f:
        g = f.create_group("grids")
        for grid in grids:
            gg = g.create_group(grid.name)
            gg.create_dataset("positions", data=grid.positions)
            gg.create_dataset("normals", data=grid.normals.astype(np.float32))
            gg.attrs["mode"] = grid.mode
        vg = f.create_group("views")
        vg.create_dataset("names", data=np.array(views.names, dtype=object), dtype=sdt)
        vg.create_dataset("positions", data=views.positions.reshape(-1, 3))
        vg.create_dataset("up", data=views.up.reshape(-1, 3))
        vg.create_dataset("directions", data=views.directions.reshape(-1, 3))
        vg.create_dataset("direction_view", data=views.direction_view.astype(np.int32))
        vg.create_dataset("direction_names", data=np.array(views.direction_names, dtype=object),
                          dtype=sdt)


def read_points(path: str | Path) -> tuple[list[Grid], Views]:
    """Read a points file written by :func:`write_points`."""
    with open_checked(path, SCHEMA, SCHEMA_VERSION) as f:
        grids = []
        for name, gg in f["grids"].items():
            grids.append(Grid(name, gg["positions"][()], gg["normals"][()],
                              str(gg.attrs["mode"])))
        vg = f["views"]
        views = Views([s.decode() for s in vg["names"][()]], vg["positions"][()], vg["up"][()],
                      vg["directions"][()], vg["direction_view"][()],
                      [s.decode() for s in vg["direction_names"][()]])
    return grids, views
