"""Quadtree cells of the double square: the partition an adaptive sampler draws.

The wavelet sampler (:mod:`rtvcore.sampling.wavelet_sampler`) draws one sample per
cell of a level's grid; the double square ``[0, 2) x [0, 1)`` maps to the
sphere with equal area (:func:`rtvcore.geometry.mapping.square_to_sphere`), so every
cell of a level has the same solid angle, ``4 pi / (2 r^2)`` at resolution
``r``.  A sample stands for its own cell except where finer samples were
drawn inside it: painting the samples' cells from the coarsest level to the
finest gives that partition exactly, as a raster of sample ids at the finest
resolution.

Level ``l`` of a sampler with start resolution ``base`` has ``r_l = base 2^l``
cells along v and ``2 r_l`` along u; a cell's flat index is ``iu r_l + iv``.
A raster of values can be stored compactly as its non-zero *leaves*: the
largest cells (merging equal 2 x 2 blocks up to level 0) over which the
value is constant.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtvcore.geometry.mapping import sphere_to_square

WIDTH = 2  # the double square (full sphere)


def resolution(base: int, level: int) -> int:
    """Cells along v at ``level`` (twice as many along u)."""
    return int(base) * 2 ** int(level)


def cell_omega(base: int, level) -> np.ndarray:
    """Solid angle of one cell at ``level`` [sr] (float or array like ``level``)."""
    r = int(base) * np.power(2.0, np.asarray(level, dtype=np.float64))
    return 4 * np.pi / (WIDTH * r * r)


def cells_at(uv: np.ndarray, base: int, level: int) -> tuple[np.ndarray, np.ndarray]:
    """(iu, iv) of the level-``level`` cells holding square positions ``uv`` (n, 2)."""
    r = resolution(base, level)
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    iu = np.clip(np.floor(uv[:, 0] * r).astype(np.int64), 0, WIDTH * r - 1)
    iv = np.clip(np.floor(uv[:, 1] * r).astype(np.int64), 0, r - 1)
    return iu, iv


def direction_cells(directions: np.ndarray, r: int) -> np.ndarray:
    """Flat indices (n,) of the cells of a (2 r, r) grid holding directions (n, 3)."""
    iu, iv = cells_at(sphere_to_square(np.asarray(directions, dtype=np.float64)), r, 0)
    return iu * r + iv


def paint(uv: np.ndarray, level: np.ndarray, base: int, at_level: int) -> np.ndarray:
    """Raster (2 r, r) at ``at_level`` of the sample owning each cell (-1: none).

    Samples are painted from the coarsest level up (each over its whole cell;
    a sample finer than ``at_level`` paints the cell holding it), so a finer
    sample takes its cell from the coarser one around it.

    Parameters
    ----------
    uv : (n, 2) float64, sample positions in the double square
    level : (n,) int, the level each sample's cell belongs to
    base : int, level-0 resolution
    at_level : int
    """
    return paint_many(uv, level, np.zeros(len(level), dtype=np.int64), 1, base, at_level)[0]


def paint_many(uv: np.ndarray, level: np.ndarray, which: np.ndarray, count: int, base: int,
               at_level: int) -> np.ndarray:
    """:func:`paint` of ``count`` sample sets at once, (count, 2 r, r): sample i belongs to
    raster ``which[i]`` and is numbered i (its index in ``uv``) there."""
    level = np.minimum(np.asarray(level, dtype=np.int64), at_level)
    which = np.asarray(which, dtype=np.int64)
    img = np.full((count, WIDTH * base, base), -1, dtype=np.int64)
    for k in range(at_level + 1):
        if k:
            img = np.repeat(np.repeat(img, 2, axis=1), 2, axis=2)
        sel = np.flatnonzero(level == k)
        if len(sel):
            iu, iv = cells_at(uv[sel], base, k)
            img[which[sel], iu, iv] = sel
    return img


@dataclass
class Leaves:
    """Non-zero constant cells of a raster (see the module docstring).

    Attributes
    ----------
    level : (m,) int8, the cell's level
    index : (m,) int32, flat cell index at that level
    value : (m,) float32
    """

    level: np.ndarray
    index: np.ndarray
    value: np.ndarray

    @classmethod
    def empty(cls) -> "Leaves":
        return cls(np.zeros(0, np.int8), np.zeros(0, np.int32), np.zeros(0, np.float32))


def encode(values: np.ndarray, base: int) -> Leaves:
    """The non-zero leaves of a raster of values (2 r, r) at resolution ``r = base 2^L``."""
    return encode_many(np.asarray(values)[None], base)[0]


def encode_many(values: np.ndarray, base: int) -> list[Leaves]:
    """:func:`encode` of a stack of rasters (k, 2 r, r), one :class:`Leaves` each.

    Works on the non-zero cells only: a parent is a uniform cell when its four children are
    uniform, non-zero and equal; the children of any other parent are its leaves.  Leaves
    are ordered from the finest level down, each level in the raster order of its parents
    and then the child's position in the parent.  Each level handles only the non-zero
    cells left (sorted by parent and child), not the whole rasters.
    """
    val = np.asarray(values, dtype=np.float32)
    count, nu, nv = val.shape
    top = int(round(np.log2(nv / base)))
    flat = np.flatnonzero(val != 0)         # one flat pass (n-D np.nonzero is far slower)
    v = val.ravel()[flat]
    s, cell = np.divmod(flat, nu * nv)
    iu, iv = np.divmod(cell, nv)
    which, levels, index, value = [], [], [], []
    for lev in range(top, 0, -1):
        pu, pv = nu // 2, nv // 2
        parent = (s * pu + (iu >> 1)) * pv + (iv >> 1)
        order = np.argsort(parent * 4 + (iu & 1) * 2 + (iv & 1), kind="stable")
        s, iu, iv, v, parent = s[order], iu[order], iv[order], v[order], parent[order]
        start = np.flatnonzero(np.r_[True, parent[1:] != parent[:-1]]) if len(parent) else parent
        size = np.diff(np.r_[start, len(parent)])
        first = np.repeat(v[start], size)
        differs = np.add.reduceat((v != first).astype(np.int64), start) if len(start) else size
        whole = (size == 4) & (differs == 0)
        leaf = ~np.repeat(whole, size)
        which.append(s[leaf])
        levels.append(np.full(int(leaf.sum()), lev, np.int8))
        index.append((iu[leaf] * nv + iv[leaf]).astype(np.int32))
        value.append(v[leaf])
        keep = start[whole]
        s, iu, iv, v = s[keep], iu[keep] >> 1, iv[keep] >> 1, v[keep]
        nu, nv = pu, pv
    order = np.argsort((s * nu + iu) * nv + iv, kind="stable")
    which.append(s[order])
    levels.append(np.zeros(len(order), np.int8))
    index.append((iu[order] * nv + iv[order]).astype(np.int32))
    value.append(v[order])
    which = np.concatenate(which)
    order = np.argsort(which, kind="stable")
    cuts = np.cumsum(np.bincount(which, minlength=count))[:-1]
    parts = [np.split(np.concatenate(x)[order], cuts) for x in (levels, index, value)]
    return [Leaves(lv, ix, vl) for lv, ix, vl in zip(*parts)]


def finest_cells(leaves: Leaves, base: int, top: int) -> tuple[np.ndarray, np.ndarray]:
    """The finest-level cells the leaves cover.

    Returns
    -------
    cells : (c,) int64, flat cell indices at level ``top``
    leaf : (c,) int64, the leaf covering each
    """
    out_c, out_l = [], []
    r_top = resolution(base, top)
    for lev in np.unique(leaves.level):
        sel = np.flatnonzero(leaves.level == lev)
        r = resolution(base, int(lev))
        f = 2 ** (top - int(lev))
        iu, iv = leaves.index[sel] // r, leaves.index[sel] % r
        du, dv = np.meshgrid(np.arange(f), np.arange(f), indexing="ij")
        cu = (iu[:, None] * f + du.ravel()[None]).ravel()
        cv = (iv[:, None] * f + dv.ravel()[None]).ravel()
        out_c.append(cu.astype(np.int64) * r_top + cv)
        out_l.append(np.repeat(sel, f * f))
    if not out_c:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    return np.concatenate(out_c), np.concatenate(out_l)


def cell_centres(cells: np.ndarray, base: int, level: int) -> np.ndarray:
    """Square positions (c, 2) of the centres of flat cell indices at ``level``."""
    r = resolution(base, level)
    cells = np.asarray(cells, dtype=np.int64)
    return np.stack([(cells // r + 0.5) / r, (cells % r + 0.5) / r], axis=1)


def lookup(leaves: Leaves, base: int, top: int, uv: np.ndarray) -> np.ndarray:
    """Value of the leaf holding each square position (0 outside every leaf), (n,) float64."""
    img = np.zeros(WIDTH * resolution(base, top) * resolution(base, top), dtype=np.float64)
    cells, leaf = finest_cells(leaves, base, top)
    img[cells] = leaves.value[leaf]
    iu, iv = cells_at(uv, base, top)
    return img[iu * resolution(base, top) + iv]
