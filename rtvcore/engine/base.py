"""The engine protocol and the settings every engine understands."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from rtvcore.presets import PRESETS, AccuracySettings
from rtvcore.sky.solar import SUN_DIAMETER_DEG

_DEFAULT = PRESETS["default"]


@dataclass(frozen=True)
class EngineSettings:
    """Rendering settings shared by the engines (frozen: derive others with
    ``dataclasses.replace``).  Without arguments: the ``default`` accuracy preset and the
    schema's ``sky.mf`` default.

    Attributes
    ----------
    bounces : int
        Diffuse bounces (Radiance ``-ab``): 0 keeps direct sun and sky seen
        through specular paths only.
    ray_samples : int
        Paths per ray for ray queries (Radiance ``-ad`` at the first hit).
    sensor_samples : int
        Hemisphere samples per sensor for illuminance coefficients.
    mf : int
        Reinhart sky subdivision of the coefficients.
    seed : int
        Random seed; the same seed and inputs give the same result.
    rr_depth : int
        Interactions (diffuse and specular) after which Russian roulette may end paths;
        5 leaves the first three diffuse bounces whole (measured: rr 3 raised the noise
        at equal time by 1.5-2x, benchmarks/bench_engine.py).
    max_specular : int
        Specular interactions allowed on top of the diffuse bounces (``-lr``).
    batch_paths : int
        Paths traced per wavefront batch (memory bound).
    qmc : bool
        Embree engine: a sensor's (or ray's) paths are the points of a randomised
        Sobol' net in the sensor direction and every diffuse bounce direction
        (:mod:`rtvcore.engine.qmc`); else independent random numbers and a
        jittered grid of sensor directions.
    """

    bounces: int = _DEFAULT.bounces
    ray_samples: int = _DEFAULT.ray_samples
    sensor_samples: int = _DEFAULT.sensor_samples
    mf: int = 4
    seed: int = _DEFAULT.seed
    rr_depth: int = 5
    max_specular: int = 8
    batch_paths: int = 1 << 18
    qmc: bool = True

    @classmethod
    def from_accuracy(cls, acc: AccuracySettings, mf: int) -> "EngineSettings":
        """The engine settings of a resolved accuracy for a sky of subdivision ``mf``."""
        return cls(bounces=acc.bounces, sensor_samples=acc.sensor_samples,
                   ray_samples=acc.ray_samples, mf=mf, seed=acc.seed)


class Engine(Protocol):
    """What the samplers and the study steps need from a renderer (world coordinates,
    metres); both engines implement all of it."""

    name: str
    settings: EngineSettings
    #: paths traced so far (the samplers' and the trade-off study's cost count)
    rays_traced: int
    #: window groups set by :meth:`set_window_groups`
    n_groups: int
    #: ``radiance(..., split=True)`` and ``first_surface`` exist (pictures smoothed per part)
    splits_view_paths: bool

    def set_window_groups(self, modifiers: list[list[str]]) -> None:
        """Window groups by their glazing modifiers (the LM-83 blinds are operated per group)."""

    def with_closed_shades(self, transmittance=0.05, reflectance=0.4) -> "Engine":
        """A copy whose window-group glazing is a closed diffusing shade."""

    def sky_coefficients(self, origins: np.ndarray, directions: np.ndarray) -> np.ndarray:
        """Radiance per unit patch luminance, (n, p) float32 (ground column first)."""

    def sensor_sky_coefficients(self, positions: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """Illuminance per unit patch luminance, (n, p) float32."""

    def sun_coefficients(self, origins: np.ndarray, directions: np.ndarray,
                         sun: np.ndarray) -> np.ndarray:
        """Radiance per unit direct-normal sun illuminance, (n,) float32, full depth."""

    def scattered_sun(self, origins: np.ndarray, directions: np.ndarray, suns: np.ndarray,
                      seed: int | None = None, samples: int | None = None,
                      cell: float = 0.0) -> np.ndarray:
        """Sun scattered on the way (not seen along a specular view path) per unit
        direct-normal illuminance, for many suns (k, 3) at once, (n, k) float32."""

    def view_sun(self, origins: np.ndarray, directions: np.ndarray, suns: np.ndarray,
                 seed: int | None = None, samples: int | None = None) -> np.ndarray:
        """Sun seen along specular view paths (sunlit surfaces, reflections of the disc; the
        Embree engine leaves the images in ``mirror`` planes to its ``mirror_discs``) per
        unit direct-normal illuminance, for many suns (k, 3), (n, k) float32."""

    def view_sun_rays(self, origins: np.ndarray, directions: np.ndarray, suns: np.ndarray,
                      ray_sun: np.ndarray, seed: int | None = None,
                      samples: int | None = None, pair_ray: np.ndarray | None = None) -> np.ndarray:
        """:meth:`view_sun` with each ray's own sun ``suns[ray_sun]`` (ray_sun (n,) int), (n,)
        float32: the rays of many suns' view-layer samplers traced as one batch.  With
        ``pair_ray`` (m,) int: the values of m (ray, sun) pairs (ray ``pair_ray[i]``, sun
        ``ray_sun[i]``), (m,), a direction several suns ask for given once."""

    def sensor_suns(self, positions: np.ndarray, normals: np.ndarray, suns: np.ndarray,
                    seed: int | None = None, by_group: bool = False, samples: int | None = None,
                    cell: float = 0.0) -> np.ndarray:
        """Sensor illuminance from the sun without its zero-bounce beam (reflected and
        scattered) per unit direct-normal illuminance, for many suns (k, 3) at once, (n, k)
        float32 or with ``by_group`` (n, g + 1, k)."""

    def direct_sun(self, positions: np.ndarray, normals: np.ndarray, suns: np.ndarray) -> np.ndarray:
        """Zero-bounce beam illuminance per unit direct-normal illuminance, (n, k) float32."""

    def radiance(self, origins: np.ndarray, directions: np.ndarray, sky_vector: np.ndarray,
                 sun: np.ndarray | None = None, dni: float = 0.0, seed: int | None = None,
                 samples: int | None = None, direct_disc: bool = True) -> np.ndarray:
        """Luminance [cd/m2] under one sky (patch luminances) and sun, (n,) float32
        (``direct_disc`` False: the directly seen sun disc left out)."""

    def sun_disc_radiance(self, origin: np.ndarray, directions: np.ndarray,
                          sun: np.ndarray) -> np.ndarray:
        """Radiance of the directly seen sun disc per unit direct-normal illuminance, (n,)."""

    def disc_view(self, origin: np.ndarray, suns: np.ndarray,
                  rays: int = 64) -> tuple[np.ndarray, np.ndarray]:
        """The sun disc seen from one point for many suns (k, 3), zero-bounce: (mean beam
        transmittance of its visible part (k,), visible share (k,))."""

    def mirror_discs(self, origin: np.ndarray, suns: np.ndarray,
                     rays: int = 64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The sun's images in mirror planes that the sun layers leave out: directions
        (k, q, 3), transmittance (k, q), visible share (k, q) (q = 0: none left out)."""


def disc_directions(suns: np.ndarray, rays: int = 64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stratified directions over each sun's disc, for the engines' ``disc_view``.

    Returns
    -------
    suns : (k, 3) unit sun directions
    up : (u,) indices of the suns above the horizon
    directions : (u, m, 3) directions over their discs (m about ``rays``)
    """
    from rtvcore.geometry.mapping import square_to_cone
    from rtvcore.geometry.frames import orthonormal_basis
    suns = np.asarray(suns, dtype=np.float64).reshape(-1, 3)
    suns = suns / np.linalg.norm(suns, axis=1, keepdims=True)
    side = max(1, int(round(np.sqrt(rays))))
    g = (np.arange(side) + 0.5) / side
    uv = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    local = square_to_cone(uv, np.array([0.0, 0.0, 1.0]), np.radians(SUN_DIAMETER_DEG / 2) * 0.999)
    up = np.flatnonzero(suns[:, 2] > 0)
    if len(up) == 0:
        return suns, up, np.zeros((0, len(local), 3))
    u, v = orthonormal_basis(suns[up])
    d = (local[None, :, :1] * u[:, None] + local[None, :, 1:2] * v[:, None]
         + local[None, :, 2:] * suns[up][:, None])
    return suns, up, d


def disc_summary(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(mean transmittance of the visible part (k,), visible share (k,)) from per-ray
    transmittances (k, m)."""
    seen = t > 0
    visible = seen.mean(axis=1)
    trans = np.where(visible > 0, t.sum(axis=1) / np.maximum(seen.sum(axis=1), 1), 0.0)
    return trans, visible
