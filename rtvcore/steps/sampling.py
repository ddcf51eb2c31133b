"""Lightfields: the sky and sun lightfields of a view point, and of the points of one chunk of
a lightfield grid, each in one shade field (:func:`rtvcore.shading.field_name`; ``open``: the
blinds open).  The sun jobs sample one share of the view suns each (sun-only files; the sky
stays in the sky job's file)."""

from __future__ import annotations

import json

import numpy as np

from rtvcore.errors import InputError
from rtvcore.job_plan import lightfield_grid_chunks, sun_share
from rtvcore.sampling.lightfield import make_point_lightfield, read_lightfields, write_lightfields
from rtvcore.sampling.samplers import sample_sky, sample_sun_share
from rtvcore.scene.model import Scene
from rtvcore.scene.points import read_points
from rtvcore.settings.jobs import SamplingJob
from rtvcore.shading import field_states, parse_field, state_engine
from rtvcore.sky.annual import AnnualSky, view_suns
from rtvcore.steps.inputs import grid_points, step_engine


def field_engine(job: SamplingJob, scene: Scene, field: str = "open", sky: AnnualSky | None = None):
    """The engine of a shade field: its window groups in their shade states, every other group
    open (``open``: the engine itself)."""
    eng = step_engine(scene, job.engine, job.groups, sky)
    return state_engine(eng, job.states, field_states(job.states, parse_field(job.states, field)))


def run_sample_view_sky(job: SamplingJob, scene_path, points_path, view: str, out,
                        field: str = "open") -> None:
    """The sky lightfield of a view point, in one shade field (``open``: blinds open)."""
    scene = Scene.read(scene_path)
    _sample_view_sky(job, scene, _view_position(points_path, view), field_engine(job, scene, field),
                     view, out, field)


def run_sample_view_suns(job: SamplingJob, scene_path, sky_path, points_path, sky_lf_path,
                         view: str, chunk: int, n_chunks: int, out, field: str = "open") -> None:
    """Sun lightfields for one share of the view suns (skipped where a sun cannot reach), in
    the shade field of the sky lightfield ``sky_lf_path``."""
    scene = Scene.read(scene_path)
    sky = AnnualSky.read(sky_path, luminance=False)
    _sample_view_suns(job, scene, sky, field_engine(job, scene, field, sky), sky_lf_path, view,
                      chunk, n_chunks, out, field)


def run_sample_view(sky_job: SamplingJob, suns_job: SamplingJob, scene_path, sky_path,
                    points_path, view: str, sky_out, suns_out, field: str = "open") -> None:
    """A view point's sky lightfield and all its suns in one job (one sun job per point: one
    start-up and scene read, one engine where both steps' engine settings agree), the same
    files as the sky job and one sun job write: the suns are sampled on the sky lightfield as
    written (``sky_out``), as a separate sun job reads it."""
    scene = Scene.read(scene_path)
    sky = AnnualSky.read(sky_path, luminance=False)
    eng = field_engine(sky_job, scene, field, sky)
    _sample_view_sky(sky_job, scene, _view_position(points_path, view), eng, view, sky_out, field)
    if (suns_job.engine, suns_job.groups, suns_job.states) != (sky_job.engine, sky_job.groups,
                                                                 sky_job.states):
        eng = field_engine(suns_job, scene, field, sky)
    _sample_view_suns(suns_job, scene, sky, eng, sky_out, view, 0, 1, suns_out, field)


def _view_position(points_path, view: str) -> np.ndarray:
    """The position (3,) of view point ``view`` in a points file."""
    _, views = read_points(points_path)
    return views.positions[views.names.index(view)]


def _sample_view_sky(job: SamplingJob, scene: Scene, position, eng, view: str, out,
                     field: str) -> None:
    """Sample and write the sky lightfield of view point ``view`` at ``position`` (3,)."""
    lf = make_point_lightfield(view, position, sample_sky(eng, position, job.lightfield))
    write_lightfields(out, [lf], {"scene_hash": scene.scene_hash, "view": view, "part": "sky",
                                  "field": field}, half=True)


def _sample_view_suns(job: SamplingJob, scene: Scene, sky: AnnualSky, eng, sky_lf_path, view: str,
                      chunk: int, n_chunks: int, out, field: str) -> None:
    """Sample share ``chunk`` of ``n_chunks`` of the view suns on the sky lightfield file
    ``sky_lf_path`` and write them (suns only)."""
    lf = read_lightfields(sky_lf_path, scene.scene_hash)[0]
    suns = view_suns(sky, job.view_sun_spacing)
    idx = sun_share(suns.n, n_chunks, chunk)
    sample_sun_share(eng, lf, suns, idx, sky.mf, job.lightfield)
    write_lightfields(out, [lf], {"scene_hash": scene.scene_hash, "view": view, "part": "suns",
                                  "field": field, "chunk": chunk, "suns": json.dumps(idx.tolist()),
                                  "skipped": int(lf.skipped.sum())}, half=True, with_sky=False)


def chunk_bounds(lightfield_points: int, n: int, chunk: int) -> tuple[int, int]:
    """[start, stop) of point chunk ``chunk`` of a lightfield grid of ``n`` points
    (:func:`rtvcore.job_plan.lightfield_grid_chunks`, as the workflow planned them)."""
    bounds = lightfield_grid_chunks(n, lightfield_points)
    if not 0 <= chunk < max(len(bounds), 1):
        raise InputError(f"point chunk {chunk} does not exist ({n} points in chunks of "
                         f"{lightfield_points})")
    return bounds[chunk] if bounds else (0, 0)


def run_sample_grid_sky(job: SamplingJob, scene_path, points_path, grid: str, chunk: int, out,
                        field: str = "open") -> None:
    """Sky lightfields of the points of one chunk of a lightfield grid, in one shade field."""
    scene = Scene.read(scene_path)
    g = grid_points(points_path, grid)
    a, b = chunk_bounds(job.lightfield_points, len(g.positions), chunk)
    eng = field_engine(job, scene, field)
    fields = [make_point_lightfield(f"{grid}:{k}", g.positions[k],
                                    sample_sky(eng, g.positions[k], job.lightfield))
              for k in range(a, b)]
    write_lightfields(out, fields, {"scene_hash": scene.scene_hash, "grid": grid, "part": "sky",
                                    "field": field, "start": a, "stop": b}, half=True)


def run_sample_grid_suns(job: SamplingJob, scene_path, sky_path, sky_lf_path, grid: str,
                         chunk: int, sun_chunk: int, n_sun_chunks: int, out,
                         field: str = "open") -> None:
    """Sun lightfields of one point chunk for one share of the view suns (suns only), in the
    shade field of its sky lightfields."""
    scene = Scene.read(scene_path)
    sky = AnnualSky.read(sky_path, luminance=False)
    fields = read_lightfields(sky_lf_path, scene.scene_hash)
    suns = view_suns(sky, job.view_sun_spacing)
    idx = sun_share(suns.n, n_sun_chunks, sun_chunk)
    eng = field_engine(job, scene, field, sky)
    for lf in fields:
        sample_sun_share(eng, lf, suns, idx, sky.mf, job.lightfield)
    write_lightfields(out, fields, {"scene_hash": scene.scene_hash, "grid": grid, "part": "suns",
                                    "field": field, "chunk": chunk, "sun_chunk": sun_chunk,
                                    "suns": json.dumps(idx.tolist())}, half=True, with_sky=False)
