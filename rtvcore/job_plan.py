"""What the workflow plans from the config alone when it reads the Snakefile: the points per
grid, the jobs of an illuminance grid, the grid whose blinds label a view's glare.

Light imports only: Snakemake runs every local ``run:`` job (the report's tables and image
gallery, the glare grids' summary) in a subprocess that reads the Snakefile again (about 4 s per
job with the whole package imported, 3 s with these modules).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np

if TYPE_CHECKING:
    from rtvcore.scene.points import GridSpec


@dataclass(frozen=True)
class ChunkSettings:
    """Config ``chunks``: how the work is split into jobs.

    ``points`` / ``grid_jobs``: points per illuminance-grid job, and at most this many jobs per
    grid; ``sun_jobs``: sun-lightfield jobs per view point (an int or ``auto``,
    :func:`sun_jobs`); ``lightfield_points`` / ``lightfield_sun_jobs``: points per lightfield
    grid chunk and sun jobs per chunk.
    """

    points: int = 64
    grid_jobs: int = 16
    sun_jobs: int | str = "auto"
    lightfield_points: int = 16
    lightfield_sun_jobs: int | str = "auto"


def point_chunks(n: int, size: int) -> list[tuple[int, int]]:
    """[start, stop) of point chunks."""
    return [(a, min(n, a + size)) for a in range(0, n, size)]


def grid_chunk_size(n: int, points: int, grid_jobs: int) -> int:
    """Points per job of an illuminance grid of ``n`` points: ``points`` (config
    ``chunks.points``), or more so that the grid has at most ``grid_jobs`` jobs."""
    return max(int(points), -(-n // int(grid_jobs)))


def grid_chunks(n: int, points: int, grid_jobs: int) -> list[tuple[int, int]]:
    """[start, stop) of the jobs of an illuminance grid of ``n`` points (:func:`grid_chunk_size`)."""
    return point_chunks(n, grid_chunk_size(n, points, grid_jobs))


def lightfield_grid_chunks(n: int, lightfield_points: int) -> list[tuple[int, int]]:
    """[start, stop) of the point chunks of a lightfield grid of ``n`` points, each
    ``lightfield_points`` points (config ``chunks.lightfield_points``; the last the rest)."""
    return point_chunks(n, int(lightfield_points))


def sun_share(n_suns: int, n_jobs: int, job: int) -> np.ndarray:
    """The representative suns of sun job ``job`` of ``n_jobs`` (a point's suns split into
    consecutive shares as even as can be), (m,) int indices into the ``n_suns`` suns."""
    if not 0 <= job < n_jobs:
        raise ValueError(f"sun job {job} does not exist (sun jobs 0 to {n_jobs - 1})")
    return np.array_split(np.arange(n_suns), n_jobs)[job]


#: most sun jobs ``auto`` gives one point (a view point, a lightfield grid's point chunk)
MAX_AUTO_SUN_JOBS = 8


def sun_jobs(setting: int | str, points: int, workers: int) -> int:
    """Sun-lightfield jobs per point (a view point or a lightfield grid's point chunk).

    Each sun job repeats the work a point's suns share (the BVH, the scene and sky reads, the
    scattered-sun paths, each sampling level's batch), so ``auto`` splits a point's suns only
    when there are fewer points than workers to keep busy: ``ceil(workers / points)`` jobs per
    point, at most :data:`MAX_AUTO_SUN_JOBS`.

    Parameters
    ----------
    setting : int or "auto", the config's ``chunks.sun_jobs`` or ``chunks.lightfield_sun_jobs``
    points : int, points that have sun jobs (view lightfields: view points times their open and
        shade fields; or point chunks of all lightfield grids)
    workers : int, jobs the run keeps busy at once (local: cores; cluster: the profile's jobs)
    """
    if setting != "auto":
        return int(setting)
    return max(1, min(MAX_AUTO_SUN_JOBS, -(-int(workers) // max(int(points), 1))))


def sun_jobs_text(views: int, view_jobs: int, chunks: int, grid_jobs: int, workers: int) -> str:
    """One line for the run summary: how the suns were split over jobs."""
    parts = []
    if views:
        parts.append(f"{views} view lightfield(s) x {view_jobs} sun job(s)"
                     + (" (each with its sky in the same job)" if view_jobs == 1 else ""))
    if chunks:
        parts.append(f"{chunks} lightfield point chunk(s) x {grid_jobs} sun job(s)")
    text = "; ".join(parts) or "no sun-lightfield jobs"
    return f"work split for {workers} worker(s): {text}"


def grid_sizes(grids: Sequence[GridSpec]) -> dict[str, int]:
    """Points per grid, computed as the points step does."""
    from rtvcore.scene.points import make_grids
    return {g.name: len(g.positions) for g in make_grids(grids)}


def grid_at(grids: Sequence[GridSpec], position) -> str | None:
    """The illuminance grid whose blinds states a glare point takes.

    Of the illuminance grids (LM-83, with a blinds rule), the first whose floor
    polygon holds the point's (x, y) with the floor below it; else the
    first; None without (or without a ``position``: the first).
    """
    from matplotlib.path import Path as PolyPath

    grids = [g for g in grids if g.mode == "illuminance"]
    for g in grids if position is not None else []:
        if g.floor is not None and g.floor_z <= position[2] \
                and PolyPath(np.asarray(g.floor, dtype=float)).contains_point(position[:2]):
            return g.name
    return grids[0].name if grids else None


def lightfield_grid_blinds(grids: Sequence[GridSpec], grid: str) -> str | None:
    """The illuminance grid whose blinds states a lightfield grid of ``shades: operated`` takes
    (:func:`grid_at` the centroid of its floor at its height; the first without a floor)."""
    spec = next(g for g in grids if g.name == grid)
    if spec.shades != "operated":
        return None
    if spec.floor is None:
        return grid_at(grids, None)
    c = np.asarray(spec.floor, dtype=float).mean(axis=0)
    return grid_at(grids, [c[0], c[1], spec.floor_z + spec.height])


def dry_run_job_counts(text: str) -> dict[str, int]:
    """Jobs per rule from the output of ``snakemake -n`` (its first ``job count`` table);
    an empty dict when it planned nothing."""
    if "Nothing to be done" in text:
        return {}
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.split() == ["job", "count"])
    jobs = {}
    for line in lines[start + 2:]:
        parts = line.split()
        if not parts or parts[0] == "total":
            break
        jobs[parts[0]] = int(parts[1])
    return jobs
