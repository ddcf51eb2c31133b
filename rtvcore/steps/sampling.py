"""Lightfields: the sky and sun lightfields of a view point, and of the points of one chunk of
a lightfield grid, each in one shade field (:func:`rtvcore.shading.field_name`; ``open``: the
blinds open).  The sun jobs sample one share of the view suns each (sun-only files; the sky
stays in the sky job's file)."""

from __future__ import annotations

import json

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
    _, views = read_points(points_path)
    i = views.names.index(view)
    eng = field_engine(job, scene, field)
    s = sample_sky(eng, views.positions[i], job.lightfield)
    lf = make_point_lightfield(view, views.positions[i], s)
    write_lightfields(out, [lf], {"scene_hash": scene.scene_hash, "view": view, "part": "sky",
                                  "field": field}, half=True)


def run_sample_view_suns(job: SamplingJob, scene_path, sky_path, points_path, sky_lf_path,
                         view: str, chunk: int, n_chunks: int, out, field: str = "open") -> None:
    """Sun lightfields for one share of the view suns (skipped where a sun cannot reach), in
    the shade field of the sky lightfield ``sky_lf_path``."""
    scene = Scene.read(scene_path)
    sky = AnnualSky.read(sky_path, luminance=False)
    lf = read_lightfields(sky_lf_path, scene.scene_hash)[0]
    suns = view_suns(sky, job.view_sun_spacing)
    idx = sun_share(suns.n, n_chunks, chunk)
    eng = field_engine(job, scene, field, sky)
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
