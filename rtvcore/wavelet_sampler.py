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
from typing import Callable

import numpy as np
from scipy import sparse
from scipy.spatial import cKDTree

from .cellmap import paint


@dataclass
class SamplerSettings:
    """Adaptive sampling settings.

    Attributes
    ----------
    start_resolution : int
        Cells along v at level 0 (the double square has twice as many along u).
    levels : int
        Number of levels; the finest grid has ``start_resolution * 2**(levels - 1)`` cells along v.
    threshold : float
        Accuracy: a cell is refined with probability detail / (threshold x mean value).
    seed : int
    """

    start_resolution: int = 16
    levels: int = 5
    threshold: float = 0.1
    seed: int = 1
    max_fraction: float = 0.02

    """``max_fraction``: at most this share of a level's cells is drawn (the
    most detailed first), which bounds the cost of noisy guides."""

    def resolution(self, level: int) -> int:
        return self.start_resolution * 2 ** level

    def max_resolution(self) -> int:
        return self.resolution(self.levels - 1)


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
    each 2 x 2 block, spread back to the block's cells (as ``pywt.dwt2(img, "haar")``)."""
    nu, nv = img.shape
    a, b = img[0:nu - 1:2, 0:nv - 1:2], img[0:nu - 1:2, 1::2]
    c, d = img[1::2, 0:nv - 1:2], img[1::2, 1::2]
    det = 0.5 * (np.abs(a + b - c - d) + np.abs(a - b + c - d) + np.abs(a - b - c + d))
    return np.repeat(np.repeat(det, 2, axis=0), 2, axis=1)[:nu, :nv]


def detail_probability(estimate: np.ndarray, threshold: float) -> np.ndarray:
    """Probability of refining each cell of an estimate image (nu, nv).

    The one-level Haar details (horizontal, vertical, diagonal) of the image
    measure the variation inside each 2 x 2 block; their summed magnitude is
    spread back to the block's cells.  The transform is taken twice, on the
    image and on the image shifted by one cell, so that a step between two
    blocks is seen as well as one inside a block.  Divided by ``threshold``
    times the image mean and clipped to [0, 1].
    """
    det = _haar_detail(estimate)
    shifted = _haar_detail(np.roll(estimate, (-1, -1), axis=(0, 1)))
    det = np.maximum(det, np.roll(shifted, (1, 1), axis=(0, 1)))
    scale = max(float(np.abs(estimate).mean()), 1e-30)
    return np.clip(det / (threshold * scale), 0.0, 1.0)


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
        painted from the coarsest level up (:func:`rtvcore.cellmap.paint`), the
        partition the samples then stand for.
    first : (c, k) values, optional
        ``evaluate`` at the level-0 grid (:func:`level0_uv`, without ``extra_uv``), computed
        beforehand (e.g. for many suns on one set of paths).
    """
    sampler = sampler_steps(guide, settings, width, extra_uv, estimate, first)
    return wavelet_sample_together([sampler], lambda which, asks: [evaluate(uv, lev) for uv, lev in asks])[0]


def wavelet_sample_together(samplers: list, evaluate_all: Callable[[list], list]) -> list[Samples]:
    """Run many samplers (:func:`sampler_steps`) in lockstep, one evaluation per round.

    ``evaluate_all(which, asks)`` gets the indices (into ``samplers``) of the samplers still
    running and their (uv (m_i, 2), level) requests, and returns their values in the same
    order, e.g. the rays of many suns' view layers traced as one batch; each sampler's result
    is what :func:`wavelet_sample` gives for it alone.
    """
    out: list = [None] * len(samplers)
    asks = {}
    for i, g in enumerate(samplers):
        try:
            asks[i] = next(g)
        except StopIteration as stop:
            out[i] = stop.value
    while asks:
        keys = list(asks)
        values = evaluate_all(keys, [asks[i] for i in keys])
        asks = {}
        for i, v in zip(keys, values):
            try:
                asks[i] = samplers[i].send(v)
            except StopIteration as stop:
                out[i] = stop.value
    return out


def sampler_steps(guide: Callable[[np.ndarray], np.ndarray], settings: SamplerSettings,
                  width: int = 2, extra_uv: np.ndarray | None = None, estimate: str = "nearest",
                  first: np.ndarray | None = None):
    """The sampler of :func:`wavelet_sample` as a generator: it yields (uv (m, 2), level)
    requests, is sent their values and returns the :class:`Samples`."""
    rng = np.random.default_rng(settings.seed)
    r0 = settings.start_resolution
    uv = _level0(settings, width, rng)
    n0 = len(uv)
    if extra_uv is not None and len(extra_uv):
        uv = np.concatenate([uv, np.asarray(extra_uv, dtype=np.float64)])
    if first is None:
        values = _as_values((yield uv, 0))
    else:
        values = _as_values(first)
        if len(values) != n0:
            raise ValueError(f"first: {len(values)} values for a level-0 grid of {n0} cells")
        if len(uv) > n0:
            extra = _as_values((yield uv[n0:], 0))
            values = sparse.vstack([values, extra], format="csr") if sparse.issparse(values) \
                else np.concatenate([values, extra])
    g = np.asarray(guide(values), dtype=np.float64).ravel()
    level = np.zeros(len(uv), dtype=np.int8)
    level[n0:] = settings.levels - 1
    all_uv, all_v, all_g, all_l = [uv], [values], [g], [level]
    for lev in range(1, settings.levels):
        res = settings.resolution(lev)
        nu, nv = width * res, res
        cur_uv = np.concatenate(all_uv)
        cur_g = np.concatenate(all_g)
        if estimate == "cells":
            owner = paint(cur_uv, np.concatenate(all_l), r0, lev)
            image = cur_g[owner]
        else:
            centres = (_grid_cells(nu, nv) + 0.5) / np.array([nu / width, nv])
            _, nearest = cKDTree(cur_uv).query(centres)
            image = cur_g[nearest].reshape(nu, nv)
        prob = detail_probability(image, settings.threshold)
        draw = rng.random(prob.shape)
        pick = draw < prob
        budget = int(settings.max_fraction * pick.size)
        idx = np.flatnonzero(pick)
        if len(idx) > budget:  # keep the most detailed cells
            score = prob.ravel()[idx] - draw.ravel()[idx] * 1e-6
            keep = idx[np.argpartition(score, -budget)[-budget:]]
            pick = np.zeros(pick.size, dtype=bool)
            pick[keep] = True
            pick = pick.reshape(prob.shape)
        if not pick.any():
            break
        chosen = np.argwhere(pick)
        new_uv = (chosen + rng.random(chosen.shape)) / np.array([nu / width, nv])
        new_v = _as_values((yield new_uv, lev))
        all_uv.append(new_uv)
        all_v.append(new_v)
        all_g.append(np.asarray(guide(new_v), dtype=np.float64).ravel())
        all_l.append(np.full(len(new_uv), lev, dtype=np.int8))
    vals = sparse.vstack(all_v, format="csr") if sparse.issparse(all_v[0]) else np.concatenate(all_v)
    return Samples(np.concatenate(all_uv), vals, np.concatenate(all_g), np.concatenate(all_l))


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
