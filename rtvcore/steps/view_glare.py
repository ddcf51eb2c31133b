"""A view's annual glare: every direction's hourly Ev, DGP, DGPs and UGR with each window
group's shades in their hourly state (and with the blinds open beside), and the glare rule's
inputs (each view's DGP in each state of the groups it sees) and states."""

from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np

from rtvcore.engine import views_take_shade_states
from rtvcore.errors import InputError
from rtvcore.h5store import atomic_h5, write_columns_csv_atomic
from rtvcore.metrics.annual_glare import sun_discs
from rtvcore.outputs.grid_chunks import glare_blinds_columns, grid_hour_columns
from rtvcore.scene.model import Scene, group_modifiers
from rtvcore.scene.points import read_points
from rtvcore.settings.jobs import GlareJob, GlareStatesJob
from rtvcore.shading import (GroupShading, field_name, hour_states, state_engine,
                             with_glare_states)
from rtvcore.sky.annual import AnnualSky, view_suns
from rtvcore.steps.inputs import step_engine, view_field_paths, view_lightfield


def view_hour_states(shading: Sequence[GroupShading], blinds_h5, hours: np.ndarray) -> np.ndarray:
    """(g, a) int8, each window group's shade state in a view's analysis ``hours``: the states
    of the grid ``blinds_h5`` (grids/<grid>.h5, its ``blinds_state``) in those hours, or
    without a grid each group's rule alone (``lm83`` leaves the group open; ``glare`` reads
    its schedule, the study's work/glare_states.h5: :func:`~rtvcore.shading.with_glare_states`)."""
    import h5py
    if blinds_h5 is None:
        return hour_states(shading, np.zeros((len(shading), len(hours)), dtype=bool), hours)
    with h5py.File(blinds_h5, "r") as f:
        gh, state = f["hours"][()], f["blinds_state"][()]
    idx = grid_hour_columns(gh, hours)
    if (idx < 0).any() or len(state) != len(shading):
        raise InputError(f"the grid's blinds states ({len(state)} groups, {len(gh)} hours) do not "
                         f"cover the view's {len(shading)} groups and {len(hours)} hours: a stale "
                         "grid", str(blinds_h5))
    return state[:, idx]


def operated_view_glare(eng, fields: dict, shading, states: np.ndarray, sky: AnnualSky,
                        position: np.ndarray, directions: np.ndarray, up: np.ndarray,
                        hours: np.ndarray, engines: dict | None = None, **glare) -> dict:
    """Annual glare of a view's directions with each window group in its shade state.

    The hours are taken per combination of the groups' states: with every group open, the
    open lightfield; else the shade field sampled with that combination if the view has one
    (:func:`rtvcore.shading.view_fields`), or the superposition of the one-group fields
    (:class:`~rtvcore.sampling.superposed.SuperposedLightfield`).  Each hour's sun discs are
    traced in the engine of its combination (a closed diffusing shade shows no disc).

    Parameters
    ----------
    eng : the study engine (blinds open)
    fields : {field name: PointLightfield}, ``open`` and the shade fields
        (:func:`rtvcore.shading.field_name`) the states use: the combination's own, or each
        changed group's alone
    shading : the groups' :class:`~rtvcore.shading.GroupShading`
    states : (g, a) int, each group's state index in the ``hours``
    sky, position, directions (k, 3), up (3,), hours (a,) : as ``annual_view_glare``
    engines : {combination: engine}, the state engines made so far, kept across calls (a
        material state builds a whole engine)
    glare : its keyword arguments (threshold, task_angle, sources)

    Returns
    -------
    dict of (k, a) float64, the keys of ``annual_view_glare``
    """
    from rtvcore.metrics.annual_glare import annual_view_glare
    from rtvcore.sampling.superposed import SuperposedLightfield

    out = None
    states = np.asarray(states)
    if len(states):
        combos, which = np.unique(states.T, axis=0, return_inverse=True)
    else:                                   # no window groups
        combos, which = np.zeros((1, 0), dtype=np.int8), np.zeros(len(hours), dtype=np.int64)
    for c, combo in enumerate(combos):
        cols = np.flatnonzero(which.ravel() == c)
        changed = tuple((g, int(k)) for g, k in enumerate(combo) if k > 0)
        names = [field_name(shading, (f,)) for f in changed]
        missing = [n for n in names if n not in fields]
        if field_name(shading, changed) in fields:        # the combination as sampled
            lf = fields[field_name(shading, changed)]
        elif missing:
            raise InputError(f"the view's shade field(s) {', '.join(missing)} were not sampled "
                             f"(have: {', '.join(sorted(fields))}); rerun the workflow")
        else:
            # where the eye sees a changed group's glazing, that group's field alone
            slot = np.full(len(shading) + 1, -1)
            slot[[g for g, _ in changed]] = np.arange(len(changed))
            slot[[g for g, k in enumerate(combo) if k == 0]] = 0   # open: as in the first field
            lf = SuperposedLightfield([fields[n] for n in names] + [fields["open"]],
                                      [1.0] * len(names) + [1.0 - len(names)],
                                      lambda d: slot[eng.seen_group(position, d)])
        h = hours[cols]
        engines = {} if engines is None else engines
        key = tuple(int(k) for k in combo)
        if key not in engines:
            engines[key] = state_engine(eng, shading, combo)
        discs = sun_discs(engines[key], position, sky.sun_direction[h], sky.direct_normal[h])
        res = annual_view_glare(lf, sky, directions, up, hours=h, **discs, **glare)
        if out is None:
            out = {key: np.full((len(directions), len(hours)), np.nan) for key in res}
        for key in res:
            out[key][:, cols] = res[key]
    return out


class ViewGlareInputs(NamedTuple):
    """What a view's glare steps read (:func:`_view_glare_inputs`)."""

    scene: Scene
    sky: AnnualSky            # with the view suns' hour map
    views: object             # the points file's views
    index: int                # this view's
    fields: dict              # {shade field name: PointLightfield}
    skipped: int              # suns the open sun files skipped
    engine: object            # the study engine, blinds open
    glare: dict               # annual_view_glare's keyword arguments


def _view_glare_inputs(job: GlareJob, scene_path, sky_path, points_path, view: str,
                       lf_paths) -> ViewGlareInputs:
    """Read what a view's glare steps take (:class:`ViewGlareInputs`)."""
    scene = Scene.read(scene_path)
    sky = AnnualSky.read(sky_path)
    _, views = read_points(points_path)
    i = views.names.index(view)
    by_field = view_field_paths(lf_paths)
    if "open" not in by_field:
        raise InputError(f"view '{view}': no open lightfield among {len(lf_paths)} file(s)")
    fields, skipped = {}, 0
    for name, paths in by_field.items():
        fields[name], n_skip = view_lightfield(paths, scene.scene_hash)
        skipped = n_skip if name == "open" else skipped
    # map hours to the view suns: swap the sky's hour map for the coarser one
    sky.suns = view_suns(sky, job.view_sun_spacing)
    glare = {**job.glare.keywords(), "progress": True}
    return ViewGlareInputs(scene, sky, views, i, fields, skipped,
                           step_engine(scene, job.engine, job.groups, sky), glare)


def run_view_glare(job: GlareJob, scene_path, sky_path, points_path, view: str, lf_paths, out,
                   blinds_h5=None, glare_states=None) -> dict:
    """Annual glare table for every direction of a view, with the window groups' shades in
    their hourly states (:func:`view_hour_states`; ``blinds_h5``, a grids/<grid>.h5, gives the
    states and labels the hours with its LM-83 rule; ``glare_states``, the study's
    work/glare_states.h5 where a group's rule is ``glare``) and with the blinds open beside."""
    scene, sky, views, i, fields, skipped, eng, glare = _view_glare_inputs(
        job, scene_path, sky_path, points_path, view, lf_paths)
    dirs = views.directions[views.direction_view == i]
    names = [n for n, v in zip(views.direction_names, views.direction_view) if v == i]
    shading = with_glare_states(job.shading, glare_states)
    hours = sky.analysis_hours
    # blinds open: each hour's own sun disc, seen directly and in mirrors (exact)
    opened = operated_view_glare(eng, fields, shading, np.zeros((len(shading), len(hours)), np.int8),
                                 sky, views.positions[i], dirs, views.up[i], hours, **glare)
    states = view_hour_states(shading, blinds_h5, hours)
    if not views_take_shade_states(job.engine.name):
        states[:] = 0          # no shade fields were sampled: the table says blinds open
    operated = states.any()
    res = (operated_view_glare(eng, fields, shading, states, sky, views.positions[i], dirs,
                               views.up[i], hours, **glare) if operated else opened)
    metric_cols = {"ev": "ev", "dgp": "dgp", "dgps": "dgps", "ugr": "ugr",
                   "max_luminance": "max_lum", "source_luminance": "source_lum",
                   "source_omega": "source_omega"}
    # one row per (direction, hour), the directions one after another
    n = len(names)
    table = {"month": np.tile(sky.month[hours], n), "day": np.tile(sky.day[hours], n),
             "hour": np.tile(sky.hour[hours], n), "direction": np.repeat(names, len(hours))}
    table.update({col: np.concatenate([res[key][j] for j in range(n)])
                  for col, key in metric_cols.items()})
    if operated:
        table.update({f"{col}_open": np.concatenate([opened[col][j] for j in range(n)])
                      for col in ("ev", "dgp", "dgps", "ugr")})
    for col, val in glare_blinds_columns([g.name for g in job.groups], blinds_h5, hours).items():
        table[col] = val if isinstance(val, str) else np.tile(val, n)
    if operated:
        table["blinds"] = "operated"
        for g, s in enumerate(shading):
            table[f"state_{s.name}"] = np.tile(np.asarray(s.state_names)[states[g]], n)
    write_columns_csv_atomic(table, out)
    return {"view": view, "suns_sampled": len(fields["open"].suns), "suns_skipped": skipped,
            "shade_fields": sorted(set(fields) - {"open"}),
            "hours_shaded": int(states.any(axis=0).sum())}


#: work/glare_fields/<view>.h5 and work/glare_states.h5: the glare rule's inputs and states
GLARE_FIELDS_SCHEMA, GLARE_STATES_SCHEMA = "rtv-glare-fields", "rtv-glare-states"


def run_view_field_glare(job: GlareJob, scene_path, sky_path, points_path, view: str, lf_paths,
                         out) -> None:
    """The glare rule's input from one view: for each window group whose rule is ``glare``,
    the DGP of the view directions that see it in each of its states, the other groups open
    (its shade fields), over the analysis hours: ``dgp/<group>`` (s + 1, m, a) float32 and
    ``sees/<group>`` (directions,) bool (:func:`rtvcore.outputs.exports.groups_in_view`)."""
    from rtvcore.outputs.exports import groups_in_view
    scene, sky, views, i, fields, _, eng, glare = _view_glare_inputs(
        job, scene_path, sky_path, points_path, view, lf_paths)
    dirs = views.directions[views.direction_view == i]
    shading = job.shading
    mods = [group_modifiers(g) for g in job.groups]
    hours = sky.analysis_hours
    sees = np.array([groups_in_view(scene, mods, views.positions[i], d) for d in dirs],
                    dtype=bool).reshape(len(dirs), len(shading))
    with atomic_h5(out, GLARE_FIELDS_SCHEMA, 1, {"view": view}) as f:
        f["hours"] = hours
        for g, s in enumerate(shading):
            if s.rule != "glare":
                continue
            seen = sees[:, g]
            dgp = np.zeros((len(s.states) + 1, int(seen.sum()), len(hours)), dtype=np.float32)
            for k in range(len(s.states) + 1 if seen.any() else 0):
                states = np.zeros((len(shading), len(hours)), dtype=np.int8)
                states[g] = k
                dgp[k] = operated_view_glare(eng, fields, shading, states, sky, views.positions[i],
                                             dirs[seen], views.up[i], hours, **glare)["dgp"]
            f[f"dgp/{s.name}"] = dgp
            f[f"sees/{s.name}"] = seen


def run_glare_states(job: GlareStatesJob, field_paths, out) -> dict:
    """The glare rule's states of the study (``work/glare_states.h5``): per group whose rule is
    ``glare``, ``states/<group>`` (8760,) int8 from every view's ``work/glare_fields/<view>.h5``
    (:func:`rtvcore.metrics.annual_glare.most_open_state`; open outside the analysis hours)."""
    from rtvcore.h5store import open_checked
    from rtvcore.metrics.annual_glare import most_open_state
    shading = [s for s in job.shading if s.rule == "glare"]
    parts: dict[str, list] = {s.name: [] for s in shading}
    hours = None
    for p in field_paths:
        with open_checked(p, GLARE_FIELDS_SCHEMA, 1) as f:
            h = f["hours"][()]
            if hours is not None and not np.array_equal(h, hours):
                raise InputError("holds other analysis hours than the other views' (a stale "
                                 "file: rerun view_field_glare)", str(p))
            hours = h
            for s in shading:
                if f"dgp/{s.name}" not in f:
                    raise InputError(f"no glare of window group '{s.name}' (a stale file: rerun "
                                     "view_field_glare)", str(p))
                parts[s.name].append(f[f"dgp/{s.name}"][()])
    summary = {}
    with atomic_h5(out, GLARE_STATES_SCHEMA, 1) as f:
        for s in shading:
            dgp = (np.concatenate(parts[s.name], axis=1) if parts[s.name]
                   else np.zeros((len(s.states) + 1, 0, 0)))
            year = np.zeros(8760, dtype=np.int8)
            if hours is not None:
                year[hours] = most_open_state(dgp, s.glare_limit)
            f[f"states/{s.name}"] = year
            summary[s.name] = {"directions": int(dgp.shape[1]),
                               "hours_shaded": int((year > 0).sum())}
    return summary
