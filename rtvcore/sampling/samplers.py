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
  overcast sky) from being ignored.  The stored coefficients are a second
  rendering of the chosen directions with independent paths, so that the
  noise that steered the sampler cannot bias the integral (:func:`render_again`).
- :func:`sun_reaches`: whether a sun can reach the point at all, read off the
  sky lightfield: the sky patch that holds the sun and its neighbours must
  contribute through some path; otherwise the sun is skipped (and recorded).
- :func:`sample_suns`: the sun lightfields of one point for many suns, in two
  layers.  The *view layer* is the sun seen along specular view paths (sunlit
  surfaces seen directly, through glass or in mirrors, and the sun's reflections in
  curved polished surfaces; its images in smooth planar reflectors, glass, polished
  plastic and metal and mirrors, are exact discs of their own,
  ``EmbreeEngine.mirror_discs``): view paths follow every
  smooth lobe without a random choice, so it
  has no Monte Carlo noise and one path per direction is exact; it is wavelet
  guided, seeded by the specular search of Figure 3c (sky samples that see the
  sun's patch through a purely specular path are resampled at the finest
  level), and stored as the non-zero leaves of its cell partition
  (:mod:`rtvcore.sampling.cellmap`).  Its level-0 grid is the same for every sun and is
  traced once for all suns of a job; the suns' samplers then run together, each
  level's rays of all suns traced as one batch.  The *scattered layer* (after a diffuse or
  rough bounce) is smooth and noisy: a uniform grid of directions whose paths do
  not depend on the sun, traced once per point with a next-event estimate per
  sun at every vertex (shadow rays shared by vertices within ``scatter_cell``).
  The directly seen disc is left to each hour's own ``disc_view`` (or, asked for,
  sampled in a small cone around the sun), so the layers never count it.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse

from rtvcore.sampling import cellmap
from rtvcore.sampling.fields import SkyField, SunField
from rtvcore.geometry.mapping import sphere_to_square, square_to_cone, square_to_sphere
from rtvcore.sky.skypatches import sky_patches
from rtvcore.sky.solar import SUN_DIAMETER_DEG
from rtvcore.sampling.settings import LightfieldSettings
from rtvcore.sampling.wavelet_sampler import level0_uv, wavelet_sample, wavelet_sample_many

#: ground weight of the guiding scalar (a ground of 0.2 x the sky's luminance)
GUIDE_GROUND = 0.2
#: weight of the uniform-sky luminance in the guide (the rest is the largest coefficient)
GUIDE_DIFFUSE = 0.1
#: a sample "sees" a sky region specularly when its coefficients there sum to this (direct: ~T)
SPECULAR_COEFFICIENT = 0.05
#: radius of the sky region around the sun searched for specular views [deg]
SEARCH_RADIUS_DEG = 6.0
#: seed offset of the sky's second rendering (:func:`render_again`)
RERENDER_SEED = 1_000_003
#: half-angle of the direct-view cone, in sun radii
CONE_RADII = 2.0
#: view layers encoded as leaves together (rasters of 131072 cells each at the default preset)
ENCODE_STACK = 16


def sample_sky(engine, point: np.ndarray, settings: LightfieldSettings) -> SkyField:
    """Adaptive sky-coefficient lightfield over the full sphere from ``point``.

    The directions are chosen by the wavelet sampler on a first rendering; the stored
    coefficients are a second, independent rendering of those directions
    (:func:`render_again`), so a sample's solid angle never depends on its own noise.
    """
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
    d = square_to_sphere(s.uv)
    return SkyField(d.astype(np.float32), render_again(engine, origin[0], d, s.level, settings),
                    s.level, engine.rays_traced - before)


def render_again(engine, point: np.ndarray, directions: np.ndarray, level: np.ndarray,
                 settings: LightfieldSettings):
    """Sky coefficients of the sampled directions from paths independent of the sampling.

    Where the sampler refines depends on the values it saw: a sample whose noisy
    interreflected value stands out from its neighbours (a lucky path that reached the
    window) shows detail, its neighbourhood is refined and its Voronoi cell shrinks, while
    a dark outlier keeps its cell.  Integrated with those values, regions seen only
    through interreflections read low (the back of a 10 m deep room seen from 7 m, view
    away from the window: Ev 24-36 % below the same engine's sensor; benchmarks/
    bench_view_ev.py).  Rendered again with other random numbers, the values are
    independent of the solid angles and the integral is unbiased.  Same paths per
    direction as the first rendering (``ray_samples``, ``coarse_factor`` x at level 0);
    each level's directions are traced in reverse order, so that an engine whose random
    numbers follow the order of the rays (Radiance's) draws new ones as well.

    Parameters
    ----------
    engine : Engine
    point : (3,) float64, world [m]
    directions : (n, 3) float64, unit sample directions
    level : (n,) int, each sample's level
    settings : LightfieldSettings

    Returns
    -------
    (n, p) CSR float32, radiance per unit patch luminance (ground first)
    """
    origin = np.asarray(point, dtype=np.float64).reshape(1, 3)
    parts, rows = [], []
    for lev in np.unique(level).tolist():
        idx = np.flatnonzero(level == lev)[::-1]
        k = settings.ray_samples * (settings.coarse_factor if lev == 0 else 1)
        parts.append(sparse.csr_matrix(engine.sky_coefficients(
            np.repeat(origin, len(idx), 0), directions[idx], samples=k, as_sparse=True,
            seed=settings.sky.seed + RERENDER_SEED + 7919 * lev)))
        rows.append(idx)
    order = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
    inverse = np.empty_like(order)
    inverse[order] = np.arange(len(order))
    out = sparse.vstack(parts, format="csr") if parts else sparse.csr_matrix((0, engine.patches.n))
    return out[inverse].astype(np.float32)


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


def specular_search(sky: SkyField, sun: np.ndarray, mf: int, settings: LightfieldSettings,
                    lookup: tuple[np.ndarray, sparse.csc_matrix] | None = None) -> np.ndarray:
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
    positions.  ``lookup``: the sky samples' square positions (n, 2) and their coefficients
    as CSC, to make once for many suns (:func:`_search_lookup`).
    """
    uv_all, coef = lookup if lookup is not None else _search_lookup(sky)
    p = sky_patches(mf)
    s = np.asarray(sun, dtype=np.float64) / np.linalg.norm(sun)
    # at least the spacing of the level-0 sky samples, so one of them lands in any mirror
    # image of the region that is larger than a level-0 cell
    spacing = np.sqrt(4 * np.pi / (2 * settings.sky.start_resolution ** 2))
    radius = max(np.radians(SEARCH_RADIUS_DEG), spacing)
    cols = np.flatnonzero(p.directions()[1:] @ s >= np.cos(radius)) + 1
    cols = np.union1d(cols, p.index(s.reshape(1, 3)))
    region = np.asarray(coef[:, cols].sum(axis=1)).ravel()
    # direct views of the region (and of the patches straddling its edge) are not searched
    marked = (region >= SPECULAR_COEFFICIENT) & (sky.directions @ s < np.cos(radius + 2 * p.alpha))
    if not marked.any():
        return np.zeros((0, 2))
    fine = settings.sun.max_resolution()
    # most promising first: samples that see the sun's own patch, then the region's strongest
    own = np.asarray(coef[:, p.index(s.reshape(1, 3))].todense()).ravel()
    order = np.flatnonzero(marked)[np.lexsort((-region[marked], -own[marked]))]
    uv = uv_all[order]
    # a flat mirror shows the region at its own angular size: cover that much around each
    # marked sample (the square spans about pi radians across a hemisphere)
    half = max(1, int(np.ceil(1.5 * radius / np.pi * fine)))
    offs = np.stack(np.meshgrid(np.arange(-half, half + 1), np.arange(-half, half + 1),
                                indexing="ij"), -1).reshape(-1, 2)
    # the cells around each marked sample in order, each cell once (at its first appearance)
    c = (np.floor(uv * fine).astype(np.int64)[:, None, :] + offs[None]).reshape(-1, 2)
    c = c[(c[:, 0] >= 0) & (c[:, 0] < 2 * fine) & (c[:, 1] >= 0) & (c[:, 1] < fine)]
    _, first = np.unique(c[:, 0] * fine + c[:, 1], return_index=True)
    cells = c[np.sort(first)[: settings.max_specular_search]].astype(np.float64)
    pts = (cells + 0.5) / fine
    pts[:, 0] = np.clip(pts[:, 0], 0, np.nextafter(2.0, 0))
    return pts


def _search_lookup(sky: SkyField) -> tuple[np.ndarray, sparse.csc_matrix]:
    """What :func:`specular_search` reads of a sky lightfield, made once for many suns."""
    return (sphere_to_square(sky.directions.astype(np.float64)),
            sparse.csc_matrix(sky.coefficients))


def sun_visible(engine, point: np.ndarray, sun: np.ndarray, rays: int = 25) -> bool:
    """True if any part of the sun disc is visible from ``point`` (rays across the disc)."""
    s = np.asarray(sun, dtype=np.float64) / np.linalg.norm(sun)
    g = (np.arange(int(np.sqrt(rays))) + 0.5) / int(np.sqrt(rays))
    uv = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    d = square_to_cone(uv, s, np.radians(SUN_DIAMETER_DEG / 2) * 0.999)
    return bool(np.any(engine.sun_disc_radiance(point, d, s) > 0))


def scatter_directions(settings: LightfieldSettings) -> np.ndarray:
    """Directions of the scattered-sun grid, one jittered per cell (2 r * r, 3), row-major."""
    r = settings.scatter_resolution
    iu, iv = np.meshgrid(np.arange(2 * r), np.arange(r), indexing="ij")
    jitter = np.random.default_rng(settings.sun.seed + 31).random((2 * r * r, 2))
    uv = (np.stack([iu.ravel(), iv.ravel()], axis=1) + jitter) / r
    return square_to_sphere(uv)


def sample_suns(engine, point: np.ndarray, suns: np.ndarray, sky: SkyField,
                settings: LightfieldSettings) -> list[SunField]:
    """Sun lightfields of one point for many suns (k, 3), sharing what does not depend on the sun.

    The scattered layer of every sun comes from one set of paths on the uniform grid
    (:meth:`~rtvcore.engine.embree.EmbreeEngine.scattered_sun`); the view layer is
    sampled per sun, wavelet guided on the noise-free sunlit surfaces seen along
    specular paths, seeded by the specular search, and stored as the non-zero leaves
    of its cell partition.
    """
    origin = np.asarray(point, dtype=np.float64).reshape(1, 3)
    suns = np.asarray(suns, dtype=np.float64).reshape(-1, 3)
    suns = suns / np.linalg.norm(suns, axis=1, keepdims=True)
    before = engine.rays_traced
    r = settings.scatter_resolution
    su_dirs = scatter_directions(settings)
    scat = engine.scattered_sun(np.repeat(origin, len(su_dirs), 0), su_dirs, suns,
                                seed=settings.sun.seed + 37, samples=settings.scatter_samples,
                                cell=settings.scatter_cell) if len(suns) else np.zeros((0, 0))
    # the view layer's level-0 grid is the same for every sun: one set of view paths
    uv0 = level0_uv(settings.sun)
    first = engine.view_sun(np.repeat(origin, len(uv0), 0), square_to_sphere(uv0), suns,
                            seed=settings.sun.seed, samples=settings.sun_ray_samples)
    views, own_rays = _sample_view_layers(engine, origin, suns, sky, settings, first)
    shared = (engine.rays_traced - before - int(own_rays.sum())) // max(len(suns), 1)
    out = []
    for j, s in enumerate(suns):
        before = engine.rays_traced
        cone = _sample_cone(engine, point, s, settings) if settings.direct_cone else None
        sf = SunField(views[j], scat[:, j].reshape(2 * r, r).astype(np.float32),
                      settings.sun.start_resolution, settings.sun.levels - 1,
                      rays=engine.rays_traced - before + shared + int(own_rays[j]))
        if cone is not None:
            sf.cone_directions, sf.cone_values, sf.cone_omega = cone
        out.append(sf)
    return out


def sample_sun(engine, point: np.ndarray, sun: np.ndarray, sky: SkyField,
               settings: LightfieldSettings) -> SunField:
    """The sun lightfield of one point and one sun (:func:`sample_suns` for one)."""
    return sample_suns(engine, point, np.asarray(sun, dtype=np.float64).reshape(1, 3), sky,
                       settings)[0]


def _sample_view_layers(engine, origin: np.ndarray, suns: np.ndarray, sky: SkyField,
                        settings: LightfieldSettings, first: np.ndarray):
    """The view layers of many suns (k, 3): adaptive samples, painted into cells, encoded as
    leaves; the suns' samplers run together (:func:`rtvcore.sampling.wavelet_sampler.wavelet_sample_many`),
    each level's rays of all suns traced as one batch
    (:meth:`~rtvcore.engine.embree.EmbreeEngine.view_sun_rays`).

    Returns
    -------
    list of k :class:`rtvcore.sampling.cellmap.Leaves`, (k,) int64 rays traced for each sun's own samples
    """
    rays = np.zeros(len(suns), dtype=np.int64)
    if not len(suns):
        return [], rays

    def evaluate_all(which, asks):
        sizes = [len(uv) for uv, _ in asks]
        uv = np.concatenate([uv for uv, _ in asks])
        ray_sun = np.repeat(np.asarray(which, dtype=np.int64), sizes)
        # a position several suns ask for (the specular search's finest-level cell centres
        # overlap from sun to sun) is traced once and estimated for each of them
        _, first, pair_ray = np.unique(np.ascontiguousarray(uv).view(np.complex128).ravel(),
                                       return_index=True, return_inverse=True)
        if len(first) < len(uv):
            values = engine.view_sun_rays(np.repeat(origin, len(first), 0),
                                          square_to_sphere(uv[first]), suns, ray_sun,
                                          samples=settings.sun_ray_samples, pair_ray=pair_ray.ravel())
        else:
            values = engine.view_sun_rays(np.repeat(origin, len(uv), 0), square_to_sphere(uv),
                                          suns, ray_sun, samples=settings.sun_ray_samples)
        np.add.at(rays, ray_sun, settings.sun_ray_samples)
        return np.split(values, np.cumsum(sizes)[:-1])

    # guided by the noise-free view part only: guiding on noisy scattered values refines
    # around samples that came out high by chance and shrinks their cells, which biases the
    # reflected sun low
    lookup = _search_lookup(sky)
    extra = [specular_search(sky, s, engine.settings.mf, settings, lookup) for s in suns]
    refl, owners = wavelet_sample_many(evaluate_all, lambda v: v[:, 0], settings.sun, len(suns),
                                       width=2, extra_uv=extra, estimate="cells",
                                       first=[first[:, j] for j in range(len(suns))], owners=True)
    leaves = []
    for a in range(0, len(suns), ENCODE_STACK):
        leaves += cellmap.encode_many(np.stack([refl[j].values[:, 0][owners[j]]      # (1-D take)
                                                for j in range(a, min(a + ENCODE_STACK, len(suns)))]),
                                      settings.sun.start_resolution)
    return leaves, rays


def _sample_cone(engine, point, s, settings: LightfieldSettings):
    """Directly seen disc in a cone about the sun: (directions, values, solid angles) or None."""
    from scipy.spatial import cKDTree
    if not sun_visible(engine, point, s):
        return None
    half = np.radians(SUN_DIAMETER_DEG / 2) * CONE_RADII
    cone = wavelet_sample(lambda uv, lev: engine.sun_disc_radiance(point, square_to_cone(uv, s, half), s),
                          lambda v: v[:, 0], settings.cone, width=1)
    # equal-area cone map: a sample's solid angle is its share of the finest cells
    # (nearest sample, as the cone sampler's own estimate)
    fine = settings.cone.max_resolution()
    g = (np.arange(fine) + 0.5) / fine
    centres = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    _, near = cKDTree(cone.uv).query(centres)
    omega = np.bincount(near, minlength=len(cone.uv)) * (2 * np.pi * (1 - np.cos(half)) / fine ** 2)
    return (square_to_cone(cone.uv, s, half).astype(np.float32), cone.values[:, 0].astype(np.float32),
            omega.astype(np.float32))


def sample_sun_share(engine, lf, suns, idx: np.ndarray, mf: int,
                     settings: LightfieldSettings) -> None:
    """Sample the suns ``idx`` of ``suns`` (:class:`~rtvcore.sky.suns.RepresentativeSuns`)
    that can reach the point of ``lf`` (a :class:`~rtvcore.sampling.lightfield.PointLightfield`
    with its sky) into ``lf.suns`` (one :func:`sample_suns` call); ``lf.skipped`` (suns.n,)
    marks the others."""
    reach = np.array([sun_reaches(lf.sky, suns.directions[j], mf) for j in idx], dtype=bool)
    lf.skipped = np.zeros(suns.n, dtype=bool)
    lf.skipped[idx[~reach]] = True
    todo = idx[reach]
    lf.suns = dict(zip(todo.tolist(), sample_suns(engine, lf.position, suns.directions[todo],
                                                  lf.sky, settings)))
