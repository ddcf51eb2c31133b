"""A small LM-83 grid through the workflow, start-up included, against Radiance's two-phase.

Usage: OPENBLAS_NUM_THREADS=1 python benchmarks/bench_small_grid.py [--spacing 0.6] [--runs 3]

The side-lit box room of ``rtvcore.validation.box_room`` (5 x 10 x 3 m, one south window,
not the room the grid step was tuned on) with the default study's weather and accuracy, one
illuminance grid at 0.76 m (0.6 m spacing, 0.3 m from the walls: 105 points), its window open
all year (``rule: open``, as the two-phase run has no blinds), no views.

- ours: ``snakemake`` runs the study; the grid's cost is the job time of its grid chunks and its
  report from the rules' benchmark files (each a new process: imports, config, reads, BVH), plus
  ``rtv sky`` run as a process (the annual sky, which the two-phase run builds with gendaymtx);
- Radiance, as ``bench_two_phase.py`` runs it on the same points: rcontrib daylight coefficients
  (rfluxmtx receivers) x gendaymtx (sun in 4 patches) with dctimestep, and rcontrib -ab 0 over
  the representative suns for ASE; the same -ab and -ad as our grid (the study's preset).

Printed: both times (medians of ``--runs``) and their ratio, sDA / ASE / mean illuminance of both,
and the hourly normalised mean absolute difference between the two (sum |E - E_rad| / sum E_rad
over points and analysis hours; also over the hours without sun, where the two-phase run's sun
smeared into 4 patches plays no part). Equal settings, not equal noise: ``bench_two_phase_accuracy.py``
measures the time at equal accuracy on the large grids.
"""

from __future__ import annotations

import argparse
import csv
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np
import yaml

from rtvcore.validation.box_room import BOX_ROOM
from bench_two_phase import metrics, radiance_two_phase
from bench_workflow import REPO, run_study

from rtvcore.settings.config import load_config
from rtvcore.scene.points import read_points
from rtvcore.settings.jobs import engine_settings
from rtvcore.sky.annual import AnnualSky


def study_config(folder: Path, spacing: float) -> dict:
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    (folder / "box.rad").write_text(BOX_ROOM)
    cfg["study"] = "small_grid"
    cfg["scene"] = {"files": [str(folder / "box.rad")]}
    cfg["weather"]["file"] = str((REPO / cfg["weather"]["file"]).resolve())
    cfg["window_groups"] = [{"name": "south", "modifiers": ["pane"], "rule": "open"}]
    cfg["grids"] = [{"name": "floor", "floor": [[0, 0], [5, 0], [5, 10], [0, 10]], "floor_z": 0.0,
                     "spacing": spacing, "height": 0.76, "margin": 0.3, "mode": "illuminance"}]
    cfg["views"], cfg["outputs"]["images"] = [], []
    return cfg


def grid_job_time(out: Path) -> float:
    """Job time [s] of the grid chunks and the grid report (the rules' benchmark files)."""
    total = 0.0
    for p in (out / "benchmarks").glob("*.tsv"):
        if p.stem.startswith(("grid_chunk_", "grid_report_")):
            total += float(next(csv.DictReader(p.open(), delimiter="\t"))["s"])
    return total


def sky_process_time(folder: Path, out: Path) -> float:
    """Wall time [s] of ``rtv sky`` as a new process, writing to a scratch file."""
    cmd = [str(Path(sys.executable).with_name("rtv")), "sky", "--config",
           str(out / "config" / "sky.json"), "-o", str(out / "sky_bench.h5")]
    t = time.perf_counter()
    subprocess.run(cmd, cwd=folder, check=True, capture_output=True)
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--spacing", type=float, default=0.6)
    ap.add_argument("--runs", type=int, default=3, help="runs of each (medians)")
    ap.add_argument("--keep", help="keep the study folders here")
    ap.add_argument("--record", help="record the table as docs/results/<name>.json")
    args = ap.parse_args()
    root = Path(args.keep or tempfile.mkdtemp(prefix="bench_small_grid_"))
    ours, sky_t, rad = [], [], []
    for k in range(args.runs):
        folder = root / f"run_{k}"
        folder.mkdir(parents=True, exist_ok=True)
        cfg = study_config(folder, args.spacing)
        run_study(cfg, folder / "study", cores=2)
        out = folder / "study" / "results" / cfg["study"]
        ours.append(grid_job_time(out))
        sky_t.append(sky_process_time(folder / "study", out))
    grids, _ = read_points(out / "work" / "points" / "grid_floor.h5")
    pos, nrm = grids[0].positions, grids[0].normals
    sky = AnnualSky.read(out / "sky.h5")
    st = engine_settings(load_config(folder / "study" / "study.yaml"))
    with h5py.File(out / "grids" / "floor.h5", "r") as f:
        tot_o, beam_o, hours = f["hourly_illuminance"][()], f["beam"][()], f["hours"][()]
    for _ in range(args.runs):
        with tempfile.TemporaryDirectory() as d:
            t, tot_r, beam_r = radiance_two_phase(cfg, pos, nrm, sky, st, Path(d))
        rad.append(t)
    assert np.array_equal(hours, sky.analysis_hours), "the grid's hours are not the sky's"
    m_o, m_r = metrics(tot_o, beam_o), metrics(tot_r, beam_r)
    diff = np.abs(tot_o - tot_r).sum() / tot_r.sum()
    dark = ~sky.sun_hours(hours)    # no sun: the sky and its interreflections alone
    diff_dark = np.abs(tot_o - tot_r)[:, dark].sum() / tot_r[:, dark].sum()
    t_o, t_s, t_r = statistics.median(ours), statistics.median(sky_t), statistics.median(rad)
    print(f"# small grid: box room, {len(pos)} points, {len(hours)} hours, -ab {st.bounces} "
          f"-ad {st.sensor_samples}, MF {st.mf}, medians of {args.runs}")
    print("| | time s | sDA % | ASE % | mean E lx |")
    print("|---|---:|---:|---:|---:|")
    print(f"| Radiance two-phase + direct sun | {t_r:.1f} | {m_r[0]:.1f} | {m_r[1]:.1f} | {m_r[2]:.0f} |")
    print(f"| rtvcore grid jobs (chunks + report) | {t_o:.1f} | {m_o[0]:.1f} | {m_o[1]:.1f} | "
          f"{m_o[2]:.0f} |")
    print(f"| rtvcore grid jobs + rtv sky | {t_o + t_s:.1f} | | | |")
    print(f"ratio rtvcore / Radiance: {t_o / t_r:.2f} (grid jobs), {(t_o + t_s) / t_r:.2f} "
          f"(with the sky); hourly difference {100 * diff:.2f} % ({100 * diff_dark:.2f} % in the "
          f"{dark.sum()} hours without sun)")
    print(f"study folders: {root}; command: {shlex.join(sys.argv)}")
    if args.record:
        from results import record, table
        record(args.record, "A small LM-83 grid through the workflow against Radiance's two-phase",
               [table("", ["run", "time s", "sDA %", "ASE %", "mean E lx"],
                      [["Radiance two-phase + direct sun", t_r, *m_r],
                       ["rtvcore grid jobs (chunks + report)", t_o, *m_o],
                       ["rtvcore grid jobs + rtv sky", t_o + t_s, None, None, None]]),
                table("", ["ratio rtvcore / Radiance (grid jobs)", "with the sky",
                           "hourly difference %", "in the hours without sun %"],
                      [[t_o / t_r, (t_o + t_s) / t_r, 100 * diff, 100 * diff_dark]])],
               f"The side-lit box room of `rtvcore.validation.box_room`, {len(pos)} points, "
               f"{len(hours)} hours, -ab {st.bounces} -ad {st.sensor_samples}, MF {st.mf}; "
               f"medians of {args.runs} runs, job times start-up included.")


if __name__ == "__main__":
    main()
