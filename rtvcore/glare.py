"""Glare metrics from luminance samples: Ev, DGP (evalglare 3.06 constants), DGPs, UGR.

Works on any set of view samples (image pixels or lightfield samples):
directions (n, 3), solid angles (n,) [sr] and luminances (n,) or (n, hours).

- Ev: sum L omega cos(theta) over the hemisphere in front of the view.
- Glare sources: samples above a threshold (default 2000 cd/m2; a value
  <= 100 is a factor on the view's mean luminance), grouped into sources
  by connectivity (samples closer than ``link`` times their own spacing are
  one source) and pieces whose centres are within the search radius (0.2
  rad, evalglare's default) merged, each source with its average luminance,
  solid angle and (L omega)-weighted mean position in the view's angular
  fisheye plane, as evalglare groups pixels.
- DGP = 5.87e-5 Ev + 0.092 log10(1 + sum Ls^2 ws / (Ev^1.87 P^2)) + 0.159,
  clipped at 1; with the low-light correction (optional) below 1000 lx.
- DGPs = 6.22e-5 Ev + 0.184.
- UGR = 8 log10(0.25 / Lb sum Ls^2 ws / P^2), Lb = (Ev - Edir) / pi with Edir
  the illuminance of the sources; NaN (documented: undefined) without
  sources or with Lb <= 0.
- Guth position index above the line of sight, the Iwata form below,
  capped at 16.

Undefined values are NaN: UGR without a glare source, every metric of a
view with Ev = 0 except Ev itself (DGP of a black view is NaN, not 0.159).
Sums of L^2 omega are accumulated in float64 so a 10^9 cd/m2 sun disc does
not overflow.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from .hdr import view_basis


@dataclass
class GlareResult:
    """Metrics of one view (scalars) or of many hours (arrays)."""

    ev: np.ndarray
    dgp: np.ndarray
    dgps: np.ndarray
    ugr: np.ndarray
    avg_lum: np.ndarray
    max_lum: np.ndarray
    source_lum: np.ndarray
    source_omega: np.ndarray
    n_sources: np.ndarray


def position_index(directions: np.ndarray, vd, vu) -> np.ndarray:
    """Guth position index (Iwata below the line of sight), capped at 16, (n,) float64."""
    right, up, fwd = view_basis(vd, vu)
    d = np.asarray(directions, dtype=np.float64)
    cos_s = np.clip(d @ fwd, -1.0, 1.0)
    sigma = np.degrees(np.arccos(cos_s))
    x, y = d @ right, d @ up
    tau = np.degrees(np.arccos(np.clip(y / np.maximum(np.hypot(x, y), 1e-12), -1.0, 1.0)))
    ln_p = ((35.2 - 0.31889 * tau - 1.22 * np.exp(-2 * tau / 9)) * 1e-3 * sigma
            + (21 + 0.26667 * tau - 0.002963 * tau * tau) * 1e-5 * sigma * sigma)
    p = np.exp(ln_p)
    below = y < 0
    if below.any():
        ct = np.cos(np.radians(tau[below]))
        with np.errstate(invalid="ignore"):
            beta = np.degrees(np.arctan(np.tan(np.radians(sigma[below])) * np.sqrt(1 + 0.3225 * ct * ct)))
        beta = np.where(sigma[below] >= 90, 90.0, beta)
        p[below] = np.exp(6.49e-3 * beta + 2.1e-4 * beta * beta)
    return np.minimum(p, 16.0)


def group_sources(directions: np.ndarray, omega: np.ndarray, mask: np.ndarray,
                  link: float = 1.5) -> np.ndarray:
    """Label glare-source samples by connectivity, (n,) int (-1 for non-source samples)."""
    labels = np.full(len(mask), -1, dtype=np.int64)
    idx = np.flatnonzero(mask)
    if len(idx) == 0:
        return labels
    if len(idx) == 1:
        labels[idx] = 0
        return labels
    d = directions[idx]
    spacing = np.sqrt(np.maximum(omega[idx], 1e-14))
    tree = cKDTree(d)
    pairs = tree.query_pairs(r=float(link * spacing.max()), output_type="ndarray")
    if len(pairs):
        dist = np.linalg.norm(d[pairs[:, 0]] - d[pairs[:, 1]], axis=1)
        ok = dist <= link * np.maximum(spacing[pairs[:, 0]], spacing[pairs[:, 1]])
        pairs = pairs[ok]
    g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])) if len(pairs) else
                   (np.zeros(0), (np.zeros(0, int), np.zeros(0, int))), shape=(len(idx), len(idx)))
    _, lab = connected_components(g, directed=False)
    labels[idx] = lab
    return labels


def merge_sources(labels: np.ndarray, directions: np.ndarray, omega: np.ndarray,
                  radius: float = 0.2) -> np.ndarray:
    """Merge source pieces that come closer than ``radius`` [rad] to each other.

    Like evalglare's search radius: a glare sample within the radius of a
    source joins it, so pieces separated by less than the radius form one
    source.  Candidate pairs are found from the pieces' bounding caps, then
    checked with kd-tree nearest distances.
    """
    sel = labels >= 0
    if not sel.any():
        return labels
    k = labels.max() + 1
    if k == 1:
        return labels
    chord = 2 * np.sin(radius / 2)
    members = [np.flatnonzero(labels == i) for i in range(k)]
    cen = np.stack([directions[m].mean(0) for m in members])
    cen /= np.maximum(np.linalg.norm(cen, axis=1, keepdims=True), 1e-300)
    reach = np.array([np.linalg.norm(directions[m] - c, axis=1).max() for m, c in zip(members, cen)])
    trees = [cKDTree(directions[m]) for m in members]
    rows, cols = [], []
    for i in range(k):
        for j in range(i + 1, k):
            if np.linalg.norm(cen[i] - cen[j]) > reach[i] + reach[j] + chord:
                continue
            a, b = (i, j) if len(members[i]) <= len(members[j]) else (j, i)
            dist, _ = trees[b].query(directions[members[a]], distance_upper_bound=chord)
            if np.isfinite(dist).any():
                rows.append(i)
                cols.append(j)
    if not rows:
        return labels
    g = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(k, k))
    _, merged = connected_components(g, directed=False)
    out = labels.copy()
    out[sel] = merged[labels[sel]]
    return out


def source_centres(d: np.ndarray, weight: np.ndarray, labels: np.ndarray, k: int, vd, vu) -> np.ndarray:
    """Source directions: the (L omega)-weighted mean position in the view's angular fisheye
    plane, mapped back to a direction (evalglare averages pixel positions this way)."""
    right, up, fwd = view_basis(vd, vu)
    theta = np.arccos(np.clip(d @ fwd, -1, 1))
    x, y = d @ right, d @ up
    r = np.maximum(np.hypot(x, y), 1e-12)
    px, py = theta * x / r, theta * y / r
    wsum = np.bincount(labels, weights=weight, minlength=k)
    mx = np.bincount(labels, weights=weight * px, minlength=k) / wsum
    my = np.bincount(labels, weights=weight * py, minlength=k) / wsum
    t = np.hypot(mx, my)
    s = np.where(t > 0, np.sin(t) / np.maximum(t, 1e-12), 1.0)
    out = np.cos(t)[:, None] * fwd + (mx * s)[:, None] * right + (my * s)[:, None] * up
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def glare_metrics(directions: np.ndarray, omega: np.ndarray, luminance: np.ndarray, vd, vu,
                  threshold: float = 2000.0, low_light: bool = False, group: bool = True,
                  search_radius: float = 0.2, task_angle: float | None = None) -> GlareResult:
    """Ev, DGP, DGPs, UGR and source statistics for one view.

    Parameters
    ----------
    directions : (n, 3) float, unit vectors
    omega : (n,) float [sr]
    luminance : (n,) float [cd/m2]
    vd, vu : view direction and up vector
    threshold : float
        Source threshold [cd/m2], or, if <= 100, a factor on the mean luminance of the
        view (or of the task area within ``task_angle`` [deg] of the view direction).
    low_light : bool
        Apply the low-light correction below Ev = 1000 lx.
    group : bool
        Group source samples into sources (as evalglare); False: each sample is a source.
    """
    d = np.asarray(directions, dtype=np.float64)
    om = np.asarray(omega, dtype=np.float64)
    lum = np.asarray(luminance, dtype=np.float64)
    fwd = view_basis(vd, vu)[2]
    cos = d @ fwd
    front = (cos > 0) & (om > 0)
    d, om, lum, cos = d[front], om[front], lum[front], cos[front]
    ev = float((lum * om * cos).sum())
    avg = float((lum * om).sum() / om.sum()) if om.sum() > 0 else 0.0
    if threshold > 100:
        thr = threshold
    elif task_angle is not None:
        task = cos >= np.cos(np.radians(task_angle))
        thr = threshold * float((lum * om)[task].sum() / max(om[task].sum(), 1e-30))
    else:
        thr = threshold * avg
    mask = lum > thr
    src_d, src_l, src_w = np.zeros((0, 3)), np.zeros(0), np.zeros(0)
    if mask.any():
        if group:
            labels = merge_sources(group_sources(d, om, mask), d, om, search_radius)
            labels[labels >= 0] = np.unique(labels[labels >= 0], return_inverse=True)[1]
        else:
            labels = np.where(mask, np.cumsum(mask) - 1, -1)
        k = labels.max() + 1
        sel = labels >= 0
        w = np.bincount(labels[sel], weights=om[sel], minlength=k)
        lw = np.bincount(labels[sel], weights=(lum * om)[sel], minlength=k)
        src_d = source_centres(d[sel], (lum * om)[sel], labels[sel], k, vd, vu)
        src_l, src_w = lw / w, w
    p = position_index(src_d, vd, vu) if len(src_l) else np.zeros(0)
    s = float(np.sum(src_l * src_l * src_w / (p * p))) if len(src_l) else 0.0
    edir = float(np.sum((lum * om * cos)[mask]))  # illuminance of the source samples
    if ev > 0:
        dgp = 5.87e-5 * ev + 0.092 * np.log10(1 + s / (ev ** 1.87)) + 0.159
        dgp = min(dgp, 1.0)
        if low_light and ev < 1000:
            c = np.exp(0.024 * ev - 4)
            dgp *= c / (1 + c)
        dgps = min(6.22e-5 * ev + 0.184, 1.0)
    else:
        dgp = dgps = np.nan
    lb = (ev - edir) / np.pi
    ugr = 8 * np.log10(0.25 / lb * s) if (len(src_l) and lb > 0 and s > 0) else np.nan
    return GlareResult(ev, dgp, dgps, ugr, avg, float(lum.max()) if len(lum) else 0.0,
                       float(src_l @ src_w / src_w.sum()) if len(src_l) else np.nan,
                       float(src_w.sum()), len(src_l))


def glare_from_picture(picture, threshold: float = 2000.0, low_light: bool = False) -> GlareResult:
    """Metrics of an angular fisheye HDR picture (as ``evalglare`` computes them)."""
    from .hdr import fisheye_directions

    h, w = picture.rgb.shape[:2]
    d, om = fisheye_directions(h, w, picture.view)
    m = om > 0
    return glare_metrics(d[m], om[m], picture.luminance[m], picture.view["vd"],
                         picture.view["vu"], threshold, low_light)
