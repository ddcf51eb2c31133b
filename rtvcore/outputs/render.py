"""Fisheye pictures traced pixel by pixel with an engine (one hour's sky and sun).

Each pixel's own ray starts at a random point of the pixel (so edges are
averaged over the pixel, as ``rpict -pj 1`` does) and carries ``samples``
paths of the engine's depth, sky and sun on the same paths.  The directly
seen sun disc (also through glass) is not left to the chance of a pixel ray
hitting 0.533 deg: it is drawn from ``disc_rays`` stratified directions over
the disc, each with its exact beam transmittance, into the pixels they fall
in, so the picture keeps the disc's illuminance and shows its real luminance
(direct-normal illuminance x transmittance / disc solid angle) where a pixel
is covered.  The sun's images in glass, polished surfaces and mirrors are drawn the
same way (:func:`image_picture`).
"""

from __future__ import annotations

import numpy as np

from rtvcore.engine.base import disc_directions
from rtvcore.sky.solar import SUN_SOLID_ANGLE
from rtvcore.geometry.view_geometry import fisheye_directions, fisheye_pixels, parse_view

#: neighbours [pixels] over which the scattered light of matte surfaces is averaged
SMOOTH_RADIUS = 4
#: directions over the sun disc drawn into a picture (a 64 x 64 stratified grid: a pixel
#: fully inside the disc gets its luminance within about 1 %)
DISC_RAYS = 4096


def view_string(vd, vu, angle: float = 180.0, vp=None) -> str:
    """Radiance view options of an angular fisheye (``-vta``), ``angle`` [deg] wide."""
    vd = np.asarray(vd, dtype=float)
    vu = np.asarray(vu, dtype=float)
    text = (f"-vta -vv {angle:g} -vh {angle:g} -vd {vd[0]:.6g} {vd[1]:.6g} {vd[2]:.6g} "
            f"-vu {vu[0]:.6g} {vu[1]:.6g} {vu[2]:.6g}")
    if vp is not None:
        vp = np.asarray(vp, dtype=float)
        text = f"-vp {vp[0]:.6g} {vp[1]:.6g} {vp[2]:.6g} " + text
    return text


def render_fisheye(engine, position, vd, vu, sky_vector: np.ndarray, sun=None, dni: float = 0.0,
                   size: int = 256, angle: float = 180.0, samples: int = 16, seed: int = 1,
                   direct_disc: bool = True, denoise: bool = True) -> np.ndarray:
    """Luminance picture of one hour seen from ``position``.

    Parameters
    ----------
    engine : an engine with ``radiance`` and ``sun_disc_radiance`` (:mod:`rtvcore.engine`)
    position : (3,) float [m]
    vd, vu : (3,) float, view direction and up
    sky_vector : (p,) float, the hour's patch luminances [cd/m2] (ground first, engine's MF)
    sun : (3,) float, optional, the hour's sun direction (towards the sun)
    dni : float, the hour's direct-normal illuminance [lx]
    size : int, pixels per side
    angle : float, 180 or 360 [deg]
    samples : int, paths per pixel
    seed : int, the pixel jitter's and the paths' seed
    direct_disc : bool, draw the directly seen sun disc (:func:`disc_picture`)
    denoise : bool, smooth the scattered light over matte surfaces (:func:`smooth_on_surfaces`;
        engines whose ``splits_view_paths`` only)

    Returns
    -------
    (size, size) float64 luminance [cd/m2]; 0 outside the image circle
    """
    view = parse_view(view_string(vd, vu, angle))
    rng = np.random.default_rng(seed)
    d, om = fisheye_directions(size, size, view, jitter=rng.random((size, size, 2)))
    inside = om > 0
    pos = np.asarray(position, dtype=np.float64).reshape(1, 3)
    rays = d[inside]
    has_sun = sun is not None and dni > 0 and float(np.asarray(sun)[2]) > 0
    origins = np.repeat(pos, len(rays), 0)
    kw = dict(sun=sun if has_sun else None, dni=float(dni) if has_sun else 0.0, seed=seed,
              samples=samples, direct_disc=False)
    lum = np.zeros((size, size))
    if denoise and engine.splits_view_paths:
        parts = engine.radiance_parts(origins, rays, sky_vector, **kw).astype(np.float64)
        dist, normal, matte = engine.first_surface(origins, rays)
        seen, rest = np.zeros((size, size)), np.zeros((size, size))
        seen[inside], rest[inside] = parts[:, 0], parts[:, 1]
        geo = np.zeros((size, size, 4))
        geo[inside, :3] = normal
        geo[inside, 3] = (rays * normal).sum(1) * np.where(np.isfinite(dist), dist, 0.0)
        m = np.zeros((size, size), dtype=bool)
        m[inside] = matte
        lum = seen + smooth_on_surfaces(rest, geo, m, np.where(inside, 1.0, 0.0))
    else:
        lum[inside] = engine.radiance(origins, rays, sky_vector, **kw)
    if has_sun and direct_disc:
        lum += disc_picture(engine, position, view, size, sun, dni)
    if has_sun:
        lum += image_picture(engine, position, view, size, sun, dni)
    return lum


def disc_picture(engine, position, view: dict, size: int, sun, dni: float,
                 disc_rays: int = DISC_RAYS) -> np.ndarray:
    """The directly seen sun disc alone as a fisheye picture (size, size) [cd/m2] of ``view``.

    Each of ``disc_rays`` equal-area directions over the disc carries its share of the
    direct-normal illuminance times its beam transmittance (``engine.sun_disc_radiance``,
    zero-bounce) into the pixel it falls in, as luminance over that pixel's solid angle.
    """
    out = np.zeros((size, size))
    _, up, dd = disc_directions(np.asarray(sun, dtype=np.float64)[None], disc_rays)
    if not len(up) or dni <= 0:
        return out
    pos = np.asarray(position, dtype=np.float64)
    t = engine.sun_disc_radiance(pos, dd[0], sun).astype(np.float64) * SUN_SOLID_ANGLE
    _splat(out, view, fisheye_directions(size, size, view)[1], dd[0], float(dni) * t / len(dd[0]))
    return out


def image_picture(engine, position, view: dict, size: int, sun, dni: float,
                  disc_rays: int = DISC_RAYS) -> np.ndarray:
    """The sun's images in smooth planar reflectors alone (``engine.sun_image_rays``: glass,
    polished facades, mirrors; the view paths leave them out) as a fisheye picture (size,
    size) [cd/m2], drawn as :func:`disc_picture` draws the disc."""
    out = np.zeros((size, size))
    _, up, dd = disc_directions(np.asarray(sun, dtype=np.float64)[None], disc_rays)
    if not len(up) or dni <= 0:
        return out
    images = engine.sun_image_rays(np.asarray(position, dtype=np.float64), dd[0], sun)
    om = fisheye_directions(size, size, view)[1] if images else None
    for dirs, t in images:
        _splat(out, view, om, dirs, float(dni) * t / len(dd[0]))
    return out


def _splat(out: np.ndarray, view: dict, om: np.ndarray, dirs: np.ndarray, e: np.ndarray) -> None:
    """Add illuminances ``e`` (m,) [lx] arriving from ``dirs`` (m, 3) to the pixels of picture
    ``out`` (size, size) they fall in, as luminance over each pixel's solid angle ``om``
    (size, size) [sr]."""
    size = out.shape[0]
    row, col, seen = fisheye_pixels(dirs, size, size, view)
    seen &= om[row, col] > 0
    seen &= e > 0
    if seen.any():
        np.add.at(out, (row[seen], col[seen]), e[seen] / om[row[seen], col[seen]])


def smooth_on_surfaces(rest: np.ndarray, geo: np.ndarray, matte: np.ndarray, weight: np.ndarray,
                       radius: int = SMOOTH_RADIUS) -> np.ndarray:
    """Average the scattered light of matte pixels over their neighbours on the same surface.

    The light a matte surface scatters varies slowly over it, while its Monte Carlo noise
    varies from pixel to pixel; what a pixel sees along specular events (sky, sunlit
    surfaces, sharp shadows) is not in ``rest`` and stays sharp.  A neighbour within
    ``radius`` pixels counts (Gaussian weight of its distance in pixels, sigma radius / 2)
    when it is matte too, faces the same way (normals within 18 deg) and lies in the same
    plane (plane offsets within 2 % of the offset + 1 cm).

    Parameters
    ----------
    rest : (h, w) float, the scattered part [cd/m2]
    geo : (h, w, 4) float, first hit's normal (turned towards the eye) and plane offset
        n . (hit - eye) [m] (negative)
    matte : (h, w) bool
    weight : (h, w) float, 1 inside the image circle, 0 outside

    Returns
    -------
    (h, w) float64, ``rest`` with matte pixels averaged (others unchanged)
    """
    h, w = rest.shape
    r = int(radius)
    pad = lambda a: np.pad(a, [(r, r), (r, r)] + [(0, 0)] * (a.ndim - 2))   # noqa: E731
    R, G, M, W = pad(rest), pad(geo), pad(matte & (weight > 0)), pad(weight)
    num = np.zeros((h, w))
    den = np.zeros((h, w))
    n, off = geo[..., :3], geo[..., 3]
    tol = 0.02 * np.abs(off) + 0.01
    sigma2 = max(r / 2.0, 0.5) ** 2
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            g = G[r + dy:r + dy + h, r + dx:r + dx + w]
            same = M[r + dy:r + dy + h, r + dx:r + dx + w] & matte \
                & ((g[..., :3] * n).sum(-1) > 0.95) & (np.abs(g[..., 3] - off) < tol)
            k = np.exp(-(dx * dx + dy * dy) / (2 * sigma2)) * same \
                * W[r + dy:r + dy + h, r + dx:r + dx + w]
            num += k * R[r + dy:r + dy + h, r + dx:r + dx + w]
            den += k
    return np.where(matte & (den > 0), num / np.where(den > 0, den, 1.0), rest)
