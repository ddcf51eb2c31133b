"""Accuracy presets and the config's accuracy overrides.

The engine's and the samplers' settings derive from them (:mod:`rtvcore.settings.jobs`).

=========  =======  =======  =======================  ============================  =========
preset     bounces  sensor   sky sampler (paths/ray,  sun sampler: view part /      view suns
                    samples  budget per level)        scattered grid (paths)
=========  =======  =======  =======================  ============================  =========
quick      2        512      16 x 2^4 (8, 1.6 %)      32 x 2^2 (1) / 64 x 32 (16)   10 deg
default    8        2048     32 x 2^4 (6, 0.4 %)      32 x 2^3 (1) / 64 x 32 (16)   6 deg
high       12       8192     32 x 2^4 (16, 3.2 %)     32 x 2^3 (1) / 128 x 64 (16)  6 deg
=========  =======  =======  =======================  ============================  =========

(``a x 2^b``: start resolution and levels above it; threshold 1.0 throughout.)
Grids use each hour's exact sun for the beam and ``grid_sun_samples`` (128 /
256 / 1024) paths per point and 6 deg representative sun for its reflections;
view glare each hour's exact sun disc.  Chosen from the speed/accuracy study
(``snakemake tradeoff``, docs/tradeoff.md): ``default`` is the cheapest
measured setting that meets every target of the study (at about 1 % of the
dense reference's rays per hour),
``high`` the measured ``budget_0.032`` setting with the grid's samples raised.

Bounces: Russian roulette ends paths after 5 interactions (``EngineSettings.rr_depth``), so a
bounce cap above that costs little, and the cap is the only bias (the light of the bounces
beyond it, which the back of a deep room misses most): ``default`` has 8, ``high`` 12, and
``quick`` keeps 2 as a draft setting. What each reads against converged Radiance and what it
costs: docs/measurements.md, "Bounces and overcast view Ev" (``benchmarks/bench_bounces.py``).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

from rtvcore.errors import ConfigError


@dataclass(frozen=True)
class AccuracySettings:
    """The resolved ``accuracy`` section: a preset with the config's overrides, built once per step.

    The defaults are the ``default`` preset (the one home of its values); the engine's and the
    samplers' settings are derived from this (:meth:`rtvcore.engine.EngineSettings.from_accuracy`,
    :meth:`rtvcore.sampling.samplers.LightfieldSettings.from_accuracy`).

    Attributes
    ----------
    bounces : int
        Diffuse bounces of a path (Radiance ``-ab``).
    sensor_samples : int
        Paths per grid point for the sky coefficients.
    ray_samples : int
        Paths per sky lightfield direction.
    start_resolution, levels : int
        Sky sampler: cells across the square's height at level 0, levels above it.
    threshold : float
        Wavelet refinement threshold of the sky and sun samplers.
    sun_start, sun_levels : int
        Sun sampler (the specular view part): start resolution and levels.
    sun_ray_samples : int
        Paths per sun lightfield direction.
    view_sun_spacing : float
        Cell size [deg] of the view lightfields' representative suns.
    sky_budget : float
        Largest share of a level's cells the sky sampler refines.
    scatter_resolution, scatter_samples : int
        Scattered-sun grid height (width twice that) and paths per direction.
    grid_sun_samples : int
        Paths per grid point for the reflected and scattered sun, per representative sun.
    sky_portals : str
        Embree engine: next-event estimates of the sky through the glazing, ``"auto"``,
        ``"on"`` or ``"off"`` (the config's true / false; :attr:`rtvcore.engine.EngineSettings.sky_portals`).
    seed : int
        Random seed of every sampler (not part of a preset).
    """

    bounces: int = 8
    sensor_samples: int = 2048
    ray_samples: int = 6
    start_resolution: int = 32
    levels: int = 5
    threshold: float = 1.0
    sun_start: int = 32
    sun_levels: int = 4
    sun_ray_samples: int = 1
    view_sun_spacing: float = 6.0
    sky_budget: float = 0.004
    scatter_resolution: int = 32
    scatter_samples: int = 16
    grid_sun_samples: int = 256
    sky_portals: str = "auto"
    seed: int = 1


PRESETS: dict[str, AccuracySettings] = {
    "quick": AccuracySettings(bounces=2, sensor_samples=512, ray_samples=8, start_resolution=16,
                              sun_levels=3, view_sun_spacing=10.0, sky_budget=0.016,
                              grid_sun_samples=128),
    "default": AccuracySettings(),
    "high": AccuracySettings(bounces=12, sensor_samples=8192, ray_samples=16, sky_budget=0.032,
                             scatter_resolution=64, grid_sun_samples=1024),
}

#: keys of a preset that a config's ``accuracy`` section may override (``seed`` is set apart)
OVERRIDABLE = tuple(f.name for f in fields(AccuracySettings) if f.name != "seed")


def accuracy_settings(cfg: dict) -> AccuracySettings:
    """The config's accuracy: its preset (``accuracy.preset``, default ``default``) with the
    overrides of ``accuracy.*`` and ``accuracy.seed`` (default 1) applied.

    Raises
    ------
    ConfigError
        An unknown preset (the schema's enum catches it first in a validated config).
    """
    acc = cfg.get("accuracy", {})
    name = acc.get("preset", "default")
    if name not in PRESETS:
        raise ConfigError(f"config.accuracy.preset: value '{name}' is not allowed; allowed "
                          f"values: {', '.join(PRESETS)}")
    over = {k: acc[k] for k in OVERRIDABLE if k in acc}
    if isinstance(over.get("sky_portals"), bool):     # the config's true / false
        over["sky_portals"] = "on" if over["sky_portals"] else "off"
    return replace(PRESETS[name], **over, seed=acc.get("seed", 1))
