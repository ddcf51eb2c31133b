"""Glare indices of a view from its sums: DGP (evalglare 3.06 constants), DGPs, UGR, the
position index and the glare-source threshold (the one home of these formulas).

The picture path (:mod:`rtvcore.metrics.glare`), the annual tables
(:mod:`rtvcore.metrics.annual_glare`), the images and the trade-off study all evaluate the
indices here.

- DGP = 5.87e-5 Ev + 0.092 log10(1 + sum Ls^2 ws / (Ev^1.87 P^2)) + 0.159,
  clipped at 1; with the low-light correction (optional) below 1000 lx.
- DGPs = 6.22e-5 Ev + 0.184, clipped at 1.
- UGR = 8 log10(0.25 / Lb sum Ls^2 ws / P^2), Lb = (Ev - Edir) / pi with Edir
  the illuminance of the sources.  0 without a glare source (as evalglare
  prints), and never negative: a sum too small for a positive log is 0.
- Guth position index above the line of sight, the Iwata form below,
  capped at 16.

NaN marks undefined values only: every index of a view with Ev = 0 (a dark
view: DGP's glare term divides by Ev, UGR's background is 0), UGR when all the
light comes from the sources (Lb <= 0, evalglare prints -99).
"""

from __future__ import annotations

import numpy as np

from rtvcore.geometry.view_geometry import view_basis

#: glare-source threshold [cd/m2] (evalglare's fixed-threshold mode; ``outputs.glare_threshold``)
SOURCE_THRESHOLD = 2000.0


def simplified_dgp(ev):
    """DGPs = 6.22e-5 Ev + 0.184, clipped at 1 (Wienold 2009), float64 of the shape of ``ev``
    [lx]; defined at every Ev (:func:`glare_indices` marks Ev <= 0 NaN)."""
    return np.minimum(6.22e-5 * np.asarray(ev, dtype=np.float64) + 0.184, 1.0)


def glare_indices(ev, s, edir, n_sources, low_light: bool = False):
    """DGP, DGPs and UGR from a view's sums (the one home of the formulas).

    Parameters
    ----------
    ev : float or (a,) float, vertical illuminance [lx]
    s : float or (a,) float, sum over the glare sources of Ls^2 ws / P^2 [cd^2 m^-4 sr]
    edir : float or (a,) float, illuminance of the glare sources [lx]
    n_sources : int or (a,) int, number of glare sources
    low_light : bool, the low-light correction below Ev = 1000 lx (off in evalglare 3.06)

    Returns
    -------
    dgp, dgps, ugr : float64 arrays of the broadcast shape.  Ev <= 0: NaN (all three);
    no source: UGR 0; Lb = (Ev - Edir) / pi <= 0 with sources: UGR NaN; UGR >= 0.
    """
    ev = np.asarray(ev, dtype=np.float64)
    s = np.asarray(s, dtype=np.float64)
    edir = np.asarray(edir, dtype=np.float64)
    n = np.asarray(n_sources)
    lit = ev > 0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        term = np.where(lit & (n > 0) & (s > 0),
                        0.092 * np.log10(1 + s / np.power(np.where(lit, ev, 1.0), 1.87)), 0.0)
        dgp = np.where(lit, np.minimum(5.87e-5 * ev + term + 0.159, 1.0), np.nan)
        if low_light:
            c = np.exp(np.minimum(0.024 * ev - 4, 50.0))
            dgp = np.where(ev < 1000, dgp * c / (1 + c), dgp)
        dgps = np.where(lit, simplified_dgp(ev), np.nan)
        lb = (ev - edir) / np.pi
        ugr = np.maximum(8 * np.log10(0.25 * s / np.where(lb > 0, lb, 1.0)), 0.0)
        ugr = np.where(lb > 0, ugr, np.nan)
        ugr = np.where((n > 0) & (s > 0), ugr, 0.0)
        ugr = np.where(lit, ugr, np.nan)
    return dgp, dgps, ugr


def position_index(directions: np.ndarray, vd, vu) -> np.ndarray:
    """Guth position index (Iwata below the line of sight), capped at 16, (n,) float64."""
    right, up, fwd = view_basis(vd, vu)
    d = np.asarray(directions, dtype=np.float64)
    sigma = np.arccos(np.clip(d @ fwd, -1.0, 1.0))
    x, y = d @ right, d @ up
    return _position_index(sigma, y / np.maximum(np.hypot(x, y), 1e-12))


def plane_position_index(mx: np.ndarray, my: np.ndarray) -> np.ndarray:
    """:func:`position_index` of angular fisheye plane positions (``rtvcore.metrics.glare._plane``) [rad], (n,)."""
    t = np.hypot(mx, my)
    return _position_index(t, my / np.maximum(t, 1e-12))


def _position_index(sigma: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Guth / Iwata position index from the angle to the view direction ``sigma`` [rad] and
    the cosine of the angle from the view's up direction in the image plane ``up``, (n,)."""
    sigma = np.degrees(sigma)
    tau = np.degrees(np.arccos(np.clip(up, -1.0, 1.0)))
    ln_p = ((35.2 - 0.31889 * tau - 1.22 * np.exp(-2 * tau / 9)) * 1e-3 * sigma
            + (21 + 0.26667 * tau - 0.002963 * tau * tau) * 1e-5 * sigma * sigma)
    p = np.exp(ln_p)
    below = up < 0
    if below.any():
        ct = np.cos(np.radians(tau[below]))
        with np.errstate(invalid="ignore"):
            beta = np.degrees(np.arctan(np.tan(np.radians(sigma[below])) * np.sqrt(1 + 0.3225 * ct * ct)))
        beta = np.where(sigma[below] >= 90, 90.0, beta)
        p[below] = np.exp(6.49e-3 * beta + 2.1e-4 * beta * beta)
    return np.minimum(p, 16.0)
