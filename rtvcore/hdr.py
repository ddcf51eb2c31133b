"""Radiance HDR (RGBE) pictures and angular fisheye view geometry.

Reading handles flat and run-length encoded scanlines (``-Y N +X M``
orientation), ``EXPOSURE`` and a ``VIEW=`` line; writing produces flat RGBE
with a ``VIEW= -vta`` header that evalglare and Radiance tools read.  Files
from elsewhere are read as data only, with their size checked.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError
from .h5store import atomic_path


@dataclass
class Picture:
    """An HDR picture.

    Attributes
    ----------
    rgb : (h, w, 3) float32, Radiance radiance (luminance = 179 x (0.265 R + 0.670 G + 0.065 B))
    view : dict, parsed VIEW= options (type, vv, vh, vd, vu, vp)
    """

    rgb: np.ndarray
    view: dict

    @property
    def luminance(self) -> np.ndarray:
        """(h, w) float64 [cd/m2]."""
        r, g, b = (self.rgb[..., k].astype(np.float64) for k in range(3))
        return 179.0 * (0.265 * r + 0.670 * g + 0.065 * b)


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


def _decode_scanline(buf: memoryview, pos: int, width: int):
    """Decode one scanline at ``pos``; returns (rgbe (width, 4) uint8, new pos)."""
    if width >= 8 and width < 32768 and buf[pos] == 2 and buf[pos + 1] == 2 and not (buf[pos + 2] & 0x80):
        if (buf[pos + 2] << 8 | buf[pos + 3]) != width:
            raise ValueError("scanline width mismatch")
        pos += 4
        out = np.empty((4, width), dtype=np.uint8)
        for c in range(4):
            x = 0
            while x < width:
                code = buf[pos]
                pos += 1
                if code > 128:
                    n = code - 128
                    out[c, x:x + n] = buf[pos]
                    pos += 1
                else:
                    out[c, x:x + code] = np.frombuffer(buf[pos:pos + code], dtype=np.uint8)
                    pos += code
                    n = code
                if n == 0:
                    raise ValueError("bad run length")
                x += n
        return out.T, pos
    flat = np.frombuffer(buf[pos:pos + 4 * width], dtype=np.uint8).reshape(width, 4)
    return flat, pos + 4 * width


def read_hdr(path: str | os.PathLike) -> Picture:
    """Read a Radiance HDR picture.

    Raises
    ------
    InputError
        Not a Radiance picture, unsupported orientation, or truncated data.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError("picture not found", str(p))
    raw = p.read_bytes()
    if not (raw.startswith(b"#?RADIANCE") or raw.startswith(b"#?RGBE")):
        raise InputError("not a Radiance picture (no '#?RADIANCE' header)", str(p))
    end = raw.find(b"\n\n")
    if end < 0:
        raise InputError("picture header does not end", str(p))
    header = raw[:end].decode(errors="replace")
    nl = raw.find(b"\n", end + 2)
    res = raw[end + 2:nl].decode(errors="replace").split()
    if len(res) != 4 or res[0] != "-Y" or res[2] != "+X":
        raise InputError(f"picture orientation '{' '.join(res)}' is not supported (-Y h +X w)", str(p))
    h, w = int(res[1]), int(res[3])
    exposure = 1.0
    view = {}
    for line in header.splitlines():
        if line.startswith("EXPOSURE="):
            exposure *= float(line.split("=", 1)[1])
        elif line.startswith("VIEW="):
            view = parse_view(line.split("=", 1)[1])
        elif line.startswith("FORMAT=") and "rgbe" not in line.lower():
            raise InputError(f"picture format '{line}' is not supported (32-bit_rle_rgbe)", str(p))
    buf = memoryview(raw)
    pos = nl + 1
    rgbe = np.empty((h, w, 4), dtype=np.uint8)
    try:
        for y in range(h):
            rgbe[y], pos = _decode_scanline(buf, pos, w)
    except (IndexError, ValueError) as exc:
        raise InputError(f"picture data truncated or corrupt at scanline {y}: {exc}", str(p)) from None
    e = rgbe[..., 3].astype(np.int32)
    scale = np.where(e > 0, np.ldexp(1.0, e - 136), 0.0)
    rgb = (rgbe[..., :3].astype(np.float64) + 0.5) * scale[..., None]
    rgb[e == 0] = 0.0
    return Picture((rgb / exposure).astype(np.float32), view or parse_view(""))


def write_hdr(path: str | os.PathLike, rgb: np.ndarray, view: str = "", extra: str = "") -> None:
    """Write a flat RGBE picture atomically; ``view`` is the text after ``VIEW=``."""
    rgb = np.asarray(rgb, dtype=np.float64)
    h, w = rgb.shape[:2]
    m = rgb.max(axis=2)
    mant, exp = np.frexp(m)
    ok = m > 1e-32
    scale = np.where(ok, mant * 256.0 / np.where(ok, m, 1.0), 0.0)
    out = np.zeros((h, w, 4), dtype=np.uint8)
    out[..., :3] = np.clip(rgb * scale[..., None], 0, 255).astype(np.uint8)
    out[..., 3] = np.where(ok, exp + 128, 0).astype(np.uint8)
    head = "#?RADIANCE\n" + (f"VIEW= {view}\n" if view else "") + extra + \
           "FORMAT=32-bit_rle_rgbe\n\n" + f"-Y {h} +X {w}\n"
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        f.write(head.encode())
        f.write(out.tobytes())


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
