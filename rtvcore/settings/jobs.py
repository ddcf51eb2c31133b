"""Each job family's settings: the part of :class:`~rtvcore.settings.study.StudySettings` its
steps read, as a frozen class whose serialised form is the job's config slice file.

The workflow gives every step only its slice (``results/<study>/config/<step>.json``, written
by a small local rule whose ``params`` hold the slice's text), so Snakemake's params
rerun-trigger rewrites only the slices that changed and only their consumers rerun: a change of
``outputs.dgp_thresholds`` reruns the report, not the lightfields.  A slice holds what the
step computes with, resolved (the engine's and the samplers' settings, not the preset's name),
so it follows from the class by construction: :data:`JOBS` names each step's class and how it
is taken from the study.

A slice file is read back (:func:`load_job`) only as written: its digest must match, so a
hand-edited slice is refused (edit the study config instead).  Every ``rtv`` step command
takes a full study config as well.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, NamedTuple

from rtvcore.engine import EngineSettings, EngineSpec
from rtvcore.errors import ConfigError
from rtvcore.settings.config import STEP_CONFIG_MARK
from rtvcore.sampling.settings import LightfieldSettings
from rtvcore.scene.model import WindowGroup, aperture_text, group_modifiers
from rtvcore.scene.points import GridSpec, ViewSpec
from rtvcore.settings.serial import from_data, to_data
from rtvcore.settings.study import (GlareSettings, ImageSpec, SceneSettings, SiteSettings,
                                    SkySettings, StudySettings, SunlightSettings)
from rtvcore.shading import GroupShading, GroupStates
from rtvcore.sky.schedule import AnalysisSchedule

#: the slice format version (the value of the file's :data:`STEP_CONFIG_MARK` key)
SLICE_VERSION = 2


def engine_spec(study: StudySettings, groups: bool = True, view_suns: bool = True) -> EngineSpec:
    """The study's engine: ``engine``, its settings (the accuracy with ``sky.mf``), and with
    ``groups`` the window groups' modifiers (glazing and apertures); for the radiance engine
    the scene files and the apertures' text.

    ``view_suns``: the step traces views with the view suns (their sun lightfields, glare), the
    only use of the engine's ``view_sun_spacing`` (which rough reflectors get each hour's own
    lobe); the other steps' engines keep the class default, so that a change of
    ``accuracy.view_sun_spacing`` reruns only the steps that read it.
    """
    wg = study.groups if groups else ()
    radiance = study.engine == "radiance"
    settings = EngineSettings.from_accuracy(study.accuracy, study.sky.mf)
    if not view_suns:
        settings = dataclasses.replace(settings, view_sun_spacing=EngineSettings.view_sun_spacing)
    return EngineSpec(name=study.engine, settings=settings,
                      window_groups=tuple(tuple(group_modifiers(g)) for g in wg),
                      rad_files=study.scene.files if radiance else (),
                      rad_text=aperture_text(wg) if radiance else "")


# ---- the job families ------------------------------------------------------------------------

@dataclass(frozen=True)
class SceneJob:
    """``rtv scene compile``: the files, and the window groups' apertures as surfaces (their
    shades are not the scene's business); ``engine: radiance`` accepts every primitive."""

    engine: str
    scene: SceneSettings
    groups: tuple[WindowGroup, ...]


@dataclass(frozen=True)
class PointsJob:
    """``rtv points``: the grids and views (all, or the one grid or view of an item step)."""

    study: str
    grids: tuple[GridSpec, ...]
    views: tuple[ViewSpec, ...]


@dataclass(frozen=True)
class SkyJob:
    """``rtv sky``: the weather file, the sky's subdivision and sun spacing, the site and the
    analysis hours."""

    weather_file: str
    sky: SkySettings
    site: SiteSettings
    schedule: AnalysisSchedule


@dataclass(frozen=True)
class GridChunkJob:
    """``rtv grid-chunk``: the engine with its window groups and their shade states, the
    grid's representative-sun spacing [deg] and sun paths per point, the grid's chunking."""

    engine: EngineSpec
    groups: tuple[WindowGroup, ...]
    states: tuple[GroupStates, ...]
    sun_spacing: float
    grid_sun_samples: int
    points: int
    grid_jobs: int


@dataclass(frozen=True)
class SamplingJob:
    """``rtv sample`` and ``rtv glare-grid sky / suns``: a lightfield's engine and samplers,
    with the window groups' shade states for a shade field (``states``: empty for the
    blinds-open field, whose engine has no groups); for the sun jobs the view suns' spacing
    [deg] and the sun jobs per point; for a lightfield grid its points per chunk."""

    engine: EngineSpec
    lightfield: LightfieldSettings
    groups: tuple[WindowGroup, ...] = ()
    states: tuple[GroupStates, ...] = ()
    view_sun_spacing: float | None = None
    sun_jobs: int | str | None = None
    lightfield_points: int | None = None


@dataclass(frozen=True)
class GlareJob:
    """``rtv view-glare``, ``view-field-glare`` and ``glare-grid glare``: the engine with the
    window groups, the view suns' spacing [deg], the glare sources, the groups' shading; for a
    lightfield grid the grid and its points per chunk (its ``shading`` empty with the blinds
    open, so a shade change leaves it alone; ``glare`` with the grid's own sources)."""

    engine: EngineSpec
    groups: tuple[WindowGroup, ...]
    shading: tuple[GroupShading, ...]
    view_sun_spacing: float
    glare: GlareSettings
    grid: GridSpec | None = None
    lightfield_points: int | None = None


@dataclass(frozen=True)
class GlareStatesJob:
    """``rtv glare-states``: the window groups' shading (the rule ``glare``'s limits)."""

    shading: tuple[GroupShading, ...]


@dataclass(frozen=True)
class ImagesJob:
    """``rtv images``: the engine with the window groups, their shading, one view's pictures,
    their size [px], samples per pixel, false-colour range [cd/m2], and the glare-source
    threshold [cd/m2] and task angle [deg] of their metrics."""

    study: str
    engine: EngineSpec
    groups: tuple[WindowGroup, ...]
    shading: tuple[GroupShading, ...]
    images: tuple[ImageSpec, ...]
    image_size: int
    image_samples: int
    image_range: tuple[float, float]
    glare_threshold: float
    task_angle: float | None


@dataclass(frozen=True)
class SunlightJob:
    """``rtv sunlight``: the engine with the window groups (blinds open), the weather file
    (the site's latitude, longitude and time zone), the model's north and the assessment."""

    engine: EngineSpec
    groups: tuple[WindowGroup, ...]
    weather_file: str
    north_rotation: float
    sunlight: SunlightSettings


@dataclass(frozen=True)
class ReportJob:
    """``rtv grid-report``, ``glare-grid report``, ``handoff``, ``honeybee`` and ``report``:
    the study's name, its window groups and their shading, the grids (one for a lightfield
    grid's report), the weather file and scene files (provenance, EN 17037's diffuse
    irradiance) and the DGP thresholds of the tables; each step's slice holds only its part."""

    study: str
    groups: tuple[WindowGroup, ...] = ()
    shading: tuple[GroupShading, ...] = ()
    grids: tuple[GridSpec, ...] = ()
    weather_file: str | None = None
    scene_files: tuple[str, ...] = ()
    dgp_thresholds: tuple[float, ...] = ()


# ---- the steps -------------------------------------------------------------------------------

def _scene(s: StudySettings, item) -> SceneJob:
    return SceneJob(s.engine, s.scene, s.groups)


def _points(s: StudySettings, item) -> PointsJob:
    return PointsJob(s.study, s.grids, s.views)


def _grid_points(s: StudySettings, item) -> PointsJob:
    return PointsJob(s.study, (s.grid(item),), ())


def _view_point(s: StudySettings, item) -> PointsJob:
    return PointsJob(s.study, (), (s.view(item),))


def _sky(s: StudySettings, item) -> SkyJob:
    return SkyJob(s.weather_file, s.sky, s.site, s.schedule)


def _grid_chunk(s: StudySettings, item) -> GridChunkJob:
    return GridChunkJob(engine_spec(s, view_suns=False), s.groups, tuple(g.states_only() for g in s.shading),
                        s.sky.sun_spacing, s.accuracy.grid_sun_samples, s.chunks.points,
                        s.chunks.grid_jobs)


def _sampling(shade: bool, suns: bool, grid: bool) -> Callable[[StudySettings, str | None], SamplingJob]:
    def build(s: StudySettings, item) -> SamplingJob:
        if grid:
            s.grid(item)     # the item must be a grid
        sun_jobs = (s.chunks.lightfield_sun_jobs if grid else s.chunks.sun_jobs) if suns else None
        return SamplingJob(engine_spec(s, groups=shade, view_suns=suns),
                           LightfieldSettings.from_accuracy(s.accuracy),
                           s.groups if shade else (),
                           tuple(g.states_only() for g in s.shading) if shade else (),
                           s.accuracy.view_sun_spacing if suns else None, sun_jobs,
                           s.chunks.lightfield_points if grid else None)
    return build


def _view_glare(s: StudySettings, item) -> GlareJob:
    return GlareJob(engine_spec(s), s.groups, s.shading, s.accuracy.view_sun_spacing,
                    s.outputs.glare)


def _grid_glare(s: StudySettings, item) -> GlareJob:
    g = s.grid(item)
    operated = g.shades == "operated"
    # the grid's own glare-source definition, else the study's
    glare = dataclasses.replace(s.outputs.glare, sources=g.glare_sources or s.outputs.glare.sources)
    return GlareJob(engine_spec(s, groups=operated), s.groups if operated else (),
                    s.shading if operated else (), s.accuracy.view_sun_spacing, glare,
                    g, s.chunks.lightfield_points)


def _sunlight(s: StudySettings, item) -> SunlightJob:
    if s.outputs.sunlight is None:
        raise ConfigError("step sunlight_exposure: the study sets no outputs.sunlight_exposure")
    return SunlightJob(engine_spec(s, view_suns=False), s.groups, s.weather_file,
                       s.site.north_rotation, s.outputs.sunlight)


def _images(s: StudySettings, item) -> ImagesJob:
    s.view(item)
    o = s.outputs
    return ImagesJob(s.study, engine_spec(s, view_suns=False), s.groups, s.shading,
                     tuple(i for i in o.images if i.view == item), o.image_size, o.image_samples,
                     o.image_range, o.glare.threshold, o.glare.task_angle)


class Step(NamedTuple):
    """A workflow step's settings class, how it is taken from the study, and the config
    section its item is named from (None: no item)."""

    job: type
    build: Callable[[StudySettings, str | None], object]
    item: str | None = None


#: every workflow step that reads settings: its job class, builder and item section
JOBS: dict[str, Step] = {
    "scene": Step(SceneJob, _scene),
    "points": Step(PointsJob, _points),
    "grid_points": Step(PointsJob, _grid_points, "grids"),
    "view_point": Step(PointsJob, _view_point, "views"),
    "sky": Step(SkyJob, _sky),
    "grid_chunk": Step(GridChunkJob, _grid_chunk),
    "grid_report": Step(ReportJob, lambda s, i: ReportJob(s.study, s.groups, s.shading)),
    "sample_view_sky": Step(SamplingJob, _sampling(False, False, False)),
    "sample_view_suns": Step(SamplingJob, _sampling(False, True, False)),
    "sample_view_shade_sky": Step(SamplingJob, _sampling(True, False, False)),
    "sample_view_shade_suns": Step(SamplingJob, _sampling(True, True, False)),
    "view_glare": Step(GlareJob, _view_glare),
    "view_field_glare": Step(GlareJob, _view_glare),
    "glare_states": Step(GlareStatesJob, lambda s, i: GlareStatesJob(s.shading)),
    "sunlight_exposure": Step(SunlightJob, _sunlight),
    "images": Step(ImagesJob, _images, "views"),
    "glare_grid_sky": Step(SamplingJob, _sampling(False, False, True), "grids"),
    "glare_grid_suns": Step(SamplingJob, _sampling(False, True, True), "grids"),
    "glare_grid_shade_sky": Step(SamplingJob, _sampling(True, False, True), "grids"),
    "glare_grid_shade_suns": Step(SamplingJob, _sampling(True, True, True), "grids"),
    "glare_grid": Step(GlareJob, _grid_glare, "grids"),
    "glare_grid_report": Step(ReportJob, lambda s, i: ReportJob(
        s.study, grids=(s.grid(i),), dgp_thresholds=s.outputs.dgp_thresholds), "grids"),
    "handoff": Step(ReportJob, lambda s, i: ReportJob(s.study, s.groups, s.shading, s.grids,
                                                      s.weather_file)),
    "honeybee": Step(ReportJob, lambda s, i: ReportJob(s.study, s.groups, s.shading)),
    "report": Step(ReportJob, lambda s, i: ReportJob(
        s.study, weather_file=s.weather_file, scene_files=s.scene.files,
        dgp_thresholds=s.outputs.dgp_thresholds)),
}

#: steps whose slice is per item, and the config list the item is taken from
ITEM_STEPS = {name: step.item for name, step in JOBS.items() if step.item is not None}


def job_settings(study: StudySettings, step: str, item: str | None = None):
    """The settings of ``step`` (a key of :data:`JOBS`; ``item``: the grid or view name of an
    item step) taken from the study.

    Raises
    ------
    ConfigError
        An unknown step, a missing or unexpected item, an item the study does not define.
    """
    if step not in JOBS:
        raise ConfigError(f"step '{step}' has no config slice; allowed steps: "
                          f"{', '.join(sorted(JOBS))}")
    section = JOBS[step].item
    if (item is None) != (section is None):
        raise ConfigError(f"step '{step}': " + (f"give the {section[:-1]} name"
                                                if item is None else "takes no item"))
    return JOBS[step].build(study, item)


def slice_digest(data) -> str:
    """SHA-256 of a slice's canonical JSON (sorted keys, no spaces)."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def job_text(study: StudySettings, step: str, item: str | None = None) -> str:
    """A step's slice file: its settings serialised, with the step, the class and a digest;
    equal settings give equal text."""
    job = job_settings(study, step, item)
    data = to_data(job)
    doc = {STEP_CONFIG_MARK: SLICE_VERSION, "step": step if item is None else f"{step}/{item}",
           "job": type(job).__name__, "settings": data, "digest": slice_digest(data)}
    return json.dumps(doc, indent=1, sort_keys=True) + "\n"


def write_job(study: StudySettings, step: str, path: str | Path, item: str | None = None) -> None:
    """Write a step's slice file atomically (what the workflow's config rules do)."""
    from rtvcore.h5store import write_text_atomic
    write_text_atomic(path, job_text(study, step, item))


def read_slice(path: str | Path, data: dict, step: str, item: str | None = None,
               steps: tuple[str, ...] | None = None):
    """The settings of a slice file's contents ``data`` (see :func:`load_job`): the slice of
    ``step`` (with ``item``), or of any of ``steps`` (items free)."""
    want = JOBS[step].job
    if data.get(STEP_CONFIG_MARK) != SLICE_VERSION:
        raise ConfigError(f"{path}: a config slice of format {data.get(STEP_CONFIG_MARK)!r}; "
                          f"this rtv writes format {SLICE_VERSION} (rerun the workflow)")
    written = str(data.get("step", "?"))
    expected = step if item is None else f"{step}/{item}"
    if (written.split("/")[0] not in steps) if steps else written != expected:
        raise ConfigError(f"{path}: the config slice of step {written}, given to step "
                          f"{' or '.join(steps) if steps else expected}")
    if data.get("job") != want.__name__:
        raise ConfigError(f"{path}: the slice of step {written} holds "
                          f"{data.get('job')!r} settings; step {step} takes {want.__name__}")
    if data.get("digest") != slice_digest(data.get("settings")):
        raise ConfigError(f"{path}: the config slice was changed after the workflow wrote it; "
                          "edit the study config instead (the workflow rewrites its slices)")
    return from_data(want, data["settings"], f"{path}: settings")


def load_job(path: str | Path, step: str, item: str | None = None):
    """The settings of ``step`` from a slice file the workflow wrote, or from a whole study
    config (YAML or JSON: validated, then :func:`job_settings` with ``item``).

    Raises
    ------
    ConfigError
        A missing or unreadable file, a schema violation, a slice of another step's class or
        one changed after it was written.
    """
    from rtvcore.settings.config import read_config_file, validate_config
    from rtvcore.settings.study import study_settings
    data = read_config_file(path)
    if isinstance(data, dict) and STEP_CONFIG_MARK in data:
        return read_slice(path, data, step, item)
    return job_settings(study_settings(validate_config(data)), step, item)


def points_job(path: str | Path, grid: str | None = None, view: str | None = None) -> PointsJob:
    """``rtv points``' settings: a slice of step ``points``, ``grid_points`` or ``view_point``,
    or a whole study config (its input files checked) with all grids and views, or only
    ``grid`` or ``view``."""
    from rtvcore.settings.config import check_files, read_config_file, validate_config
    from rtvcore.settings.study import study_settings
    data = read_config_file(path)
    if isinstance(data, dict) and STEP_CONFIG_MARK in data:
        return read_slice(path, data, "points", steps=("points", "grid_points", "view_point"))
    cfg = validate_config(data)
    check_files(cfg)
    study = study_settings(cfg)
    if grid is not None or view is not None:
        return PointsJob(study.study, (study.grid(grid),) if grid else (),
                         (study.view(view),) if view else ())
    return job_settings(study, "points")


def engine_settings(cfg: dict) -> EngineSettings:
    """:class:`~rtvcore.engine.EngineSettings` of a validated config (its accuracy, ``sky.mf``):
    for scripts that start from a config."""
    from rtvcore.settings.presets import accuracy_settings
    return EngineSettings.from_accuracy(accuracy_settings(cfg), cfg["sky"]["mf"])


def lightfield_settings(cfg: dict) -> LightfieldSettings:
    """:class:`~rtvcore.sampling.settings.LightfieldSettings` of a config's accuracy: for
    scripts that start from a config."""
    from rtvcore.settings.presets import accuracy_settings
    return LightfieldSettings.from_accuracy(accuracy_settings(cfg))
