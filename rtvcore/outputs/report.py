"""The study's hand-off: summary tables, study.h5 and plots a consultant puts in a report."""

from __future__ import annotations

import json
import platform
from pathlib import Path
from typing import Sequence

import h5py
import numpy as np
import pandas as pd

from rtvcore import __version__
from rtvcore.h5store import atomic_h5, sha256_file, write_csv_atomic
from rtvcore.metrics.compliance import (EN17037_GLARE_LEVELS, EN17037_LEVEL_NAMES,
                                        en17037_glare_level, en17037_glare_shares)

#: glare_summary.csv's EN 17037 protection-from-glare columns (docs/outputs.md)
EN17037_GLARE_COLUMNS = ["en17037_glare_level"] + [
    f"en17037_percent_dgp_above_{limit:.2f}" for _, limit in EN17037_GLARE_LEVELS]


def glare_summary(glare_csvs: list[Path], thresholds: list[float]) -> pd.DataFrame:
    """glare_summary.csv: one row per view direction (columns in docs/outputs.md); a study
    without views gets the header alone (a table every reader can read)."""
    rows = []
    for p in glare_csvs:
        t = pd.read_csv(p)
        for direction, g in t.groupby("direction", sort=False):
            row = {"view": Path(p).stem, "direction": direction,
                   "blinds": str(g["blinds"].iloc[0]) if "blinds" in g else "open", "hours": len(g),
                   "mean_ev": g["ev"].mean(), "max_dgp": g["dgp"].max()}
            dgp = g["dgp"].to_numpy()
            row["en17037_glare_level"] = EN17037_LEVEL_NAMES[int(en17037_glare_level(dgp))]
            shares = en17037_glare_shares(dgp)
            for name, limit in EN17037_GLARE_LEVELS:
                row[f"en17037_percent_dgp_above_{limit:.2f}"] = 100 * float(shares[name])
            if "dgp_open" in g:           # operated shades: the blinds-open reading beside
                row["max_dgp_blinds_open"] = g["dgp_open"].max()
                row["en17037_glare_level_blinds_open"] = EN17037_LEVEL_NAMES[
                    int(en17037_glare_level(g["dgp_open"].to_numpy()))]
                for thr in thresholds:
                    row[f"percent_dgp_above_{thr:.2f}_blinds_open"] = \
                        100 * float((g["dgp_open"] > thr).mean())
            rule = [c for c in g.columns if c.startswith("rule_closed_")]
            rule_open = (g[rule].to_numpy().max(axis=1) == 0) if rule else None
            for thr in thresholds:
                row[f"hours_dgp_above_{thr:.2f}"] = int((g["dgp"] > thr).sum())
                row[f"percent_dgp_above_{thr:.2f}"] = 100 * float((g["dgp"] > thr).mean())
                if rule_open is not None:
                    row[f"hours_dgp_above_{thr:.2f}_rule_open"] = int(((g["dgp"] > thr) & rule_open).sum())
            rows.append(row)
    if not rows:
        return pd.DataFrame(columns=["view", "direction", "blinds", "hours", "mean_ev", "max_dgp"]
                            + EN17037_GLARE_COLUMNS
                            + [f"{k}_dgp_above_{thr:.2f}" for thr in thresholds
                               for k in ("hours", "percent")])
    return pd.DataFrame(rows)


#: DGP classes (FACTS.md, glare autonomy): colours of the bands between the thresholds
DGP_BAND_COLOURS = ("#4c9a2a", "#f1c232", "#e69138", "#cc0000", "#7f0000")
#: colours of hours without a DGP: outside the analysis schedule, and dark (sun down / no light)
OFF_SCHEDULE_COLOUR, DARK_COLOUR = "#f2f2f2", "#5b5b73"
MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")


def _point_squares(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """(n, 4, 2) squares centred on grid points, side = the median nearest-neighbour spacing."""
    from scipy.spatial import cKDTree
    xy = np.column_stack([x, y])
    side = float(np.median(cKDTree(xy).query(xy, k=2)[0][:, 1])) if len(xy) > 1 else 0.6
    h = side / 2
    offs = np.array([[-h, -h], [h, -h], [h, h], [-h, h]])
    return xy[:, None, :] + offs[None]


def plot_grid(csv: Path, out: Path, title: str, scene=None, cut_height: float = 1.5) -> None:
    """DA300, UDI 100-2000 and direct-sun hours on the plan, one panel each.

    Parameters
    ----------
    csv : grids/<grid>.csv
    out : PNG path
    title : figure title (the caller puts sDA / ASE in it)
    scene : Scene, optional
        Walls, windows and obstructions are outlined from its plan section.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    from rtvcore.outputs.plan import draw_plan_outline

    t = pd.read_csv(csv)
    squares = _point_squares(t["x"].to_numpy(), t["y"].to_numpy())
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.4), dpi=110, layout="constrained")
    panels = ((axes[0], "da300", "DA300 [% of analysis hours]", "viridis", 100,
               t["da300"] >= 50, "DA300 >= 50 % (in sDA)"),
              (axes[1], "udi_100_2000", "UDI 100-2000 lx [% of analysis hours]", "viridis", 100,
               None, None),
              (axes[2], "ase_hours", "direct sun >= 1000 lx [hours, blinds open]", "magma",
               max(500, float(t["ase_hours"].max())), t["ase_hours"] > 250, "> 250 h (in ASE)"))
    for ax, col, label, cmap, vmax, mark, mark_label in panels:
        pc = PolyCollection(squares, array=t[col].to_numpy(), cmap=cmap, edgecolor="none",
                            clim=(0, vmax))
        ax.add_collection(pc)
        if scene is not None:
            draw_plan_outline(ax, scene, cut_height, legend=False, furniture=False)
        else:
            ax.set_aspect("equal")
            ax.autoscale_view()
            ax.set_xlabel("x (east) [m]")
            ax.set_ylabel("y (north) [m]")
        if mark is not None and mark.any():
            ax.plot(t["x"][mark], t["y"][mark], ".", ms=2.5, color="white", label=mark_label)
            ax.legend(loc="lower right", fontsize=7, framealpha=0.6)
        ax.set_title(label, fontsize=10)
        fig.colorbar(pc, ax=ax, shrink=0.75)
    fig.suptitle(title, fontsize=11)
    fig.savefig(out)
    plt.close(fig)


def grid_plot_title(study: str, name: str, summary: dict, compliance: dict | None = None) -> str:
    """The grid map's title: sDA (blinds operated and open) and ASE."""
    s = (f"{study}, grid {name}: sDA300/50% {summary['sda_300_50']:.1f} % (blinds operated)")
    if compliance is not None:
        s += f", {compliance['sda_300_50_blinds_open']:.1f} % blinds open"
    return s + f";  ASE1000,250 {summary['ase_1000_250']:.1f} %"


def plot_dgp_map(csv: Path, out: Path, title: str, thresholds=(0.35, 0.40, 0.45)) -> None:
    """DGP by day and hour per view direction, banded at the thresholds.

    Hours outside the analysis schedule are light grey, dark hours (no DGP or
    Ev = 0) dark grey; hatching marks hours in which the grid's LM-83 rule
    would close a window group (columns ``rule_closed_*``).  The title names
    the blinds state the glare was computed with (column ``blinds``).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch
    from rtvcore.sky.schedule import day_of_year

    t = pd.read_csv(csv)
    dirs = list(dict.fromkeys(t["direction"]))
    thr = sorted(float(x) for x in thresholds)
    bounds = [0.0] + thr + [1.0]
    colours = list(DGP_BAND_COLOURS[:len(bounds) - 2]) + [DGP_BAND_COLOURS[-1]]
    cmap, norm = ListedColormap(colours), BoundaryNorm(bounds, len(colours))
    state = str(t["blinds"].iloc[0]) if "blinds" in t and len(t) else "open"
    rule_cols = [c for c in t.columns if c.startswith("rule_closed_")]
    hours_min = int(t["hour"].min()) - 1 if len(t) else 6
    hours_max = int(t["hour"].max()) if len(t) else 20
    fig, axes = plt.subplots(len(dirs), 1, figsize=(12, 2.3 * len(dirs) + 1.2), dpi=110, squeeze=False)
    for ax, name in zip(axes[:, 0], dirs):
        g = t[t["direction"] == name]
        r = (g["hour"].to_numpy() - 1).astype(int)
        c = day_of_year(g["month"], g["day"]) - 1
        base = np.zeros((24, 365))                   # 0: outside the schedule
        dark = g["dgp"].isna().to_numpy() | (g["ev"].to_numpy() <= 0)
        base[r, c] = np.where(dark, 1, 2)
        ax.imshow(np.where(base == 2, np.nan, base), aspect="auto", origin="lower",
                  cmap=ListedColormap([OFF_SCHEDULE_COLOUR, DARK_COLOUR]), vmin=0, vmax=1,
                  extent=[0, 365, 0, 24], interpolation="nearest")
        img = np.full((24, 365), np.nan)
        img[r, c] = g["dgp"].to_numpy()
        im = ax.imshow(img, aspect="auto", origin="lower", cmap=cmap, norm=norm,
                       extent=[0, 365, 0, 24], interpolation="nearest")
        if rule_cols:
            closed = np.zeros((24, 365))
            closed[r, c] = g[rule_cols].to_numpy().max(axis=1)
            ax.contourf(np.arange(365) + 0.5, np.arange(24) + 0.5, closed, levels=[0.5, 1.5],
                        colors="none", hatches=["////"])
        ax.set_ylabel(f"{name}\nhour of day (standard time)", fontsize=8)
        ax.set_ylim(hours_min, hours_max)
        ax.set_xticks(day_of_year(np.arange(1, 13), 1) - 1)
        ax.set_xticklabels(MONTHS, ha="left")
        cb = fig.colorbar(im, ax=ax, ticks=bounds, pad=0.01)
        cb.set_label("DGP")
    handles = [Patch(facecolor=OFF_SCHEDULE_COLOUR, edgecolor="#999", label="outside analysis hours"),
               Patch(facecolor=DARK_COLOUR, label="dark (sun down / no light)")]
    if rule_cols:
        grid = t["rule_grid"].iloc[0] if "rule_grid" in t else "grid"
        handles.append(Patch(facecolor="white", edgecolor="k", hatch="////",
                             label=f"LM-83 rule of {grid} closes a blind"))
    axes[-1, 0].legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=3,
                       fontsize=8, frameon=False)
    fig.suptitle(f"{title}  (glare computed with blinds {state}; bands at DGP "
                 + ", ".join(f"{x:.2f}" for x in thr) + ")", fontsize=10)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def write_report(study: str, dgp_thresholds: Sequence[float], input_files: Sequence[str],
                 out_dir: Path, grid_jsons: list[Path], grid_h5s: list[Path],
                 glare_csvs: list[Path], study_json: Path,
                 grid_csvs: list[Path] | None = None, scene_path: Path | None = None,
                 compliance_csv: Path | None = None) -> None:
    """summary.csv, glare_summary.csv, study.h5 and plots in ``out_dir``.

    Parameters
    ----------
    study : str
        The study's name (the plots' titles).
    dgp_thresholds : list of float
        The glare tables' DGP thresholds.
    input_files : list of path
        The scene and weather files, whose SHA-256 go into study.h5.
    study_json : Path
        The whole validated config, stored in study.h5.
    grid_csvs : list of Path, optional
        Per-point tables in the order of ``grid_h5s`` (default ``out_dir/grids/<grid>.csv``).
    scene_path : Path, optional
        scene.h5: the grid maps outline its plan.
    compliance_csv : Path, optional
        compliance.csv: the grid maps' titles add the blinds-open sDA.
    """
    scene = None
    if scene_path is not None:
        from rtvcore.scene.model import Scene
        scene = Scene.read(scene_path)
    comp = {}
    if compliance_csv is not None and Path(compliance_csv).is_file():
        comp = {r["grid"]: r for r in pd.read_csv(compliance_csv).to_dict("records")}
    summaries = [json.loads(Path(p).read_text()) for p in grid_jsons]
    write_csv_atomic(pd.DataFrame(summaries, columns=["grid", "points", "sda_300_50", "ase_1000_250",
                                                "blinds_closed_hours"]), out_dir / "summary.csv")
    thresholds = list(dgp_thresholds)
    gs = glare_summary(glare_csvs, thresholds)
    write_csv_atomic(gs, out_dir / "glare_summary.csv")
    (out_dir / "plots").mkdir(parents=True, exist_ok=True)
    by_name = {s["grid"]: s for s in summaries}
    csvs = grid_csvs or [out_dir / "grids" / f"{Path(p).stem}.csv" for p in grid_h5s]
    for p in csvs:
        name = Path(p).stem
        plot_grid(Path(p), out_dir / "plots" / f"grid_{name}.png",
                  grid_plot_title(study, name, by_name[name], comp.get(name)), scene=scene)
    for p in glare_csvs:
        plot_dgp_map(p, out_dir / "plots" / f"dgp_{Path(p).stem}.png",
                     f"{study}: DGP by day and hour, view {Path(p).stem}", thresholds)
    import pvlib, scipy, snakemake, trimesh  # their versions go into the provenance
    versions = {"rtvcore": __version__, "python": platform.python_version(), "numpy": np.__version__,
                "scipy": scipy.__version__, "h5py": h5py.__version__, "pandas": pd.__version__,
                "pvlib": pvlib.__version__, "trimesh": trimesh.__version__,
                "snakemake": snakemake.__version__}
    inputs = {f: sha256_file(f) for f in input_files}
    attrs = {"config": study_json.read_text(), "versions": json.dumps(versions),
             "input_sha256": json.dumps(inputs)}
    with atomic_h5(out_dir / "study.h5", "rtv-study", 1, attrs) as f:
        for s in summaries:
            f.create_group(f"summary/{s['grid']}").attrs.update(
                {k: v for k, v in s.items() if k != "grid"})
        for p in grid_h5s:
            with h5py.File(p, "r") as src:
                src.copy(src, f, name=f"grids/{Path(p).stem}")
        for p in glare_csvs:
            t = pd.read_csv(p)
            g = f.create_group(f"glare/{Path(p).stem}")
            for col in t.columns:
                vals = t[col].to_numpy()
                if vals.dtype == object:
                    g.create_dataset(col, data=vals.astype(str).astype(object), dtype=h5py.string_dtype())
                else:
                    g[col] = vals


def run_summary_text(folder: str | Path, worst: int = 3) -> str:
    """What a finished study found and where its files are (printed at the end of a run).

    Per grid sDA300/50%, ASE1000,250 and the hours with blinds closed
    (``summary.csv``), the ``worst`` view directions by hours above the middle
    DGP threshold (``glare_summary.csv``), and the result files.
    """
    folder = Path(folder)
    lines = [f"study results in {folder}/"]
    s = folder / "summary.csv"
    if s.is_file():
        for r in pd.read_csv(s).itertuples():
            lines.append(f"  grid {r.grid} ({r.points} points): sDA300/50% {r.sda_300_50:.1f} %, "
                         f"ASE1000,250 {r.ase_1000_250:.1f} %, blinds closed in "
                         f"{r.blinds_closed_hours} hours")
    g = folder / "glare_summary.csv"
    if g.is_file():
        t = pd.read_csv(g)
        cols = [c for c in t.columns if c.startswith("hours_dgp_above_")
                and not c.endswith("_rule_open")]
        if len(t) and cols:
            col = cols[len(cols) // 2]
            thr = col.rsplit("_", 1)[-1]
            pct = col.replace("hours_", "percent_")
            top = t.sort_values([col, "max_dgp"], ascending=False).head(worst)
            lines.append(f"  worst glare (hours with DGP > {thr}):")
            for r in top.to_dict("records"):
                lines.append(f"    {r['view']} / {r['direction']}: {r[col]} h ({r[pct]:.1f} % of "
                             f"{r['hours']}), max DGP {r['max_dgp']:.2f}")
    c = folder / "compliance.csv"
    if c.is_file():
        for r in pd.read_csv(c).to_dict("records"):
            lines.append(f"  grid {r['grid']}: LEED v4.1 option 1 {r['leed_points']} points"
                         + (", ASE > 10 %: glare justification needed" if r["leed_ase_justification"]
                            else "") + f"; EN 17037 {r['en17037_level']}"
                         + (f"; WELL L06 {r['well_l06_points']} points; BREEAM Hea 01 "
                            f"{r['breeam_grid_credits']} credits ({r['breeam_space_type']})"
                            if "well_l06_points" in r else ""))
    lines.append("  files: summary.csv, compliance.csv, glare_summary.csv, study.h5, "
                 "grids/<grid>.csv|.h5, glare/<view>.csv, blinds/, honeybee/, plots/, images/, logs/"
                 " (columns: docs/outputs.md)")
    return "\n".join(lines)


def _html_table(csv: Path, title: str, transpose: bool = False) -> str:
    """A CSV as a styled HTML page; ``transpose``: one column per row of the CSV (wide tables)."""
    t = pd.read_csv(csv)
    if transpose:
        key = t.columns[0]
        t = pd.DataFrame({key: list(t.columns[1:]),
                          **{str(r[key]): [r[c] for c in t.columns[1:]] for _, r in t.iterrows()}})
    body = t.to_html(index=False, float_format=lambda v: f"{v:.2f}", na_rep="", border=0,
                     classes="rtv")
    style = ("<style>table.rtv{border-collapse:collapse;font:13px sans-serif}"
             "table.rtv th,table.rtv td{border:1px solid #ccc;padding:3px 6px;text-align:right}"
             "table.rtv th{background:#eee}</style>")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{title}</title>{style}"
            f"</head><body><h3>{title}</h3>{body}<p>Columns: docs/outputs.md.</p></body></html>")


def report_tables(inputs, outputs) -> None:
    """HTML versions of summary.csv, compliance.csv and glare_summary.csv for snakemake --report
    (its viewer shows HTML inline; a CSV only downloads)."""
    from rtvcore.h5store import write_text_atomic
    glare = pd.read_csv(inputs.glare)
    operated = "blinds" in glare and (glare["blinds"] == "operated").any()
    for key, title, transpose in (
            ("summary", "LM-83 summary per grid", False),
            ("compliance", "Compliance per grid: LEED v4.1 EQ Daylight option 1, EN 17037", True),
            ("glare", "Annual glare per view direction ("
             + ("shades operated by each window group's rule" if operated else "blinds open")
             + ")", False)):
        write_text_atomic(getattr(outputs, key),
                          _html_table(Path(getattr(inputs, key)), title, transpose))


def report_images(done_files, out_dir) -> list[str]:
    """Copy the false-colour fisheye PNGs listed in images/<view>.done into ``out_dir``."""
    import shutil
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    names = []
    for d in done_files:
        for name in Path(d).read_text().split():
            src = Path(d).parent / f"{name}.png"
            shutil.copyfile(src, out / src.name)
            names.append(name)
    return names
