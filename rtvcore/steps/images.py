"""The pictures of a view: fisheyes of the configured hours, traced pixel by pixel with each
window group's shades in that hour's state, as Radiance HDR and false-colour PNG, with the
hour's sky as Radiance reads it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rtvcore.engine import views_take_shade_states
from rtvcore.outputs.grid_chunks import grid_hour_columns
from rtvcore.scene.model import Scene
from rtvcore.scene.points import read_points
from rtvcore.settings.jobs import ImagesJob
from rtvcore.shading import state_engine, with_glare_states
from rtvcore.sky.annual import AnnualSky, hour_index
from rtvcore.steps.inputs import step_engine
from rtvcore.steps.view_glare import view_hour_states


def image_states(job: ImagesJob, blinds_h5, hour: int, glare_states=None) -> np.ndarray:
    """(g,) int, each window group's shade state in one hour of the year for a picture: the
    grid's (:func:`~rtvcore.steps.view_glare.view_hour_states`) in an analysis hour, else its
    rule alone (``lm83`` open); all open with an engine that cannot shade one group alone."""
    import h5py
    n = len(job.groups)
    if not views_take_shade_states(job.engine.name):
        return np.zeros(n, dtype=np.int64)
    if blinds_h5 is not None:
        with h5py.File(blinds_h5, "r") as f:
            if grid_hour_columns(f["hours"][()], [hour])[0] < 0:
                blinds_h5 = None
    shading = with_glare_states(job.shading, glare_states)
    return view_hour_states(shading, blinds_h5, np.array([hour]))[:, 0].astype(np.int64)


def run_images(job: ImagesJob, scene_path, sky_path, points_path, view: str, out_dir,
               blinds_h5=None, glare_states=None) -> list[str]:
    """Fisheye pictures of the configured hours for one view point, traced pixel by pixel,
    with each window group's shades in that hour's state (:func:`image_states`).

    Per picture ``images/<view>_<direction>_<MMDD>_<HH>[_360]``: a Radiance HDR (``VIEW=``
    with the eye position) and a false-colour PNG on the study's scale with its Ev, DGP and
    UGR; per hour ``images/<view>_<MMDD>_<HH>_sky.rad/.cal``, the hour's sky and sun as
    Radiance reads them (:mod:`rtvcore.sky.radsky`).
    """
    from rtvcore.geometry.view_geometry import fisheye_pixels, parse_view
    from rtvcore.outputs.images import false_colour, picture_metrics, write_fisheye
    from rtvcore.sky.radsky import write_hour_sky
    from rtvcore.outputs.render import render_fisheye, view_string

    scene = Scene.read(scene_path)
    sky = AnnualSky.read(sky_path)
    _, views = read_points(points_path)
    i = views.names.index(view)
    eng = step_engine(scene, job.engine, job.groups, sky)
    shading = job.shading
    size, samples, scale = job.image_size, job.image_samples, job.image_range
    seed = job.engine.settings.seed
    written = []
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    pos = views.positions[i]
    for spec in job.images:
        if spec.view != view:
            continue
        h = hour_index(sky, spec.month, spec.day, spec.hour)
        when = f"{spec.month:02d}{spec.day:02d}_{int(spec.hour):02d}"
        sun, dni = sky.sun_direction[h].astype(np.float64), float(sky.direct_normal[h])
        write_hour_sky(out_dir, f"{view}_{when}_sky", sky.patch_luminance[h], sky.mf, sun, dni)
        angle = spec.angle
        states = image_states(job, blinds_h5, h, glare_states)
        hour_eng = state_engine(eng, shading, states)
        shades = ", ".join(f"{s.name} {s.state_names[k]}" for s, k in zip(shading, states) if k)
        for j in np.flatnonzero(views.direction_view == i):
            name = f"{view}_{views.direction_names[j]}_{when}" + ("_360" if angle == 360 else "")
            text = view_string(views.directions[j], views.up[i], angle, vp=pos)
            lum = render_fisheye(hour_eng, pos, views.directions[j], views.up[i], sky.patch_luminance[h],
                                 sun, dni, size=size, angle=angle, samples=samples, seed=seed + j)
            write_fisheye(out_dir / f"{name}.hdr", lum, text)
            pv = parse_view(text)
            metrics = picture_metrics(lum, pv, job.glare_threshold, job.task_angle)
            sun_px, sun_lum = None, 0.0
            if dni > 0 and sun[2] > 0:
                row, col, seen = fisheye_pixels(sun[None], size, size, pv)
                if seen[0] and lum[row[0], col[0]] > scale[1]:
                    disc = dni * float(hour_eng.sun_disc_radiance(pos, sun[None], sun)[0])
                    sun_px = (int(row[0]), int(col[0]))
                    sun_lum = max(disc, float(lum[sun_px]))
            title = (f"{job.study}  {view} {views.direction_names[j]}  "
                     f"{spec.day}/{spec.month} {int(spec.hour):02d}:00"
                     + ("  (360 deg)" if angle == 360 else "")
                     + (f"  shades: {shades}" if shades else ""))
            false_colour(out_dir / f"{name}.png", lum, pv, title, scale, metrics, sun_px, sun_lum)
            written.append(name)
    (out_dir / f"{view}.done").write_text("\n".join(written) + "\n")
    return written
