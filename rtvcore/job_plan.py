"""What the workflow plans from the config alone when it reads the Snakefile: the points per
grid, the jobs of an illuminance grid, the grid whose blinds label a view's glare.

Light imports only: Snakemake runs every local ``run:`` job (the report's tables and image
gallery, the glare grids' summary) in a subprocess that reads the Snakefile again (about 4 s per
job with the whole package imported, 3 s with these modules).
"""

from __future__ import annotations

import numpy as np


def point_chunks(n: int, size: int) -> list[tuple[int, int]]:
    """[start, stop) of point chunks."""
    return [(a, min(n, a + size)) for a in range(0, n, size)]


def grid_chunk_size(n: int, chunks: dict) -> int:
    """Points per job of an illuminance grid of ``n`` points: ``chunks.points``, or more so
    that the grid has at most ``chunks.grid_jobs`` jobs.

    Parameters
    ----------
    n : int, points of the grid
    chunks : dict, the config's ``chunks`` section (``points``, ``grid_jobs``)
    """
    per_job = int(chunks["points"])
    jobs = int(chunks["grid_jobs"])
    return max(per_job, -(-n // jobs))


def grid_chunks(n: int, chunks: dict) -> list[tuple[int, int]]:
    """[start, stop) of the jobs of an illuminance grid of ``n`` points (:func:`grid_chunk_size`)."""
    return point_chunks(n, grid_chunk_size(n, chunks))


def grid_sizes(cfg: dict) -> dict[str, int]:
    """Points per grid, computed from the config as the points step does."""
    from rtvcore.scene.points import grids_from_config
    return {g.name: len(g.positions) for g in grids_from_config(cfg["grids"])}


def view_grid(cfg: dict, view: str) -> str | None:
    """The grid whose blinds rule labels a view's glare hours.

    Of the illuminance grids (LM-83, with a blinds rule), the first whose floor
    polygon holds the view point's (x, y) with the floor below it; else the
    first; None without.
    """
    from matplotlib.path import Path as PolyPath

    grids = [g for g in cfg.get("grids", []) if g.get("mode", "illuminance") == "illuminance"]
    v = next(x for x in cfg.get("views", []) if x["name"] == view)
    for g in grids:
        if "floor" in g and g.get("floor_z", 0.0) <= v["position"][2] \
                and PolyPath(np.asarray(g["floor"], dtype=float)).contains_point(v["position"][:2]):
            return g["name"]
    return grids[0]["name"] if grids else None
