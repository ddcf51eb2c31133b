"""Floor-plan pictures of a compiled scene with its analysis points."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rtvcore.scene.points import Grid, Views
from rtvcore.scene.model import Scene


def plot_plan(scene: Scene, grids: list[Grid], views: Views, out: str | Path,
              cut_height: float = 1.5, title: str = "") -> None:
    """Draw a plan: triangles crossing ``cut_height`` as walls, others greyed.

    Parameters
    ----------
    scene : Scene
    grids : list of Grid
    views : Views
    out : path
        PNG file to write.
    cut_height : float
        Section height [m, world z].
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 6.5), dpi=110)
    draw_plan_outline(ax, scene, cut_height)
    for g in grids:
        ax.plot(g.positions[:, 0], g.positions[:, 1], ".", ms=3,
                label=f"grid {g.name} ({len(g.positions)} points)")
    for i, name in enumerate(views.names):
        p = views.positions[i]
        ax.plot(p[0], p[1], "o", color="#e67e22", ms=6)
        for d in views.directions[views.direction_view == i]:
            ax.annotate("", xy=(p[0] + 0.8 * d[0], p[1] + 0.8 * d[1]), xytext=(p[0], p[1]),
                        arrowprops=dict(arrowstyle="->", color="#e67e22", lw=1.5))
        ax.text(p[0] + 0.1, p[1] + 0.15, name, fontsize=7, color="#a04000")
    ax.plot([], [], "o", color="#e67e22", label="views")
    ax.set_title(title or f"plan, section at z = {cut_height} m")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=8)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def draw_plan_outline(ax, scene: Scene, cut_height: float = 1.5, legend: bool = True,
                      furniture: bool = True) -> None:
    """Draw a scene's plan on matplotlib axes: walls and obstructions cut at ``cut_height``
    (black; metal red), glazing (blue), skylights above (dashed), furniture below (beige);
    ``legend`` adds their legend entries.

    Sets equal aspect, limits to the scene's bounding box (plus 0.5 m) and axis labels in
    metres (x east, y north).
    """
    from matplotlib.collections import LineCollection, PolyCollection

    v = scene.vertices.astype(np.float64) + scene.origin
    tri = v[scene.triangles]
    zmin, zmax = tri[..., 2].min(1), tri[..., 2].max(1)
    vertical = np.abs(scene.normals[:, 2]) < 0.2
    cut = vertical & (zmin <= cut_height) & (zmax >= cut_height)
    below = ~vertical & (zmax < cut_height) & (zmax > zmin.min() + 0.05)
    mats = np.array([m.mtype for m in scene.materials])[scene.material_index]
    if furniture:
        ax.add_collection(PolyCollection(tri[below][..., :2], facecolor="#d9d2c5",
                                         edgecolor="none", label="furniture (below cut)"))
    colours = np.where(np.isin(mats, ["glass", "trans"]), "#3a8fd9",
                       np.where(mats == "metal", "#b03a2e", "#222222"))
    ax.add_collection(PolyCollection(tri[cut][..., :2], facecolor="none",
                                     edgecolors=colours[cut], linewidths=2.0))
    above = ~vertical & (zmin > cut_height) & np.isin(mats, ["trans", "glass"])
    if above.any():
        # filled without triangle edges (a triangulated square would show its diagonal)
        ax.add_collection(PolyCollection(tri[above][..., :2], facecolor="#3a8fd940",
                                         edgecolor="none", label="skylight (above)" if legend else None))
        ax.add_collection(LineCollection(_outline_edges(v[scene.triangles[above]][..., :2]),
                                         colors="#3a8fd9", linestyles="--", linewidths=1.0))
    if legend:
        ax.plot([], [], color="#3a8fd9", lw=2, label="glazing / trans")
        ax.plot([], [], color="#b03a2e", lw=2, label="metal")
        ax.plot([], [], color="#222222", lw=2, label="walls, obstructions")
    b = scene.bounds()
    ax.set_xlim(b[0][0] - 0.5, b[1][0] + 0.5)
    ax.set_ylim(b[0][1] - 0.5, b[1][1] + 0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (east) [m]")
    ax.set_ylabel("y (north) [m]")


def _outline_edges(tri2d: np.ndarray) -> np.ndarray:
    """(k, 2, 2) edges of a set of 2-D triangles that belong to one triangle only (the outline)."""
    e = np.concatenate([tri2d[:, [0, 1]], tri2d[:, [1, 2]], tri2d[:, [2, 0]]])
    ends = np.round(e, 6)
    first = (ends[:, 0, 0] < ends[:, 1, 0]) | ((ends[:, 0, 0] == ends[:, 1, 0])
                                              & (ends[:, 0, 1] <= ends[:, 1, 1]))
    canon = np.where(first[:, None, None], ends, ends[:, ::-1])
    _, inv, counts = np.unique(canon.reshape(len(e), 4), axis=0, return_inverse=True,
                               return_counts=True)
    return e[counts[inv.ravel()] == 1]
