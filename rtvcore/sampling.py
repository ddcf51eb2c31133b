"""Sky and sun lightfield samplers for one point (paper section 2.1, Figures 2 and 3).

- :func:`sample_sky`: the full sphere of sky-patch coefficients, wavelet
  guided.  The guiding scalar is a sample's largest patch coefficient plus
  0.1 x its uniform-sky luminance (ground weighted 0.2).  Seen through an
  opening (directly, through glass, or in a mirror) the largest coefficient
  is the path's transmittance (0.05 to 1) and carries no Monte Carlo noise,
  because all of the ray's paths reach the same patch; on interior surfaces
  it is the small, noisy share of one patch in the reflected light.  So the
  outlines of window edges, mullions, frits, louvers and skylight wells are
  steps in the guide of the size of the sky's luminance, while the noise of
  interior reflections stays below the detail threshold; the second term
  keeps bright interior surfaces (a sunlit-like white wall under an
  overcast sky) from being ignored.
- :func:`sun_reaches`: whether a sun can reach the point at all, read off the
  sky lightfield: the sky patch that holds the sun and its neighbours must
  contribute through some path; otherwise the sun is skipped (and recorded).
- :func:`sample_sun`: the reflected and scattered sun at full depth, wavelet
  guided, seeded by the specular search of Figure 3c (sky samples that see
  the sun's patch through a purely specular path, i.e. with a coefficient
  near that of the patch seen directly, are resampled at the finest level);
  and, where the sun disc is visible from the point, the same iterative
  sampling inside a small cone around the sun so that a partly occluded sun
  is resolved.  The direct view is zero-bounce and exact (transmittance over
  the disc's solid angle); the reflected sampler leaves it out so the two
  never count the sun twice.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from .engine.base import SUN_DIAMETER_DEG
from .mapping import jittered_grid, sphere_to_square, square_to_cone, square_to_sphere
from .skypatches import sky_patches
from .wavelet_sampler import SamplerSettings, wavelet_sample

#: ground weight of the guiding scalar (a ground of 0.2 x the sky's luminance)
GUIDE_GROUND = 0.2
#: weight of the uniform-sky luminance in the guide (the rest is the largest coefficient)
GUIDE_DIFFUSE = 0.1
#: a sample "sees" a sky region specularly when its coefficients there sum to this (direct: ~T)
SPECULAR_COEFFICIENT = 0.05
#: radius of the sky region around the sun searched for specular views [deg]
SEARCH_RADIUS_DEG = 6.0
#: half-angle of the direct-view cone, in sun radii
CONE_RADII = 2.0
KIND_REFLECTED, KIND_DIRECT = 0, 1


@dataclass
class SkyField:
    """Sky lightfield of one point: directions (n, 3), coefficients (n, p) CSR float32, levels (n,)."""

    directions: np.ndarray
    coefficients: np.ndarray
    level: np.ndarray
    rays: int = 0


@dataclass
class SunField:
    """Sun lightfield of one point and one sun.

    Attributes
    ----------
    directions : (m, 3) float32
    values : (m,) float32, radiance per unit direct-normal illuminance
    kind : (m,) int8, KIND_REFLECTED or KIND_DIRECT (view-cone samples)
    """

    directions: np.ndarray
    values: np.ndarray
    kind: np.ndarray
    rays: int = 0


@dataclass
class LightfieldSettings:
    """Settings of the sky and sun samplers (the accuracy presets set these)."""

    sky: SamplerSettings = field(default_factory=lambda: SamplerSettings(32, 5, 1.0, 1, 0.016))
    sun: SamplerSettings = field(default_factory=lambda: SamplerSettings(16, 6, 0.5, 2))
    cone: SamplerSettings = field(default_factory=lambda: SamplerSettings(8, 4, 0.05, 3, 1.0))
    max_specular_search: int = 4000
    ray_samples: int = 16
    coarse_factor: int = 2
    sun_ray_samples: int = 8
    scatter_resolution: int = 32
    scatter_samples: int = 16

    """``ray_samples``: paths per sample direction; level-0 samples, each of which
    stands for a large solid angle, get ``coarse_factor`` times as many.  The
    scattered sun is sampled on a uniform 2 ``scatter_resolution`` x
    ``scatter_resolution`` grid with ``scatter_samples`` paths per direction."""


def sample_sky(engine, point: np.ndarray, settings: LightfieldSettings) -> SkyField:
    """Adaptive sky-coefficient lightfield over the full sphere from ``point``."""
    p = engine.patches
    weights = np.ones(p.n)
    weights[0] = GUIDE_GROUND
    origin = np.asarray(point, dtype=np.float64).reshape(1, 3)
    before = engine.rays_traced

    def evaluate(uv, level):
        d = square_to_sphere(uv)
        k = settings.ray_samples * (settings.coarse_factor if level == 0 else 1)
        return engine.sky_coefficients(np.repeat(origin, len(d), 0), d, samples=k,
                                       seed=settings.sky.seed + 7919 * level, as_sparse=True)

    def guide(v):
        return np.asarray(v.max(axis=1).todense()).ravel() + GUIDE_DIFFUSE * (v @ weights)

    s = wavelet_sample(evaluate, guide, settings.sky, width=2)
    return SkyField(square_to_sphere(s.uv).astype(np.float32), s.values, s.level,
                    engine.rays_traced - before)


def sun_patch_neighbours(sun: np.ndarray, mf: int) -> np.ndarray:
    """Indices of the patch holding ``sun`` and the patches around it (within 1.5 rows)."""
    p = sky_patches(mf)
    d = p.directions()
    centre = p.index(np.asarray(sun, dtype=np.float64).reshape(1, 3))[0]
    near = np.flatnonzero(d[1:] @ d[centre] >= np.cos(1.5 * p.alpha * np.sqrt(2))) + 1
    return np.union1d(near, [centre])


def sun_reaches(sky: SkyField, sun: np.ndarray, mf: int, floor: float = 1e-7) -> bool:
    """False when no path from the point reaches the sun's patch or its neighbours."""
    cols = sun_patch_neighbours(sun, mf)
    return bool((sky.coefficients[:, cols] > floor).nnz > 0)


def specular_search(sky: SkyField, sun: np.ndarray, mf: int, settings: LightfieldSettings) -> np.ndarray:
    """Square positions to sample at the finest level where the sun's sky region is seen specularly.

    The region is the sky within :data:`SEARCH_RADIUS_DEG` of the sun (the
    size of a Tregenza patch, so that its mirror images are large enough for
    the sky sampling to have landed in them).  Sky samples whose summed
    coefficient for the region's patches is at least
    :data:`SPECULAR_COEFFICIENT` (a direct, glass or mirror view of the region,
    not diffuse light, which spreads over many patches) and that do not look
    at the region directly are each expanded to
    the finest-level cells around them, as far as the region's size, the
    samples that see the sun's own patch first, up to ``max_specular_search``
    positions.
    """
    p = sky_patches(mf)
    s = np.asarray(sun, dtype=np.float64) / np.linalg.norm(sun)
    # at least the spacing of the level-0 sky samples, so one of them lands in any mirror
    # image of the region that is larger than a level-0 cell
    spacing = np.sqrt(4 * np.pi / (2 * settings.sky.start_resolution ** 2))
    radius = max(np.radians(SEARCH_RADIUS_DEG), spacing)
    cols = np.flatnonzero(p.directions()[1:] @ s >= np.cos(radius)) + 1
    cols = np.union1d(cols, p.index(s.reshape(1, 3)))
    region = np.asarray(sky.coefficients[:, cols].sum(axis=1)).ravel()
    # direct views of the region (and of the patches straddling its edge) are not searched
    marked = (region >= SPECULAR_COEFFICIENT) & (sky.directions @ s < np.cos(radius + 2 * p.alpha))
    if not marked.any():
        return np.zeros((0, 2))
    fine = settings.sun.max_resolution()
    # most promising first: samples that see the sun's own patch, then the region's strongest
    own = np.asarray(sky.coefficients[:, p.index(s.reshape(1, 3))].todense()).ravel()
    order = np.flatnonzero(marked)[np.lexsort((-region[marked], -own[marked]))]
    uv = sphere_to_square(sky.directions[order].astype(np.float64))
    # a flat mirror shows the region at its own angular size: cover that much around each
    # marked sample (the square spans about pi radians across a hemisphere)
    half = max(1, int(np.ceil(1.5 * radius / np.pi * fine)))
    offs = np.stack(np.meshgrid(np.arange(-half, half + 1), np.arange(-half, half + 1),
                                indexing="ij"), -1).reshape(-1, 2)
    seen: set = set()
    cells = []
    for base in np.floor(uv * fine).astype(np.int64):
        c = base[None] + offs
        c = c[(c[:, 0] >= 0) & (c[:, 0] < 2 * fine) & (c[:, 1] >= 0) & (c[:, 1] < fine)]
        new = [tuple(x) for x in c.tolist() if tuple(x) not in seen]
        seen.update(new)
        cells.extend(new)
        if len(cells) >= settings.max_specular_search:
            break
    cells = np.array(cells[: settings.max_specular_search], dtype=np.float64).reshape(-1, 2)
    pts = (cells + 0.5) / fine
    pts[:, 0] = np.clip(pts[:, 0], 0, np.nextafter(2.0, 0))
    return pts


def sun_visible(engine, point: np.ndarray, sun: np.ndarray, rays: int = 25) -> bool:
    """True if any part of the sun disc is visible from ``point`` (rays across the disc)."""
    s = np.asarray(sun, dtype=np.float64) / np.linalg.norm(sun)
    g = (np.arange(int(np.sqrt(rays))) + 0.5) / int(np.sqrt(rays))
    uv = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    d = square_to_cone(uv, s, np.radians(SUN_DIAMETER_DEG / 2) * 0.999)
    return bool(np.any(engine.sun_disc_radiance(point, d, s) > 0))


def sample_sun(engine, point: np.ndarray, sun: np.ndarray, sky: SkyField,
               settings: LightfieldSettings) -> SunField:
    """Reflected/scattered sun lightfield plus the direct-view cone for one point and sun."""
    origin = np.asarray(point, dtype=np.float64).reshape(1, 3)
    s = np.asarray(sun, dtype=np.float64) / np.linalg.norm(sun)
    before = engine.rays_traced

    def evaluate(uv, level):
        d = square_to_sphere(uv)
        k = settings.sun_ray_samples * (settings.coarse_factor if level == 0 else 1)
        return engine.sun_coefficients(np.repeat(origin, len(d), 0), d, s, samples=k,
                                       seed=settings.sun.seed + 7919 * level, reflected_only=True,
                                       split_view=True, view_only=True)[:, 0]

    # the scattered sun (after a diffuse or rough bounce) is smooth but noisy per path: a
    # uniform stratified grid with many paths per direction
    r = settings.scatter_resolution
    su_dirs = square_to_sphere(jittered_grid(2 * r, r, np.random.default_rng(settings.sun.seed + 31),
                                             width=2))
    scat = engine.sun_coefficients(np.repeat(origin, len(su_dirs), 0), su_dirs, s,
                                   samples=settings.scatter_samples, seed=settings.sun.seed + 37,
                                   reflected_only=True, split_view=True)
    extra = specular_search(sky, s, engine.settings.mf, settings)
    # the adaptive part: sunlit surfaces seen along specular paths (directly, through glass,
    # in mirrors), which has no Monte Carlo noise.  Guiding on the noisy scattered part instead
    # refines around samples that came out high by chance and shrinks their cells, and keeps the
    # large cells of those that came out low (measured: reflected-sun illuminance 20-45 % low).
    refl = wavelet_sample(evaluate, lambda v: v[:, 0], settings.sun, width=2, extra_uv=extra)
    refl_d = square_to_sphere(refl.uv)
    _, near = cKDTree(su_dirs).query(refl_d)
    dirs = [refl_d, su_dirs]
    vals = [refl.values[:, 0] + scat[near, 1], scat.sum(axis=1)]
    kinds = [np.full(len(refl_d) + len(su_dirs), KIND_REFLECTED, dtype=np.int8)]
    if sun_visible(engine, point, s):
        half = np.radians(SUN_DIAMETER_DEG / 2) * CONE_RADII
        cone = wavelet_sample(lambda uv, lev: engine.sun_disc_radiance(point, square_to_cone(uv, s, half), s),
                              lambda v: v[:, 0], settings.cone, width=1)
        dirs.append(square_to_cone(cone.uv, s, half))
        vals.append(cone.values[:, 0])
        kinds.append(np.full(len(cone.uv), KIND_DIRECT, dtype=np.int8))
    return SunField(np.concatenate(dirs).astype(np.float32), np.concatenate(vals).astype(np.float32),
                    np.concatenate(kinds), engine.rays_traced - before)
