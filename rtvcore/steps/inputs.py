"""What the steps share: the step's engine (checked against the sky and the scene), a grid of
the points file, a view's lightfields by shade field; for scripts, a whole study's engine and
sky."""

from __future__ import annotations

from typing import Sequence

from rtvcore.engine import EngineSpec, engine_for
from rtvcore.errors import InputError
from rtvcore.sampling.lightfield import read_merged_lightfields
from rtvcore.scene.model import Scene, WindowGroup, check_window_groups
from rtvcore.scene.points import Grid, read_points
from rtvcore.sky.annual import AnnualSky


def step_engine(scene: Scene, spec: EngineSpec, groups: Sequence[WindowGroup] = (),
                sky: AnnualSky | None = None):
    """The engine of ``spec`` with its window ``groups`` (checked against the scene's glazing).

    ``sky``: the annual sky the step combines with the engine's coefficients, whose subdivision
    must be the engine's (``sky.mf`` of the config; else :class:`~rtvcore.errors.InputError`
    naming both).
    """
    mf = spec.settings.mf
    if sky is not None and sky.mf != mf:
        raise InputError(f"the sky file has MF {sky.mf} (sky.mf when rtv sky ran) but config.sky.mf "
                         f"is {mf}, the engine's: rebuild the sky with sky.mf {mf} or set sky.mf to "
                         f"{sky.mf}")
    check_window_groups(scene, groups)
    return engine_for(scene, spec)


def view_lightfield(lf_paths, scene_hash: str):
    """A view point's lightfield from its sky file and sun files: (PointLightfield, suns skipped)."""
    fields, skipped = read_merged_lightfields(lf_paths, scene_hash)
    return fields[0], int(skipped[0])


def view_field_paths(lf_paths) -> dict[str, list[str]]:
    """A view's lightfield files by shade field (their ``field`` attribute; ``open`` for files
    written without one), each list its sky file first, then its sun files."""
    import h5py
    out: dict[str, list[str]] = {}
    for p in lf_paths:
        with h5py.File(p, "r") as f:
            field, part = str(f.attrs.get("field", "open")), str(f.attrs.get("part", ""))
        paths = out.setdefault(field, [])
        paths.insert(0, str(p)) if part == "sky" else paths.append(str(p))
    return out


def study_engine(study, scene: Scene, accuracy=None, sky: AnnualSky | None = None):
    """The engine of a whole study (a :class:`~rtvcore.settings.study.StudySettings`) with its
    window groups, at its accuracy or ``accuracy``: for scripts and the trade-off study."""
    import dataclasses
    from rtvcore.settings.jobs import engine_spec
    if accuracy is not None:
        study = dataclasses.replace(study, accuracy=accuracy)
    return step_engine(scene, engine_spec(study), study.groups, sky)


def study_sky(settings) -> AnnualSky:
    """The annual sky of a :class:`~rtvcore.settings.jobs.SkyJob` or a whole
    :class:`~rtvcore.settings.study.StudySettings` (its weather file, sky, site and schedule)."""
    from rtvcore.sky.annual import build_sky
    from rtvcore.sky.weather import read_weather
    return build_sky(read_weather(settings.weather_file), settings.sky.mf,
                     settings.site.ground_reflectance, settings.site.north_rotation,
                     settings.schedule, settings.sky.sun_spacing)


def grid_points(points_path, grid: str) -> Grid:
    """The grid ``grid`` of a points file (:class:`~rtvcore.errors.InputError` if absent)."""
    grids, _ = read_points(points_path)
    g = next((x for x in grids if x.name == grid), None)
    if g is None:
        raise InputError(f"grid '{grid}' is not in the points file", str(points_path))
    return g
