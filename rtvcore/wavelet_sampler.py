"""Wavelet-guided adaptive sampling over a (double) square (paper section 2.1).

Sampling walks the levels of a multi-level wavelet decomposition from the
coarsest: level 0 samples every cell of a jittered ``start_resolution`` grid;
at each next level (twice the resolution) the current samples are spread to
that level's grid (nearest sample in the square), a one-level Haar transform
of that estimate (PyWavelets) gives the detail coefficients, their magnitude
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
import pywt
from scipy import sparse
from scipy.spatial import cKDTree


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
    nu, nv = img.shape
    _, (ch, cv, cd) = pywt.dwt2(img, "haar", mode="periodization")
    return np.kron(np.abs(ch) + np.abs(cv) + np.abs(cd), np.ones((2, 2)))[:nu, :nv]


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
                   extra_uv: np.ndarray | None = None) -> Samples:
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
        Positions sampled in addition at level 0 (e.g. a specular search).
    """
    rng = np.random.default_rng(settings.seed)
    r0 = settings.start_resolution
    nu, nv = width * r0, r0
    cells = _grid_cells(nu, nv)
    uv = (cells + rng.random(cells.shape)) / np.array([nu / width, nv])
    if extra_uv is not None and len(extra_uv):
        uv = np.concatenate([uv, np.asarray(extra_uv, dtype=np.float64)])
    values = _as_values(evaluate(uv, 0))
    g = np.asarray(guide(values), dtype=np.float64).ravel()
    level = np.zeros(len(uv), dtype=np.int8)
    all_uv, all_v, all_g, all_l = [uv], [values], [g], [level]
    for lev in range(1, settings.levels):
        res = settings.resolution(lev)
        nu, nv = width * res, res
        cur_uv = np.concatenate(all_uv)
        cur_g = np.concatenate(all_g)
        centres = (_grid_cells(nu, nv) + 0.5) / np.array([nu / width, nv])
        _, nearest = cKDTree(cur_uv).query(centres)
        estimate = cur_g[nearest].reshape(nu, nv)
        prob = detail_probability(estimate, settings.threshold)
        draw = rng.random(prob.shape)
        pick = draw < prob
        budget = int(settings.max_fraction * pick.size)
        if pick.sum() > budget:  # keep the most detailed cells
            score = np.where(pick, prob - draw * 1e-6, -1.0).ravel()
            keep = np.argpartition(score, -budget)[-budget:]
            pick = np.zeros(pick.size, dtype=bool)
            pick[keep] = True
            pick = pick.reshape(prob.shape)
        if not pick.any():
            break
        chosen = np.argwhere(pick)
        new_uv = (chosen + rng.random(chosen.shape)) / np.array([nu / width, nv])
        new_v = _as_values(evaluate(new_uv, lev))
        all_uv.append(new_uv)
        all_v.append(new_v)
        all_g.append(np.asarray(guide(new_v), dtype=np.float64).ravel())
        all_l.append(np.full(len(new_uv), lev, dtype=np.int8))
    vals = sparse.vstack(all_v, format="csr") if sparse.issparse(all_v[0]) else np.concatenate(all_v)
    return Samples(np.concatenate(all_uv), vals, np.concatenate(all_g), np.concatenate(all_l))


def _as_values(v):
    if sparse.issparse(v):
        return v.tocsr().astype(np.float32)
    v = np.asarray(v, dtype=np.float32)
    return v[:, None] if v.ndim == 1 else v
