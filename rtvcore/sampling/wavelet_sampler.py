"""Wavelet-guided adaptive sampling over a (double) square (paper section 2.1).

Sampling walks the levels of a multi-level wavelet decomposition from the
coarsest: level 0 samples every cell of a jittered ``start_resolution`` grid;
at each next level (twice the resolution) the current samples are spread to
that level's grid (nearest sample in the square), a one-level Haar transform
of that estimate gives the detail coefficients, their magnitude
(taken on the grid and on the grid shifted by one cell) divided by
``threshold x mean`` is the probability of drawing a new jittered sample in
each cell, and the drawn cells are evaluated.  ``threshold`` is the accuracy
setting: smaller means more samples.  Everything is vectorised per level and
deterministic for a seed.

The domain is the unit square (``width = 1``: hemisphere or view cone) or the
double square (``width = 2``: the full sphere).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

import numpy as np
from scipy import sparse

from rtvcore.sampling import cellmap
from rtvcore.sampling.settings import SamplerSettings

if TYPE_CHECKING:   # scipy.spatial is imported where a tree is built: not every job builds one
    from scipy.spatial import cKDTree

#: samplers whose estimate images are stacked in one array (:func:`wavelet_sample_many`)
STACK = 2


@dataclass
class Samples:
    """Result of adaptive sampling.

    Attributes
    ----------
    uv : (n, 2) float64, sample positions in the square
    values : (n, k) float32 array or CSR matrix, what ``evaluate`` returned
    guide : (n,) float64, the scalar that drove the sampling
    level : (n,) int8, level each sample was drawn at
    """

    uv: np.ndarray
    values: np.ndarray
    guide: np.ndarray
    level: np.ndarray


def _grid_cells(nu: int, nv: int) -> np.ndarray:
    iu, iv = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    return np.stack([iu.ravel(), iv.ravel()], axis=1)


def _haar_detail(img: np.ndarray) -> np.ndarray:
    """Summed magnitude of the one-level Haar details (horizontal, vertical, diagonal) of
    each 2 x 2 block, spread back to the block's cells (as ``pywt.dwt2(img, "haar")``), for
    images (..., nu, nv)."""
    nu, nv = img.shape[-2:]
    a, b = img[..., 0:nu - 1:2, 0:nv - 1:2], img[..., 0:nu - 1:2, 1::2]
    c, d = img[..., 1::2, 0:nv - 1:2], img[..., 1::2, 1::2]
    det = 0.5 * (np.abs(a + b - c - d) + np.abs(a - b + c - d) + np.abs(a - b - c + d))
    return np.repeat(np.repeat(det, 2, axis=-2), 2, axis=-1)[..., :nu, :nv]


def detail_probability(estimate: np.ndarray, threshold: float) -> np.ndarray:
    """Probability of refining each cell of an estimate image (nu, nv), or of each of a stack
    of images (k, nu, nv).

    The one-level Haar details (horizontal, vertical, diagonal) of the image
    measure the variation inside each 2 x 2 block; their summed magnitude is
    spread back to the block's cells.  The transform is taken twice, on the
    image and on the image shifted by one cell, so that a step between two
    blocks is seen as well as one inside a block.  Divided by ``threshold``
    times the image mean and clipped to [0, 1].
    """
    e = np.asarray(estimate)
    e = e if e.dtype == np.float32 else e.astype(np.float64)      # float32 images stay float32
    nu, nv = e.shape[-2:]
    if nu % 2 or nv % 2:
        det = _haar_detail(e)
        shifted = _haar_detail(np.roll(e, (-1, -1), axis=(-2, -1)))
        det = np.maximum(det, np.roll(shifted, (1, 1), axis=(-2, -1)))
    else:                                   # the same at block resolution, no full-size copies
        block = _block_detail(e)
        shifted = _block_detail(np.roll(e, (-1, -1), axis=(-2, -1)))
        # cell (2p + r, 2q + s) lies in block (p, q) and in shifted block (p - 1 + r, q - 1 + s)
        det = np.empty(e.shape[:-2] + (nu // 2, 2, nv // 2, 2), dtype=e.dtype)
        for r in (0, 1):
            sr = shifted if r else np.roll(shifted, 1, axis=-2)
            for c in (0, 1):
                det[..., :, r, :, c] = np.maximum(block, sr if c else np.roll(sr, 1, axis=-1))
        det = det.reshape(e.shape)
    scale = np.maximum(np.abs(e).mean(axis=(-2, -1), keepdims=True), 1e-30)
    det /= threshold * scale
    return np.clip(det, 0.0, 1.0, out=det)


def _block_detail(img: np.ndarray) -> np.ndarray:
    """:func:`_haar_detail` per 2 x 2 block of images (..., nu, nv) of even size, (..., nu/2, nv/2)."""
    a, b = img[..., 0::2, 0::2], img[..., 0::2, 1::2]
    c, d = img[..., 1::2, 0::2], img[..., 1::2, 1::2]
    return 0.5 * (np.abs(a + b - c - d) + np.abs(a - b + c - d) + np.abs(a - b - c + d))


def wavelet_sample(evaluate: Callable[[np.ndarray], np.ndarray],
                   guide: Callable[[np.ndarray], np.ndarray],
                   settings: SamplerSettings, width: int = 2,
                   extra_uv: np.ndarray | None = None, estimate: str = "nearest",
                   first: np.ndarray | None = None) -> Samples:
    """Adaptively sample a function over the (double) square.

    Parameters
    ----------
    evaluate : callable
        ``(uv (m, 2), level) -> values (m, k)``, e.g. sky coefficients along the
        mapped directions (the level lets coarse samples, which stand for large
        solid angles, be rendered with more paths).
    guide : callable
        ``values (m, k) -> (m,)`` the scalar whose detail drives the sampling.
    settings : SamplerSettings
    width : int
        1 for the unit square, 2 for the double square.
    extra_uv : (e, 2) float, optional
        Positions sampled in addition at level 0 (e.g. a specular search); they stand
        for finest-level cells (their ``level`` in the result is the finest).
    estimate : {"nearest", "cells"}
        How a level's estimate image is made from the samples so far: the nearest
        sample to each cell centre, or (double square only) each sample's own cell
        painted from the coarsest level up (:func:`rtvcore.sampling.cellmap.paint`), the
        partition the samples then stand for.
    first : (c, k) values, optional
        ``evaluate`` at the level-0 grid (:func:`level0_uv`, without ``extra_uv``), computed
        beforehand (e.g. for many suns on one set of paths).
    """
    return wavelet_sample_many(lambda which, asks: [evaluate(uv, lev) for uv, lev in asks], guide,
                               settings, 1, width, [extra_uv], estimate,
                               None if first is None else [first])[0]


def wavelet_sample_many(evaluate_all: Callable[[list, list], list],
                        guide: Callable[[np.ndarray], np.ndarray], settings: SamplerSettings,
                        count: int, width: int = 2, extra_uv: list | None = None,
                        estimate: str = "nearest", first: list | None = None,
                        owners: bool = False):
    """``count`` samplers of :func:`wavelet_sample` run together, level by level.

    Each sampler draws its own random numbers (its result is what :func:`wavelet_sample`
    gives for it alone); a level's estimate images and refinement probabilities are made as
    one stack, and ``evaluate_all(which, asks)`` gets the indices of the samplers that
    refine at a level and their (uv (m_i, 2), level) requests, returning their values in
    the same order (e.g. the rays of many suns' view layers traced as one batch).
    ``extra_uv`` and ``first``: one entry (or None) per sampler, as for :func:`wavelet_sample`.
    With ``estimate="cells"`` each sampler's painted cells are carried from level to level
    (:class:`_Painter`); ``owners`` then also returns them at the finest level: a list of
    ``count`` (2 r, r) int32 rasters of the sample owning each cell
    (:func:`rtvcore.sampling.cellmap.paint` of the result).
    """
    rngs = [np.random.default_rng(settings.seed) for _ in range(count)]
    uvs = [_level0(settings, width, rng) for rng in rngs]
    n0 = len(uvs[0])
    extra_uv = extra_uv or [None] * count
    first = first or [None] * count
    for j, e in enumerate(extra_uv):
        if e is not None and len(e):
            uvs[j] = np.concatenate([uvs[j], np.asarray(e, dtype=np.float64)])
    # level 0: every sampler's grid (or only the extra positions, with ``first``)
    ask = [j for j in range(count) if first[j] is None or len(uvs[j]) > n0]
    got = dict(zip(ask, evaluate_all(ask, [(uvs[j] if first[j] is None else uvs[j][n0:], 0)
                                          for j in ask]))) if ask else {}
    all_uv, all_v, all_g, all_l = [], [], [], []
    for j in range(count):
        if first[j] is None:
            values = _as_values(got[j])
        else:
            values = _as_values(first[j])
            if len(values) != n0:
                raise ValueError(f"first: {len(values)} values for a level-0 grid of {n0} cells")
            if j in got:
                extra = _as_values(got[j])
                values = sparse.vstack([values, extra], format="csr") if sparse.issparse(values) \
                    else np.concatenate([values, extra])
        level = np.zeros(len(uvs[j]), dtype=np.int8)
        level[n0:] = settings.levels - 1
        all_uv.append([uvs[j]])
        all_v.append([values])
        all_g.append([np.asarray(guide(values), dtype=np.float64).ravel()])
        all_l.append([level])
    active = list(range(count))
    top = settings.levels - 1
    painter = _Painter(uvs, n0, settings.start_resolution, top) if estimate == "cells" else None
    for lev in range(1, settings.levels):
        if not active:
            break
        res = settings.resolution(lev)
        asks, who = [], []
        for g0 in range(0, len(active), STACK):         # stacks small enough to stay in cache
            group = active[g0:g0 + STACK]
            if painter is not None:
                images = np.stack([np.concatenate(all_g[j]).astype(np.float32)[painter.estimate(j, lev)]
                                   for j in group])
            else:
                images = _nearest_estimates([np.concatenate(all_uv[j]) for j in group],
                                            [np.concatenate(all_g[j]) for j in group],
                                            settings.start_resolution, lev, width)
            prob = detail_probability(images, settings.threshold)
            for i, j in enumerate(group):
                new_uv = _draw(prob[i], rngs[j], settings, res)
                if new_uv is not None:
                    asks.append((new_uv, lev))
                    who.append(j)
        active = who
        if who:
            for j, (new_uv, _), new_v in zip(who, asks, evaluate_all(who, asks)):
                new_v = _as_values(new_v)
                if painter is not None:
                    painter.add(j, lev, new_uv, sum(len(u) for u in all_uv[j]))
                all_uv[j].append(new_uv)
                all_v[j].append(new_v)
                all_g[j].append(np.asarray(guide(new_v), dtype=np.float64).ravel())
                all_l[j].append(np.full(len(new_uv), lev, dtype=np.int8))
    out = []
    for j in range(count):
        v = all_v[j]
        vals = sparse.vstack(v, format="csr") if sparse.issparse(v[0]) else np.concatenate(v)
        out.append(Samples(np.concatenate(all_uv[j]), vals, np.concatenate(all_g[j]),
                           np.concatenate(all_l[j])))
    if owners:
        if painter is None:
            raise ValueError("owners: with estimate='cells' only")
        return out, [painter.final(j) for j in range(count)]
    return out


class _Painter:
    """Each sampler's cell partition (:func:`rtvcore.sampling.cellmap.paint`), carried from level to
    level: the regular samples painted at the last level that drew any (int32 rasters), the
    extra positions (finest-level cells, sample indices n0.., painted over the regular ones
    below the finest level) laid over when a level's estimate is asked for.  Gives the
    rasters :func:`rtvcore.sampling.cellmap.paint` gives, without repainting every level."""

    def __init__(self, uvs: list, n0: int, base: int, top: int):
        self.base, self.top, self.n0 = base, top, n0
        first = cellmap.paint(uvs[0][:n0], np.zeros(n0, dtype=np.int8), base, 0).astype(np.int32)
        same = all(np.array_equal(u[:n0], uvs[0][:n0]) for u in uvs)
        self.images = [first if same else
                       cellmap.paint(u[:n0], np.zeros(n0, dtype=np.int8), base, 0).astype(np.int32)
                       for u in uvs]
        self.levels = [0] * len(uvs)
        self.extra = [u[n0:] for u in uvs]
        self._extra_cells: dict = {}      # (sampler, level) -> the extra positions' cells

    def _up(self, j: int, lev: int) -> np.ndarray:
        img, f = self.images[j], 1 << (lev - self.levels[j])
        return np.repeat(np.repeat(img, f, axis=0), f, axis=1) if f > 1 else img

    def _lay_extra(self, j: int, img: np.ndarray, lev: int) -> np.ndarray:
        if len(self.extra[j]):
            img = img.copy()
            if (j, lev) not in self._extra_cells:
                self._extra_cells[j, lev] = cellmap.cells_at(self.extra[j], self.base, lev)
            iu, iv = self._extra_cells[j, lev]
            img[iu, iv] = self.n0 + np.arange(len(iu), dtype=np.int32)
        return img

    def estimate(self, j: int, lev: int) -> np.ndarray:
        """The owners at level ``lev`` of sampler ``j``'s samples so far, (2 r, r) int32."""
        return self._lay_extra(j, self._up(j, lev), lev)

    def add(self, j: int, lev: int, uv: np.ndarray, start: int) -> None:
        """Paint samples drawn at level ``lev``, numbered from ``start``."""
        img = self._up(j, lev)
        if lev == self.top:                 # at the finest level the extras lie below them
            img = self._lay_extra(j, img, lev)
        elif img is self.images[j]:
            img = img.copy()
        iu, iv = cellmap.cells_at(uv, self.base, lev)
        img[iu, iv] = start + np.arange(len(iu), dtype=np.int32)
        self.images[j], self.levels[j] = img, lev

    def final(self, j: int) -> np.ndarray:
        """The owners at the finest level, (2 r, r) int32."""
        if self.levels[j] == self.top:
            return self.images[j]
        return self.estimate(j, self.top)


def _nearest_estimates(uvs: list, guides: list, r0: int, lev: int, width: int) -> np.ndarray:
    """The estimate images (k, width r, r) at level ``lev`` of k samplers' samples so far: the
    guide of the nearest sample to each cell centre (``estimate="nearest"``; the cell partition
    of ``"cells"`` is :class:`_Painter`'s)."""
    from scipy.spatial import cKDTree
    res = r0 * 2 ** lev
    nu, nv = width * res, res
    centres = (_grid_cells(nu, nv) + 0.5) / np.array([nu / width, nv])
    return np.stack([g[_grid_nearest(cKDTree(u), centres, nu, nv, res)].reshape(nu, nv)
                     for u, g in zip(uvs, guides)])


#: grids of more cells than this find their nearest samples 2 x 2 cells at a time where they can
#: (:func:`_grid_nearest`)
BLOCK_NEAREST_CELLS = 1 << 16


def _grid_nearest(tree: cKDTree, centres: np.ndarray, nu: int, nv: int, res: int) -> np.ndarray:
    """``tree.query(centres)[1]`` for the centres (nu nv, 2) of a grid of square cells of side
    1 / res (row-major, nu and nv even), (nu nv,) int.

    A 2 x 2 block whose centre has its nearest sample closer, by more than the block's
    diagonal between cell centres, than the second nearest has that sample nearest to each of
    its cells (strictly: no tie), so only the other blocks' cells are queried one by one.
    """
    if nu * nv <= BLOCK_NEAREST_CELLS or nu % 2 or nv % 2 or tree.n < 2:
        return tree.query(centres)[1]
    pu, pv = nu // 2, nv // 2
    block = (_grid_cells(pu, pv) * 2 + 1.0) / res
    dist, near = tree.query(block, k=2)
    safe = dist[:, 1] - dist[:, 0] > np.sqrt(2.0) / res * (1 + 1e-9) + 1e-12
    out = np.empty((pu, 2, pv, 2), dtype=near.dtype)
    out[...] = near[:, 0].reshape(pu, 1, pv, 1)
    out = out.reshape(nu, nv)
    bu, bv = np.divmod(np.flatnonzero(~safe), pv)
    cells = ((2 * bu[:, None] + np.array([0, 0, 1, 1])) * nv
             + 2 * bv[:, None] + np.array([0, 1, 0, 1])).ravel()
    out.reshape(-1)[cells] = tree.query(centres[cells])[1]
    return out.reshape(-1)


def _draw(prob: np.ndarray, rng: np.random.Generator, settings: SamplerSettings,
          res: int) -> np.ndarray | None:
    """New jittered sample positions in the cells drawn with probability ``prob`` (nu, nv),
    at most ``max_fraction`` of them (the most detailed first); None when none is drawn."""
    draw = rng.random(prob.shape)
    pick = draw < prob
    budget = int(settings.max_fraction * pick.size)
    idx = np.flatnonzero(pick)
    if len(idx) > budget:  # keep the most detailed cells
        score = prob.ravel()[idx] - draw.ravel()[idx] * 1e-6
        idx = np.sort(idx[np.argpartition(score, -budget)[-budget:]])
    if not len(idx):
        return None
    chosen = np.stack(np.divmod(idx, prob.shape[1]), axis=1)     # np.argwhere's (row, column)
    return (chosen + rng.random(chosen.shape)) / np.array([res, res])


def _level0(settings: SamplerSettings, width: int, rng: np.random.Generator) -> np.ndarray:
    r0 = settings.start_resolution
    cells = _grid_cells(width * r0, r0)
    return (cells + rng.random(cells.shape)) / np.array([r0, r0])


def level0_uv(settings: SamplerSettings, width: int = 2) -> np.ndarray:
    """The level-0 sample positions :func:`wavelet_sample` draws for ``settings``, (c, 2)."""
    return _level0(settings, width, np.random.default_rng(settings.seed))


def _as_values(v):
    if sparse.issparse(v):
        return v.tocsr().astype(np.float32)
    v = np.asarray(v, dtype=np.float32)
    return v[:, None] if v.ndim == 1 else v
