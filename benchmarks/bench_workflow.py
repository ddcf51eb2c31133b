"""The workflow's own cost: job time per view point and per grid point through ``snakemake``.

Runs a small study (the default office's illuminance grid and its first ``--views`` view points,
one direction each, the default preset, no pictures, no lightfield grid) with the local profile
once per ``--sun-jobs`` setting, each in a fresh folder, and reads every job's wall and CPU time
from the rules' ``benchmark:`` files (results/<study>/benchmarks/*.tsv). Prints per setting and
rule family the jobs, their job time, the job time per view point or per grid point, and the
run's wall time; the first setting is the reference the others are compared with (a ratio), and
the tables they write are compared too (identical or the largest difference).

    .venv/bin/python benchmarks/bench_workflow.py --sun-jobs 6 auto --runs 3

``--reference REV`` runs each setting with the code of git revision REV too (its Snakefile and
rtvcore, unpacked into the run folder), first: ours against it, side by side, as ratios.

``--states 0 2`` compares shade states instead (sun jobs auto): 0 leaves both window groups
open all year (no shade fields), k gives each group k diffusing states (rule lm83), so the views
sample k shade fields per group (and, while few, their combinations); the lightfields stored
are printed too.
"""

from __future__ import annotations

import argparse
import csv
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from git_tree import extract

REPO = Path(__file__).resolve().parent.parent
SNAKEMAKE = [str(Path(sys.executable).with_name("snakemake"))]

#: rule families: the rules whose jobs a view point or a grid point pays for
#: (the shade fields' jobs count under their open rule: their benchmark files share its prefix)
VIEW_RULES = ("sample_view_sky", "sample_view_suns", "sample_view", "view_glare", "view_field_glare")
GRID_RULES = ("grid_chunk", "grid_report")


def study_config(n_views: int, sun_jobs: str, states: int | None = None) -> dict:
    """The default study cut down to its illuminance grid and ``n_views`` one-direction views;
    ``states``: each window group's diffusing states (0: the groups open all year)."""
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    # as measured since the benchmark exists: LM-83 blinds, no sunlight assessment (the default
    # study's glare rule and EN 17037 sunlight came later)
    cfg["outputs"].pop("sunlight_exposure", None)
    for g in cfg["window_groups"]:
        g["rule"] = "lm83"
    if states is not None:
        for g in cfg["window_groups"]:
            g.pop("shade_transmittance", None)
            if states == 0:
                g["rule"] = "open"
            else:
                g["states"] = [{"name": f"s{k + 1}", "transmittance": round(0.3 / (k + 1) ** 2, 4)}
                               for k in range(states)]
    cfg["study"] = "bench_workflow"
    cfg["grids"] = [g for g in cfg["grids"] if g.get("mode", "illuminance") == "illuminance"]
    cfg["views"] = [{**v, "directions": v["directions"][:1]} for v in cfg["views"][:n_views]]
    cfg["outputs"]["images"] = []
    cfg.setdefault("chunks", {})["sun_jobs"] = sun_jobs if sun_jobs == "auto" else int(sun_jobs)
    return cfg


def run_study(cfg: dict, folder: Path, cores: int, extra: tuple[str, ...] = (),
              tree: Path = REPO) -> float:
    """Run the study in ``folder`` (config/ linked in), ``extra`` snakemake arguments, with the
    Snakefile and rtvcore of ``tree`` (a checkout or an unpacked revision); the wall time [s]."""
    folder.mkdir(parents=True)
    (folder / "config").symlink_to(tree / "config")
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump(cfg))
    env = dict(os.environ, PYTHONPATH=str(tree)) if tree != REPO else None
    t = time.perf_counter()
    proc = subprocess.run(SNAKEMAKE + ["-s", str(tree / "Snakefile"), "-d", str(folder),
                                       "--workflow-profile", str(tree / "profiles" / "local"),
                                       "--cores", str(cores), "--configfile", str(path), *extra],
                          capture_output=True, text=True, cwd=folder, env=env)
    wall = time.perf_counter() - t
    if proc.returncode:
        raise SystemExit(proc.stderr[-3000:])
    return wall


def job_times(out: Path) -> dict[str, tuple[int, float, float]]:
    """(jobs, wall s, cpu s) per rule from the benchmark files."""
    per: dict[str, list[tuple[float, float]]] = {}
    for p in sorted((out / "benchmarks").glob("*.tsv")):
        rule = next(r for r in VIEW_RULES + GRID_RULES + ("glare_grid_sky", "glare_grid_suns",
                                                          "glare_grid_chunk")
                    if p.stem.startswith(r + "_"))
        row = next(csv.DictReader(p.open(), delimiter="\t"))
        per.setdefault(rule, []).append((float(row["s"]), float(row["cpu_time"])))
    return {r: (len(v), sum(a for a, _ in v), sum(b for _, b in v)) for r, v in per.items()}


def tables(out: Path) -> dict[str, str]:
    return {str(p.relative_to(out)): p.read_text()
            for p in [out / "summary.csv", *sorted((out / "glare").glob("*.csv"))]}


def compare(a: dict[str, str], b: dict[str, str]) -> str:
    differ = [k for k in a if a[k] != b.get(k)]
    return "identical" if not differ and a.keys() == b.keys() else "differ: " + ", ".join(differ)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sun-jobs", nargs="+", default=["6", "auto"],
                    help="chunks.sun_jobs settings; the first is the reference")
    ap.add_argument("--views", type=int, default=3, help="view points (one direction each)")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--runs", type=int, default=1, help="runs per setting (medians)")
    ap.add_argument("--keep", help="keep the run folders here")
    ap.add_argument("--states", nargs="+", type=int,
                    help="compare shade states per window group instead (0: open all year)")
    ap.add_argument("--reference", help="git revision: each setting with its code first")
    args = ap.parse_args(argv)
    root = Path(args.keep or tempfile.mkdtemp(prefix="bench_workflow_"))
    rows, first_tables, stored = {}, None, {}
    trees = {"": REPO}
    if args.reference:
        rev = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", args.reference],
                             capture_output=True, text=True, check=True).stdout.strip()
        ref_tree = root / f"tree_{rev}"
        if not ref_tree.is_dir():
            extract(args.reference, ref_tree)
        trees = {f"{rev} ": ref_tree, "ours ": REPO}
    settings = [(label + s, tree, s) for s in
                ([f"states_{k}" for k in args.states] if args.states else args.sun_jobs)
                for label, tree in trees.items()]
    for setting, tree, plain in settings:
        walls, per_rule = [], []
        for k in range(args.runs):
            folder = root / f"sun_jobs_{setting.replace(' ', '_')}_{k}"
            shutil.rmtree(folder, ignore_errors=True)
            cfg = (study_config(args.views, "auto", int(plain.split("_")[1])) if args.states
                   else study_config(args.views, plain))
            walls.append(run_study(cfg, folder, args.cores, tree=tree))
            out = folder / "results" / cfg["study"]
            per_rule.append(job_times(out))
            stored[setting] = sum(p.stat().st_size for p in (out / "work" / "lightfields").rglob("*.h5"))
            t = tables(out)
            first_tables = first_tables or t
            same = compare(first_tables, t)
        med = {r: tuple(statistics.median(x[r][i] for x in per_rule) for i in range(3))
               for r in per_rule[0]}
        rows[setting] = (statistics.median(walls), med, same)
    from rtvcore.job_plan import grid_sizes
    from rtvcore.settings.config import validate_config
    from rtvcore.settings.study import study_settings
    n_grid = sum(grid_sizes(study_settings(validate_config(study_config(args.views, "auto"))).grids).values())
    ref = settings[0][0]
    print(f"# workflow cost, {args.views} view points x 1 direction, {n_grid} grid points, "
          f"{args.cores} cores, medians of {args.runs}")
    print("| setting | rule | jobs | job time s | cpu s | per point s | ratio to ref |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for setting, (wall, med, same) in rows.items():
        for family, rules, n in (("views", VIEW_RULES, args.views), ("grid", GRID_RULES, n_grid)):
            for r in rules:
                if r in med:
                    j, s, c = med[r]
                    ref_s = rows[ref][1].get(r, (0, 0.0))[1]
                    print(f"| {setting} | {r} | {int(j)} | {s:.1f} | {c:.1f} | {s / n:.3f} | "
                          f"{f'{s / ref_s:.2f}' if ref_s else ''} |")
            s = sum(med[r][1] for r in rules if r in med)
            s_ref = sum(rows[ref][1][r][1] for r in rules if r in rows[ref][1])
            print(f"| {setting} | **{family} total** | | {s:.1f} | | {s / n:.3f} | "
                  f"{s / s_ref:.2f} |")
        print(f"| {setting} | **run wall time** | | {wall:.1f} | | | {wall / rows[ref][0]:.2f} |")
        print(f"| {setting} | tables vs {ref} | {same} | | | | |")
        print(f"| {setting} | view lightfields stored | | {stored[setting] / 1e6:.1f} MB | | | "
              f"{stored[setting] / max(stored[ref], 1):.2f} |")
    print(f"run folders: {root}")


if __name__ == "__main__":
    main()
