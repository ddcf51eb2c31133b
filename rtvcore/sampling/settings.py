"""The samplers' settings (light: the workflow's planning reads them without the samplers):
each adaptive sampler's :class:`SamplerSettings` and a lightfield's :class:`LightfieldSettings`,
derived from a resolved accuracy."""

from __future__ import annotations

from dataclasses import dataclass, field

from rtvcore.settings.presets import PRESETS, AccuracySettings

_DEFAULT = PRESETS["default"]


@dataclass(frozen=True)
class SamplerSettings:
    """Adaptive sampling settings (frozen: derive others with ``dataclasses.replace``).

    Attributes
    ----------
    start_resolution : int
        Cells along v at level 0 (the double square has twice as many along u).
    levels : int
        Number of levels; the finest grid has ``start_resolution * 2**(levels - 1)`` cells along v.
    threshold : float
        Accuracy: a cell is refined with probability detail / (threshold x mean value).
    seed : int
    max_fraction : float
        At most this share of a level's cells is drawn (the most detailed first), which
        bounds the cost of noisy guides.
    """

    start_resolution: int = 16
    levels: int = 5
    threshold: float = 0.1
    seed: int = 1
    max_fraction: float = 0.02

    def resolution(self, level: int) -> int:
        return self.start_resolution * 2 ** level

    def max_resolution(self) -> int:
        return self.resolution(self.levels - 1)


#: the cone sampler about the sun (``direct_cone``): start resolution, levels, threshold,
#: seed offset from the accuracy's seed, budget (no preset sets it)
CONE_SAMPLER = (8, 4, 0.05, 2, 1.0)


def sampler_settings(acc: AccuracySettings) -> tuple[SamplerSettings, SamplerSettings, SamplerSettings]:
    """The sky, sun and cone samplers of a resolved accuracy (seeds ``seed``, +1, +2)."""
    start, levels, threshold, offset, budget = CONE_SAMPLER
    return (SamplerSettings(acc.start_resolution, acc.levels, acc.threshold, acc.seed, acc.sky_budget),
            SamplerSettings(acc.sun_start, acc.sun_levels, acc.threshold, acc.seed + 1),
            SamplerSettings(start, levels, threshold, acc.seed + offset, budget))


@dataclass(frozen=True)
class LightfieldSettings:
    """Settings of the sky and sun samplers (frozen: derive others with
    ``dataclasses.replace``).  Without arguments: the ``default`` accuracy preset."""

    sky: SamplerSettings = field(default_factory=lambda: sampler_settings(_DEFAULT)[0])
    sun: SamplerSettings = field(default_factory=lambda: sampler_settings(_DEFAULT)[1])
    cone: SamplerSettings = field(default_factory=lambda: sampler_settings(_DEFAULT)[2])
    max_specular_search: int = 4000
    ray_samples: int = _DEFAULT.ray_samples
    coarse_factor: int = 2
    sun_ray_samples: int = _DEFAULT.sun_ray_samples
    scatter_resolution: int = _DEFAULT.scatter_resolution
    scatter_samples: int = _DEFAULT.scatter_samples
    scatter_cell: float = 0.2
    direct_cone: bool = False

    """``ray_samples``: paths per sample direction; level-0 samples, each of which
    stands for a large solid angle, get ``coarse_factor`` times as many.  The
    scattered sun is sampled on a uniform 2 ``scatter_resolution`` x
    ``scatter_resolution`` grid with ``scatter_samples`` paths per direction, vertices
    within ``scatter_cell`` [m] of each other on a triangle sharing their shadow rays
    (0.2 m: half the shadow rays of 0.1 m at about the same error of each sun's scattered
    total; ``benchmarks/bench_scatter_cell.py``, docs/measurements.md "Scattered-sun cells").
    ``direct_cone``: also sample the directly seen disc in a cone about the sun (the workflow
    takes each hour's own disc from the engine's ``disc_view`` instead)."""

    @classmethod
    def from_accuracy(cls, acc: AccuracySettings) -> "LightfieldSettings":
        """The sampler settings of a resolved accuracy."""
        sky, sun, cone = sampler_settings(acc)
        return cls(sky=sky, sun=sun, cone=cone, ray_samples=acc.ray_samples,
                   sun_ray_samples=acc.sun_ray_samples, scatter_resolution=acc.scatter_resolution,
                   scatter_samples=acc.scatter_samples)
