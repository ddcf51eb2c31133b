"""An illuminance grid: the hourly illuminance parts of each chunk of its points, and the
whole grid's LM-83 metrics (sDA, ASE, UDI) with the blinds operated by each window group's rule.
"""

from __future__ import annotations

import json

import numpy as np

from rtvcore.errors import InputError
from rtvcore.h5store import atomic_h5, write_csv_atomic
from rtvcore.job_plan import grid_chunks
from rtvcore.metrics.grid import (grid_components, grid_shares, grid_sun_count, hourly_illuminance,
                                  point_metrics)
from rtvcore.outputs.grid_chunks import GRID_SCHEMA, GRID_VERSION, GridChunks
from rtvcore.scene.model import Scene
from rtvcore.settings.jobs import GridChunkJob, ReportJob
from rtvcore.shading import component_states, state_count, state_engine, with_glare_states
from rtvcore.sky.annual import AnnualSky
from rtvcore.steps.inputs import grid_points, step_engine


def run_grid_chunk(job: GridChunkJob, scene_path, sky_path, points_path, grid: str, chunk: int,
                   out) -> None:
    """Hourly illuminance parts of one chunk of a grid's points (``work/grid_chunks``: the sky
    and sun parts with the blinds open and in each shade state, the beam)."""
    scene = Scene.read(scene_path)
    sky = AnnualSky.read(sky_path)
    g = grid_points(points_path, grid)
    a, b = grid_chunks(len(g.positions), job.points, job.grid_jobs)[chunk]
    eng = step_engine(scene, job.engine, job.groups, sky)
    # one component per shade state: every group in its k-th state, each with its own shade
    shading = job.states
    spacing = job.sun_spacing
    states = [state_engine(eng, shading, component_states(shading, k))
              for k in range(1, state_count(shading) + 1)]
    comp = grid_components(eng, states, g.positions[a:b], g.normals[a:b], sky,
                           sun_samples=job.grid_sun_samples, sun_spacing=spacing)
    for k, e in enumerate([eng] + states):   # sky_portals auto: what the pilot chose (the log)
        if e.portal_choice is not None:
            print(f"sky portals, {'blinds open' if k == 0 else f'shade state {k}'}: "
                  f"{'on' if e.portal_choice[0] else 'off'} (pilot gain {e.portal_choice[1]:.2f})")
    attrs = {"grid": grid, "chunk": chunk, "start": a, "stop": b, "scene_hash": scene.scene_hash,
             "weather_sha256": sky.attrs.get("weather_sha256", ""), "sun_spacing": spacing,
             "suns": grid_sun_count(sky, spacing),
             "shade_transmittance": json.dumps([s.states[-1].transmittance for s in shading]),
             "shade_states": json.dumps([[[st.name, st.transmittance, st.reflectance, st.material]
                                          for st in s.states] for s in shading]),
             "window_groups": json.dumps([w.name for w in job.groups])}
    # uncompressed: a work file read once by the grid report and once by the hand-off; gzip
    # took 3.3 s to write and 0.6 s to read per 1270-point chunk for 1.5x less disk
    # (benchmarks/bench_large_grid.py)
    with atomic_h5(out, GRID_SCHEMA, GRID_VERSION, attrs) as f:
        for name in ("open", "closed", "beam", "beam_group"):
            f.create_dataset(name, data=getattr(comp, name))


def run_grid_report(job: ReportJob, sky_path, points_path, grid: str, chunk_paths, csv_out, h5_out,
                    glare_states=None) -> dict:
    """Whole-grid LM-83 metrics: CSV per point and an HDF5 with hourly illuminance.

    The chunks are read one at a time (:class:`~rtvcore.outputs.grid_chunks.GridChunks`): the blinds
    rule from every chunk's beam first, then each chunk's hourly illuminance, written into
    the HDF5 rows of its points, and its per-point metrics.
    """
    import pandas as pd
    sky = AnnualSky.read(sky_path)
    g = grid_points(points_path, grid)
    chunks = GridChunks(chunk_paths)
    if chunks.n != len(g.positions):
        raise InputError(f"grid '{grid}': chunks hold {chunks.n} points, the grid has "
                         f"{len(g.positions)} (a chunk is missing or stale)")
    hours = sky.analysis_hours
    shading = with_glare_states(job.shading, glare_states)
    state = chunks.blinds_states(shading, hours)
    closed = state > 0
    n, a = chunks.n, chunks.n_hours
    parts = []
    attrs = {"window_groups": chunks.window_groups,
             "state_names": json.dumps([list(s.state_names) for s in shading])}
    with atomic_h5(h5_out, "rtv-grid", 1, attrs) as f:
        f["positions"] = g.positions
        ill = f.create_dataset("hourly_illuminance", (n, a), dtype=np.float32)
        f["hours"] = hours
        f["blinds_closed"] = closed
        f["blinds_state"] = state
        beam = f.create_dataset("beam", (n, a), dtype=np.float32)
        for start, stop, c in chunks:
            e = hourly_illuminance(c, state)
            ill[start:stop] = e.astype(np.float32)
            beam[start:stop] = c.beam
            parts.append(point_metrics(e, c.beam))
        da = np.concatenate([m.da300 for m in parts])
        udi = np.concatenate([m.udi for m in parts])
        ase_hours = np.concatenate([m.ase_hours for m in parts])
        sda, ase = grid_shares(da, ase_hours)
        table = pd.DataFrame({"x": g.positions[:, 0], "y": g.positions[:, 1], "z": g.positions[:, 2],
                              "da300": 100 * da, "udi_under_100": 100 * udi[:, 0],
                              "udi_100_2000": 100 * udi[:, 1], "udi_over_2000": 100 * udi[:, 2],
                              "ase_hours": ase_hours,
                              "mean_illuminance": np.concatenate([m.mean_illuminance for m in parts])})
        summary = {"grid": grid, "points": len(g.positions), "sda_300_50": 100 * sda,
                   "ase_1000_250": 100 * ase,
                   "blinds_closed_hours": int(closed.any(axis=0).sum()) if len(closed) else 0}
        f.attrs["summary"] = json.dumps(summary)
        for col in table.columns:
            f[f"table/{col}"] = table[col].to_numpy()
    write_csv_atomic(table, csv_out, "%.3f")
    return summary
