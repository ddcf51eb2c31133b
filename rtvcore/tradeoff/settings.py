"""The accuracy settings the trade-off study measures: the presets and one-parameter variations."""

from __future__ import annotations

from dataclasses import replace

from rtvcore.errors import InputError
from rtvcore.settings.presets import PRESETS, AccuracySettings
from rtvcore.settings.study import StudySettings

#: name -> overrides on a preset (``mf`` is the sky subdivision, everything else an accuracy key)
#: the one-parameter variations are taken around ``BASE`` (the default preset before the study:
#: 16 paths per sky sample, sky budget 1.6 % per level, a 128 x 64 scattered-sun grid, and the
#: 3 bounces they were measured with; the default preset now has 8)
BASE = {"preset": "default", "bounces": 3, "scatter_resolution": 64, "ray_samples": 16,
        "sky_budget": 0.016}
#: the first round's pick, the second round's base
BASE32 = {**BASE, "scatter_resolution": 32}

TRADEOFF_SETTINGS: dict[str, dict] = {
    "quick": {"preset": "quick"},
    "default": {"preset": "default"},
    "high": {"preset": "high"},
    "scatter_64": dict(BASE),
    "budget_0.004": {**BASE, "sky_budget": 0.004},
    "budget_0.008": {**BASE, "sky_budget": 0.008},
    "budget_0.032": {**BASE, "sky_budget": 0.032},
    "threshold_4": {**BASE, "threshold": 4.0},
    "levels_4": {**BASE, "levels": 4},
    "suns_3deg": {**BASE, "view_sun_spacing": 3.0},
    "suns_10deg": {**BASE, "view_sun_spacing": 10.0},
    "sun_start_16": {**BASE, "sun_start": 16, "sun_levels": 5},
    "scatter_k32": {**BASE, "scatter_samples": 32},
    "mf_2": {**BASE, "mf": 2},
    "bounces_2": {**BASE, "bounces": 2},
    "bounces_4": {**BASE, "bounces": 4},
    "bounces_8": {**BASE, "bounces": 8},
    "bounces_12": {**BASE, "bounces": 12},
    # a second round around the first round's pick (scatter_32): fewer paths per sky sample
    # and a smaller sky budget; today's default is 6 paths with budget 0.004
    "scatter_32": dict(BASE32),
    "paths_8": {**BASE32, "ray_samples": 8},
    "paths_8_budget_0.008": {**BASE32, "ray_samples": 8, "sky_budget": 0.008},
    "paths_8_budget_0.004": {**BASE32, "ray_samples": 8, "sky_budget": 0.004},
    "paths_4": {**BASE32, "ray_samples": 4},
    # after the engine's Sobol' paths and later Russian roulette (less noise per path, 26 %
    # more rays per path): the default with fewer paths per sky sample (measured at 3 bounces)
    "default_paths_4": {"preset": "default", "bounces": 3, "ray_samples": 4},
}

#: settings whose annual integration is timed (the others scale the default's time by their
#: sample count: the integration's work is proportional to it)
TIMED_SETTINGS = ("quick", "default", "high", "suns_3deg", "scatter_64")

#: paths per direction of the dense references
DENSE_SKY_PATHS, DENSE_SUN_PATHS = 64, 16

#: the paper's comparison methods, evaluated with the default preset's rendering
COMPARISON_METHODS = ("low", "ill")


def _accuracy(overrides: dict, seed: int) -> AccuracySettings:
    """A preset (``overrides["preset"]``) with the other overrides and ``seed``."""
    over = dict(overrides)
    return replace(PRESETS[over.pop("preset", "default")], **over, seed=seed)


def setting_study(study: StudySettings, name: str) -> StudySettings:
    """The study with the named setting's accuracy and sky subdivision (its seed kept)."""
    if name not in TRADEOFF_SETTINGS:
        raise InputError(f"unknown trade-off setting '{name}'; known: {', '.join(TRADEOFF_SETTINGS)}")
    over = dict(TRADEOFF_SETTINGS[name])
    mf = over.pop("mf", study.sky.mf)
    return replace(study, accuracy=_accuracy(over, study.accuracy.seed), sky=replace(study.sky, mf=mf))


def render_key(study: StudySettings) -> str:
    """Which dense reference a setting is compared with: same bounces and sky subdivision."""
    return f"b{study.accuracy.bounces}_mf{study.sky.mf}"


def render_study(study: StudySettings, key: str) -> StudySettings:
    """The study of a dense reference ``b<bounces>_mf<mf>`` (default preset otherwise)."""
    try:
        b, mf = key.split("_")
        bounces, mf = int(b[1:]), int(mf[2:])
    except ValueError:
        raise InputError(f"render key '{key}' is not of the form b<bounces>_mf<mf>") from None
    # fixed paths per direction (16 for the sky, 4 for the sun), whatever the presets say: the
    # dense grid's 2^19 directions average the per-direction noise away
    acc = _accuracy({"bounces": bounces, "ray_samples": DENSE_SKY_PATHS,
                     "sun_ray_samples": DENSE_SUN_PATHS}, study.accuracy.seed)
    return replace(study, accuracy=acc, sky=replace(study.sky, mf=mf))


def render_keys(study: StudySettings) -> list[str]:
    """The dense references the settings need, sorted."""
    return sorted({render_key(setting_study(study, n)) for n in TRADEOFF_SETTINGS})


def describe(name: str) -> str:
    """One line of what a setting changes, for the tables."""
    over = {k: v for k, v in TRADEOFF_SETTINGS[name].items() if k != "preset"}
    base = TRADEOFF_SETTINGS[name]["preset"]
    if not over:
        p = PRESETS[base]
        return (f"preset {base}: {p.bounces} bounces, sky {p.start_resolution}x2^{p.levels - 1} "
                f"thr {p.threshold:g} budget {p.sky_budget:g}, scattered sun "
                f"{2 * p.scatter_resolution}x{p.scatter_resolution} x {p.scatter_samples} paths, "
                f"suns {p.view_sun_spacing:g} deg")
    return f"{base} with " + ", ".join(f"{k} {v:g}" for k, v in over.items())


#: sensor samples of the grid's same-engine reference (8 x the default preset)
GRID_REFERENCE_SAMPLES = 16384
#: paths per point and sun of the grid reference's reflected sun (8 x the default preset)
GRID_REFERENCE_SUN_SAMPLES = 2048
#: sensor samples of the grid's Radiance reference (rcontrib -ad)
GRID_RADIANCE_SAMPLES = 4096


def _grid_key(s: StudySettings) -> tuple:
    """What a grid computation depends on."""
    return s.accuracy.bounces, s.accuracy.sensor_samples, s.accuracy.grid_sun_samples, s.sky.mf


def grid_runs(study: StudySettings) -> dict[str, StudySettings]:
    """Distinct grid computations: setting name -> its study (settings differing only in the
    lightfield sampler share the default's grid), plus ``reference_<key>`` and ``radiance``."""
    runs, seen = {}, {}
    for name in TRADEOFF_SETTINGS:
        c = setting_study(study, name)
        key = _grid_key(c)
        if key not in seen:
            seen[key] = name
            runs[name] = c
    for name, c in list(runs.items()):
        ref = f"reference_{render_key(c)}"
        if ref not in runs:
            rc = render_study(study, ref[len("reference_"):])
            runs[ref] = replace(rc, accuracy=replace(rc.accuracy,
                                                     sensor_samples=GRID_REFERENCE_SAMPLES,
                                                     grid_sun_samples=GRID_REFERENCE_SUN_SAMPLES))
    rad = setting_study(study, "default")
    runs["radiance"] = replace(rad, engine="radiance",
                               accuracy=replace(rad.accuracy, sensor_samples=GRID_RADIANCE_SAMPLES))
    return runs


def grid_setting_of(study: StudySettings, name: str) -> str:
    """The grid run whose numbers a setting uses."""
    key = _grid_key(setting_study(study, name))
    for run, rc in grid_runs(study).items():
        if not run.startswith(("reference_", "radiance")) and _grid_key(rc) == key:
            return run
    raise InputError(f"no grid run for setting '{name}'")
