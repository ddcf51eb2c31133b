"""The engine protocol and the settings every engine understands."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from rtvcore.settings.presets import PRESETS, AccuracySettings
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
        5 leaves the first three diffuse bounces whole, which carry most of the light (an
        earlier cut costs more noise at equal time than it saves; benchmarks/bench_engine.py).
    max_specular : int
        Specular interactions allowed on top of the diffuse bounces (``-lr``).
    batch_paths : int
        Paths traced per wavefront batch (memory bound).
    qmc : bool
        Embree engine: a sensor's (or ray's) paths are the points of a randomised
        Sobol' net in the sensor direction and every diffuse bounce direction
        (:mod:`rtvcore.engine.qmc`); else independent random numbers and a
        jittered grid of sensor directions.
    sky_portals : str
        Embree engine: next-event estimates of the sky through the glazing at the sensor
        and every diffuse reflection that may be followed by another bounce, towards a
        point drawn by area on the glass (:mod:`rtvcore.engine.portals`), which lowers the
        noise of side-lit rooms: ``"on"``, ``"off"``, or ``"auto"``: sensors (illuminance
        grids) decide per call by a short pilot of both estimators at some of the call's
        points (:func:`rtvcore.engine.portals.choose_portals`) and, with portals, take an
        eighth of ``sensor_samples`` (the pilot found that at most as noisy as all of them
        without, at 3/8 of the time); view rays (lightfields) only with ``"on"``.  The
        Radiance engine ignores it.
    view_sun_spacing : float
        Spacing of the representative suns of view lightfields [deg]: the Embree engine
        traces the sun's glossy lobe in rough planar reflectors narrower than this for each
        hour's own sun (:mod:`rtvcore.engine.glossy_images`) and leaves it out of the sun
        layers of view paths.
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
    sky_portals: str = "auto"
    view_sun_spacing: float = 6.0

    @classmethod
    def from_accuracy(cls, acc: AccuracySettings, mf: int) -> "EngineSettings":
        """The engine settings of a resolved accuracy for a sky of subdivision ``mf``."""
        return cls(bounces=acc.bounces, sensor_samples=acc.sensor_samples,
                   ray_samples=acc.ray_samples, mf=mf, seed=acc.seed,
                   sky_portals=acc.sky_portals, view_sun_spacing=acc.view_sun_spacing)


class EngineQueries:
    """The named queries of :class:`Engine`, on top of each engine's own implementations
    (``_sun_coefficients``, ``_sensor_sky_coefficients``, ``_sensor_sun``, ``_sensor_suns``,
    ``_direct_sun``), so that no caller passes a mode flag.  Arrays as in :class:`Engine`."""

    #: see :attr:`Engine.portal_choice` (the Radiance engine has no portals: always None)
    portal_choice: tuple[bool, float] | None = None

    def sun_coefficients(self, origins, directions, sun, seed: int | None = None,
                         samples: int | None = None) -> np.ndarray:
        """Radiance per unit direct-normal sun illuminance at full depth, (n,) float32."""
        return self._sun_coefficients(origins, directions, sun, seed, samples=samples)

    def reflected_sun_coefficients(self, origins, directions, sun, seed: int | None = None,
                                   samples: int | None = None) -> np.ndarray:
        """:meth:`sun_coefficients` without the directly seen disc (also through glass) and
        its images in smooth planar reflectors (the view-cone sampler's and the image discs',
        ``mirror_discs``)."""
        return self._sun_coefficients(origins, directions, sun, seed, reflected_only=True,
                                      samples=samples)

    def reflected_sun_parts(self, origins, directions, sun, seed: int | None = None,
                            samples: int | None = None) -> np.ndarray:
        """:meth:`reflected_sun_coefficients` in two parts, (n, 2) float32: the sunlit
        surfaces seen along specular view paths and the light scattered on the way (one sun's
        :meth:`view_sun` and :meth:`scattered_sun`)."""
        return self._sun_coefficients(origins, directions, sun, seed, reflected_only=True,
                                      samples=samples, split_view=True)

    def sun_view_part(self, origins, directions, sun, seed: int | None = None,
                      samples: int | None = None) -> np.ndarray:
        """The first part of :meth:`reflected_sun_parts` alone, (n,) float32, on paths that
        end at their first non-specular event (one sun's :meth:`view_sun`)."""
        return self._sun_coefficients(origins, directions, sun, seed, reflected_only=True,
                                      samples=samples, split_view=True, view_only=True)[:, 0]

    def sensor_sky_coefficients(self, positions, normals, seed: int | None = None) -> np.ndarray:
        """Illuminance per unit patch luminance, (n, p) float32."""
        return self._sensor_sky_coefficients(positions, normals, seed)

    def sensor_sky_coefficients_by_group(self, positions, normals,
                                         seed: int | None = None) -> np.ndarray:
        """:meth:`sensor_sky_coefficients` split by the window group the light comes through,
        (n, g + 1, p) float32 (last slot: no group)."""
        return self._sensor_sky_coefficients(positions, normals, seed, by_group=True)

    def sensor_sun(self, positions, normals, sun, seed: int | None = None,
                   samples: int | None = None) -> np.ndarray:
        """Sensor illuminance per unit direct-normal sun illuminance, beam included, (n,)."""
        return self._sensor_sun(positions, normals, sun, seed, samples=samples)

    def reflected_sensor_sun(self, positions, normals, sun, seed: int | None = None,
                             samples: int | None = None) -> np.ndarray:
        """:meth:`sensor_sun` without the sensor's own zero-bounce beam, (n,) float32."""
        return self._sensor_sun(positions, normals, sun, seed, beam=False, samples=samples)

    def reflected_sensor_sun_by_group(self, positions, normals, sun, seed: int | None = None,
                                      samples: int | None = None) -> np.ndarray:
        """:meth:`reflected_sensor_sun` split by window group, (n, g + 1) float32."""
        return self._sensor_sun(positions, normals, sun, seed, by_group=True, beam=False,
                                samples=samples)

    def sensor_suns(self, positions, normals, suns, seed: int | None = None,
                    samples: int | None = None, cell: float = 0.0) -> np.ndarray:
        """:meth:`reflected_sensor_sun` for many suns (k, 3) at once, (n, k) float32."""
        return self._sensor_suns(positions, normals, suns, seed, samples=samples, cell=cell)

    def sensor_suns_by_group(self, positions, normals, suns, seed: int | None = None,
                             samples: int | None = None, cell: float = 0.0) -> np.ndarray:
        """:meth:`sensor_suns` split by window group, (n, g + 1, k) float32."""
        return self._sensor_suns(positions, normals, suns, seed, by_group=True, samples=samples,
                                 cell=cell)

    def direct_sun(self, positions, normals, suns) -> np.ndarray:
        """Zero-bounce beam illuminance per unit direct-normal illuminance, (n, k) float32."""
        return self._direct_sun(positions, normals, suns)

    def direct_sun_groups(self, positions, normals, suns) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`direct_sun` and the window group each beam enters through, (n, k) int8
        (-1: none or no beam)."""
        return self._direct_sun(positions, normals, suns, with_groups=True)


class Engine(Protocol):
    """What the samplers and the study steps need from a renderer (world coordinates,
    metres); both engines implement all of it, the named queries through
    :class:`EngineQueries`.  Arrays float32 unless said."""

    name: str
    settings: EngineSettings
    #: paths traced so far (the samplers' and the trade-off study's cost count)
    rays_traced: int
    #: window groups set by :meth:`set_window_groups`
    n_groups: int
    #: ``radiance_parts`` and ``first_surface`` exist (pictures smoothed per part)
    splits_view_paths: bool
    #: ``sky_portals: auto``: the last sensor call's decision, (portals on, the pilot's gain);
    #: None before one (or with another setting, or an engine without portals)
    portal_choice: tuple[bool, float] | None

    def set_window_groups(self, modifiers: list[list[str]]) -> None:
        """Window groups by their glazing modifiers (the LM-83 blinds are operated per group)."""

    def with_closed_shades(self, transmittance=0.05, reflectance=0.4) -> "Engine":
        """A copy whose window-group glazing is a closed diffusing shade."""

    # -- along rays (n origins, n directions) --
    def sky_coefficients(self, origins, directions, seed=None, as_sparse: bool = False,
                         samples: int | None = None):
        """Radiance per unit patch luminance, (n, p) (ground column first; CSR if sparse)."""

    def sun_coefficients(self, origins, directions, sun, seed=None, samples=None) -> np.ndarray:
        """Radiance per unit direct-normal sun illuminance, (n,), full depth."""

    def reflected_sun_coefficients(self, origins, directions, sun, seed=None,
                                   samples=None) -> np.ndarray:
        """:meth:`sun_coefficients` without the directly seen disc and its images in smooth
        planar reflectors (``mirror_discs``), (n,)."""

    def reflected_sun_parts(self, origins, directions, sun, seed=None, samples=None) -> np.ndarray:
        """:meth:`reflected_sun_coefficients` as (n, 2): seen along specular view paths, rest."""

    def sun_view_part(self, origins, directions, sun, seed=None, samples=None) -> np.ndarray:
        """The first part of :meth:`reflected_sun_parts` alone, (n,)."""

    def scattered_sun(self, origins, directions, suns, seed=None, samples=None,
                      cell: float = 0.0) -> np.ndarray:
        """The second part of :meth:`reflected_sun_parts` for many suns (k, 3), (n, k)."""

    def view_sun(self, origins, directions, suns, seed=None, samples=None) -> np.ndarray:
        """:meth:`sun_view_part` for many suns (k, 3), (n, k)."""

    def view_sun_rays(self, origins, directions, suns, ray_sun, seed=None,
                      samples=None, pair_ray=None) -> np.ndarray:
        """:meth:`view_sun` with each ray's own sun ``suns[ray_sun]`` (ray_sun (n,) int), (n,).
        With ``pair_ray`` (m,) int: the values of m (ray, sun) pairs (ray ``pair_ray[i]``, sun
        ``ray_sun[i]``), (m,), a direction several suns ask for given once."""

    def radiance(self, origins, directions, sky_vector, sun=None, dni: float = 0.0, seed=None,
                 samples=None, direct_disc: bool = True) -> np.ndarray:
        """Luminance [cd/m2] under one sky (patch luminances) and sun, (n,) (``direct_disc``
        False: the directly seen sun disc left out)."""

    def sun_disc_radiance(self, origin, directions, sun) -> np.ndarray:
        """Radiance of the directly seen sun disc per unit direct-normal illuminance, (n,)."""

    # -- at sensors (n positions, n normals) --
    def sensor_sky_coefficients(self, positions, normals, seed=None) -> np.ndarray:
        """Illuminance per unit patch luminance, (n, p)."""

    def sensor_sky_coefficients_by_group(self, positions, normals, seed=None) -> np.ndarray:
        """:meth:`sensor_sky_coefficients` per window group slot, (n, g + 1, p)."""

    def sensor_sun(self, positions, normals, sun, seed=None, samples=None) -> np.ndarray:
        """Illuminance per unit direct-normal sun illuminance, beam included, (n,)."""

    def reflected_sensor_sun(self, positions, normals, sun, seed=None, samples=None) -> np.ndarray:
        """:meth:`sensor_sun` without the zero-bounce beam, (n,)."""

    def reflected_sensor_sun_by_group(self, positions, normals, sun, seed=None,
                                      samples=None) -> np.ndarray:
        """:meth:`reflected_sensor_sun` per window group slot, (n, g + 1)."""

    def sensor_suns(self, positions, normals, suns, seed=None, samples=None,
                    cell: float = 0.0) -> np.ndarray:
        """:meth:`reflected_sensor_sun` for many suns (k, 3) on one set of paths, (n, k)."""

    def sensor_suns_by_group(self, positions, normals, suns, seed=None, samples=None,
                             cell: float = 0.0) -> np.ndarray:
        """:meth:`sensor_suns` per window group slot, (n, g + 1, k)."""

    def direct_sun(self, positions, normals, suns) -> np.ndarray:
        """Zero-bounce beam illuminance per unit direct-normal illuminance, (n, k)."""

    def direct_sun_groups(self, positions, normals, suns) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`direct_sun` and the window group each beam enters through, (n, k) int8."""

    # -- from one point --
    def disc_view(self, origin, suns, rays: int = 64) -> tuple[np.ndarray, np.ndarray]:
        """The sun disc seen from one point for many suns (k, 3), zero-bounce: (mean beam
        transmittance of its visible part (k,), visible share (k,)), float64."""

    def mirror_discs(self, origin, suns, rays: int = 64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The sun's images in smooth planar reflectors (mirrors, glass, polished surfaces)
        that the sun layers leave out: directions (k, q, 3), transmittance (k, q), visible
        share (k, q), float64 (q = 0: none)."""

    def sun_image_rays(self, origin, directions, sun) -> list[tuple[np.ndarray, np.ndarray]]:
        """The same images for rays over one sun's disc, per plane: (image directions (m, 3),
        reflectance x transmittance (m,)) (none: an engine whose view rays hold them)."""

    def glossy_lobes(self, origin, suns, dni=None) -> tuple[np.ndarray, ...]:
        """The sun's glossy lobes in rough planar reflectors that the sun layers leave out, per
        sun (k, 3) (those without direct-normal illuminance ``dni`` (k,) none), as source samples: directions (k, m, 3), solid angles (k, m) [sr],
        luminance per unit direct-normal illuminance (k, m) [cd/m2 per lx], plane (k, m) int
        (-1: none; m = 0: none at all)."""


def disc_directions(suns: np.ndarray, rays: int = 64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stratified directions over each sun's disc, for the engines' ``disc_view``.

    Returns
    -------
    suns : (k, 3) unit sun directions
    up : (u,) indices of the suns above the horizon
    directions : (u, m, 3) directions over their discs (m about ``rays``)
    """
    from rtvcore.geometry.mapping import cone_grid
    suns = np.asarray(suns, dtype=np.float64).reshape(-1, 3)
    suns = suns / np.linalg.norm(suns, axis=1, keepdims=True)
    side = max(1, int(round(np.sqrt(rays))))
    up = np.flatnonzero(suns[:, 2] > 0)
    if len(up) == 0:
        return suns, up, np.zeros((0, side * side, 3))
    return suns, up, cone_grid(suns[up], np.radians(SUN_DIAMETER_DEG / 2) * 0.999, side)


def disc_summary(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(mean transmittance of the visible part (k,), visible share (k,)) from per-ray
    transmittances (k, m)."""
    seen = t > 0
    visible = seen.mean(axis=1)
    trans = np.where(visible > 0, t.sum(axis=1) / np.maximum(seen.sum(axis=1), 1), 0.0)
    return trans, visible
