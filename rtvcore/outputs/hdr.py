"""Radiance HDR (RGBE) pictures.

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

from rtvcore.errors import InputError
from rtvcore.h5store import atomic_path
from rtvcore.geometry.view_geometry import parse_view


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
