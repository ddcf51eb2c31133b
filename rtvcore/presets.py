"""Accuracy presets and the config's accuracy overrides, turned into engine and sampler settings.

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
measured setting that meets every target of the study (under 1 % of the
dense reference's rays per hour; measured at 3 bounces with one sky rendering:
with 8 bounces and :func:`~rtvcore.sampling.render_again` about 1.3 %, not rerun),
``high`` the measured ``budget_0.032`` setting with the grid's samples raised.

Bounces: Russian roulette ends paths after 5 interactions (``EngineSettings.rr_depth``),
so a bounce cap above that costs little, and the cap is the only bias (the light of the
bounces beyond it).  Measured under a CIE overcast sky against converged ``rtrace -I -aa 0
-as 0 -ab 12`` (``benchmarks/bench_bounces.py``): the mean of 27 office grid points reads
-4.0 / -1.6 / -0.7 / -0.0 / +0.2 % at 3 / 4 / 5 / 6 / 8 bounces; 7 and 9 m from the window
of a 10 m deep ``genbox`` room (reflectance 0.5) -16 / -20 % at 3, -3 / -4 % at 8 (Radiance
itself -0.3 / -2.5 % at -ab 9, -4 / -2 % at -ab 7), -1 / -0 % at 12.  CPU time against 3
bounces: a grid job +17 / +20 / +21 %, a view's sun lightfields +13 / +19 / +26 % at 6 / 8 /
12.  So ``default`` has 8 (was 3: the back of deep rooms read dark) and ``high`` 12;
``quick`` keeps 2, a draft setting: -9 % on the office grid, -23 / -32 % at 7 / 9 m in the
deep room (4 bounces would cost +28 % per grid job, +36 % per view's sun lightfields).
"""

from __future__ import annotations

from .engine import EngineSettings
from .sampling import LightfieldSettings
from .wavelet_sampler import SamplerSettings

PRESETS = {
    "quick": {"bounces": 2, "sensor_samples": 512, "ray_samples": 8, "start_resolution": 16,
              "levels": 5, "threshold": 1.0, "sun_start": 32, "sun_levels": 3, "sun_ray_samples": 1,
              "view_sun_spacing": 10.0, "sky_budget": 0.016,
              "scatter_resolution": 32, "scatter_samples": 16, "grid_sun_samples": 128},
    "default": {"bounces": 8, "sensor_samples": 2048, "ray_samples": 6, "start_resolution": 32,
                "levels": 5, "threshold": 1.0, "sun_start": 32, "sun_levels": 4, "sun_ray_samples": 1,
                "view_sun_spacing": 6.0, "sky_budget": 0.004,
                "scatter_resolution": 32, "scatter_samples": 16, "grid_sun_samples": 256},
    "high": {"bounces": 12, "sensor_samples": 8192, "ray_samples": 16, "start_resolution": 32,
             "levels": 5, "threshold": 1.0, "sun_start": 32, "sun_levels": 4, "sun_ray_samples": 1,
             "view_sun_spacing": 6.0, "sky_budget": 0.032,
             "scatter_resolution": 64, "scatter_samples": 16, "grid_sun_samples": 1024},
}


#: keys of a preset that a config's ``accuracy`` section may override
OVERRIDABLE = ("bounces", "sensor_samples", "ray_samples", "start_resolution", "levels", "threshold",
               "sun_start", "sun_levels", "sun_ray_samples", "view_sun_spacing", "sky_budget",
               "scatter_resolution", "scatter_samples", "grid_sun_samples")


def resolve_accuracy(cfg: dict) -> dict:
    """Preset values with the config's overrides (``accuracy.*``) applied."""
    acc = cfg.get("accuracy", {})
    out = dict(PRESETS[acc.get("preset", "default")])
    for key in OVERRIDABLE:
        if key in acc:
            out[key] = acc[key]
    out["seed"] = acc.get("seed", 1)
    return out


def engine_settings(cfg: dict) -> EngineSettings:
    a = resolve_accuracy(cfg)
    return EngineSettings(bounces=a["bounces"], sensor_samples=a["sensor_samples"],
                          ray_samples=a["ray_samples"], mf=cfg["sky"]["mf"], seed=a["seed"])


def lightfield_settings(cfg: dict) -> LightfieldSettings:
    a = resolve_accuracy(cfg)
    return LightfieldSettings(
        sky=SamplerSettings(a["start_resolution"], a["levels"], a["threshold"], a["seed"],
                            a["sky_budget"]),
        sun=SamplerSettings(a["sun_start"], a["sun_levels"], a["threshold"], a["seed"] + 1),
        cone=SamplerSettings(8, 4, 0.05, a["seed"] + 2, 1.0),
        ray_samples=a["ray_samples"], sun_ray_samples=a["sun_ray_samples"],
        scatter_resolution=a["scatter_resolution"], scatter_samples=a["scatter_samples"])
