"""A grid's chunk files (``work/grid/<grid>/chunk_<k>.h5``) read one chunk at a time.

The whole-grid steps (``rtv grid-report``, ``rtv handoff``, ``rtv honeybee``) never hold a grid's components
at once: a 20,000-point grid with two window groups has 2.1 GB of them over 3650 hours.  The
blinds rule needs every point of an hour; it is summed from the beam alone
(:func:`~rtvcore.metrics.grid.sunlit_counts`), then each chunk's hourly illuminance and per-point
metrics follow with the grid's blinds state, the same numbers as the whole grid at once.

Also here, for the steps that label hours with a grid's blinds (the view glare tables): the
columns of the grid's hours (:func:`grid_hour_columns`) and the blinds columns of a glare table
(:func:`glare_blinds_columns`), read from ``grids/<grid>.h5`` without pandas.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Sequence

import h5py
import numpy as np

from rtvcore.errors import InputError
from rtvcore.metrics.grid import GridComponents, blinds_from_counts, sunlit_counts
from rtvcore.h5store import open_checked

#: version 2: ``closed`` holds one component per shade state, (k, n, g + 1, a)
GRID_SCHEMA, GRID_VERSION = "rtv-grid-chunk", 2


class GridChunks:
    """The chunk files of one grid, in point order.

    Parameters
    ----------
    paths : chunk files, in any order; they must cover points 0..n-1 once

    Attributes
    ----------
    paths : list of Path, ordered by first point
    bounds : (k, 2) int, [start, stop) of each chunk
    n : int, points; n_hours : int, hours; n_groups : int, window groups
    n_states : int, shade states beyond open (the components of ``closed``)
    window_groups : str, the JSON list of group names (the rows of the blinds state)
    """

    def __init__(self, paths):
        if not paths:
            raise InputError("a grid needs at least one chunk file")
        info = []
        for p in paths:
            with open_checked(p, GRID_SCHEMA, GRID_VERSION) as f:
                info.append((int(f.attrs["start"]), int(f.attrs["stop"]), Path(p),
                             f["open"].shape, str(f.attrs.get("window_groups", "[]")),
                             f["closed"].shape[0]))
        info.sort(key=lambda x: x[0])
        self.paths = [x[2] for x in info]
        self.bounds = np.array([x[:2] for x in info], dtype=np.int64).reshape(-1, 2)
        expect = 0
        for (a, b, p, shape, _, _) in info:
            if a != expect or b - a != shape[0]:
                raise InputError(f"grid chunks do not cover the points once: {p.name} holds "
                                 f"points {a}-{b}, the next expected start is {expect}", str(p))
            expect = b
        self.n = expect
        self.n_groups, self.n_hours = info[0][3][1] - 1, info[0][3][2]
        self.window_groups = info[0][4]
        self.n_states = min(x[5] for x in info)
        if len(json.loads(self.window_groups)) not in (0, self.n_groups):
            raise InputError(f"{self.paths[0].name}: {self.n_groups} window groups in the data, "
                             f"names {self.window_groups}", str(self.paths[0]))

    def read(self, i: int) -> GridComponents:
        """The components of chunk ``i``."""
        with open_checked(self.paths[i], GRID_SCHEMA, GRID_VERSION) as f:
            return GridComponents(f["open"][()], f["closed"][()], f["beam"][()],
                                  f["beam_group"][()])

    def __iter__(self) -> Iterator[tuple[int, int, GridComponents]]:
        """(start, stop, components) of each chunk in point order."""
        for i, (a, b) in enumerate(self.bounds):
            yield int(a), int(b), self.read(i)

    def blinds_states(self, shading, hours: np.ndarray) -> np.ndarray:
        """(g, a) int8: each group's state per analysis hour by its rule
        (:func:`rtvcore.shading.hour_states`; ``shading``: the groups'
        :class:`~rtvcore.shading.GroupShading`, ``hours``: the columns' rows of the year)."""
        from rtvcore.shading import hour_states, state_count
        if self.n_states < state_count(shading) or len(shading) != self.n_groups:
            raise InputError(f"{self.paths[0].name} holds {self.n_states} shade state(s) of "
                             f"{self.n_groups} window group(s); the config has "
                             f"{state_count(shading)} of {len(shading)} (a stale chunk: rerun "
                             "snakemake --forcerun grid_chunk)", str(self.paths[0]))
        return hour_states(shading, self.blinds_closed(), hours)

    def blinds_closed(self) -> np.ndarray:
        """(g, a) bool, the grid's LM-83 blinds state (reads only the beam of each chunk)."""
        counts = np.zeros((self.n_groups, self.n_hours), dtype=np.int64)
        for p in self.paths:
            with open_checked(p, GRID_SCHEMA, GRID_VERSION) as f:
                counts += sunlit_counts(f["beam"][()], f["beam_group"][()], self.n_groups)
        return blinds_from_counts(counts, self.n)


def grid_hour_columns(grid_hours: np.ndarray, hours: np.ndarray) -> np.ndarray:
    """(a,) int64: the column of each of ``hours`` (0-based hours of the year) among a grid's
    ``grid_hours`` (grids/<grid>.h5 ``hours``, ascending), -1 where the grid has no such hour."""
    grid_hours, hours = np.asarray(grid_hours, dtype=np.int64), np.asarray(hours, dtype=np.int64)
    if len(grid_hours) == 0:
        return np.full(len(hours), -1, dtype=np.int64)
    col = np.minimum(np.searchsorted(grid_hours, hours), len(grid_hours) - 1)
    return np.where(grid_hours[col] == hours, col, -1)


#: the blinds state annual glare is computed with (rtvcore.metrics.annual_glare: every group open)
GLARE_BLINDS_STATE = "open"


def glare_blinds_columns(group_names: Sequence[str], blinds_h5,
                         hours: np.ndarray) -> dict[str, np.ndarray | str]:
    """Columns that label annual glare rows with the blinds state.

    Parameters
    ----------
    group_names : the window groups' names (if the grid file lacks them)
    blinds_h5 : path of grids/<grid>.h5 or None (its ``window_groups`` attribute names the rows)
    hours : (a,) int, the glare table's hours (indices into the 8760-hour year)

    Returns
    -------
    dict: ``blinds`` (the state the glare was computed with: ``open``), and
    with a grid ``rule_grid`` and ``rule_closed_<group>`` ((a,) int8, 1 when
    the grid's LM-83 rule closes the group in that hour)
    """
    cols: dict = {"blinds": GLARE_BLINDS_STATE}
    if blinds_h5 is None:
        return cols
    with h5py.File(blinds_h5, "r") as f:
        gh = f["hours"][()]
        closed = f["blinds_closed"][()]
        names = json.loads(f.attrs["window_groups"]) if "window_groups" in f.attrs else \
            list(group_names)
    if len(names) != len(closed):
        raise ValueError(f"{blinds_h5}: {len(closed)} blinds rows, {len(names)} group names")
    idx = grid_hour_columns(gh, hours)
    if (idx < 0).any():
        raise ValueError(f"{blinds_h5}: {(idx < 0).sum()} glare hours are not among the grid's hours")
    cols["rule_grid"] = Path(blinds_h5).stem
    for k, name in enumerate(names):
        cols[f"rule_closed_{name}"] = closed[k][idx].astype(np.int8)
    return cols
