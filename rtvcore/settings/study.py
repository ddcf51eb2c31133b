"""The study's settings as one frozen tree, built once from the validated config.

:func:`study_settings` turns the output of :func:`rtvcore.settings.config.validate_config`
(defaults filled in, cross-checked) into :class:`StudySettings`; below the config layer every
step reads its part of this tree (:mod:`rtvcore.settings.jobs`), never the config mapping.
Each section's type lives where it is consumed (a grid's :class:`~rtvcore.scene.points.GridSpec`
in the scene layer, the analysis hours' :class:`~rtvcore.sky.schedule.AnalysisSchedule` in the
sky layer, a window group's shading in :mod:`rtvcore.shading`); the ones only the steps read
are here.
"""

from __future__ import annotations

from dataclasses import dataclass

from rtvcore.errors import ConfigError
from rtvcore.job_plan import ChunkSettings
from rtvcore.metrics.glare_indices import SOURCE_THRESHOLD
from rtvcore.scene.model import MeshSpec, WindowGroup
from rtvcore.scene.points import GridSpec, ViewSpec, named_directions
from rtvcore.settings.presets import AccuracySettings, accuracy_settings
from rtvcore.shading import GLARE_LIMIT, GroupShading, ShadeState
from rtvcore.sky.schedule import AnalysisSchedule


@dataclass(frozen=True)
class SceneSettings:
    """Config ``scene``: Radiance files in order, meshes, tessellation tolerance [m], and
    whether inline ``!command`` lines run."""

    files: tuple[str, ...]
    meshes: tuple[MeshSpec, ...] = ()
    tessellation_tolerance: float = 0.01
    allow_commands: bool = False


@dataclass(frozen=True)
class SiteSettings:
    """Config ``site``: ground reflectance and the angle [deg] from +Y to true north
    (counter-clockwise)."""

    ground_reflectance: float = 0.2
    north_rotation: float = 0.0


@dataclass(frozen=True)
class SkySettings:
    """Config ``sky``: Reinhart subdivision and the grids' representative-sun spacing [deg]."""

    mf: int = 4
    sun_spacing: float = 6.0


@dataclass(frozen=True)
class GlareSettings:
    """How a view's glare sources are found (config ``outputs.glare_threshold`` [cd/m2],
    ``glare_sources``, ``task_angle`` [deg] or None)."""

    threshold: float = SOURCE_THRESHOLD
    sources: str = "evalglare"
    task_angle: float | None = None

    def keywords(self) -> dict:
        """:func:`rtvcore.metrics.annual_glare.annual_view_glare`'s keyword arguments."""
        return {"threshold": self.threshold, "task_angle": self.task_angle, "sources": self.sources}


@dataclass(frozen=True)
class ImageSpec:
    """A picture (config ``outputs.images[]``): a view, the hour (month, day, hour ending,
    standard time) and the fisheye's angle [deg]."""

    view: str
    month: int
    day: int
    hour: float
    angle: float = 180.0


@dataclass(frozen=True)
class SunlightSettings:
    """EN 17037 exposure to sunlight (config ``outputs.sunlight_exposure``): the day assessed,
    the minimum solar altitude [deg] and the floor level [m] of the reference points."""

    month: int
    day: int
    min_altitude: float
    floor_z: float = 0.0


@dataclass(frozen=True)
class OutputSettings:
    """Config ``outputs``: the pictures, their size [px], samples per pixel and false-colour
    range [cd/m2], the glare-source definition and the DGP thresholds of the tables."""

    images: tuple[ImageSpec, ...] = ()
    image_size: int = 400
    image_samples: int = 8
    image_range: tuple[float, float] = (10.0, 100000.0)
    glare: GlareSettings = GlareSettings()
    dgp_thresholds: tuple[float, ...] = (0.35, 0.40, 0.45)
    sunlight: SunlightSettings | None = None


@dataclass(frozen=True)
class StudySettings:
    """A validated study config as typed settings.

    ``groups`` and ``shading`` are the window groups in config order: what the scene sees
    of each (glazing modifiers, apertures) and its shade states and rule.
    """

    study: str
    engine: str
    scene: SceneSettings
    weather_file: str
    site: SiteSettings
    sky: SkySettings
    schedule: AnalysisSchedule
    grids: tuple[GridSpec, ...]
    views: tuple[ViewSpec, ...]
    groups: tuple[WindowGroup, ...]
    shading: tuple[GroupShading, ...]
    accuracy: AccuracySettings
    chunks: ChunkSettings
    outputs: OutputSettings

    def grid(self, name: str) -> GridSpec:
        """The grid of this name (:class:`~rtvcore.errors.ConfigError` naming the grids
        otherwise)."""
        return _named(self.grids, name, "grids")

    def view(self, name: str) -> ViewSpec:
        """The view of this name (:class:`~rtvcore.errors.ConfigError` naming the views
        otherwise)."""
        return _named(self.views, name, "views")


def _named(items, name: str, section: str):
    for x in items:
        if x.name == name:
            return x
    raise ConfigError(f"config.{section}: no entry named '{name}'; defined: "
                      f"{', '.join(x.name for x in items) or 'none'}")


def _point_check(value) -> str:
    return "off" if value is False else str(value)


def _polygon(points) -> tuple:
    return tuple(tuple(float(x) for x in p) for p in points)


def _grid(g: dict) -> GridSpec:
    return GridSpec(
        name=g["name"], floor=_polygon(g["floor"]) if "floor" in g else None,
        holes=tuple(_polygon(h) for h in g["holes"]) if "holes" in g else None,
        pts=g.get("pts"), floor_z=float(g["floor_z"]), spacing=float(g["spacing"]),
        height=float(g["height"]), margin=float(g["margin"]), mode=g["mode"],
        shades=g.get("shades", "open"), view_directions=g.get("view_directions"),
        directions=named_directions(g["directions"]) if g.get("directions") else None,
        glare_sources=g.get("glare_sources"), breeam_space_type=g["breeam_space_type"],
        point_check=_point_check(g["point_check"]))


def _view(v: dict) -> ViewSpec:
    return ViewSpec(name=v["name"], position=tuple(float(x) for x in v["position"]),
                    directions=named_directions(v["directions"]),
                    up=tuple(float(x) for x in v.get("up", (0.0, 0.0, 1.0))),
                    point_check=_point_check(v["point_check"]))


def _shading(g: dict) -> GroupShading:
    states = tuple(ShadeState(st["name"], None if st.get("transmittance") is None
                              else float(st["transmittance"]), float(st.get("reflectance", 0.4)),
                              st.get("material")) for st in g.get("states", []))
    if not states:
        states = (ShadeState("closed", float(g["shade_transmittance"])),)
    rule = g["rule"]
    return GroupShading(g["name"], states, rule, g.get("schedule") if rule == "schedule" else None,
                        float(g.get("glare_limit", GLARE_LIMIT)))


def study_settings(cfg: dict) -> StudySettings:
    """The :class:`StudySettings` of a validated config (:func:`validate_config`'s output)."""
    scene, out, ch = cfg["scene"], cfg["outputs"], cfg["chunks"]
    sched = cfg["schedule"]
    groups = cfg["window_groups"]
    return StudySettings(
        study=cfg["study"], engine=cfg["engine"],
        scene=SceneSettings(tuple(scene["files"]),
                            tuple(MeshSpec(m["file"], dict(m["materials"]), m.get("default"),
                                           float(m["scale"])) for m in scene["meshes"]),
                            float(scene["tessellation_tolerance"]), bool(scene["allow_commands"])),
        weather_file=cfg["weather"]["file"],
        site=SiteSettings(float(cfg["site"]["ground_reflectance"]),
                          float(cfg["site"]["north_rotation"])),
        sky=SkySettings(int(cfg["sky"]["mf"]), float(cfg["sky"]["sun_spacing"])),
        schedule=AnalysisSchedule(sched["kind"], sched["clock"], float(sched["start_hour"]),
                                  float(sched["end_hour"]), tuple(int(m) for m in sched["months"])),
        grids=tuple(_grid(g) for g in cfg["grids"]),
        views=tuple(_view(v) for v in cfg["views"]),
        groups=tuple(WindowGroup(g["name"], tuple(g.get("modifiers", ())),
                                 tuple(_polygon(a) for a in g.get("apertures", ())))
                     for g in groups),
        shading=tuple(_shading(g) for g in groups),
        accuracy=accuracy_settings(cfg),
        chunks=ChunkSettings(int(ch["points"]), int(ch["grid_jobs"]), ch["sun_jobs"],
                             int(ch["lightfield_points"]), ch["lightfield_sun_jobs"]),
        outputs=OutputSettings(
            images=tuple(ImageSpec(i["view"], int(i["month"]), int(i["day"]), float(i["hour"]),
                                   float(i["angle"])) for i in out["images"]),
            image_size=int(out["image_size"]), image_samples=int(out["image_samples"]),
            image_range=(float(out["image_range"][0]), float(out["image_range"][1])),
            glare=GlareSettings(float(out["glare_threshold"]), out["glare_sources"],
                                None if out.get("task_angle") is None else float(out["task_angle"])),
            dgp_thresholds=tuple(float(t) for t in out["dgp_thresholds"]),
            sunlight=_sunlight(out.get("sunlight_exposure"))))


def _sunlight(s: dict | None) -> SunlightSettings | None:
    if s is None:
        return None
    month, day = (int(x) for x in s["date"].split("-"))
    return SunlightSettings(month, day, float(s["min_altitude"]), float(s["floor_z"]))
