"""The Snakemake workflow runs for real on a small study (second config, own results folder)."""

import copy
import subprocess
import sys
from pathlib import Path

import pytest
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
    for name in ("scene.h5", "points.h5", "sky.h5", "plots/plan.png", "points/desk_row.pts", "study.json"):
        assert (out / name).is_file(), name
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
