"""The Snakemake workflow runs for real on a small study (second config, own results folder)."""

import subprocess
import sys
from pathlib import Path

import yaml

from conftest import REPO

SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def small_study(tmp_path: Path, name: str = "small") -> Path:
    with open(REPO / "config" / "config.yaml") as f:
        cfg = yaml.safe_load(f)
    cfg["study"] = name
    cfg["scene"]["files"] = [str(REPO / f) for f in cfg["scene"]["files"]]
    cfg["weather"]["file"] = str(REPO / cfg["weather"]["file"])
    cfg["grids"] = [{"name": "desk_row", "floor": [[0, 0], [12, 0], [12, 2], [0, 2]],
                     "spacing": 1.0, "mode": "illuminance"}]
    cfg["views"] = [{"name": "desk", "position": [3.3, 1.2, 1.2],
                     "directions": [{"name": "window", "direction": [0, -1, 0]}]}]
    cfg["outputs"]["images"] = []
    cfg["accuracy"] = {"preset": "quick", "sensor_samples": 128}
    cfg["sky"]["mf"] = 1
    # June working hours only: few suns, so the run takes seconds
    cfg["schedule"] = {"kind": "hours", "start_hour": 9, "end_hour": 17, "months": [6]}
    cfg["chunks"] = {"points": 6, "suns": 8, "hours": 8760}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def run(tmp_path, *args):
    return subprocess.run(SNAKEMAKE + ["-s", str(REPO / "Snakefile"), "-d", str(tmp_path),
                                       "--cores", "2", *args],
                          capture_output=True, text=True, timeout=900)


def test_second_study_lands_in_its_own_folder(tmp_path):
    cfg = small_study(tmp_path)
    proc = run(tmp_path, "--configfile", str(cfg))
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = tmp_path / "results" / "small"
    for name in ("scene.h5", "points.h5", "sky.h5", "plots/plan.png", "points/desk_row.pts",
                 "study.json", "summary.csv", "glare_summary.csv", "study.h5", "grids/desk_row.csv",
                 "glare/desk.csv", "plots/grid_desk_row.png", "plots/dgp_desk.png"):
        assert (out / name).is_file(), name
    import pandas as pd
    summary = pd.read_csv(out / "summary.csv")
    assert summary.loc[0, "grid"] == "desk_row" and summary.loc[0, "points"] == 11
    assert 0 <= summary.loc[0, "sda_300_50"] <= 100 and 0 <= summary.loc[0, "ase_1000_250"] <= 100
    grid = pd.read_csv(out / "grids" / "desk_row.csv")
    assert {"x", "y", "z", "da300", "udi_100_2000", "ase_hours", "mean_illuminance"} <= set(grid.columns)
    glare = pd.read_csv(out / "glare" / "desk.csv")
    assert {"month", "day", "hour", "direction", "ev", "dgp", "ugr"} <= set(glare.columns)
    assert len(glare) == 8 * 30 and glare["ev"].gt(0).all()
    # next to a south window in June the view is bright: DGP well above the no-glare floor
    assert glare["dgp"].median() > 0.25
    # hand-off (issue 18): glare labelled with the blinds state, compliance, schedules, honeybee
    assert (glare["blinds"] == "open").all() and (glare["rule_grid"] == "desk_row").all()
    assert set(glare["rule_closed_south"].unique()) <= {0, 1}
    comp = pd.read_csv(out / "compliance.csv")
    assert comp.loc[0, "grid"] == "desk_row"
    assert comp.loc[0, "sda_300_50"] == summary.loc[0, "sda_300_50"]
    assert comp.loc[0, "en17037_hours_evaluated"] <= 240 and comp.loc[0, "en17037_daylight_hours"] == 4380
    for group in ("south", "west"):
        b = pd.read_csv(out / "blinds" / f"{group}.csv")
        assert list(b.columns) == ["month", "day", "hour", "hour_of_year", "desk_row", "glare_rule"]
        assert len(b) == 240
    assert (out / "honeybee" / "grids_info.json").is_file()
    assert (out / "honeybee" / "south" / "1_south" / "total" / "desk_row.npy").is_file()
    assert (out / "report" / "compliance.html").is_file()
    import h5py
    with h5py.File(out / "study.h5", "r") as f:
        assert "config" in f.attrs and "versions" in f.attrs and "input_sha256" in f.attrs
        assert f["grids/desk_row/hourly_illuminance"].shape == (11, 240)
    from rtvcore.points import read_points
    grids, views = read_points(out / "points.h5")
    assert grids[0].name == "desk_row" and len(grids[0].positions) == 11  # x = 1..11 m at y = 1 m
    # nothing to do on a rerun
    again = run(tmp_path, "--configfile", str(cfg), "-n")
    assert "Nothing to be done" in again.stdout + again.stderr


def test_invalid_config_stops_with_the_key(tmp_path):
    cfg_path = small_study(tmp_path, "broken")
    cfg = yaml.safe_load(cfg_path.read_text())
    cfg["sky"]["mf"] = 5
    cfg_path.write_text(yaml.safe_dump(cfg))
    proc = run(tmp_path, "--configfile", str(cfg_path), "-n")
    assert proc.returncode != 0
    assert "config.sky.mf: value 5 is not allowed; allowed values: 1, 2, 4, 6" in proc.stderr + proc.stdout


def test_cluster_generic_executor_with_a_fake_scheduler(tmp_path):
    """The cluster path for real: jobs go through submit/status scripts, not a dry run."""
    cfg = small_study(tmp_path, "cluster")
    prof = tmp_path / "profile"
    prof.mkdir()
    src = REPO / "profiles" / "fake-cluster"
    text = (src / "config.yaml").read_text().replace("profiles/fake-cluster", str(src))
    (prof / "config.yaml").write_text(text)
    env_spool = tmp_path / "spool"
    proc = subprocess.run(SNAKEMAKE + ["-s", str(REPO / "Snakefile"), "-d", str(tmp_path),
                                       "--workflow-profile", str(prof), "--configfile", str(cfg)],
                          capture_output=True, text=True, timeout=900,
                          env={**__import__("os").environ, "FAKE_SCHEDULER_SPOOL": str(env_spool)})
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (tmp_path / "results" / "cluster" / "summary.csv").is_file()
    exits = list(env_spool.glob("*.exit"))
    assert len(exits) >= 8 and all(p.read_text().strip() == "0" for p in exits)


def test_whole_building_dry_run_plans_quickly(tmp_path):
    """10 floors x ~2000 points x 20 views: planned in under a minute with fewer than 10^4 jobs."""
    import time
    with open(REPO / "config" / "config.yaml") as f:
        cfg = yaml.safe_load(f)
    cfg["study"] = "building"
    cfg["scene"]["files"] = [str(REPO / p) for p in cfg["scene"]["files"]]
    cfg["weather"]["file"] = str(REPO / cfg["weather"]["file"])
    cfg["grids"] = [{"name": f"floor{k:02d}", "floor": [[0, 0], [27.5, 0], [27.5, 27.5], [0, 27.5]],
                     "floor_z": 3.5 * k} for k in range(10)]
    cfg["views"] = [{"name": f"v{k:02d}", "position": [1 + k, 2, 1.2 + 3.5 * (k % 10)],
                     "directions": [[0, -1, 0], [1, 0, 0]]} for k in range(20)]
    cfg["outputs"]["images"] = []
    path = tmp_path / "building.yaml"
    path.write_text(yaml.safe_dump(cfg))
    t = time.perf_counter()
    proc = run(tmp_path, "--configfile", str(path), "-n", "--quiet", "rules")
    elapsed = time.perf_counter() - t
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = proc.stdout + proc.stderr
    total = next(int(line.split()[-1]) for line in out.splitlines() if line.strip().startswith("total"))
    assert total < 10_000 and elapsed < 60, (total, elapsed)
    from rtvcore.study import grid_sizes
    assert min(grid_sizes(cfg).values()) >= 1900


def test_killed_run_resumes_with_the_same_numbers_and_reports(tmp_path):
    import os
    import signal
    import time
    import pandas as pd

    clean, work = tmp_path / "clean", tmp_path / "work"
    clean.mkdir()
    work.mkdir()
    cfg = small_study(tmp_path, "resume")
    assert run(clean, "--configfile", str(cfg)).returncode == 0
    args = SNAKEMAKE + ["-s", str(REPO / "Snakefile"), "-d", str(work), "--cores", "2",
                        "--configfile", str(cfg)]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    marker = work / "results" / "resume" / "sky.h5"
    deadline = time.time() + 120
    while not marker.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)   # snakemake and its running jobs die mid-way
    proc.wait()
    finished = sorted(p.name for p in (work / "results" / "resume").rglob("*.h5"))
    assert run(work, "--configfile", str(cfg), "--unlock").returncode == 0
    again = run(work, "--configfile", str(cfg), "--rerun-incomplete")
    assert again.returncode == 0, again.stderr[-2000:]
    for name in ("summary.csv", "glare/desk.csv", "grids/desk_row.csv"):
        a = pd.read_csv(clean / "results" / "resume" / name)
        b = pd.read_csv(work / "results" / "resume" / name)
        pd.testing.assert_frame_equal(a, b)
    # jobs finished before the kill were not run again
    log = again.stdout + again.stderr
    assert "rule scene:" not in log.replace("localrule", "rule") or "scene.h5" not in finished
    # the Snakemake report with the plots
    rep = run(clean, "--configfile", str(cfg), "--report", str(tmp_path / "report.html"))
    assert rep.returncode == 0, rep.stderr[-2000:]
    assert (tmp_path / "report.html").stat().st_size > 10000


def test_radiance_engine_runs_the_whole_study(tmp_path):
    """`engine: radiance` through grid, view sampling, glare and report, against embree."""
    import pandas as pd
    import pytest
    pytest.importorskip("pyradiance")
    results = {}
    for engine in ("embree", "radiance"):
        cfg_path = small_study(tmp_path, f"eng_{engine}")
        cfg = yaml.safe_load(cfg_path.read_text())
        cfg["engine"] = engine
        cfg["accuracy"]["sensor_samples"] = 2048   # the hourly sun reflections are noisy below
        cfg_path.write_text(yaml.safe_dump(cfg))
        proc = run(tmp_path, "--configfile", str(cfg_path))
        assert proc.returncode == 0, proc.stderr[-3000:]
        out = tmp_path / "results" / f"eng_{engine}"
        results[engine] = (pd.read_csv(out / "grids" / "desk_row.csv"), pd.read_csv(out / "glare" / "desk.csv"))
    (ge, ve), (gr, vr) = results["embree"], results["radiance"]
    # mean illuminance per point, 2048 sensor samples: the sun's reflections come from one
    # patch's coefficient (MF 1), noisy in both engines
    ratio = gr["mean_illuminance"] / ge["mean_illuminance"]
    assert abs(ratio.median() - 1) < 0.1 and ratio.between(0.75, 1.33).all(), ratio.to_list()
    assert (gr["ase_hours"] - ge["ase_hours"]).abs().max() <= 3
    assert abs(vr["ev"].median() / ve["ev"].median() - 1) < 0.15
    assert abs(vr["dgp"].median() - ve["dgp"].median()) < 0.05
