"""View geometry: Radiance view options, a view's basis, the angular fisheye (-vta) mapping.

Directions are unit vectors in model coordinates; angles in the fisheye plane
are [rad].  The HDR codec (:mod:`rtvcore.outputs.hdr`) reads and writes ``VIEW=`` lines
with :func:`parse_view`; the glare metrics and the renderers use the rest.
"""

from __future__ import annotations

import numpy as np

from rtvcore.errors import InputError


def parse_view(text: str) -> dict:
    """Parse Radiance view options (-vta -vv 180 -vh 180 -vd x y z -vu x y z -vp x y z)."""
    view = {"type": "a", "vv": 180.0, "vh": 180.0, "vd": np.array([0, 1.0, 0]),
            "vu": np.array([0, 0, 1.0]), "vp": np.zeros(3)}
    tok = text.split()
    i = 0
    while i < len(tok):
        t = tok[i]
        if t.startswith("-vt") and len(t) == 4:
            view["type"] = t[3]
        elif t in ("-vv", "-vh") and i + 1 < len(tok):
            view[t[1:]] = float(tok[i + 1])
            i += 1
        elif t in ("-vd", "-vu", "-vp") and i + 3 < len(tok):
            view[t[1:]] = np.array([float(x) for x in tok[i + 1:i + 4]])
            i += 3
        i += 1
    return view


def view_basis(vd, vu):
    """Right, up, forward unit vectors of a view (Radiance: right = vd x vu)."""
    f = np.asarray(vd, dtype=np.float64).reshape(3)
    f = f / np.sqrt(f @ f)
    right = _cross3(f, np.asarray(vu, dtype=np.float64).reshape(3))
    right /= np.sqrt(right @ right)
    return right, _cross3(right, f), f


def _cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors (np.cross costs ~20x more for one pair)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _angular_geometry(view: dict):
    if view.get("type", "a") != "a":
        raise InputError(f"view type -vt{view.get('type')} is not supported (angular fisheye -vta)")
    return np.radians(view["vh"]), np.radians(view["vv"]), view_basis(view["vd"], view["vu"])


def fisheye_directions(h: int, w: int, view: dict, jitter: np.ndarray | None = None):
    """Directions and solid angles of the pixels of an angular fisheye (-vta) picture.

    Parameters
    ----------
    h, w : int
        Rows and columns.
    view : dict
        :func:`parse_view` result (``vh``, ``vv`` [deg], ``vd``, ``vu``).
    jitter : (h, w, 2) float, optional
        Position of each pixel's ray within the pixel (column, row fraction in [0, 1));
        the pixel centre (0.5, 0.5) without it.

    Returns
    -------
    directions : (h, w, 3) float64 (undefined outside the image circle)
    omega : (h, w) float64 [sr] of the pixel (at its centre), 0 outside ``vv / 2``
    """
    vh, vv, (right, up, fwd) = _angular_geometry(view)
    cx = (np.arange(w) + 0.5) / w
    cy = (np.arange(h) + 0.5) / h
    X, Y = np.meshgrid((cx - 0.5) * vh, (0.5 - cy) * vv)   # row 0 is the top
    theta = np.hypot(X, Y)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(theta > 0, np.sin(theta) / theta, 1.0)
    pix = (vh / w) * (vv / h)
    omega = np.where(theta <= min(vh, vv) / 2, pix * s, 0.0)
    if jitter is not None:
        jx, jy = np.meshgrid(np.arange(w, dtype=float), np.arange(h, dtype=float))
        X = ((jx + jitter[..., 0]) / w - 0.5) * vh
        Y = (0.5 - (jy + jitter[..., 1]) / h) * vv
        theta = np.hypot(X, Y)
        with np.errstate(invalid="ignore", divide="ignore"):
            s = np.where(theta > 0, np.sin(theta) / theta, 1.0)
    d = (np.cos(theta)[..., None] * fwd + (X * s)[..., None] * right + (Y * s)[..., None] * up)
    return d, omega


def fisheye_pixels(directions: np.ndarray, h: int, w: int, view: dict):
    """Pixel of each direction in an angular fisheye (-vta) picture (the inverse of
    :func:`fisheye_directions`).

    Parameters
    ----------
    directions : (n, 3) float, need not be unit

    Returns
    -------
    row, col : (n,) int64 (clipped into the picture)
    inside : (n,) bool, within the image circle
    """
    vh, vv, (right, up, fwd) = _angular_geometry(view)
    d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    x, y = d @ right, d @ up
    theta = np.arccos(np.clip(d @ fwd, -1.0, 1.0))
    r = np.hypot(x, y)
    with np.errstate(invalid="ignore", divide="ignore"):
        k = np.where(r > 1e-12, theta / r, 0.0)
    X, Y = x * k, y * k
    col = np.floor((X / vh + 0.5) * w).astype(np.int64)
    row = np.floor((0.5 - Y / vv) * h).astype(np.int64)
    inside = theta <= min(vh, vv) / 2
    return np.clip(row, 0, h - 1), np.clip(col, 0, w - 1), inside
