"""The lightfield store: sampled sky and sun lightfields per point, in HDF5.

One file per sampling job (schema ``rtv-lightfield`` version 1)::

    /points/<k>/                      attrs: position (3,) world [m], name
        sky/direction    (n, 3) float32   unit sample directions
        sky/omega        (n,) float32     spherical Voronoi solid angles [sr], sum 4 pi
        sky/coefficients/{data,indices,indptr}  CSR matrix (n, p) of radiance per
                         unit patch luminance (ground first); attrs shape
        sky/level        (n,) int8        sampling level
        suns/<j>/direction (m, 3) float32
        suns/<j>/value     (m,) float32   radiance per unit direct-normal illuminance
        suns/<j>/kind      (m,) int8      0 reflected / scattered, 1 direct-view cone
        sun_skipped      (s,) bool        suns that cannot reach the point (not sampled)
        sun_index        (t,) int32       representative-sun indices sampled here

Root attributes: scene_hash, sky_mf, settings (JSON), seeds, engine.
kd-trees (scipy) are built when loading, never stored.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import sparse
from scipy.spatial import ConvexHull, QhullError, cKDTree

from .errors import InputError
from .h5store import atomic_h5, open_checked
from .sampling import KIND_DIRECT, SkyField, SunField

SCHEMA = "rtv-lightfield"
SCHEMA_VERSION = 1


def voronoi_solid_angles(directions: np.ndarray) -> np.ndarray:
    """Solid angle of each direction's spherical Voronoi cell, (n,) float64 summing to 4 pi.

    Directions closer than about 1e-7 rad are merged and share their cell
    equally (the hull of near-duplicates is degenerate); a degenerate set falls
    back to counting nearest probe directions.
    """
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
    from .mapping import jittered_grid, square_to_sphere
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

    @property
    def sky_tree(self) -> cKDTree:
        if self._sky_tree is None:
            self._sky_tree = cKDTree(self.sky.directions.astype(np.float64))
        return self._sky_tree

    def sky_luminance(self, directions: np.ndarray, sky_vector: np.ndarray) -> np.ndarray:
        """Luminance of the sky component along directions (nearest sample), (n,) float64."""
        _, i = self.sky_tree.query(np.asarray(directions, dtype=np.float64))
        return self.sky.coefficients[i] @ np.asarray(sky_vector, dtype=np.float64)

    def view_sphere(self, sun: int | None = None, direct: bool = True):
        """Sky and sun samples merged into one view sphere (without ``direct``: the sun's
        reflected samples only, its direct-view cone left out).

        Returns
        -------
        directions : (n, 3) float64
        omega : (n,) float64, Voronoi solid angles of the union [sr]
        coefficients : (n, p) CSR float32, sky coefficients (nearest sky sample)
        sun_values : (n,) float64, sun radiance per unit DNI (nearest reflected sample plus
            nearest direct-view sample inside the view cone); zeros without ``sun``
        """
        sky_d = self.sky.directions.astype(np.float64)
        if sun is None or sun not in self.suns:
            return sky_d, self.sky_omega.astype(np.float64), self.sky.coefficients, np.zeros(len(sky_d))
        sf = self.suns[sun]
        if not direct:
            keep = sf.kind != KIND_DIRECT
            sf = SunField(sf.directions[keep], sf.values[keep], sf.kind[keep], sf.rays)
        sun_d = sf.directions.astype(np.float64)
        d = np.concatenate([sky_d, sun_d])
        omega = voronoi_solid_angles(d)
        _, ci = self.sky_tree.query(sun_d)
        coef = sparse.vstack([self.sky.coefficients, self.sky.coefficients[ci]], format="csr")
        values = np.zeros(len(d))
        refl = sf.kind != KIND_DIRECT
        if refl.any():
            _, ri = cKDTree(sun_d[refl]).query(d)
            values += sf.values[refl][ri]
        direct = ~refl
        if direct.any():
            cone_d = sun_d[direct]
            axis = cone_d.mean(0)
            axis /= np.linalg.norm(axis)
            cone_cos = float((cone_d @ axis).min())
            inside = d @ axis >= cone_cos
            _, di = cKDTree(cone_d).query(d[inside])
            values[inside] += sf.values[direct][di]
        return d, omega, coef, values


def write_lightfields(path: str | Path, fields: list[PointLightfield], attrs: dict,
                      half: bool = False) -> None:
    """Write point lightfields atomically (layout in the module docstring)."""
    with atomic_h5(path, SCHEMA, SCHEMA_VERSION, attrs) as f:
        g = f.create_group("points")
        for k, lf in enumerate(fields):
            pg = g.create_group(str(k))
            pg.attrs["position"] = np.asarray(lf.position, dtype=np.float64)
            pg.attrs["name"] = lf.name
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
            ug = pg.create_group("suns")
            for j, sf in lf.suns.items():
                jg = ug.create_group(str(j))
                jg["direction"] = sf.directions.astype(np.float32)
                jg["value"] = sf.values.astype(np.float32)
                jg["kind"] = sf.kind.astype(np.int8)
                jg.attrs["rays"] = sf.rays
            pg["sun_skipped"] = np.asarray(lf.skipped, dtype=bool)


def read_lightfields(path: str | Path, scene_hash: str | None = None) -> list[PointLightfield]:
    """Read lightfields, checking schema, shapes and (optionally) the scene they belong to."""
    out = []
    with open_checked(path, SCHEMA, SCHEMA_VERSION) as f:
        if scene_hash is not None and f.attrs.get("scene_hash") != scene_hash:
            raise InputError("lightfield was sampled in another scene (scene hash differs); "
                             "resample it", str(path))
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
            suns = {}
            for j, jg in pg["suns"].items():
                sd, sv, sk = jg["direction"][()], jg["value"][()], jg["kind"][()]
                if sd.shape != (len(sv), 3) or sk.shape != sv.shape:
                    raise InputError(f"point {key} sun {j}: inconsistent arrays", str(path))
                suns[int(j)] = SunField(sd, sv, sk, int(jg.attrs.get("rays", 0)))
            out.append(PointLightfield(str(pg.attrs["name"]), pg.attrs["position"], sky, omega, suns,
                                       pg["sun_skipped"][()]))
    return out


def make_point_lightfield(name: str, position, sky: SkyField) -> PointLightfield:
    """Wrap a sampled sky field with its Voronoi solid angles."""
    return PointLightfield(name, np.asarray(position, dtype=np.float64), sky,
                           voronoi_solid_angles(sky.directions).astype(np.float32))
