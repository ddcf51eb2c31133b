"""Reinhart / Tregenza sky patches in gendaymtx order.

Row 0 of a sky vector is the ground; patch 1 is centred due north on the
horizon, numbering runs eastward around each row and rows go up to the
zenith cap (Radiance ``gendaymtx``, ``rfluxmtx`` with ``h=r<MF>``).  A row
spans ``90 / (7 MF + 0.5)`` degrees of altitude.  Directions are +X east,
+Y north, +Z up.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

#: patches per row of the Tregenza sky (MF = 1), horizon to the row below the cap
TREGENZA_ROWS = (30, 30, 24, 24, 18, 12, 6)


@dataclass(frozen=True)
class SkyPatches:
    """Patch geometry for one subdivision.

    Attributes
    ----------
    mf : int
    altitude : (n,) float64, patch centre altitude [rad]; ground = -pi/2
    azimuth : (n,) float64, patch centre azimuth east of north [rad]
    solid_angle : (n,) float64 [sr]; ground = 2 pi
    row : (n,) int, altitude row of each patch (-1 for the ground)
    row_start : (r + 1,) int, first patch index of each row (and the end)
    row_count : (r,) int, patches per row (cap included, count 1)
    alpha : float, row height [rad]
    """

    mf: int
    altitude: np.ndarray
    azimuth: np.ndarray
    solid_angle: np.ndarray
    row: np.ndarray
    row_start: np.ndarray
    row_count: np.ndarray
    alpha: float

    @property
    def n(self) -> int:
        """Number of rows of a sky vector: ground plus sky patches."""
        return len(self.altitude)

    def directions(self) -> np.ndarray:
        """Patch centre directions, (n, 3) float64 (ground: straight down)."""
        ca = np.cos(self.altitude)
        return np.stack([ca * np.sin(self.azimuth), ca * np.cos(self.azimuth),
                         np.sin(self.altitude)], axis=1)

    def index(self, directions: np.ndarray) -> np.ndarray:
        """Patch index of each direction (0 for directions below the horizon).

        Parameters
        ----------
        directions : (m, 3) float, unit vectors

        Returns
        -------
        (m,) int64
        """
        d = np.asarray(directions, dtype=np.float64)
        alt = np.arcsin(np.clip(d[:, 2], -1, 1))
        az = np.mod(np.arctan2(d[:, 0], d[:, 1]), 2 * np.pi)
        nrows = len(self.row_count)
        r = np.minimum(np.floor(alt / self.alpha).astype(np.int64), nrows - 1)
        out = np.zeros(len(d), dtype=np.int64)
        up = alt >= 0
        r = r[up]
        count = self.row_count[r]
        j = np.mod(np.floor(az[up] / (2 * np.pi) * count + 0.5).astype(np.int64), count)
        out[up] = self.row_start[r] + j
        return out


@lru_cache(maxsize=8)
def sky_patches(mf: int) -> SkyPatches:
    """Reinhart patches for subdivision ``mf`` (1 gives the 145 Tregenza patches).

    Returns
    -------
    SkyPatches
        With ``144 mf^2 + 2`` entries: ground, sky patches, zenith cap.
    """
    if mf < 1:
        raise ValueError(f"mf must be >= 1, got {mf}")
    nrow = 7 * mf
    alpha = (np.pi / 2) / (nrow + 0.5)
    alts, azis, doms, rows, counts = [-np.pi / 2], [0.0], [2 * np.pi], [-1], []
    for i in range(nrow):
        n = TREGENZA_ROWS[i // mf] * mf
        counts.append(n)
        dom = 2 * np.pi * (np.sin(alpha * (i + 1)) - np.sin(alpha * i)) / n
        alts.extend([alpha * (i + 0.5)] * n)
        azis.extend(2 * np.pi * np.arange(n) / n)
        doms.extend([dom] * n)
        rows.extend([i] * n)
    counts.append(1)
    alts.append(np.pi / 2)
    azis.append(0.0)
    doms.append(2 * np.pi * (1 - np.cos(alpha / 2)))
    rows.append(nrow)
    counts = np.array(counts)
    starts = np.concatenate([[1], 1 + np.cumsum(counts)])
    return SkyPatches(mf, np.array(alts), np.array(azis), np.array(doms), np.array(rows),
                      starts, counts, alpha)
