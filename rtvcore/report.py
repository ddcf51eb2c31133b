"""The study's hand-off: summary tables, study.h5 and plots a consultant puts in a report."""

from __future__ import annotations

import json
import platform
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from . import __version__
from .h5store import atomic_h5, sha256_file, write_csv_atomic


def glare_summary(glare_csvs: list[Path], thresholds: list[float]) -> pd.DataFrame:
    rows = []
    for p in glare_csvs:
        t = pd.read_csv(p)
        for direction, g in t.groupby("direction", sort=False):
            row = {"view": Path(p).stem, "direction": direction, "hours": len(g),
                   "mean_ev": g["ev"].mean(), "max_dgp": g["dgp"].max()}
            for thr in thresholds:
                row[f"hours_dgp_above_{thr:.2f}"] = int((g["dgp"] > thr).sum())
                row[f"percent_dgp_above_{thr:.2f}"] = 100 * float((g["dgp"] > thr).mean())
            rows.append(row)
    return pd.DataFrame(rows)


def plot_grid(csv: Path, out: Path, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = pd.read_csv(csv)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), dpi=100)
    for ax, col, label, cmap, vmax in ((axes[0], "da300", "DA300 [% of hours]", "viridis", 100),
                                       (axes[1], "udi_100_2000", "UDI 100-2000 [% of hours]", "viridis", 100),
                                       (axes[2], "ase_hours", "direct sun >= 1000 lx [hours]", "magma", None)):
        sc = ax.scatter(t["x"], t["y"], c=t[col], cmap=cmap, s=40, marker="s", vmin=0, vmax=vmax)
        if col == "da300":
            ax.scatter(t["x"][t["da300"] >= 50], t["y"][t["da300"] >= 50], s=6, c="white")
        if col == "ase_hours":
            ax.scatter(t["x"][t["ase_hours"] > 250], t["y"][t["ase_hours"] > 250], s=6, c="cyan")
        ax.set_aspect("equal")
        ax.set_title(label, fontsize=10)
        fig.colorbar(sc, ax=ax, shrink=0.8)
    fig.suptitle(title + "  (white dots: DA300 >= 50 %, cyan: ASE > 250 h)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def plot_dgp_map(csv: Path, out: Path, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from .schedule import day_of_year

    t = pd.read_csv(csv)
    dirs = list(dict.fromkeys(t["direction"]))
    fig, axes = plt.subplots(len(dirs), 1, figsize=(11, 2.4 * len(dirs)), dpi=100, squeeze=False)
    for ax, name in zip(axes[:, 0], dirs):
        g = t[t["direction"] == name]
        img = np.full((24, 365), np.nan)
        img[(g["hour"].to_numpy() - 1).astype(int), day_of_year(g["month"], g["day"]) - 1] = g["dgp"]
        im = ax.imshow(img, aspect="auto", origin="lower", cmap="RdYlGn_r", vmin=0.2, vmax=0.5,
                       extent=[0.5, 365.5, 0, 24])
        ax.set_ylabel(f"{name}\nhour")
        ax.set_ylim(6, 20)
        fig.colorbar(im, ax=ax, label="DGP")
    axes[-1, 0].set_xlabel("day of year")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def write_report(cfg: dict, out_dir: Path, grid_jsons: list[Path], grid_h5s: list[Path],
                 glare_csvs: list[Path], study_json: Path,
                 grid_csvs: list[Path] | None = None) -> None:
    """summary.csv, glare_summary.csv, study.h5 and plots in ``out_dir``.

    Parameters
    ----------
    cfg : dict
        The study config or the report's slice (``study``, ``scene.files``,
        ``weather.file``, ``outputs.dgp_thresholds``).
    study_json : Path
        The whole validated config, stored in study.h5.
    grid_csvs : list of Path, optional
        Per-point tables in the order of ``grid_h5s`` (default ``out_dir/grids/<grid>.csv``).
    """
    summaries = [json.loads(Path(p).read_text()) for p in grid_jsons]
    write_csv_atomic(pd.DataFrame(summaries, columns=["grid", "points", "sda_300_50", "ase_1000_250",
                                                "blinds_closed_hours"]), out_dir / "summary.csv")
    gs = glare_summary(glare_csvs, cfg["outputs"]["dgp_thresholds"])
    write_csv_atomic(gs, out_dir / "glare_summary.csv")
    (out_dir / "plots").mkdir(parents=True, exist_ok=True)
    csvs = grid_csvs or [out_dir / "grids" / f"{Path(p).stem}.csv" for p in grid_h5s]
    for p in csvs:
        name = Path(p).stem
        plot_grid(Path(p), out_dir / "plots" / f"grid_{name}.png", f"{cfg['study']}: grid {name}")
    for p in glare_csvs:
        plot_dgp_map(p, out_dir / "plots" / f"dgp_{Path(p).stem}.png",
                     f"{cfg['study']}: DGP by day and hour, view {Path(p).stem}")
    import pvlib, scipy, snakemake, trimesh  # their versions go into the provenance
    versions = {"rtvcore": __version__, "python": platform.python_version(), "numpy": np.__version__,
                "scipy": scipy.__version__, "h5py": h5py.__version__, "pandas": pd.__version__,
                "pvlib": pvlib.__version__, "trimesh": trimesh.__version__,
                "snakemake": snakemake.__version__}
    inputs = {f: sha256_file(f) for f in cfg["scene"]["files"] + [cfg["weather"]["file"]]}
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
        cols = [c for c in t.columns if c.startswith("hours_dgp_above_")]
        if len(t) and cols:
            col = cols[len(cols) // 2]
            thr = col.rsplit("_", 1)[-1]
            pct = col.replace("hours_", "percent_")
            top = t.sort_values([col, "max_dgp"], ascending=False).head(worst)
            lines.append(f"  worst glare (hours with DGP > {thr}):")
            for r in top.to_dict("records"):
                lines.append(f"    {r['view']} / {r['direction']}: {r[col]} h ({r[pct]:.1f} % of "
                             f"{r['hours']}), max DGP {r['max_dgp']:.2f}")
    lines.append("  files: summary.csv, glare_summary.csv, study.h5, grids/<grid>.csv|.h5, "
                 "glare/<view>.csv, plots/, images/, logs/")
    return "\n".join(lines)
