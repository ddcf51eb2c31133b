"""A 20,000-point LM-83 grid, or a 100,000-point building, end to end through the real workflow.

Usage: python benchmarks/bench_large_grid.py [--scene office box building] [--chunk-points N]
       [--floors 10] [--lightfield 2000] [--no-illuminance] [--plan] [--keep DIR]

Per scene a study with one illuminance grid and nothing else (no views, lightfield grids,
images or trade-off): scene, points, sky, grid chunks, grid report, compliance / hand-off, honeybee,
report.  It is written as a YAML config (the project's schema) and run with
``snakemake --workflow-profile profiles/local`` (2 cores here) from an empty results folder
in a temporary directory, the jobs importing this checkout's ``rtvcore`` (PYTHONPATH).

- ``office``: the default office's scene and window groups, its floor grid at 0.064 m
  spacing (20,320 points; the column left out; ``point_check: warn``, as 75 points at this
  density lie inside partitions);
- ``box``: a genbox-style side-lit room of 122 x 61 x 3 m (walls facing out, as genbox
  makes them), a ribbon window in the south and in the north facade (one window group each),
  the floor grid at 2 ft (0.6096 m) spacing (19,701 points);
- ``building``: ``--floors`` storeys (10) of that room's kind, 61 x 61 m, stacked 3.5 m apart,
  an illuminance grid per floor at 2 ft (10,000 points each, 100,000 in all); ``--lightfield
  2000`` adds a lightfield grid of 2,025 points x 4 directions on the ground floor (the default
  study's lightfield settings), ``--no-illuminance`` leaves the floors' grids out; ``--plan``
  only times ``snakemake -n``.

Memory is read by polling every process of the run (``/proc/<pid>/status``, ``VmHWM``, the
kernel's peak resident set of the process, every 0.1 s); job times are from the process's
start to the last poll that saw it.  Prints per scene a table of the job kinds (jobs, summed
and slowest job time, largest peak RSS) and the totals: points, chunks / jobs, wall time end
to end, the slowest job, the largest job's peak RSS, sDA300/50% and ASE1000,250, time per
1000 points.  ``--chunk-points`` overrides ``chunks.points`` (the config key; default: the
config default); ``--spacing`` the grid spacing (a small grid for a quick check).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import pandas as pd
import yaml

REPO = Path(__file__).resolve().parent.parent
WEATHER = REPO / "config" / "weather" / "USA_NJ_McGuire.AFB.724096_TMY3.epw"
OFFICE_SPACING = 0.064
BOX_W, BOX_D, BOX_H = 121.92, 60.96, 3.0      # 400 x 200 ft
BOX_SPACING = 0.6096                          # 2 ft


MATERIALS = ("void plastic floor\n0\n0\n5 .2 .2 .2 0 0\n", "void plastic wall\n0\n0\n5 .5 .5 .5 0 0\n",
             "void plastic ceiling\n0\n0\n5 .7 .7 .7 0 0\n",
             "void glass pane_south\n0\n0\n3 .96 .96 .96\n",
             "void glass pane_north\n0\n0\n3 .96 .96 .96\n")
#: the building: storeys of the box room's kind, 61.6 x 61.6 m (10,000 points at 2 ft each)
BUILDING_SIDE, STOREY = 61.6, 3.5


def box_room(w: float = BOX_W, d: float = BOX_D, h: float = BOX_H, sill: float = 0.8,
             head: float = 2.4, jamb: float = 0.5, z0: float = 0.0, tag: str = "",
             materials: bool = True) -> str:
    """A genbox-style room (polygons facing out) with a ribbon window in the south (y = 0)
    and the north (y = d) facade, jambs of ``jamb`` m at the ends; glass Tn 0.88. Its floor
    at height ``z0`` [m], its surfaces' names end in ``tag``; without ``materials`` it uses
    the materials another room defined."""
    def poly(mod, name, pts):
        return (f"{mod} polygon {name}{tag}\n0\n0\n12 "
                + " ".join(f"{v + (z0 if i == 2 else 0):g}" for p in pts for i, v in enumerate(p))
                + "\n")

    s = [*(MATERIALS if materials else ()),
         poly("floor", "f", [(0, 0, 0), (0, d, 0), (w, d, 0), (w, 0, 0)]),
         poly("ceiling", "c", [(0, 0, h), (w, 0, h), (w, d, h), (0, d, h)]),
         poly("wall", "e", [(w, 0, 0), (w, d, 0), (w, d, h), (w, 0, h)]),
         poly("wall", "w", [(0, 0, 0), (0, 0, h), (0, d, h), (0, d, 0)])]
    a, b = jamb, w - jamb
    # south facade (outward normal -y) and north facade (+y): sill, head, jambs, window
    for y, tag, flip in ((0.0, "s", False), (d, "n", True)):
        quads = {f"{tag}_sill": [(0, y, 0), (w, y, 0), (w, y, sill), (0, y, sill)],
                 f"{tag}_head": [(0, y, head), (0, y, h), (w, y, h), (w, y, head)],
                 f"{tag}_left": [(0, y, sill), (0, y, head), (a, y, head), (a, y, sill)],
                 f"{tag}_right": [(b, y, sill), (b, y, head), (w, y, head), (w, y, sill)]}
        for name, pts in quads.items():
            s.append(poly("wall", name, pts[::-1] if flip else pts))
        win = [(a, y, sill), (b, y, sill), (b, y, head), (a, y, head)]
        s.append(poly("pane_south" if tag == "s" else "pane_north", f"window_{tag}",
                      win[::-1] if flip else win))
    return "".join(s)


def study_config(scene: str, work: Path, chunk_points: int | None,
                 spacing: float | None = None, floors: int = 10, lightfield: int = 0,
                 illuminance: bool = True) -> dict:
    """The study of one scene: a single illuminance grid, the default study's weather and preset."""
    base = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    if scene == "office":
        files = [str(REPO / f) for f in base["scene"]["files"]]
        # at 6.4 cm about 75 points fall inside partitions and desk edges: kept, reported
        grid = dict(base["grids"][0], name="floor", spacing=OFFICE_SPACING, point_check="warn")
        groups = base["window_groups"]
    elif scene == "building":
        return building_config(work, chunk_points, spacing, floors, lightfield, illuminance)
    else:
        room = work / "box_room.rad"
        room.write_text(box_room())
        files = [str(room)]
        grid = {"name": "floor", "floor": [[0, 0], [BOX_W, 0], [BOX_W, BOX_D], [0, BOX_D]],
                "spacing": BOX_SPACING, "height": 0.76, "margin": 0.3, "mode": "illuminance"}
        groups = [{"name": "south", "modifiers": ["pane_south"]},
                  {"name": "north", "modifiers": ["pane_north"]}]
    cfg = {"study": f"large_{scene}", "engine": "embree", "scene": {"files": files},
           "weather": {"file": str(WEATHER)}, "sky": base["sky"], "schedule": base["schedule"],
           "grids": [grid], "views": [], "window_groups": groups,
           "accuracy": {"preset": "default"}, "outputs": {"images": []}}
    if spacing:
        grid["spacing"] = spacing
    if chunk_points:
        cfg["chunks"] = {"points": int(chunk_points)}
    return cfg


def building_config(work: Path, chunk_points: int | None, spacing: float | None, floors: int,
                    lightfield: int, illuminance: bool) -> dict:
    """``floors`` storeys of a 61 x 61 m box room stacked 3.5 m apart: an illuminance grid per
    floor at 2 ft (10,000 points each), and with ``lightfield`` a lightfield grid of about that
    many points x 4 directions on the ground floor at eye height (the default study's
    lightfield settings)."""
    room = work / "building.rad"
    side = BUILDING_SIDE
    room.write_text("".join(box_room(side, side, BOX_H, z0=STOREY * k, tag=f"_{k}", materials=k == 0)
                            for k in range(floors)))
    base = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    outline = [[0, 0], [side, 0], [side, side], [0, side]]
    grids = [{"name": f"floor{k:02d}", "floor": outline, "floor_z": STOREY * k,
              "spacing": spacing or BOX_SPACING, "height": 0.76, "margin": 0.3,
              "mode": "illuminance"} for k in range(floors)] if illuminance else []
    if lightfield:
        lf = next(g for g in base["grids"] if g.get("mode") == "lightfield")
        # ceil(sqrt(N)) points a side, the default lightfield grid's 0.6 m margin
        step = 0.999 * (side - 2 * lf["margin"]) / (math.ceil(lightfield ** 0.5) - 1)
        grids.append({**lf, "name": "floor00_glare", "floor": outline, "holes": [],
                      "spacing": round(step, 3)})
    cfg = {"study": "building", "engine": "embree", "scene": {"files": [str(room)]},
           "weather": {"file": str(WEATHER)}, "sky": base["sky"], "schedule": base["schedule"],
           "grids": grids, "views": [],
           "window_groups": [{"name": "south", "modifiers": ["pane_south"]},
                             {"name": "north", "modifiers": ["pane_north"]}],
           "accuracy": {"preset": "default"}, "outputs": {"images": []}}
    if chunk_points:
        cfg["chunks"] = {"points": int(chunk_points)}
    return cfg


def _label(cmd: list[str]) -> str | None:
    """The job kind of an ``rtv`` process (None for other processes)."""
    i = next((k for k, c in enumerate(cmd) if c.endswith("/rtv") or c == "rtv"), None)
    if i is None or i + 1 >= len(cmd):
        return None
    words = [w for w in cmd[i + 1:i + 3] if not w.startswith("-")]
    return " ".join(words[:2] if words[0] in ("scene", "glare-grid", "tradeoff") else words[:1])


def _hwm_kb(pid: int) -> int:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


class Sampler(threading.Thread):
    """Polls the descendants of a process: per ``rtv`` process its kind, start, last seen and
    peak resident memory (VmHWM); and the peak of the root process (snakemake)."""

    def __init__(self, root: int, every: float = 0.1):
        super().__init__(daemon=True)
        self.root, self.every, self.jobs, self.root_kb = root, every, {}, 0
        self.stop = threading.Event()

    def run(self) -> None:
        import psutil
        try:
            proc = psutil.Process(self.root)
        except psutil.NoSuchProcess:
            return
        while not self.stop.is_set():
            now = time.time()
            self.root_kb = max(self.root_kb, _hwm_kb(self.root))
            try:
                kids = proc.children(recursive=True)
            except psutil.NoSuchProcess:
                break
            for p in kids:
                try:
                    key = (p.pid, p.create_time())   # a pid the kernel gives a later job again
                    if key not in self.jobs:
                        kind = _label(p.cmdline())
                        if kind is None:
                            continue
                        self.jobs[key] = {"kind": kind, "cmd": p.cmdline(), "start": key[1],
                                          "end": now, "kb": 0}
                    j = self.jobs[key]
                    j["end"] = now
                    j["kb"] = max(j["kb"], _hwm_kb(p.pid))
                except psutil.Error:
                    continue
            time.sleep(self.every)


def snakemake_cmd(work: Path, cfg: dict, cores: int | None) -> tuple[list[str], dict]:
    """The study's config written to ``work`` and the snakemake command (local profile)."""
    work.mkdir(parents=True, exist_ok=True)
    cfg_path = work / "study.yaml"
    cfg_path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    env = dict(os.environ, PYTHONPATH=str(REPO), OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    cmd = [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "-d", str(work),
           "--workflow-profile", str(REPO / "profiles" / "local"), "--configfile", str(cfg_path)]
    if cores:
        cmd += ["--cores", str(cores)]
    return cmd, env


def plan_study(scene: str, work: Path, cfg: dict, cores: int | None) -> None:
    """Time a dry run of the study (``snakemake -n``) and print its jobs per rule."""
    cmd, env = snakemake_cmd(work, cfg, cores)
    t0 = time.time()
    proc = subprocess.run(cmd + ["-n", "--quiet", "rules"], capture_output=True, text=True,
                          env=env, cwd=str(work))
    wall = time.time() - t0
    if proc.returncode:
        raise SystemExit(proc.stderr[-3000:])
    from rtvcore.job_plan import dry_run_job_counts, grid_sizes
    jobs = dry_run_job_counts(proc.stdout + proc.stderr)
    from rtvcore.settings.config import validate_config
    from rtvcore.settings.study import study_settings
    n = grid_sizes(study_settings(validate_config(cfg)).grids)
    print(f"\n{scene}: snakemake -n planned {sum(jobs.values())} jobs in {wall:.1f} s; "
          f"{sum(n.values())} points in {len(n)} grids")
    print("  " + ", ".join(f"{k} {v}" for k, v in jobs.items()))


def run_study(scene: str, work: Path, cfg: dict, cores: int | None = None) -> dict:
    cmd, env = snakemake_cmd(work, cfg, cores)
    t0 = time.time()
    with open(work / "snakemake.log", "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=str(work))
        sampler = Sampler(proc.pid)
        sampler.start()
        rc = proc.wait()
        wall = time.time() - t0
        sampler.stop.set()
        sampler.join()
    if rc != 0:
        tail = (work / "snakemake.log").read_text()[-3000:]
        raise SystemExit(f"{scene}: snakemake failed ({rc}); {work}/snakemake.log:\n{tail}")
    out = work / "results" / cfg["study"]
    summary = pd.read_csv(out / "summary.csv")
    glare = (pd.read_csv(out / "glare_grid_summary.csv")
             if (out / "glare_grid_summary.csv").is_file() else pd.DataFrame())
    chunk_files = sorted((out / "work" / "grid").glob("*/chunk_*.h5"))
    w = summary["points"]
    return {"scene": scene, "points": int(w.sum()), "chunks": len(chunk_files),
            "glare_points": int(glare["points"].sum()) if len(glare) else 0,
            "wall": wall, "jobs": list(sampler.jobs.values()), "snakemake_mb": sampler.root_kb / 1024,
            "sda": float((summary["sda_300_50"] * w).sum() / max(w.sum(), 1)),
            "ase": float((summary["ase_1000_250"] * w).sum() / max(w.sum(), 1)),
            "chunk_points": json.loads((out / "study.json").read_text())["chunks"]["points"],
            "disk_mb": sum(p.stat().st_size for p in out.rglob("*") if p.is_file()) / 2 ** 20}


#: job kinds in the order of the workflow's stages (a stage's jobs need only earlier stages)
STAGES = (("scene compile",), ("points", "sky", "scene plan"), ("grid-chunk", "glare-grid sky"),
          ("grid-report", "glare-grid suns"), ("glare-grid glare",),
          ("glare-grid report", "handoff", "honeybee"), ("report",))


def stage_wall(jobs: pd.DataFrame, workers: int) -> float:
    """Wall time [s] of the measured jobs on ``workers`` cores: per stage the larger of its
    slowest job and its job time shared evenly (stages one after another; a bound that the
    measured 2-core run checks)."""
    stage = {kind: k for k, kinds in enumerate(STAGES) for kind in kinds}
    s = jobs.assign(stage=jobs["kind"].map(stage).fillna(len(STAGES)))
    return float(sum(max(g["s"].max(), g["s"].sum() / workers) for _, g in s.groupby("stage")))


def report(r: dict) -> None:
    jobs = pd.DataFrame([{"kind": j["kind"], "s": j["end"] - j["start"], "mb": j["kb"] / 1024}
                         for j in r["jobs"]])
    print(f"\n{r['scene']}: {r['points']} grid points, {r['glare_points']} lightfield points, "
          f"chunks.points {r['chunk_points']}, {r['chunks']} grid chunks, {len(jobs)} rtv jobs, "
          f"results {r['disk_mb']:.0f} MB on disk")
    print(f"  {'job kind':<16} {'jobs':>5} {'sum s':>8} {'max s':>7} {'max RSS MB':>11}")
    for kind, g in jobs.groupby("kind", sort=False):
        print(f"  {kind:<16} {len(g):>5} {g['s'].sum():>8.1f} {g['s'].max():>7.1f} {g['mb'].max():>11.0f}")
    slow = jobs.loc[jobs["s"].idxmax()]
    big = jobs.loc[jobs["mb"].idxmax()]
    print(f"  wall {r['wall']:.1f} s end to end ({1000 * r['wall'] / max(r['points'], 1):.1f} s per 1000 "
          f"grid points); slowest job {slow['kind']} {slow['s']:.1f} s; largest peak RSS {big['kind']} "
          f"{big['mb']:.0f} MB (snakemake itself {r['snakemake_mb']:.0f} MB); "
          f"sDA300/50% {r['sda']:.1f} %, ASE1000,250 {r['ase']:.1f} %")
    print(f"  the same jobs by stage: {stage_wall(jobs, 2):.0f} s on 2 cores (measured "
          f"{r['wall']:.0f} s), {stage_wall(jobs, 16):.0f} s on a 16-core node, "
          f"{stage_wall(jobs, 1600):.0f} s on 100 such nodes (the slowest job of each stage)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scene", nargs="+", choices=("office", "box", "building"),
                    default=["office", "box"])
    ap.add_argument("--floors", type=int, default=10, help="building: storeys (10,000 points each)")
    ap.add_argument("--lightfield", type=int, default=0,
                    help="building: a lightfield grid of about N points x 4 directions")
    ap.add_argument("--no-illuminance", action="store_true",
                    help="building: leave out the floors' illuminance grids")
    ap.add_argument("--plan", action="store_true", help="only time snakemake -n and print its jobs")
    ap.add_argument("--chunk-points", type=int, help="chunks.points (default: the config default)")
    ap.add_argument("--spacing", type=float, help="grid spacing [m] instead of the scene's "
                    "(a smaller grid for a quick check)")
    ap.add_argument("--cores", type=int, help="instead of the profile's (all cores)")
    ap.add_argument("--keep", type=Path, help="run in DIR/<scene> and keep the results")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        base = args.keep or Path(tmp)
        for scene in args.scene:
            work = base / scene
            work.mkdir(parents=True, exist_ok=True)
            cfg = study_config(scene, work, args.chunk_points, args.spacing, args.floors,
                               args.lightfield, not args.no_illuminance)
            if args.plan:
                plan_study(scene, work, cfg, args.cores)
                continue
            r = run_study(scene, work, cfg, args.cores)
            report(r)
            rows.append(r)
    print(f"\n{'scene':<7} {'points':>6} {'chunks':>6} {'jobs':>5} {'wall s':>7} {'s/1000 pts':>10} "
          f"{'slowest job s':>13} {'peak RSS MB':>11} {'sDA %':>6} {'ASE %':>6}")
    for r in rows:
        s = max(j["end"] - j["start"] for j in r["jobs"])
        mb = max(j["kb"] for j in r["jobs"]) / 1024
        print(f"{r['scene']:<7} {r['points']:>6} {r['chunks']:>6} {len(r['jobs']):>5} {r['wall']:>7.1f} "
              f"{1000 * r['wall'] / max(r['points'], 1):>10.1f} {s:>13.1f} {mb:>11.0f} {r['sda']:>6.1f} "
              f"{r['ase']:>6.1f}")


if __name__ == "__main__":
    main()
