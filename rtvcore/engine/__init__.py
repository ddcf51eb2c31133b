"""Renderers behind one interface.

The samplers and the study steps ask an engine for light along rays, at sensors and
from a point, and never care which engine answers (:class:`rtvcore.engine.base.Engine`
lists every query; each is a named method, no mode flags), for example:

- ``sky_coefficients(origins, directions)`` -> (n, p) radiance per unit
  luminance of each sky patch (ground first, gendaymtx order);
- ``sensor_sky_coefficients(positions, normals)`` -> (n, p) illuminance per
  unit patch luminance (cosine weighted; ``_by_group``: per window group);
- ``sun_coefficients(origins, directions, sun)`` -> (n,) radiance per unit
  direct-normal illuminance of the sun disc, at full depth (``reflected_sun_*``: without
  the directly seen disc);
- ``direct_sun(positions, normals, suns)`` -> (n, k) zero-bounce beam
  illuminance per unit direct-normal illuminance (transmittance included);
- ``radiance(origins, directions, sky_vector, sun, dni)`` -> (n,) luminance.

``embree`` is the default (a batched wavefront Monte Carlo path tracer on
embreex, :mod:`rtvcore.engine.path_tracer`), ``radiance`` runs rcontrib / rtrace from
the pyradiance wheel.
"""

from dataclasses import dataclass

from rtvcore.engine.base import Engine, EngineSettings

__all__ = ["Engine", "EngineSettings", "EngineSpec", "engine_for", "make_engine",
           "VIEW_SHADE_ENGINES", "views_take_shade_states"]


@dataclass(frozen=True)
class EngineSpec:
    """Everything a study step's engine is made of, built once from the validated config
    (:func:`rtvcore.settings.jobs.engine_spec`): :func:`engine_for` turns it into the engine.

    Attributes
    ----------
    name : ``embree`` or ``radiance``
    settings : EngineSettings
    window_groups : the glazing modifiers of each window group, in the config's order
    rad_files : the Radiance scene files (the radiance engine; empty: the scene's sources)
    rad_text : Radiance text read after them (the window groups' apertures), or ""
    """

    name: str = "embree"
    settings: EngineSettings = EngineSettings()
    window_groups: tuple[tuple[str, ...], ...] = ()
    rad_files: tuple[str, ...] = ()
    rad_text: str = ""


def engine_for(scene, spec: EngineSpec) -> Engine:
    """The engine of ``spec`` for a compiled scene, its window groups set."""
    eng = make_engine(spec.name, scene, spec.settings, rad_files=list(spec.rad_files) or None,
                      rad_text=spec.rad_text)
    eng.set_window_groups([list(m) for m in spec.window_groups])
    return eng

#: engines that put one window group's shades in a state while the others stay open (the
#: view lightfields' shade fields, :func:`rtvcore.shading.view_fields`); the radiance
#: engine closes every group at once, for sensors only
VIEW_SHADE_ENGINES = ("embree",)


def views_take_shade_states(name: str) -> bool:
    """Whether the views and lightfield grids of a study on engine ``name`` sample shade fields
    (one window group in a state, the others open) and so take the groups' states in glare."""
    return name in VIEW_SHADE_ENGINES


def make_engine(name: str, scene, settings: EngineSettings | None = None, rad_files=None,
                rad_text: str = "") -> Engine:
    """Engine by name (``embree`` or ``radiance``) for a compiled scene.

    Parameters
    ----------
    name : str
    scene : rtvcore.scene.model.Scene
    settings : EngineSettings
    rad_files : list of path, optional
        Radiance scene files for the radiance engine (default: the scene's sources).
    rad_text : str
        Radiance text the radiance engine reads after them (the Embree engine has it compiled
        into the scene already: the window groups' apertures).
    """
    settings = settings or EngineSettings()
    if name == "embree":
        from rtvcore.engine.embree import EmbreeEngine
        return EmbreeEngine(scene, settings)
    if name == "radiance":
        from rtvcore.engine.radiance import RadianceEngine
        files = rad_files or [s["file"] for s in scene.sources if s["file"].endswith(".rad")]
        return RadianceEngine(files, settings, scene.sources, rad_text)
    raise ValueError(f"unknown engine {name!r}; allowed: embree, radiance")
