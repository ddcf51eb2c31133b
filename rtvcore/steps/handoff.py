"""The hand-off of a study's grids: ``compliance.csv`` (LEED, EN 17037, WELL, BREEAM),
``blinds/<group>.csv`` (each window group's state per hour) and the honeybee folder."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from rtvcore.h5store import write_csv_atomic
from rtvcore.metrics.compliance import EN17037_DAYLIGHT_HOURS, daylight_hours
from rtvcore.metrics.grid import hourly_illuminance
from rtvcore.outputs.exports import (DEFAULT_BREEAM_SPACE_TYPE, GridCompliance, HoneybeeFolder, analysis_hours,
                                     blinds_schedules, compliance_rows, glare_rule_schedule,
                                     groups_in_view)
from rtvcore.outputs.grid_chunks import GridChunks
from rtvcore.scene.model import Scene, group_modifiers
from rtvcore.scene.points import read_points
from rtvcore.settings.jobs import ReportJob
from rtvcore.shading import with_glare_states
from rtvcore.sky.weather import read_weather


def run_handoff(job: ReportJob, sky_path, grid_chunk_paths: dict[str, list], out_dir,
                scene_path=None, points_path=None, glare_csvs=(), glare_states=None) -> dict:
    """compliance.csv and blinds/<group>.csv of a study (the honeybee folder: :func:`run_honeybee`).

    Each grid's chunks are read one at a time (:class:`~rtvcore.outputs.grid_chunks.GridChunks`).

    Parameters
    ----------
    job : the study's window groups, their shading, its grids and weather file
    sky_path : path of sky.h5
    grid_chunk_paths : dict grid -> the grid's chunk files (``work/grid/<grid>/chunk_*.h5``)
    out_dir : path, results/<study>
    scene_path, points_path, glare_csvs : optional
        scene.h5, points.h5 and glare/<view>.csv: add the glare rule's state
        (column ``glare_rule``) to the blinds schedules.
    glare_states : path of the study's work/glare_states.h5 (groups whose rule is ``glare``)

    Returns
    -------
    dict: the LEED points and EN 17037 levels (for the log)
    """
    out_dir = Path(out_dir)
    groups = [g.name for g in job.groups]
    table, hours, hoys = analysis_hours(sky_path)
    w = read_weather(job.weather_file)
    if len(w.dhi) != len(table):
        raise ValueError(f"weather has {len(w.dhi)} hours, the sky {len(table)}")
    day_mask = daylight_hours(w.dhi, EN17037_DAYLIGHT_HOURS)
    space_types = {g.name: g.breeam_space_type for g in job.grids}
    shading = with_glare_states(job.shading, glare_states)
    # LEED and WELL take LM-83's blinds, whatever rule operates a group in the building (a group
    # of rule open has no shades)
    lm83 = [s if s.rule == "open" else dataclasses.replace(s, rule="lm83", schedule=None)
            for s in shading]
    closed, parts = {}, []
    for grid, paths in grid_chunk_paths.items():
        chunks = GridChunks(paths)
        closed[grid] = chunks.blinds_states(shading, hours)
        leed_states = chunks.blinds_states(lm83, hours)
        comp = GridCompliance(grid, hours, day_mask, space_types.get(grid, DEFAULT_BREEAM_SPACE_TYPE))
        for _, _, c in chunks:
            comp.add(hourly_illuminance(c, leed_states), hourly_illuminance(c), c.beam,
                     c.beam_group, leed_states)
        parts.append((comp, comp.ase()))
    with h5py.File(sky_path, "r") as f:
        sun_up = f["sun/altitude"][()] > 0
    sun_up[hours] = False
    comp = compliance_rows(parts, day_mask, int(sun_up.sum()))
    write_csv_atomic(comp, out_dir / "compliance.csv", "%.2f")
    tabs = blinds_schedules(table.iloc[hours].reset_index(drop=True), closed, groups,
                            [s.state_names for s in shading])
    if glare_csvs and scene_path is not None and points_path is not None:
        scene = Scene.read(scene_path)
        _, views = read_points(points_path)
        mods = [group_modifiers(g) for g in job.groups]
        sees = {(views.names[int(vi)], name): groups_in_view(scene, mods, views.positions[int(vi)], d)
                for name, vi, d in zip(views.direction_names, views.direction_view, views.directions)}
        rule = glare_rule_schedule({Path(p).stem: pd.read_csv(p) for p in glare_csvs}, sees, hoys,
                                   len(groups))
        for k, name in enumerate(groups):
            tabs[name]["glare_rule"] = rule[k].astype(np.int8)
    for name, t in tabs.items():
        write_csv_atomic(t, out_dir / "blinds" / f"{name}.csv")
    return {"grids": comp.get("grid", pd.Series(dtype=str)).tolist(),
            "leed_points": int(comp["leed_points"].iloc[0]) if len(comp) else None,
            "en17037": comp.get("en17037_level", pd.Series(dtype=str)).tolist()}


def run_honeybee(job: ReportJob, sky_path, grid_chunk_paths: dict[str, list], out_dir,
                 glare_states=None) -> None:
    """The honeybee folder ``out_dir/honeybee`` of a study, each grid's chunks read one at a
    time (its own job beside :func:`run_handoff`, so the report need not wait for it).

    Parameters
    ----------
    job : the study's window groups' shading
    sky_path : path of sky.h5
    grid_chunk_paths : dict grid -> the grid's chunk files (``work/grid/<grid>/chunk_*.h5``)
    out_dir : path, results/<study>
    glare_states : path of the study's work/glare_states.h5 (groups whose rule is ``glare``)
    """
    _, hours, hoys = analysis_hours(sky_path)
    shading = with_glare_states(job.shading, glare_states)
    hb = HoneybeeFolder(Path(out_dir) / "honeybee", hoys, [s.name for s in shading],
                        [len(s.states) for s in shading])
    for grid, paths in grid_chunk_paths.items():
        chunks = GridChunks(paths)
        closed = chunks.blinds_states(shading, hours)
        hb.write_grid(grid, ((a, b, c, hourly_illuminance(c, closed)) for a, b, c in chunks),
                      chunks.n, closed)
    hb.finish()
