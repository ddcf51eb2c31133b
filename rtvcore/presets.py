"""Accuracy presets and the config's accuracy overrides, turned into engine and sampler settings.

=========  =======  ===============  =========================  ==========================
preset     bounces  sensor samples   sky sampler (paths/ray)    sun sampler (paths/ray)
=========  =======  ===============  =========================  ==========================
quick      2        512              16 x 2^4, thr 1.0 (8)      8 x 2^4, thr 1.0 (4)
default    3        2048             32 x 2^4, thr 1.0 (16)     8 x 2^5, thr 1.0 (4)
high       4        8192             32 x 2^5, thr 0.5 (32)     16 x 2^5, thr 0.5 (16)
=========  =======  ===============  =========================  ==========================

(``a x 2^b``: start resolution and levels above it.)  View lightfields use
representative suns spaced 10 / 6 / 4 deg (quick / default / high) over the
analysis hours; grids always use each hour's exact sun.  The presets are
provisional until the speed/accuracy study (issue 8) measures them.
"""

from __future__ import annotations

import copy

from .engine import EngineSettings
from .sampling import LightfieldSettings
from .wavelet_sampler import SamplerSettings

PRESETS = {
    "quick": {"bounces": 2, "sensor_samples": 512, "ray_samples": 8, "start_resolution": 16,
              "levels": 5, "threshold": 1.0, "sun_start": 8, "sun_levels": 5, "sun_ray_samples": 4,
              "view_sun_spacing": 10.0},
    "default": {"bounces": 3, "sensor_samples": 2048, "ray_samples": 16, "start_resolution": 32,
                "levels": 5, "threshold": 1.0, "sun_start": 8, "sun_levels": 6, "sun_ray_samples": 4,
                "view_sun_spacing": 6.0},
    "high": {"bounces": 4, "sensor_samples": 8192, "ray_samples": 32, "start_resolution": 32,
             "levels": 6, "threshold": 0.5, "sun_start": 16, "sun_levels": 6, "sun_ray_samples": 16,
             "view_sun_spacing": 4.0},
}


#: share of a level's cells the sky sampler may draw (measured on the default study: 2.7 % of a
#: dense sampling's rays for vertical illuminance within 3 %)
SKY_BUDGET = 0.016


def resolve_accuracy(cfg: dict) -> dict:
    """Preset values with the config's overrides (``accuracy.*``) applied."""
    acc = cfg.get("accuracy", {})
    out = dict(PRESETS[acc.get("preset", "default")])
    for key in ("bounces", "sensor_samples", "start_resolution", "levels", "threshold"):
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
                            SKY_BUDGET),
        sun=SamplerSettings(a["sun_start"], a["sun_levels"], a["threshold"], a["seed"] + 1),
        cone=SamplerSettings(8, 4, 0.05, a["seed"] + 2, 1.0),
        ray_samples=a["ray_samples"], sun_ray_samples=a["sun_ray_samples"])


def with_bounces(engine, bounces: int):
    """A shallow copy of an engine with another bounce count (shares the scene)."""
    other = copy.copy(engine)
    other.settings = copy.copy(engine.settings)
    other.settings.bounces = bounces
    return other
