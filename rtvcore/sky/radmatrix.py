"""Radiance matrix files (``rmtxop`` / ``dctimestep`` / ``gendaymtx`` format).

A header starting ``#?RADIANCE`` with ``NROWS=``, ``NCOLS=``, ``NCOMP=`` and
``FORMAT=ascii|float|double`` lines ends at a blank line; binary data follow
in row-major order, components innermost.  Files from elsewhere are read as
data only, with the size checked against the header before use.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from rtvcore.errors import InputError
from rtvcore.h5store import atomic_path


def write_matrix(path: str | os.PathLike, data: np.ndarray, fmt: str = "float",
                 command: str = "rtv") -> None:
    """Write a (rows, cols, comps) array as a Radiance matrix, atomically.

    Parameters
    ----------
    data : (nrows, ncols, ncomp) or (nrows, ncols) float
    fmt : {"float", "double", "ascii"}
    """
    arr = np.asarray(data)
    if arr.ndim == 2:
        arr = arr[..., None]
    nrows, ncols, ncomp = arr.shape
    head = ["#?RADIANCE", command, f"NROWS={nrows}", f"NCOLS={ncols}", f"NCOMP={ncomp}"]
    if fmt in ("float", "double"):
        head.append(f"BigEndian={int(sys.byteorder == 'big')}")
    elif fmt != "ascii":
        raise ValueError(f"format must be float, double or ascii, got {fmt!r}")
    head.append(f"FORMAT={fmt}")
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        f.write(("\n".join(head) + "\n\n").encode())
        if fmt == "ascii":
            np.savetxt(f, arr.reshape(nrows * ncols, ncomp), fmt="%.6g")
        else:
            f.write(np.ascontiguousarray(arr, dtype=np.float32 if fmt == "float" else np.float64).tobytes())


def read_matrix(path: str | os.PathLike) -> np.ndarray:
    """Read a Radiance matrix.

    Returns
    -------
    (nrows, ncols, ncomp) float64

    Raises
    ------
    InputError
        Missing header fields, an unknown format, or a data size that does
        not match the header.
    """
    p = Path(path)
    raw = p.read_bytes()
    end = raw.find(b"\n\n")
    if not raw.startswith(b"#?RADIANCE") or end < 0:
        raise InputError("not a Radiance matrix (no '#?RADIANCE' header ending in a blank line)",
                         str(p))
    info = {}
    for line in raw[:end].decode(errors="replace").splitlines():
        if "=" in line:
            k, v = line.split("=", 1)
            info[k.strip()] = v.strip()
    try:
        nrows, ncols, ncomp = int(info["NROWS"]), int(info["NCOLS"]), int(info.get("NCOMP", 3))
    except (KeyError, ValueError):
        raise InputError("matrix header needs NROWS and NCOLS", str(p)) from None
    fmt = info.get("FORMAT", "ascii")
    body = raw[end + 2:]
    count = nrows * ncols * ncomp
    if fmt in ("float", "double"):
        big = info.get("BigEndian", info.get("BYTEORDER", "0")) in ("1", "BigEndian")
        dt = np.dtype(("f4" if fmt == "float" else "f8")).newbyteorder(">" if big else "<")
        if len(body) != count * dt.itemsize:
            raise InputError(f"matrix data has {len(body)} bytes, header says {nrows} x {ncols} "
                             f"x {ncomp} {fmt} = {count * dt.itemsize}", str(p))
        data = np.frombuffer(body, dtype=dt).astype(np.float64)
    elif fmt == "ascii":
        data = np.array(body.split(), dtype=np.float64)
        if data.size != count:
            raise InputError(f"matrix has {data.size} values, header says {count}", str(p))
    else:
        raise InputError(f"matrix FORMAT '{fmt}' is not supported (ascii, float, double)", str(p))
    return data.reshape(nrows, ncols, ncomp)


def rgb_to_luminance(rgb: np.ndarray) -> np.ndarray:
    """Radiance radiance (R, G, B) [W/sr/m2] to luminance [cd/m2]: 179 (0.265 R + 0.670 G + 0.065 B)."""
    rgb = np.asarray(rgb)
    return 179.0 * (0.265 * rgb[..., 0] + 0.670 * rgb[..., 1] + 0.065 * rgb[..., 2])
