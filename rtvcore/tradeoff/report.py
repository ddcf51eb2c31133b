"""Error tables and the Pareto plot of the trade-off study.

Errors are taken over every (view direction, test hour) pair:

- Ev: rMSE and MAD [lx], relative MAD (mean of |diff| / reference) and MSD
  (mean signed difference) [%];
- DGP: rMSE, MAD, MSD, the largest |diff| and the number of cases over 0.05;
- UGR: rMSE, MAD, MSD; a UGR without glare source (none above 2000 cd/m2) or
  below 0 counts as 0, as evalglare reports it.

Costs per view point: rays traced (every ray segment, all bounces), samples
per steradian, and the annual wall time (sampling of the sky and of every
view sun that reaches the point, plus the annual integration of all analysis
hours and directions); the dense reference's annual time is its sky once
plus a dense sun per sunny analysis hour and its integration per hour.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from rtvcore.settings.study import StudySettings

KEYS = ["view", "direction", "hour"]


def _ugr(x) -> np.ndarray:
    v = np.nan_to_num(np.asarray(x, dtype=np.float64), nan=0.0)
    return np.maximum(v, 0.0)


def error_stats(test: pd.DataFrame, ref: pd.DataFrame) -> dict:
    """The paper's error table for one method against one reference (rows paired on KEYS)."""
    m = test.merge(ref, on=KEYS, suffixes=("", "_ref"))
    out = {"cases": len(m)}
    if not len(m):
        return out
    de = m["ev"] - m["ev_ref"]
    rel = de / np.maximum(m["ev_ref"], 1e-9)
    out.update(ev_rmse=float(np.sqrt((de ** 2).mean())), ev_mad=float(de.abs().mean()),
               ev_rel_mad=float(100 * rel.abs().mean()), ev_rel_msd=float(100 * rel.mean()))
    dd = m["dgp"] - m["dgp_ref"]
    out.update(dgp_rmse=float(np.sqrt((dd ** 2).mean())), dgp_mad=float(dd.abs().mean()),
               dgp_msd=float(dd.mean()), dgp_max=float(dd.abs().max()),
               dgp_over_005=int((dd.abs() > 0.05).sum()))
    if m["ugr"].notna().any():
        du = _ugr(m["ugr"]) - _ugr(m["ugr_ref"])
        out.update(ugr_rmse=float(np.sqrt((du ** 2).mean())), ugr_mad=float(np.abs(du).mean()),
                   ugr_msd=float(du.mean()))
    return out


def adaptive_costs(costs: list[dict], integration_per_sample: float | None = None) -> dict:
    """Mean per-view-point costs of an adaptive (or LOW / ILL) run.

    Runs without a timed annual integration get ``integration_per_sample`` [s per stored
    sample of a view point] times their stored samples (the default preset's measured rate).
    """
    def mean(key, f=lambda c, k: c[k]):
        vals = [f(c, key) for c in costs if key in c]
        return float(np.mean(vals)) if vals else float("nan")

    sun = lambda c, k: float(np.mean(c[k])) if len(c[k]) else 0.0  # noqa: E731
    out = {"rays_per_hour": mean("rays_sky") + mean("rays_sun", sun),
           "samples_per_sr": (mean("samples_sky") + mean("samples_sun", sun)) / (4 * np.pi),
           "t_sample_hour": mean("t_sky") + mean("t_sun", sun)}
    if all("suns_reaching" in c for c in costs):
        for c in costs:
            if "t_integrate_annual" not in c:
                c["t_integrate_annual"] = integration_per_sample * _stored_samples(c)
                out["integration_estimated"] = True
        annual = [c["t_sky"] + sun(c, "t_sun") * c["suns_reaching"] + c["t_integrate_annual"]
                  for c in costs]
        sampling = [c["t_sky"] + sun(c, "t_sun") * c["suns_reaching"] for c in costs]
        stored = [c["bytes_sky"] + c["bytes_sun"] * c["suns_reaching"] for c in costs]
        rays = [c["rays_sky"] + sun(c, "rays_sun") * c["suns_reaching"] for c in costs]
        out["rays_annual"] = float(np.mean(rays))
        out.update(t_annual=float(np.mean(annual)), t_annual_sampling=float(np.mean(sampling)),
                   t_annual_integration=float(np.mean([c["t_integrate_annual"] for c in costs])),
                   bytes_annual=float(np.mean(stored)),
                   suns_reaching=float(np.mean([c["suns_reaching"] for c in costs])))
    return out


def _stored_samples(c: dict) -> float:
    """Samples a view point's annual lightfields hold: sky plus every reaching sun's."""
    return c["samples_sky"] + (float(np.mean(c["samples_sun"])) if c["samples_sun"] else 0.0) * c["suns_reaching"]


def integration_rate(costs: list[dict]) -> float:
    """Measured annual integration time per stored sample [s], mean over view points."""
    return float(np.mean([c["t_integrate_annual"] / max(_stored_samples(c), 1.0) for c in costs]))


def dense_costs(costs: list[dict], sun_hours: int, analysis_hours: int) -> dict:
    sun = lambda c, k: float(np.mean(c[k])) if len(c[k]) else 0.0  # noqa: E731
    annual = [c["t_sky"] + sun_hours * sun(c, "t_sun") + analysis_hours * float(np.mean(c["t_integrate"]))
              for c in costs]
    return {"rays_per_hour": float(np.mean([c["rays_sky"] + sun(c, "rays_sun") for c in costs])),
            "rays_annual": float(np.mean([c["rays_sky"] + sun_hours * sun(c, "rays_sun") for c in costs])),
            "samples_per_sr": float(np.mean([c["samples_sky"] for c in costs])) / (4 * np.pi),
            "t_annual": float(np.mean(annual))}


def _load(folder: Path, method: str) -> tuple[pd.DataFrame, list[dict]]:
    rows = [pd.read_csv(p) for p in sorted((folder / method).glob("*.csv"))]
    costs = [json.loads(p.read_text()) for p in sorted((folder / method).glob("*.json"))]
    if not rows:
        raise FileNotFoundError(f"no results for '{method}' in {folder}")
    return pd.concat(rows, ignore_index=True), costs


def _grid_errors(study: StudySettings, folder: Path) -> pd.DataFrame:
    from rtvcore.metrics.grid import ASE_HOURS, ASE_LUX, SDA_FRACTION, SDA_LUX
    from rtvcore.tradeoff.settings import TRADEOFF_SETTINGS, grid_setting_of, render_key, setting_study
    from rtvcore.tradeoff.steps import read_grid

    def lm83(total, beam):
        return (100 * ((total >= SDA_LUX).mean(axis=1) >= SDA_FRACTION).mean(),
                100 * ((beam >= ASE_LUX).sum(axis=1) > ASE_HOURS).mean())

    rad_total, rad_beam, rad_attrs = read_grid(folder / "grid" / "radiance.h5")
    rows = []
    for name in TRADEOFF_SETTINGS:
        run = grid_setting_of(study, name)
        total, beam, attrs = read_grid(folder / "grid" / f"{run}.h5")
        ref_total, ref_beam, ref_attrs = read_grid(
            folder / "grid" / f"reference_{render_key(setting_study(study, name))}.h5")
        sda, ase = lm83(total, beam)
        row = {"setting": name, "grid_run": run, "grid_seconds": float(attrs["seconds"]),
               "sda": sda, "ase": ase}
        for ref, (rt, rb) in (("ref", (ref_total, ref_beam)), ("radiance", (rad_total, rad_beam))):
            d = total.astype(np.float64) - rt
            lit = rt > 10            # relative errors where the reference has daylight
            rs, ra = lm83(rt, rb)
            row.update({f"ill_mad_{ref}": float(np.abs(d).mean()),
                        f"ill_rel_mad_{ref}": float(100 * np.abs(d[lit] / rt[lit]).mean()),
                        f"ill_rel_msd_{ref}": float(100 * (d[lit] / rt[lit]).mean()),
                        f"dsda_{ref}": sda - rs, f"dase_{ref}": ase - ra})
        rows.append(row)
    ref_sda, ref_ase = lm83(rad_total, rad_beam)
    rows.append({"setting": "radiance", "grid_run": "radiance",
                 "grid_seconds": float(rad_attrs["seconds"]), "sda": ref_sda, "ase": ref_ase})
    return pd.DataFrame(rows)


def write_report(study: StudySettings, folder, out_dir) -> str:
    """errors.csv, errors_by_label.csv, grid_errors.csv, pareto.png and tradeoff.md; returns
    the markdown."""
    from rtvcore.h5store import write_csv_atomic, write_text_atomic
    from rtvcore.steps.inputs import study_sky
    from rtvcore.tradeoff.settings import (COMPARISON_METHODS, TRADEOFF_SETTINGS, describe,
                                           render_key, render_keys, setting_study)

    folder, out_dir = Path(folder), Path(out_dir)
    hours = pd.read_csv(folder / "hours.csv")
    sky = study_sky(study)
    ah = sky.analysis_hours
    sun_hours = int(sky.sun_hours(ah).sum())
    dense, dense_cost = {}, {}
    for key in render_keys(study):
        rows, costs = _load(folder / "methods", f"dense_{key}")
        dense[key] = rows
        dense_cost[key] = dense_costs(costs, sun_hours, len(ah))
    rad_rows, rad_costs = _load(folder / "methods", "radiance")
    n_dirs = len(rad_rows[["view", "direction"]].drop_duplicates())
    t_img = float(np.mean([np.mean(c["t_rpict"]) for c in rad_costs]))
    rad_annual = t_img * len(ah) * n_dirs / max(len(rad_costs), 1)
    table, by_label = [], []
    labelled = hours[["hour", "label"]]
    rate = integration_rate(_load(folder / "methods", "default")[1])
    for name in list(TRADEOFF_SETTINGS) + list(COMPARISON_METHODS):
        rows, costs = _load(folder / "methods", name)
        key = render_key(setting_study(study, name if name in TRADEOFF_SETTINGS else "default"))
        row = {"method": name, "reference_key": key, **adaptive_costs(costs, rate)}
        row["rays_fraction"] = row["rays_per_hour"] / dense_cost[key]["rays_per_hour"]
        if "rays_annual" in row:
            row["rays_fraction_annual"] = row["rays_annual"] / dense_cost[key]["rays_annual"]
        if "t_annual" in row:
            row["speedup_dense"] = dense_cost[key]["t_annual"] / row["t_annual"]
            row["speedup_radiance"] = rad_annual / row["t_annual"]
        row.update({f"{k}": v for k, v in error_stats(rows, dense[key]).items()})
        row.update({f"{k}_radiance": v for k, v in error_stats(rows, rad_rows).items() if k != "cases"})
        table.append(row)
        lab = rows.merge(labelled, on="hour")
        for label, part in lab.groupby("label"):
            by_label.append({"method": name, "label": label,
                             **error_stats(part.drop(columns="label"), dense[key])})
    for key in render_keys(study):
        table.append({"method": f"dense_{key}", "reference_key": key, **dense_cost[key],
                      **{f"{k}_radiance": v for k, v in error_stats(dense[key], rad_rows).items()
                         if k != "cases"}})
    table.append({"method": "radiance", "t_annual": rad_annual})
    errors = pd.DataFrame(table)
    labels = pd.DataFrame(by_label)
    grid = _grid_errors(study, folder)
    out_dir.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(errors, out_dir / "errors.csv", "%.5g")
    write_csv_atomic(labels, out_dir / "errors_by_label.csv", "%.5g")
    write_csv_atomic(grid, out_dir / "grid_errors.csv", "%.5g")
    _pareto(errors, out_dir / "pareto.png")
    md = _markdown(errors, labels, grid, hours, describe)
    write_text_atomic(out_dir / "tradeoff.md", md)
    return md


def _pareto(errors: pd.DataFrame, path: Path) -> None:
    """Error against annual time per view point for every setting (LOW and ILL are in the
    tables: they have no annual lightfield to time), the dense reference as a line."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rtvcore.h5store import atomic_path
    e = errors[errors["ev_rel_mad"].notna() & errors.get("t_annual", pd.Series(dtype=float)).notna()]
    dense = errors[errors["method"] == "dense_b3_mf4"]
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    for ax, col, label in ((axes[0], "ev_rel_mad", "Ev relative MAD [%]"),
                           (axes[1], "dgp_mad", "DGP MAD")):
        for _, r in e.iterrows():
            preset = r["method"] in ("quick", "default", "high")
            ax.scatter(r["t_annual"], r[col], marker="*" if preset else "o", s=120 if preset else 25,
                       c="C3" if preset else "C0", zorder=3)
            ax.annotate(r["method"], (r["t_annual"], r[col]), fontsize=7, xytext=(4, 2),
                        textcoords="offset points")
        if len(dense):
            ax.axvline(float(dense["t_annual"].iloc[0]), color="k", ls="--", lw=1)
            ax.annotate("dense reference", (float(dense["t_annual"].iloc[0]), ax.get_ylim()[1]),
                        fontsize=8, ha="right", va="top", rotation=90)
        ax.set_xscale("log")
        ax.set_xlabel("annual wall time per view point, all directions [s] (2 cores)")
        ax.set_ylabel(label + " against the dense same-engine reference")
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle("Speed / accuracy of the view lightfields (stars: the presets)")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def _markdown(errors, labels, grid, hours, describe) -> str:
    def f(x, nd=2):
        return "" if x is None or (isinstance(x, float) and not np.isfinite(x)) else f"{x:.{nd}f}"

    lines = ["## Test hours", "", "| hour | date | clock | label | chosen for view | altitude | DNI [lx] | DHI [lx] |",
             "|---|---|---|---|---|---|---|---|"]
    for _, h in hours.iterrows():
        lines.append(f"| {int(h['hour'])} | {int(h['month'])}/{int(h['day'])} | {h['clock']:g} | {h['label']} | "
                     f"{h['view'] if isinstance(h['view'], str) else ''} | {h['altitude']:.1f} | {h['dni']:.0f} | {h['dhi']:.0f} |")
    lines += ["", "## Views: errors against the dense same-engine reference, costs per view point", "",
              "| method | rays/hour | % of dense rays (hour) | % (year) | samples/sr | annual time [s] | "
              "x faster than dense | Ev rMSE [lx] | Ev rel MAD [%] | Ev rel MSD [%] | DGP rMSE | DGP MAD | "
              "DGP MSD | max dDGP | > 0.05 | UGR MAD | UGR MSD |", "|" + "---|" * 17]
    for _, r in errors[errors["ev_rel_mad"].notna()].iterrows():
        lines.append(f"| {r['method']} | {r['rays_per_hour']:.3g} | {f(100 * r['rays_fraction'])} | "
                     f"{f(100 * r.get('rays_fraction_annual', np.nan), 3)} | "
                     f"{r['samples_per_sr']:.0f} | {f(r.get('t_annual'), 1)}"
                     f"{'*' if r.get('integration_estimated') in (True, 1.0) else ''} | {f(r.get('speedup_dense'), 0)} | "
                     f"{f(r['ev_rmse'], 0)} | {f(r['ev_rel_mad'])} | {f(r['ev_rel_msd'])} | {f(r['dgp_rmse'], 3)} | "
                     f"{f(r['dgp_mad'], 4)} | {f(r['dgp_msd'], 4)} | {f(r['dgp_max'], 3)} | {int(r['dgp_over_005'])} | "
                     f"{f(r.get('ugr_mad'))} | {f(r.get('ugr_msd'))} |")
    lines += ["", "\\* annual integration time scaled from the default preset's measured time per stored "
              "sample; all other times measured.", "",
              "## Views: errors against Radiance (rpict + evalglare, rtrace -I)", "",
              "| method | Ev rel MAD [%] | Ev rel MSD [%] | DGP MAD | DGP MSD | max dDGP | > 0.05 | UGR MAD | annual time [s] |",
              "|" + "---|" * 9]
    for _, r in errors[errors["ev_rel_mad_radiance"].notna()].iterrows():
        lines.append(f"| {r['method']} | {f(r['ev_rel_mad_radiance'])} | {f(r['ev_rel_msd_radiance'])} | "
                     f"{f(r['dgp_mad_radiance'], 4)} | {f(r['dgp_msd_radiance'], 4)} | {f(r['dgp_max_radiance'], 3)} | "
                     f"{int(r['dgp_over_005_radiance'])} | {f(r.get('ugr_mad_radiance'))} | {f(r.get('t_annual'), 1)} |")
    rad = errors[errors["method"] == "radiance"]["t_annual"]
    if len(rad):
        lines.append(f"\nRadiance annual time per view point (every analysis hour and direction an rpict image, "
                     f"extrapolated from the measured mean image time): {rad.iloc[0]:.0f} s.")
    lines += ["", "## Views: errors by test-hour label (dense same-engine reference)", "",
              "| method | label | cases | Ev rel MAD [%] | DGP MAD | max dDGP | UGR MAD |", "|" + "---|" * 7]
    for _, r in labels[labels["method"].isin(["quick", "default", "high", "low", "ill"])].iterrows():
        lines.append(f"| {r['method']} | {r['label']} | {int(r['cases'])} | {f(r['ev_rel_mad'])} | "
                     f"{f(r['dgp_mad'], 4)} | {f(r['dgp_max'], 3)} | {f(r.get('ugr_mad'))} |")
    lines += ["", "## Grid (blinds open, every analysis hour and point)", "",
              "| setting | grid run | time [s] | sDA [%] | ASE [%] | E rel MAD vs ref [%] | E rel MSD vs ref [%] | "
              "dsDA vs ref | dASE vs ref | E rel MAD vs Radiance [%] | E rel MSD vs Radiance [%] | dsDA vs Radiance | dASE vs Radiance |",
              "|" + "---|" * 13]
    for _, r in grid.iterrows():
        lines.append(f"| {r['setting']} | {r['grid_run']} | {f(r['grid_seconds'], 1)} | {f(r['sda'], 1)} | {f(r['ase'], 1)} | "
                     f"{f(r.get('ill_rel_mad_ref'))} | {f(r.get('ill_rel_msd_ref'))} | {f(r.get('dsda_ref'), 1)} | "
                     f"{f(r.get('dase_ref'), 1)} | {f(r.get('ill_rel_mad_radiance'))} | {f(r.get('ill_rel_msd_radiance'))} | "
                     f"{f(r.get('dsda_radiance'), 1)} | {f(r.get('dase_radiance'), 1)} |")
    lines += ["", "Settings:", ""] + [f"- `{n}`: {describe(n)}" for n in errors["method"]
                                      if n in _setting_names()]
    return "\n".join(lines) + "\n"


def _setting_names():
    from rtvcore.tradeoff.settings import TRADEOFF_SETTINGS
    return TRADEOFF_SETTINGS
