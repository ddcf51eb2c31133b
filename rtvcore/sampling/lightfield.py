"""The lightfield store: sampled sky and sun lightfields per point, in HDF5.

One file per sampling job (schema ``rtv-lightfield`` version 3)::

    /points/<k>/                      attrs: position (3,) world [m], name
        sky/direction    (n, 3) float32   unit sample directions
        sky/omega        (n,) float32     spherical Voronoi solid angles [sr], sum 4 pi
        sky/coefficients/{data,indices,indptr}  CSR matrix (n, p) of radiance per
                         unit patch luminance (ground first); attrs shape
        sky/level        (n,) int8        sampling level
        suns/index       (s,) int32       representative-sun ids of the point's sun fields
        suns/view_{level,index,value}  (L,) int8, int32, float16/32: every sun's view-layer
                         leaves, sun k's at view_ptr[k]:view_ptr[k + 1], ordered by level and
                         index, the index stored as the step from the previous leaf of the same
                         sun and level (the first of each such run as it is); radiance per unit
                         direct-normal illuminance [1/sr]; attrs base, top (the view layer's
                         level-0 resolution and finest level)
        suns/scatter     (s, 2 r, r) float16  each sun's scattered layer on its uniform grid,
                         rounded to 6 significant bits (steps of at most 1.6 %, unbiased; the
                         layer's own noise per direction is about 100 %, bench_scatter_cell.py)
        suns/cone_{direction,value,omega}  the direct-view cones (if sampled), at cone_ptr
        suns/rays        (s,) int64       rays traced per sun
        sun_skipped      (s,) bool        suns that cannot reach the point (not sampled)
        sun_index        (t,) int32       representative-sun indices sampled here

Root attributes: scene_hash, sky_mf, settings (JSON), seeds, engine.
kd-trees (scipy) are built when loading, never stored.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from scipy import sparse

from rtvcore.errors import InputError
from rtvcore.h5store import atomic_h5, open_checked
from rtvcore.sampling import cellmap
from rtvcore.sampling.cellmap import Leaves
from rtvcore.sampling.fields import SkyField, SunField
from rtvcore.geometry.mapping import sphere_to_square, square_to_sphere

if TYPE_CHECKING:   # scipy.spatial is imported where a tree is built: not every job builds one
    from scipy.spatial import cKDTree

SCHEMA = "rtv-lightfield"
#: 4: the sun layers of view paths leave out the hour lobes of rough planar reflectors
#: (rtvcore.engine.glossy_images), so files of version 3 hold light the glare steps add again
SCHEMA_VERSION = 4
#: mantissa bits kept of the scattered layers' float16 values (of 10)
SCATTER_MANTISSA_BITS = 5


def voronoi_solid_angles(directions: np.ndarray) -> np.ndarray:
    """Solid angle of each direction's spherical Voronoi cell, (n,) float64 summing to 4 pi.

    Directions closer than about 1e-7 rad are merged and share their cell
    equally (the hull of near-duplicates is degenerate); a degenerate set falls
    back to counting nearest probe directions.
    """
    from scipy.spatial import QhullError
    d = np.asarray(directions, dtype=np.float64)
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    if len(d) < 4:
        return np.full(len(d), 4 * np.pi / max(len(d), 1))
    uniq, inverse, counts = np.unique(np.round(d, 7), axis=0, return_inverse=True,
                                      return_counts=True)
    inverse = inverse.ravel()
    uniq = uniq / np.linalg.norm(uniq, axis=1, keepdims=True)
    if len(uniq) < 4:
        return np.full(len(d), 4 * np.pi / len(d))
    try:
        with np.errstate(invalid="ignore", divide="ignore"):   # degenerate sets: checked below
            areas = _hull_voronoi_areas(uniq)
        if not np.all(np.isfinite(areas)) or abs(areas.sum() / (4 * np.pi) - 1) > 1e-6 \
                or areas.min() < 0:
            raise ValueError("inexact Voronoi areas")
    except (ValueError, QhullError):
        areas = _nearest_areas(uniq)
    return areas[inverse] / counts[inverse]


def _signed_triangle_area(a, b, c) -> np.ndarray:
    """Signed solid angle of spherical triangles (Van Oosterom - Strackee), (m,)."""
    num = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = 1 + np.einsum("ij,ij->i", a, b) + np.einsum("ij,ij->i", b, c) + np.einsum("ij,ij->i", c, a)
    return 2 * np.arctan2(num, den)


def _hull_voronoi_areas(d: np.ndarray) -> np.ndarray:
    """Spherical Voronoi cell areas from the convex hull (the spherical Delaunay triangulation).

    Each Delaunay triangle (a, b, c) gives vertex a the part of it nearest to a, the
    quadrilateral (a, mid ab, circumcentre, mid ca), as two signed spherical triangles (an
    obtuse triangle's circumcentre lies outside it; the signs make the sums exact).  Same
    areas as scipy's SphericalVoronoi to 1e-8, in half the time.
    """
    from scipy.spatial import ConvexHull
    s = ConvexHull(d).simplices.copy()
    a, b, c = d[s[:, 0]], d[s[:, 1]], d[s[:, 2]]
    flip = np.einsum("ij,ij->i", np.cross(b - a, c - a), a) < 0
    s[flip, 1], s[flip, 2] = s[flip, 2], s[flip, 1].copy()
    a, b, c = d[s[:, 0]], d[s[:, 1]], d[s[:, 2]]
    o = np.cross(b - a, c - a)
    o /= np.linalg.norm(o, axis=1, keepdims=True)

    def mid(x, y):
        m = x + y
        return m / np.linalg.norm(m, axis=1, keepdims=True)

    mab, mbc, mca = mid(a, b), mid(b, c), mid(c, a)
    w = np.stack([_signed_triangle_area(a, mab, o) + _signed_triangle_area(a, o, mca),
                  _signed_triangle_area(b, mbc, o) + _signed_triangle_area(b, o, mab),
                  _signed_triangle_area(c, mca, o) + _signed_triangle_area(c, o, mbc)], axis=1)
    return np.bincount(s.ravel(), weights=w.ravel(), minlength=len(d))


def _nearest_areas(d: np.ndarray, n: int = 1 << 20) -> np.ndarray:
    """Fallback solid angles for degenerate sample sets: the share of 2^20 stratified
    directions nearest to each sample (error ~ 4 pi / 2^20 sr per cell edge)."""
    from scipy.spatial import cKDTree
    from rtvcore.geometry.mapping import jittered_grid, square_to_sphere
    side = int(np.sqrt(n / 2))
    probe = square_to_sphere(jittered_grid(2 * side, side, np.random.default_rng(0), width=2))
    _, idx = cKDTree(d).query(probe)
    counts = np.bincount(idx, minlength=len(d)).astype(np.float64)
    counts = np.maximum(counts, 1e-3)
    return counts / counts.sum() * 4 * np.pi


@dataclass
class PointLightfield:
    """All sampled data of one point, with kd-trees for look-ups."""

    name: str
    position: np.ndarray
    sky: SkyField
    sky_omega: np.ndarray
    suns: dict[int, SunField] = field(default_factory=dict)
    skipped: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))

    def __post_init__(self):
        self._sky_tree = None
        self._cell_grids: dict = {}       # (base, top) -> finest cells' directions, sky samples
        self._grid_counts: dict = {}      # (base, top) -> finest cells nearest to each sky sample
        self._orphans: dict = {}          # (base, top) -> sky samples without one, their cells
        self._cell_leaf: dict = {}        # (base, top) -> a finest cell -> leaf buffer (-1 unset)
        self._scatter_cells: dict = {}    # r -> the sky samples' cells in a (2 r, r) scattered grid

    @property
    def sky_tree(self) -> cKDTree:
        if self._sky_tree is None:
            from scipy.spatial import cKDTree
            self._sky_tree = cKDTree(self.sky.directions.astype(np.float64))
        return self._sky_tree

    def cell_grid(self, base: int, top: int) -> tuple[np.ndarray, np.ndarray]:
        """Every cell of a sun layer's finest level (:mod:`rtvcore.sampling.cellmap`): its centre's
        direction (c, 3) float64 and the sky sample nearest to it (c,) int64, made once per
        point (every sun of a point shares the grid)."""
        key = (int(base), int(top))
        if key not in self._cell_grids:
            r = cellmap.resolution(base, top)
            d = square_to_sphere(cellmap.cell_centres(np.arange(2 * r * r), base, top))
            near = self.sky_tree.query(d)[1]
            self._cell_grids[key] = (d, near)
            self._grid_counts[key] = np.bincount(near, minlength=len(self.sky_omega))
        return self._cell_grids[key]

    def orphan_cells(self, base: int, top: int) -> tuple[np.ndarray, np.ndarray]:
        """The sky samples finer than a sun layer's finest cells, which no cell is nearest to
        (:meth:`cell_grid`): their indices (o,) int64 and the finest cell holding each (o,)
        int64.  Their Voronoi cells stay whole with them, so :meth:`sun_layer` gives them the
        layer's value at their own direction."""
        key = (int(base), int(top))
        if key not in self._orphans:
            self.cell_grid(base, top)
            orphan = np.flatnonzero(self._grid_counts[key] == 0)
            r = cellmap.resolution(base, top)
            iu, iv = cellmap.cells_at(sphere_to_square(self.sky.directions[orphan].astype(np.float64)),
                                      base, top)
            self._orphans[key] = (orphan, iu * r + iv)
        return self._orphans[key]

    def _orphan_values(self, sf: SunField, cells: np.ndarray, leaf: np.ndarray) -> tuple:
        """The sky samples of :meth:`orphan_cells` that the sun layer ``sf`` covers (its finest
        ``cells`` and their ``leaf``), and its view value there."""
        key = (int(sf.base), int(sf.top))
        orphan, cell = self.orphan_cells(*key)
        if not len(orphan):
            return orphan, np.zeros(0)
        if key not in self._cell_leaf:
            self._cell_leaf[key] = np.full(2 * cellmap.resolution(*key) ** 2, -1, dtype=np.int64)
        buf = self._cell_leaf[key]
        buf[cells] = leaf
        at = buf[cell]
        buf[cells] = -1                     # the buffer back to unset for the next layer
        hit = at >= 0
        return orphan[hit], sf.view.value[at[hit]].astype(np.float64)

    def sun_layer(self, sun: int | None = None, direct: bool = True):
        """The sky samples and one sun's view layer laid over each other as one view sphere.

        The sun's view layer is a set of cells (:mod:`rtvcore.sampling.cellmap`); each of its
        finest cells takes the sky sample nearest to it, and every (view leaf, sky sample)
        pair becomes a piece of the sphere with its own solid angle, taken from that sky
        sample's Voronoi cell; a sky sample finer than those cells, nearest to none of them,
        takes the layer's value at its own direction.  The scattered layer is added at every
        direction from its grid.  Without ``sun`` (or one not sampled): the sky samples alone.

        Returns
        -------
        directions : (n, 3) float64, sky samples first, then the pieces
        omega : (n,) float64 [sr], summing to 4 pi
        sky_index : (n,) int64, the sky sample whose coefficients hold at each direction
        sun_values : (n,) float64, sun radiance per unit DNI [1/sr]
        """
        sky_d = self.sky.directions.astype(np.float64)
        n_sky = len(sky_d)
        omega = self.sky_omega.astype(np.float64)
        if sun is None or sun not in self.suns:
            return sky_d, omega, np.arange(n_sky), np.zeros(n_sky)
        sf = self.suns[sun]
        cells, leaf = cellmap.finest_cells(sf.view, sf.base, sf.top)
        grid_d, grid_near = self.cell_grid(sf.base, sf.top)
        cell_d = grid_d[cells]
        r = sf.scatter.shape[1]
        if r not in self._scatter_cells:
            self._scatter_cells[r] = cellmap.direction_cells(sky_d, r)
        sky_v = sf.scatter.ravel()[self._scatter_cells[r]].astype(np.float64)
        parts_d, parts_om, parts_i, parts_v = [sky_d], [omega], [np.arange(n_sky)], [sky_v]
        if len(cells):
            # sky samples finer than the layer's cells own none of them: the layer's value at
            # their direction (else the layer's light over their solid angle would be lost)
            orphan, value = self._orphan_values(sf, cells, leaf)
            sky_v[orphan] += value
            key = leaf * n_sky + grid_near[cells]
            uniq, inv, count = np.unique(key, return_inverse=True, return_counts=True)
            inv = inv.ravel()
            pd = np.stack([np.bincount(inv, weights=cell_d[:, a]) for a in range(3)], axis=1)
            pd /= np.linalg.norm(pd, axis=1, keepdims=True)
            psky = uniq % n_sky
            # each piece's share of its sky sample's cell, measured on the grid that assigns
            # the cells (a sample's nearest grid cells are its Voronoi cell to within the
            # grid's discretisation): the pieces and what the sample keeps are its Voronoi
            # solid angle split in those shares, so the sphere keeps 4 pi and the layer its
            # area (solid angles taken as grid area and clipped at the sample's cell added
            # 0.3 % to 1.2 % to the sphere, in the bright directions the sampler refines)
            share = count / self._grid_counts[(int(sf.base), int(sf.top))][psky]
            pom = omega[psky] * share
            parts_om[0] = omega * np.maximum(1.0 - np.bincount(psky, weights=share,
                                                               minlength=n_sky), 0.0)
            parts_d.append(pd)
            parts_om.append(pom)
            parts_i.append(psky)
            parts_v.append(sf.view.value[uniq // n_sky].astype(np.float64) + sf.scatter_at(pd))
        if direct and len(sf.cone_values):
            cd = sf.cone_directions.astype(np.float64)
            com = sf.cone_omega.astype(np.float64)
            _, near = self.sky_tree.query(cd)
            parts_om[0], com = _take_from_cells(parts_om[0], near, com)
            parts_d.append(cd)
            parts_om.append(com)
            parts_i.append(near)
            parts_v.append(sf.cone_values.astype(np.float64) + sf.scatter_at(cd))
        return (np.concatenate(parts_d), np.concatenate(parts_om), np.concatenate(parts_i),
                np.concatenate(parts_v))

    def view_sphere(self, sun: int | None = None, direct: bool = True):
        """:meth:`sun_layer` with the sky coefficients of each direction.

        Returns
        -------
        directions : (n, 3) float64
        omega : (n,) float64 [sr]
        coefficients : (n, p) CSR float32, sky coefficients
        sun_values : (n,) float64, sun radiance per unit DNI
        """
        d, omega, idx, values = self.sun_layer(sun, direct)
        return d, omega, self.sky.coefficients[idx], values

    def sky_luminance(self, sky, hours, dtype=np.float64) -> np.ndarray:
        """Luminance of the sky samples at the hours, (n_sky, a) ``dtype`` [cd/m2] (``sky``:
        :class:`rtvcore.sky.annual.AnnualSky`, :meth:`~rtvcore.sky.annual.AnnualSky.sky_product`)."""
        return np.asarray(sky.sky_product(self.sky.coefficients, hours, dtype), dtype=dtype)

    def evaluate(self, sky, hours, sun: int | None = None, direct: bool = True):
        """The view sphere of one sun (:meth:`sun_layer`) and its luminance at the hours:
        the sky part plus, with a sampled ``sun``, its radiance times the hours' DNI.

        Parameters
        ----------
        sky : :class:`rtvcore.sky.annual.AnnualSky`
        hours : (a,) int, rows of the sky
        sun, direct : as :meth:`sun_layer`

        Returns
        -------
        directions : (n, 3) float64
        omega : (n,) float64 [sr]
        luminance : (n, a) float64 [cd/m2]
        """
        d, omega, idx, values = self.sun_layer(sun, direct)
        lum = self.sky_luminance(sky, hours)[idx]
        if sun is not None and sun in self.suns:
            add_sun(lum, values, sky.direct_normal[hours])
        return d, omega, lum


def add_sun(lum: np.ndarray, sun_values: np.ndarray, dni: np.ndarray) -> None:
    """Add a sun's radiance per unit DNI (n,) [1/sr] times the hours' DNI (a,) [lx] to the
    luminance (n, a) [cd/m2], in place."""
    lum += sun_values[:, None] * dni[None, :]


def write_lightfields(path: str | Path, fields: list[PointLightfield], attrs: dict,
                      half: bool = False, with_sky: bool = True) -> None:
    """Write point lightfields atomically (layout in the module docstring).

    ``half``: float16 values; without ``with_sky`` the suns only (a sun job's file, read
    with :func:`read_sun_fields`).
    """
    with atomic_h5(path, SCHEMA, SCHEMA_VERSION, dict(attrs, with_sky=int(with_sky))) as f:
        g = f.create_group("points")
        for k, lf in enumerate(fields):
            pg = g.create_group(str(k))
            pg.attrs["position"] = np.asarray(lf.position, dtype=np.float64)
            pg.attrs["name"] = lf.name
            if with_sky:
                _write_sky(pg, lf, half)
            _write_suns(pg, lf, half)


def _write_sky(pg, lf: PointLightfield, half: bool) -> None:
    sg = pg.create_group("sky")
    sg["direction"] = lf.sky.directions.astype(np.float32)
    sg["omega"] = lf.sky_omega.astype(np.float32)
    csr = sparse.csr_matrix(lf.sky.coefficients)
    cg = sg.create_group("coefficients")
    cg.create_dataset("data", data=csr.data.astype(np.float16 if half else np.float32),
                      compression="gzip", shuffle=True)
    cg.create_dataset("indices", data=csr.indices.astype(np.int16 if csr.shape[1] < 32768 else np.int32),
                      compression="gzip", shuffle=True)
    cg.create_dataset("indptr", data=csr.indptr.astype(np.int64), compression="gzip")
    cg.attrs["shape"] = np.array(csr.shape, dtype=np.int64)
    sg["level"] = lf.sky.level.astype(np.int8)
    sg.attrs["rays"] = lf.sky.rays


def _write_suns(pg, lf: PointLightfield, half: bool) -> None:
    """All suns of a point in a few concatenated datasets (HDF5 objects cost ~2 kB each)."""
    ug = pg.create_group("suns")
    ids = sorted(lf.suns)
    fields = [lf.suns[j] for j in ids]
    order = [np.lexsort((sf.view.index, sf.view.level)) for sf in fields]   # runs compress well
    ptr = np.concatenate([[0], np.cumsum([len(sf.view.value) for sf in fields])]).astype(np.int64)
    cptr = np.concatenate([[0], np.cumsum([len(sf.cone_values) for sf in fields])]).astype(np.int64)

    def cat(get, dtype, width=None):
        parts = [np.asarray(get(sf, o)) for sf, o in zip(fields, order)]
        empty = np.zeros((0,) if width is None else (0, width))
        return (np.concatenate(parts) if parts else empty).astype(dtype)

    gz = {"compression": "gzip", "shuffle": True}
    ug.create_dataset("index", data=np.asarray(ids, dtype=np.int32))
    ug.create_dataset("view_ptr", data=ptr, **gz)
    level = cat(lambda sf, o: sf.view.level[o], np.int8)
    index = cat(lambda sf, o: sf.view.index[o], np.int32)
    ug.create_dataset("view_level", data=level, **gz)
    starts = _run_starts(ptr, level)
    step = index.copy()
    step[1:] -= index[:-1]
    step[starts] = index[starts]
    ug.create_dataset("view_index", data=step, **gz)
    ug.create_dataset("view_value", data=cat(lambda sf, o: sf.view.value[o],
                                             np.float16 if half else np.float32), **gz)
    r = fields[0].scatter.shape[1] if fields else 0
    scatter = np.stack([sf.scatter for sf in fields]) if fields else np.zeros((0, 2 * r, r))
    ug.create_dataset("scatter", data=_round_float16(scatter, SCATTER_MANTISSA_BITS), **gz)
    ug.create_dataset("rays", data=np.asarray([sf.rays for sf in fields], dtype=np.int64))
    ug.create_dataset("cone_ptr", data=cptr)
    ug.create_dataset("cone_direction", data=cat(lambda sf, o: sf.cone_directions, np.float32, 3))
    ug.create_dataset("cone_value", data=cat(lambda sf, o: sf.cone_values, np.float32))
    ug.create_dataset("cone_omega", data=cat(lambda sf, o: sf.cone_omega, np.float32))
    ug.attrs["base"] = int(fields[0].base) if fields else 0
    ug.attrs["top"] = int(fields[0].top) if fields else 0
    if any((sf.base, sf.top) != (fields[0].base, fields[0].top) for sf in fields):
        raise ValueError("the suns of a point were sampled with different view-layer grids")
    pg["sun_skipped"] = np.asarray(lf.skipped, dtype=bool)


def _run_starts(ptr: np.ndarray, level: np.ndarray) -> np.ndarray:
    """Positions (r,) where a run of leaves of one sun and one level begins."""
    start = np.zeros(len(level), dtype=bool)
    start[ptr[:-1][ptr[:-1] < len(level)]] = True
    if len(level):
        start[0] = True
        start[1:] |= level[1:] != level[:-1]
    return np.flatnonzero(start)


def _undo_steps(step: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """The indices from their steps within runs beginning at ``starts`` (r,), (L,) int32."""
    total = np.cumsum(step, dtype=np.int64)
    before = total[starts] - step[starts]          # the running sum just before each run
    first = np.zeros(len(step), dtype=bool)
    first[starts] = True
    run = np.cumsum(first) - 1
    return (total - before[run]).astype(np.int32)


def _round_float16(x: np.ndarray, keep: int) -> np.ndarray:
    """``x`` as float16 rounded to nearest with ``keep`` of the 10 mantissa bits, (same shape)."""
    h = np.asarray(x, dtype=np.float16)
    drop = 10 - keep
    if drop <= 0:
        return h
    bits = h.view(np.uint16)
    sign, mag = bits & np.uint16(0x8000), bits & np.uint16(0x7FFF)
    finite = mag < np.uint16(0x7C00)
    up = ((mag.astype(np.uint32) + (1 << (drop - 1))) >> drop) << drop
    up = np.where(finite & (up < 0x7C00), up, mag).astype(np.uint16)
    return (sign | up).view(np.float16)


def read_lightfields(path: str | Path, scene_hash: str | None = None) -> list[PointLightfield]:
    """Read lightfields, checking schema, shapes and (optionally) the scene they belong to."""
    out = []
    with open_checked(path, SCHEMA, SCHEMA_VERSION) as f:
        _check_scene(f, path, scene_hash)
        if not int(f.attrs.get("with_sky", 1)):
            raise InputError("a sun job's file holds no sky lightfields (read_sun_fields)", str(path))
        for key in sorted(f["points"], key=int):
            pg = f["points"][key]
            d = pg["sky/direction"][()]
            cg = pg["sky/coefficients"]
            shape = tuple(int(x) for x in cg.attrs["shape"])
            coef = sparse.csr_matrix((cg["data"][()].astype(np.float32), cg["indices"][()].astype(np.int32),
                                      cg["indptr"][()]), shape=shape)
            omega = pg["sky/omega"][()]
            if d.ndim != 2 or d.shape[1] != 3 or coef.shape[0] != len(d) or omega.shape != (len(d),):
                raise InputError(f"point {key}: inconsistent sky arrays", str(path))
            sky = SkyField(d, coef, pg["sky/level"][()], int(pg["sky"].attrs.get("rays", 0)))
            out.append(PointLightfield(str(pg.attrs["name"]), pg.attrs["position"], sky, omega,
                                       _read_suns(pg, key, path), pg["sun_skipped"][()]))
    return out


def read_sun_fields(path: str | Path, scene_hash: str | None = None) -> list[tuple[dict, np.ndarray]]:
    """The sun fields of each point of a lightfield file: [(suns {index: SunField}, skipped)]."""
    with open_checked(path, SCHEMA, SCHEMA_VERSION) as f:
        _check_scene(f, path, scene_hash)
        return [(_read_suns(f["points"][key], key, path), f["points"][key]["sun_skipped"][()])
                for key in sorted(f["points"], key=int)]


def _take_from_cells(omega: np.ndarray, owner: np.ndarray, piece: np.ndarray):
    """Pieces of the sphere (a sun layer's cells) that take their solid angles ``piece`` (m,)
    from the cells ``omega`` (n,) [sr] of their ``owner`` (m,) sky samples.

    A sky sample keeps what its pieces leave of its cell; where they would take more, they
    share its cell in proportion, so the sphere keeps 4 pi (the direct-view cones: a few
    pieces about the sun).

    Returns
    -------
    (n,) what each sky sample keeps, (m,) each piece's solid angle [sr]
    """
    taken = np.bincount(owner, weights=piece, minlength=len(omega))
    scale = np.where(taken > omega, omega / np.maximum(taken, 1e-300), 1.0)
    return omega - np.minimum(taken, omega), piece * scale[owner]


def read_merged_lightfields(paths, scene_hash: str | None = None) -> tuple[list[PointLightfield], np.ndarray]:
    """The points of a sky file (``paths[0]``) with the suns of its sun files (``paths[1:]``).

    Returns the lightfields and the number of suns each sun file skipped per point, (n,) int.
    A sun file with another number of points is refused (stale).
    """
    fields = read_lightfields(paths[0], scene_hash)
    skipped = np.zeros(len(fields), dtype=np.int64)
    for p in paths[1:]:
        parts = read_sun_fields(p, scene_hash)
        if len(parts) != len(fields):
            raise InputError(f"holds {len(parts)} points, the sky lightfields {len(fields)} "
                             f"({paths[0]}): a stale file", str(p))
        for k, (lf, (suns, skip)) in enumerate(zip(fields, parts)):
            lf.suns.update(suns)
            skipped[k] += int(np.sum(skip))
    return fields, skipped


def _check_scene(f, path, scene_hash) -> None:
    if scene_hash is not None and f.attrs.get("scene_hash") != scene_hash:
        raise InputError("lightfield was sampled in another scene (scene hash differs); "
                         "resample it", str(path))


def _read_suns(pg, key, path) -> dict:
    ug = pg["suns"]
    ids = ug["index"][()]
    if len(ids) == 0:
        return {}
    ptr, cptr = ug["view_ptr"][()], ug["cone_ptr"][()]
    level, index = ug["view_level"][()], ug["view_index"][()]
    if index.shape == level.shape and len(ptr) and ptr[-1] == len(level):
        index = _undo_steps(index, _run_starts(ptr, level))
    value = ug["view_value"][()].astype(np.float32)
    scatter = ug["scatter"][()].astype(np.float32)
    rays = ug["rays"][()]
    cd, cv, co = ug["cone_direction"][()], ug["cone_value"][()], ug["cone_omega"][()]
    base, top = int(ug.attrs["base"]), int(ug.attrs["top"])
    n = len(ids)
    if (ptr.shape != (n + 1,) or cptr.shape != (n + 1,) or ptr[-1] != len(level)
            or index.shape != level.shape or value.shape != level.shape
            or scatter.ndim != 3 or len(scatter) != n or scatter.shape[1] != 2 * scatter.shape[2]
            or (len(level) and (level.max() > top or level.min() < 0)) or cptr[-1] != len(cv)):
        raise InputError(f"point {key}: inconsistent sun arrays", str(path))
    suns = {}
    for k, j in enumerate(ids.tolist()):
        a, b = ptr[k], ptr[k + 1]
        c, d = cptr[k], cptr[k + 1]
        suns[j] = SunField(Leaves(level[a:b], index[a:b], value[a:b]), scatter[k], base, top,
                           cd[c:d], cv[c:d], co[c:d], int(rays[k]))
    return suns


def make_point_lightfield(name: str, position, sky: SkyField) -> PointLightfield:
    """Wrap a sampled sky field with its Voronoi solid angles."""
    return PointLightfield(name, np.asarray(position, dtype=np.float64), sky,
                           voronoi_solid_angles(sky.directions).astype(np.float32))
