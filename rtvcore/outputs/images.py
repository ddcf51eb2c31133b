"""Picture files of a rendered fisheye: Radiance HDR, its glare metrics, false-colour PNG.

The PNGs of a study share one logarithmic false-colour scale
(``outputs.image_range`` [cd/m2]); luminance above it, such as the sun disc,
is drawn in the scale's "over" colour and the disc is ringed and labelled with
its luminance, so it never disappears in an auto-range.  Each PNG carries the
Ev, DGP and UGR of its picture (:func:`picture_metrics`, the glare code of
:mod:`rtvcore.metrics.glare` on the picture's pixels).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rtvcore.metrics.glare import GlareResult, glare_metrics, pixel_graph
from rtvcore.outputs.hdr import write_hdr
from rtvcore.metrics.glare_indices import SOURCE_THRESHOLD
from rtvcore.sky.radsky import RADIANCE_EFFICACY
from rtvcore.geometry.view_geometry import fisheye_directions

#: colour of luminance above the scale (the sun, its mirror images), below it, outside the circle
OVER_COLOUR, UNDER_COLOUR, OUTSIDE_COLOUR = "white", "black", "#d0d0d0"


def write_fisheye(path, lum: np.ndarray, view: str) -> None:
    """Write a luminance picture (h, w) [cd/m2] as a grey Radiance HDR with ``VIEW= view``."""
    rgb = np.repeat((np.asarray(lum, dtype=np.float64) / RADIANCE_EFFICACY)[..., None], 3, axis=2)
    write_hdr(path, rgb, view)


def picture_metrics(lum: np.ndarray, view: dict, threshold: float = SOURCE_THRESHOLD,
                    task_angle: float | None = None) -> GlareResult:
    """Ev, DGP, DGPs, UGR of a fisheye luminance picture (h, w) [cd/m2] of ``view``
    (:func:`rtvcore.geometry.view_geometry.parse_view`), as ``rtv view-glare`` takes the threshold and task
    angle; a 360 deg picture is judged on its front half."""
    h, w = lum.shape
    d, om = fisheye_directions(h, w, view)
    m = om > 0
    return glare_metrics(d[m], om[m], lum[m], view["vd"], view["vu"], threshold,
                         task_angle=task_angle, graph=pixel_graph(m))


def false_colour(path, lum: np.ndarray, view: dict, title: str, scale: tuple[float, float],
                 metrics: GlareResult | None = None, sun_pixel: tuple[int, int] | None = None,
                 sun_luminance: float = 0.0) -> None:
    """False-colour PNG of a fisheye luminance picture (h, w) [cd/m2] of ``view`` on a log
    ``scale`` (low, high) [cd/m2].

    ``sun_pixel`` (row, column) rings the sun disc and labels it with ``sun_luminance``
    [cd/m2] (the disc's own luminance: a pixel larger than the disc holds less); ``metrics``
    are printed under the picture.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    low, high = (float(x) for x in scale)
    cmap = plt.get_cmap("inferno").with_extremes(over=OVER_COLOUR, under=UNDER_COLOUR,
                                                 bad=OUTSIDE_COLOUR)
    h, w = lum.shape
    inside = fisheye_directions(h, w, view)[1] > 0
    shown = np.where(inside, np.maximum(lum, low * 0.999), np.nan)   # NaN: outside the circle
    fig, ax = plt.subplots(figsize=(6.4, 5.8), dpi=100)
    im = ax.imshow(shown, cmap=cmap, norm=LogNorm(vmin=low, vmax=high), interpolation="nearest")
    if sun_pixel is not None:
        r, c = sun_pixel
        ax.add_patch(plt.Circle((c, r), max(h, w) / 40, fill=False, color="cyan", lw=1.2))
        ax.annotate(f"sun {sun_luminance:.2g} cd/m2", (c, r), xytext=(0, 18),
                    textcoords="offset points", color="cyan", fontsize=8, ha="center",
                    bbox={"boxstyle": "round,pad=0.2", "fc": "black", "ec": "none", "alpha": 0.6})
    ax.set_axis_off()
    ax.set_title(title, fontsize=9)
    if metrics is not None:
        dgp = "n/a" if not np.isfinite(metrics.dgp) else f"{metrics.dgp:.2f}"
        ugr = "n/a" if not np.isfinite(metrics.ugr) else f"{metrics.ugr:.1f}"
        ax.text(0.5, -0.04, f"Ev {metrics.ev:.0f} lx    DGP {dgp}    UGR {ugr}",
                transform=ax.transAxes, ha="center", va="top", fontsize=10)
    fig.colorbar(im, ax=ax, label="luminance [cd/m2]", shrink=0.8, extend="both")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)

