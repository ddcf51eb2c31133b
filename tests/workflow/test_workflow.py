"""The Snakemake workflow runs for real on the small study of ``.test/config.yaml``.

One finished run (module fixture) serves the output checks, the rerun checks (which jobs a
config change schedules, by real dry runs against it) and the resume test's reference.
"""

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import REPO

SNAKEMAKE = [sys.executable, "-m", "snakemake"]
TEST_CONFIG = REPO / ".test" / "config.yaml"
#: bookkeeping rules (config slices, the aggregate target): scheduled with any real change
BOOKKEEPING = {"study_config", "step_config", "item_config", "all"}


def workdir(path: Path) -> Path:
    """A folder to run the workflow in: the .test study's paths (config/...) resolve there."""
    path.mkdir(parents=True, exist_ok=True)
    for name in ("config", ".test"):
        if not (path / name).exists():
            (path / name).symlink_to(REPO / name)
    return path


def run(folder, *args, configfile=TEST_CONFIG, env=None, timeout=900):
    cf = ["--configfile", str(configfile)] if configfile else []
    return subprocess.run(SNAKEMAKE + ["-s", str(REPO / "Snakefile"), "-d", str(folder),
                                       "--cores", "2", *args, *cf],
                          capture_output=True, text=True, timeout=timeout, env=env, cwd=str(folder))


def config_without(tmp_path: Path, lightfield_grids: bool = True, views: bool = True) -> Path:
    """The .test study's config without its lightfield grids and / or views (fewer jobs, for
    the tests of the executors and engines), written to ``tmp_path``."""
    cfg = yaml.safe_load(TEST_CONFIG.read_text())
    if not lightfield_grids:
        cfg["grids"] = [g for g in cfg["grids"] if g.get("mode") != "lightfield"]
    if not views:
        cfg["views"] = []
    out = tmp_path / "config.yaml"
    out.write_text(yaml.safe_dump(cfg))
    return out


def scheduled(proc) -> dict[str, int]:
    """Jobs per rule of a dry run (``-n --quiet rules``): the first job stats table."""
    assert proc.returncode == 0, proc.stderr[-3000:]
    from rtvcore.job_plan import dry_run_job_counts
    return dry_run_job_counts(proc.stdout + proc.stderr)


def work_jobs(proc) -> dict[str, int]:
    return {k: v for k, v in scheduled(proc).items() if k not in BOOKKEEPING}


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """The .test study run once to the end (about a minute on 2 cores)."""
    folder = workdir(tmp_path_factory.mktemp("finished"))
    proc = run(folder)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return folder, proc


def test_test_study_runs_and_says_what_it_found(finished):
    folder, proc = finished
    out = folder / "results" / "test"
    for name in ("scene.h5", "points.h5", "sky.h5", "plots/plan.png", "points/desk_row.pts",
                 "study.json", "summary.csv", "glare_summary.csv", "study.h5", "grids/desk_row.csv",
                 "glare/desk.csv", "plots/grid_desk_row.png", "plots/dgp_desk.png",
                 "config/grid_chunk.json", "config/view_point/desk.json"):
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
        assert json.loads(f.attrs["config"])["study"] == "test"   # the whole config, not a slice
        assert f["grids/desk_row/hourly_illuminance"].shape == (11, 240)
    # the grid's reflected sun uses sky.sun_spacing, each group its own shade
    with h5py.File(out / "work" / "grid" / "desk_row" / "chunk_0.h5", "r") as f:
        assert float(f.attrs["sun_spacing"]) == 6.0 and int(f.attrs["suns"]) > 0
        assert json.loads(f.attrs["shade_transmittance"]) == [0.05, 0.05]
    from rtvcore.scene.points import read_points
    grids, views = read_points(out / "points.h5")
    row_grid = next(g for g in grids if g.name == "desk_row")
    assert len(row_grid.positions) == 11  # x = 1..11 m at y = 1 m
    # the end of the run: each grid's numbers, the worst glare, where the files are
    log = proc.stdout + proc.stderr
    row = summary.iloc[0]
    assert (f"grid desk_row (11 points): sDA300/50% {row.sda_300_50:.1f} %, "
            f"ASE1000,250 {row.ase_1000_250:.1f} %, blinds closed in {row.blinds_closed_hours} hours") in log
    assert "worst glare (hours with DGP > 0.40):" in log and "desk / window:" in log
    assert "study results in results/test/" in log
    # nothing to do on a rerun
    assert scheduled(run(folder, "-n")) == {}


def test_lightfield_grid_gives_the_views_glare_and_its_tables(finished):
    """The .test study's lightfield grid: shapes, tables, and its first point (the view 'desk'
    looking -Y) gives the view's annual glare (same lightfields, same seeds)."""
    import h5py
    import pandas as pd
    folder, _ = finished
    out = folder / "results" / "test"
    with h5py.File(out / "glare_grids" / "desk_glare.h5", "r") as f:
        assert f["ev"].shape == f["dgp"].shape == f["ugr"].shape == (2, 4, 240)
        assert f["ev"].dtype == np.float32 and f.attrs["blinds"] == "open"
        assert np.allclose(f["directions"][()], [[0, 1, 0], [1, 0, 0], [0, -1, 0], [-1, 0, 0]])
        assert np.allclose(f["points"][0], [3.3, 1.2, 1.2])
        ev, dgp, ugr = f["ev"][0, 2], f["dgp"][0, 2], f["ugr"][0, 2]
        hours = f["hours"][()]
    view = pd.read_csv(out / "glare" / "desk.csv")
    assert np.allclose(view["ev"], ev, rtol=1e-4)
    assert np.allclose(view["dgp"], dgp, atol=2e-4)
    assert np.allclose(view["ugr"].fillna(-99), np.nan_to_num(ugr, nan=-99), atol=2e-3)
    with h5py.File(out / "sky.h5", "r") as f:
        assert len(hours) == 240
    table = pd.read_csv(out / "glare_grids" / "desk_glare.csv")
    assert len(table) == 8 and {"ga_40", "mean_ev", "percent_dgp_above_0.40"} <= set(table.columns)
    row = table[(table.x == 3.3) & (table.dy == -1)].iloc[0]
    assert row.ga_40 == pytest.approx(100 * np.mean(~(dgp >= 0.40)), abs=1e-3)
    summary = pd.read_csv(out / "glare_grid_summary.csv")
    passes = (table["ga_40"] >= 95).to_numpy()
    assert summary.loc[0, "sga_40"] == pytest.approx(100 * passes.mean())
    # the certification columns follow the hourly DGP: EN 17037 glare level and sDG
    from rtvcore.metrics.compliance import EN17037_LEVEL_NAMES, en17037_glare_level
    assert row.en17037_glare_level == EN17037_LEVEL_NAMES[int(en17037_glare_level(dgp))]
    assert row.disturbing_glare == bool(np.mean(dgp >= 0.38) >= 0.05)
    assert summary.loc[0, "sdg_38"] == pytest.approx(100 * table["disturbing_glare"].mean())
    views = pd.read_csv(out / "glare_summary.csv")
    assert views.loc[0, "en17037_glare_level"] == row.en17037_glare_level
    assert views.loc[0, "en17037_percent_dgp_above_0.45"] == pytest.approx(
        100 * np.mean(view["dgp"] > 0.45))
    assert (out / "plots" / "glare_grid_desk_glare.png").stat().st_size > 5000


def test_lightfield_grid_point_sees_the_illuminance_grids_light(finished):
    """The second lightfield-grid point sits on an illuminance-grid point: the lightfield's
    up-facing illuminance agrees with the grid's hourly illuminance within the noise."""
    import h5py
    from rtvcore.metrics.annual_glare import annual_view_glare
    from rtvcore.engine import make_engine
    from rtvcore.sampling.lightfield import read_lightfields, read_sun_fields
    from rtvcore.settings.jobs import engine_settings
    from rtvcore.scene.model import Scene
    from rtvcore.sky.annual import AnnualSky
    from rtvcore.settings.presets import accuracy_settings
    from rtvcore.sky.annual import view_suns
    folder, _ = finished
    out = folder / "results" / "test"
    work = out / "work" / "glare_grid" / "desk_glare"
    lf = read_lightfields(work / "sky_1.h5")[0]
    for p in sorted(work.glob("suns_1_*.h5")):
        lf.suns.update(read_sun_fields(p)[0][0])
    cfg = json.loads((out / "study.json").read_text())
    sky = AnnualSky.read(out / "sky.h5")
    sky.suns = view_suns(sky, accuracy_settings(cfg).view_sun_spacing)
    eng = make_engine("embree", Scene.read(out / "scene.h5"), engine_settings(cfg))
    hours = sky.analysis_hours
    disc = eng.disc_view(lf.position, sky.sun_direction[hours])
    e_lf = annual_view_glare(lf, sky, np.array([[0, 0, 1.0]]), np.array([0, 1.0, 0]),
                             disc=disc)["ev"][0]
    with h5py.File(out / "grids" / "desk_row.h5", "r") as f:
        k = int(np.argmin(np.linalg.norm(f["positions"][()] - lf.position, axis=1)))
        assert np.allclose(f["positions"][k], [6.0, 1.0, 0.76])
        assert not f["blinds_closed"][()].any()     # blinds open all June: the same light
        e_grid = f["hourly_illuminance"][k]
    assert len(e_grid) == len(e_lf) == 240
    # the .test grid has 128 sensor samples: its own noise is several percent (measured -6 %
    # against 4096 samples at this point); the lightfield is far less noisy
    assert np.mean(e_lf) == pytest.approx(np.mean(e_grid), rel=0.2)
    assert np.median(np.abs(e_lf - e_grid) / e_grid) < 0.25
    # the tight check, sky only: the lightfield against a 4096-sample sensor of the same engine
    sky.suns.hour_sun[:] = -1
    e_sky = annual_view_glare(lf, sky, np.array([[0, 0, 1.0]]), np.array([0, 1.0, 0]))["ev"][0]
    eng.settings = dataclasses.replace(eng.settings, sensor_samples=4096)
    c = eng.sensor_sky_coefficients(lf.position[None], np.array([[0, 0, 1.0]]))
    e_sensor = (c @ sky.patch_luminance[hours].T)[0]
    assert np.mean(e_sky) == pytest.approx(np.mean(e_sensor), rel=0.03)


def _h5_contents(path: Path) -> dict:
    """Every dataset's dtype, shape and bytes and every attribute of an HDF5 file."""
    import h5py
    out = {}

    def visit(name, obj):
        attrs = {k: np.asarray(v).tobytes() for k, v in obj.attrs.items()}
        out[name] = (attrs, (obj.dtype.str, obj.shape, obj[()].tobytes())
                     if isinstance(obj, h5py.Dataset) else None)
    with h5py.File(path, "r") as f:
        visit("/", f)
        f.visititems(visit)
    return out


def test_one_job_writes_what_the_sky_job_and_a_sun_job_write(finished, tmp_path):
    """``rtv sample --suns-output`` (rule sample_view: one sun job per view, the sky lightfield
    and its suns in one process) writes the sky job's file and that of one sun job of one
    chunk, dataset for dataset and attribute for attribute."""
    folder, _ = finished
    out = folder / "results" / "test"
    rtv = [sys.executable, "-m", "rtvcore.cli", "sample", "--scene", str(out / "scene.h5"),
           "--points", str(out / "work" / "points" / "view_desk.h5"), "--view", "desk"]
    sky_cfg, suns_cfg = (str(out / "config" / f"sample_view_{p}.json") for p in ("sky", "suns"))
    split = [rtv + ["--config", sky_cfg, "-o", str(tmp_path / "sky.h5")],
             rtv + ["--config", suns_cfg, "--sky", str(out / "sky.h5"), "--sky-lightfield",
                    str(tmp_path / "sky.h5"), "--sun-chunk", "0", "--sun-chunks", "1", "-o",
                    str(tmp_path / "suns.h5")]]
    one = rtv + ["--config", sky_cfg, "--suns-config", suns_cfg, "--sky", str(out / "sky.h5"),
                 "-o", str(tmp_path / "one_sky.h5"), "--suns-output", str(tmp_path / "one_suns.h5")]
    for argv in split + [one]:
        proc = subprocess.run(argv, capture_output=True, text=True, cwd=folder)
        assert proc.returncode == 0, proc.stderr[-3000:]
    assert _h5_contents(tmp_path / "one_sky.h5") == _h5_contents(tmp_path / "sky.h5")
    assert _h5_contents(tmp_path / "one_suns.h5") == _h5_contents(tmp_path / "suns.h5")
    bad = subprocess.run(one + ["--sun-chunk", "0"], capture_output=True, text=True, cwd=folder)
    assert bad.returncode != 0 and "not --sun-chunk" in bad.stderr + bad.stdout


def test_a_report_only_change_reruns_only_the_report(finished):
    folder, _ = finished
    proc = run(folder, "-n", "--quiet", "rules", "--config", "outputs={'dgp_thresholds': [0.3, 0.5]}")
    # report_tables, study_page: the HTML versions of the tables and the page; the lightfield grid's report and
    # summary count hours above the thresholds too
    assert work_jobs(proc) == {"report": 1, "report_tables": 1, "study_page": 1, "glare_grid_report": 1,
                               "glare_grid_summary": 1}
    assert scheduled(proc)["step_config"] == 1     # only the report's slice is rewritten
    assert scheduled(proc)["item_config"] == 1     # and the glare grid report's


def test_a_sky_change_reruns_the_sky_and_what_follows(finished):
    folder, _ = finished
    proc = run(folder, "-n", "--quiet", "rules", "--config", "site={'ground_reflectance': 0.3}")
    # the sky's lightfields do not depend on the sky; its suns and the hours do
    assert work_jobs(proc) == {"sky": 1, "grid_chunk": 2, "grid_report": 1, "sample_view_suns": 2,
                               "sample_view_shade_suns": 6, "view_glare": 1, "report": 1, "handoff": 1, "honeybee": 1,
                               "report_tables": 1, "study_page": 1, "glare_grid_suns": 4, "glare_grid_chunk": 2, "glare_grid_report": 1,
                               "glare_grid_summary": 1}


def test_a_shade_change_reruns_the_grid_and_the_shade_fields_only(finished):
    folder, _ = finished
    groups = ("window_groups=[{'name': 'south', 'modifiers': ['glass_south'], 'shade_transmittance': 0.1},"
              " {'name': 'west', 'modifiers': ['glass_west']}]")
    proc = run(folder, "-n", "--quiet", "rules", "--config", groups)
    # the grid, its hand-off (compliance, blinds schedules, the honeybee folder), the view's
    # shade fields (south.1, west.1, south.1+west.1: each a sky and 2 sun jobs) and glare; not
    # the view's open lightfield
    assert work_jobs(proc) == {"grid_chunk": 2, "grid_report": 1, "view_glare": 1, "handoff": 1,
                               "honeybee": 1, "report": 1, "report_tables": 1, "study_page": 1,
                               "sample_view_shade_sky": 3, "sample_view_shade_suns": 6}


def test_a_new_view_adds_only_its_own_jobs(finished):
    folder, _ = finished
    views = ("views=[{'name': 'desk', 'position': [3.3, 1.2, 1.2], "
             "'directions': [{'name': 'window', 'direction': [0, -1, 0]}]}, "
             "{'name': 'door', 'position': [6, 4, 1.2], 'directions': [[1, 0, 0]]}]")
    proc = run(folder, "-n", "--quiet", "rules", "--config", views)
    # the new view's point, lightfields (1 sky + 2 sun jobs, open and in each of 3 shade fields)
    # and glare; points.h5 and the plan show every view, the report every view's glare
    assert work_jobs(proc) == {"view_point": 1, "sample_view_sky": 1, "sample_view_suns": 2,
                               "sample_view_shade_sky": 3, "sample_view_shade_suns": 6,
                               "view_glare": 1, "points": 1, "plan": 1, "report": 1, "handoff": 1,
                               "report_tables": 1, "study_page": 1}
    # the existing view's jobs are not among them
    dry = run(folder, "-n", "--config", views)
    text = dry.stdout + dry.stderr
    assert "work/lightfields/door/sky.h5" in text and "work/lightfields/desk/" not in text


def test_override_forms_keep_their_types(tmp_path):
    """--config with a nested number, a list and strings, on the .test study, for real."""
    folder = workdir(tmp_path)
    targets = [f"results/2024/config/{s}.json" for s in ("sky", "report", "sample_view_sky")]
    proc = run(folder, *targets, "--config", "sky={'mf': 2}", "outputs={'dgp_thresholds': [0.3, 0.5]}",
               "accuracy={'preset': 'default', 'levels': 4}", "study=2024")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert ("config overrides: sky.mf = 2, outputs.dgp_thresholds = [0.3, 0.5], "
            "accuracy.preset = 'default', accuracy.levels = 4, study = '2024'") in proc.stderr
    sky, report, lf = (json.loads((folder / t).read_text())["settings"] for t in targets)
    assert sky["sky"] == {"mf": 2, "sun_spacing": 6.0} and isinstance(sky["sky"]["mf"], int)
    # single keys: the rest of the section stays as the config file has it
    assert sky["schedule"]["months"] == [6] and sky["schedule"]["kind"] == "hours"
    assert report["dgp_thresholds"] == [0.3, 0.5] and report["study"] == "2024"
    # the slice holds the resolved values: the default preset's, levels overridden
    assert lf["lightfield"]["sky"]["levels"] == 4 and lf["engine"]["settings"]["bounces"] == 8
    assert lf["engine"]["settings"]["sensor_samples"] == 128      # from the config file, kept


def test_overrides_of_the_default_study_merge_single_keys(tmp_path):
    folder = workdir(tmp_path)
    proc = run(folder, "-n", "--quiet", "rules", "--config", "sky={'mf': 2}", configfile=None)
    assert proc.returncode == 0, proc.stderr[-3000:]
    # sky.sun_spacing and the rest of the default study are kept: the whole study is planned
    jobs = scheduled(proc)
    # 4 view points on 2 cores: one sun job each (chunks.sun_jobs auto), with the sky in one job
    assert jobs["view_glare"] == 4 and jobs["grid_chunk"] == 4 and jobs["sample_view"] == 4
    assert "sample_view_sky" not in jobs and "sample_view_suns" not in jobs
    bad = run(folder, "-n", "--config", "sky={'mf': 'four'}", configfile=None)
    assert bad.returncode != 0
    assert "config.sky.mf: value 'four' has the wrong type; expected integer" in bad.stderr + bad.stdout


def test_invalid_config_stops_with_the_key(tmp_path):
    proc = run(workdir(tmp_path), "-n", "--config", "sky={'mf': 5}")
    assert proc.returncode != 0
    assert "config.sky.mf: value 5 is not allowed; allowed values: 1, 2, 4, 6" in proc.stderr + proc.stdout


def test_cluster_generic_executor_with_a_fake_scheduler(tmp_path):
    """The cluster path for real: jobs go through submit/status scripts, not a dry run."""
    folder = workdir(tmp_path / "run")
    prof = tmp_path / "profile"
    prof.mkdir()
    src = REPO / "profiles" / "fake-cluster"
    text = (src / "config.yaml").read_text().replace("profiles/fake-cluster", str(src))
    (prof / "config.yaml").write_text(text)
    env_spool = tmp_path / "spool"
    # the illuminance grid alone: every kind of step job still goes through the scheduler
    config = config_without(tmp_path, lightfield_grids=False, views=False)
    proc = subprocess.run(SNAKEMAKE + ["-s", str(REPO / "Snakefile"), "-d", str(folder),
                                       "--workflow-profile", str(prof), "--configfile", str(config),
                                       "--config", "study=cluster"],
                          capture_output=True, text=True, timeout=900, cwd=str(folder),
                          env={**os.environ, "FAKE_SCHEDULER_SPOOL": str(env_spool)})
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (folder / "results" / "cluster" / "summary.csv").is_file()
    exits = list(env_spool.glob("*.exit"))
    assert len(exits) >= 8 and all(p.read_text().strip() == "0" for p in exits)
    # the config slices are local rules: never submitted
    submitted = " ".join(p.read_text() for p in env_spool.glob("*") if p.suffix != ".exit")
    assert "rule study_config" not in submitted and "rule step_config" not in submitted


def plan_without_weather(tmp_path: Path, cfg: dict, name: str):
    """A dry run (``-n --quiet rules``) of ``cfg`` whose weather file is not weather at all:
    planning reads none (it would again in every cluster job). Returns (process, seconds)."""
    import time
    folder = workdir(tmp_path)
    (folder / "garbage.epw").write_text("not a weather file\n")
    cfg["weather"]["file"] = "garbage.epw"
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(cfg))
    t = time.perf_counter()
    proc = run(folder, "-n", "--quiet", "rules", configfile=path)
    return proc, time.perf_counter() - t


def planned_grid_sizes(cfg: dict) -> dict[str, int]:
    """Points per grid of a study config, as the workflow plans them."""
    from rtvcore.job_plan import grid_sizes
    from rtvcore.settings.config import validate_config
    from rtvcore.settings.study import study_settings
    return grid_sizes(study_settings(validate_config(cfg)).grids)


def test_whole_building_dry_run_plans_quickly(tmp_path):
    """10 floors x ~2000 points x 20 views: planned in under a minute with fewer than 10^4 jobs,
    without reading the weather file at planning time."""
    with open(REPO / "config" / "config.yaml") as f:
        cfg = yaml.safe_load(f)
    cfg["study"] = "building"
    cfg["grids"] = [{"name": f"floor{k:02d}", "floor": [[0, 0], [27.5, 0], [27.5, 27.5], [0, 27.5]],
                     "floor_z": 3.5 * k} for k in range(10)]
    cfg["views"] = [{"name": f"v{k:02d}", "position": [1 + k, 2, 1.2 + 3.5 * (k % 10)],
                     "directions": [[0, -1, 0], [1, 0, 0]]} for k in range(20)]
    cfg["outputs"]["images"] = []
    proc, elapsed = plan_without_weather(tmp_path, cfg, "building")
    jobs = scheduled(proc)
    total = sum(jobs.values())
    assert total < 10_000 and elapsed < 60, (total, elapsed)
    assert jobs["sample_view"] == 20   # chunks.sun_jobs auto: 20 view points fill 2 cores
    assert min(planned_grid_sizes(cfg).values()) >= 1900


def test_auto_sun_jobs_split_a_point_only_to_fill_the_workers(tmp_path):
    """chunks.sun_jobs / lightfield_sun_jobs auto: one sun job per point unless there are fewer
    points than cores; the count is in the sun files' names (another split is never merged)."""
    cfg = yaml.safe_load(TEST_CONFIG.read_text())
    # 1 view point in 4 fields (open and 3 shade fields), 2 point chunks
    cfg["chunks"] = {"points": 6, "lightfield_points": 1}
    path = tmp_path / "auto.yaml"
    path.write_text(yaml.safe_dump(cfg))
    folder = workdir(tmp_path / "run")
    for cores, view_jobs, grid_jobs in ((1, 1, 1), (2, 1, 1), (6, 2, 3), (64, 8, 8)):
        proc = run(folder, "-n", "--cores", str(cores), configfile=path)
        jobs = scheduled(run(folder, "-n", "--quiet", "rules", "--cores", str(cores),
                             configfile=path))
        # one sun job: the sky and the suns are one job (sample_view)
        assert jobs["sample_view_suns" if view_jobs > 1 else "sample_view"] == view_jobs, (cores, jobs)
        assert ("sample_view_sky" in jobs) == (view_jobs > 1), (cores, jobs)
        assert jobs["glare_grid_suns"] == 2 * grid_jobs, (cores, jobs)
        out = proc.stdout + proc.stderr
        assert f"suns_{view_jobs - 1}of{view_jobs}.h5" in out
        assert f"suns_1_{grid_jobs - 1}of{grid_jobs}.h5" in out


def test_lightfield_floor_plans_in_seconds(tmp_path):
    """A 2000-point x 4-direction lightfield floor: planned in seconds, every job small."""
    with open(REPO / "config" / "config.yaml") as f:
        cfg = yaml.safe_load(f)
    cfg["study"] = "glarefloor"
    cfg["grids"] = [{"name": "floor", "floor": [[0, 0], [27.5, 0], [27.5, 27.5], [0, 27.5]],
                     "mode": "lightfield", "view_directions": 4, "height": 1.2}]
    cfg["views"], cfg["outputs"]["images"] = [], []
    for g in cfg["window_groups"]:      # no views: no glare rule
        g["rule"] = "lm83"
    proc, elapsed = plan_without_weather(tmp_path, cfg, "floor")
    jobs = scheduled(proc)
    n = planned_grid_sizes(cfg)["floor"]
    chunks = -(-n // 16)   # chunks.lightfield_points default
    assert n >= 1900 and elapsed < 30, (n, elapsed)
    assert jobs["glare_grid_sky"] == chunks and jobs["glare_grid_chunk"] == chunks
    # chunks.lightfield_sun_jobs auto: the point chunks fill the cores, one sun job each
    assert jobs["glare_grid_suns"] == chunks and jobs["glare_grid_report"] == 1
    assert "grid_chunk" not in jobs   # a lightfield grid is no LM-83 illuminance grid


def test_killed_run_resumes_with_the_same_numbers_and_reports(finished, tmp_path):
    import signal
    import time
    import pandas as pd

    clean, _ = finished
    work = workdir(tmp_path / "work")
    args = SNAKEMAKE + ["-s", str(REPO / "Snakefile"), "-d", str(work), "--cores", "2",
                        "--configfile", str(TEST_CONFIG)]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True, cwd=str(work))
    marker = work / "results" / "test" / "sky.h5"
    deadline = time.time() + 120
    while not marker.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)   # snakemake and its running jobs die mid-way
    proc.wait()
    finished_files = sorted(p.name for p in (work / "results" / "test").rglob("*.h5"))
    assert run(work, "--unlock").returncode == 0
    again = run(work, "--rerun-incomplete")
    assert again.returncode == 0, again.stderr[-2000:]
    for name in ("summary.csv", "glare/desk.csv", "grids/desk_row.csv"):
        a = pd.read_csv(clean / "results" / "test" / name)
        b = pd.read_csv(work / "results" / "test" / name)
        pd.testing.assert_frame_equal(a, b)
    # jobs finished before the kill were not run again
    log = again.stdout + again.stderr
    assert "rule scene:" not in log.replace("localrule", "rule") or "scene.h5" not in finished_files
    # the Snakemake report with the plots, in the study's folder
    report = clean / "results" / "test" / "report.html"
    rep = run(clean, "--report", str(report))
    assert rep.returncode == 0, rep.stderr[-2000:]
    assert report.stat().st_size > 10000


@pytest.mark.slow
def test_radiance_engine_runs_the_whole_study(tmp_path):
    """`engine: radiance` through grid, view sampling, glare and report, against embree.

    Slow (about 150 s: the Radiance engine runs rtrace per sun and window-group variant);
    ``pytest -m slow`` runs it.  The default suite keeps the Radiance engine's unit checks
    (tests/validation/test_radiance_engine.py: the grid step, the sky split, the beam groups)."""
    import pandas as pd
    pytest.importorskip("pyradiance")
    folder = workdir(tmp_path / "run")
    config = config_without(tmp_path, lightfield_grids=False)   # the grid and the view
    results = {}
    for engine in ("embree", "radiance"):
        # the hourly sun reflections are noisy below 2048 sensor samples
        proc = run(folder, "--config", f"study=eng_{engine}", f"engine={engine}",
                   "accuracy={'sensor_samples': 2048}", configfile=config)
        assert proc.returncode == 0, proc.stderr[-3000:]
        out = folder / "results" / f"eng_{engine}"
        results[engine] = (pd.read_csv(out / "grids" / "desk_row.csv"), pd.read_csv(out / "glare" / "desk.csv"))
    (ge, ve), (gr, vr) = results["embree"], results["radiance"]
    # mean illuminance per point, 2048 sensor samples: the sun's reflections come from one
    # patch's coefficient (MF 1), noisy in both engines
    ratio = gr["mean_illuminance"] / ge["mean_illuminance"]
    assert abs(ratio.median() - 1) < 0.1 and ratio.between(0.75, 1.33).all(), ratio.to_list()
    assert (gr["ase_hours"] - ge["ase_hours"]).abs().max() <= 3
    assert abs(vr["ev"].median() / ve["ev"].median() - 1) < 0.15
    assert abs(vr["dgp"].median() - ve["dgp"].median()) < 0.05


@pytest.mark.slow
def test_radiance_engine_runs_a_brtdfunc_shade_study(tmp_path):
    """`engine: radiance` with the office's glazing as a ``transfunc`` whose transmission
    comes from a ``.cal`` file next to the scene file: the workflow compiles it (the Embree
    engine would refuse it), runs every step and the grid gets light through it; the same
    study with ``engine: embree`` stops at the scene step naming the primitive."""
    import pandas as pd
    pytest.importorskip("pyradiance")
    folder = workdir(tmp_path / "run")
    scene = tmp_path / "scene"
    scene.mkdir()
    # the BRTD function of the light direction (Radiance calls it with three arguments)
    (scene / "shade.cal").write_text("tsp(lx, ly, lz) = 0.6;\n")
    office = (REPO / "config" / "scene" / "office.rad").read_text().replace(
        "void glass glass_south\n0\n0\n3 0.96 0.96 0.96\n",
        "void transfunc glass_south\n2 tsp shade.cal\n0\n6 .5 .5 .5 0 .8 .8\n")
    (scene / "office.rad").write_text(office)
    cfg = yaml.safe_load(config_without(tmp_path, lightfield_grids=False).read_text())
    cfg["scene"]["files"] = [str(scene / "office.rad")]
    path = tmp_path / "shade.yaml"
    path.write_text(yaml.safe_dump(cfg))
    refused = run(folder, "--config", "study=brtd_embree", "engine=embree", configfile=path)
    assert refused.returncode != 0
    log = (folder / "results" / "brtd_embree" / "logs" / "scene.log").read_text()
    assert "transfunc" in log and "engine: radiance" in log
    proc = run(folder, "--config", "study=brtd_radiance", "engine=radiance", configfile=path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    grid = pd.read_csv(folder / "results" / "brtd_radiance" / "grids" / "desk_row.csv")
    assert (grid["mean_illuminance"] > 0).all()
    glare = pd.read_csv(folder / "results" / "brtd_radiance" / "glare" / "desk.csv")
    assert glare["ev"].gt(0).all()


def test_a_study_of_lightfield_grids_alone_runs_to_the_end(tmp_path):
    """No illuminance grid and no view: the hand-off and the report still finish (compliance.csv
    holds its header alone, summary.csv no grid) and the glare grid's tables are written."""
    cfg = yaml.safe_load(TEST_CONFIG.read_text())
    cfg["grids"] = [g for g in cfg["grids"] if g.get("mode") == "lightfield"]
    cfg["views"], cfg["study"] = [], "lightfield_only"
    path = tmp_path / "lf.yaml"
    path.write_text(yaml.safe_dump(cfg))
    folder = workdir(tmp_path / "run")
    proc = run(folder, configfile=path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = folder / "results" / "lightfield_only"
    import pandas as pd
    comp = pd.read_csv(out / "compliance.csv")
    assert len(comp) == 0 and "sda_300_50" in comp.columns
    assert len(pd.read_csv(out / "summary.csv")) == 0
    assert len(pd.read_csv(out / "glare_grid_summary.csv")) == 1
    assert "work split for 2 worker(s)" in proc.stderr


def test_shade_states_and_rules_reach_the_grid_the_blinds_and_honeybee(tmp_path):
    """A group with two states on a schedule and a group operated by glare: the blinds tables
    name each hour's state, the grid's illuminance follows the states (the dim state lets
    in more than the dark one), honeybee gets a folder per state and the view's glare is
    computed with the shades in their states, the blinds-open values beside."""
    import pandas as pd
    cfg = yaml.safe_load(config_without(tmp_path).read_text())
    folder = workdir(tmp_path / "run")
    # the lightfield grid: one point, the view's, with the shades operated
    (folder / "one.pts").write_text("3.3 1.2 1.2 0 0 1\n")
    lf = next(g for g in cfg["grids"] if g.get("mode") == "lightfield")
    lf.update(pts="one.pts", shades="operated")
    # one sun job per view lightfield: each field's sky and suns are one job (sample_view,
    # sample_view_shade); the .test study's fixture runs them split
    cfg["chunks"].update(lightfield_sun_jobs=1, sun_jobs=1)
    rows = ["dim" if h % 24 < 12 else "dark" for h in range(8760)]
    (folder / "south.csv").write_text("state\n" + "\n".join(rows) + "\n")
    cfg["study"] = "states"
    cfg["window_groups"][0].update(states=[{"name": "dim", "transmittance": 0.3},
                                           {"name": "dark", "transmittance": 0.05}],
                                   rule="schedule", schedule="south.csv")
    cfg["window_groups"][1]["rule"] = "glare"
    cfg["views"][0]["directions"].append({"name": "west", "direction": [-1, 0, 0]})
    path = tmp_path / "states.yaml"
    path.write_text(yaml.safe_dump(cfg))
    proc = run(folder, configfile=path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = folder / "results" / "states"
    south = pd.read_csv(out / "blinds" / "south.csv")
    west = pd.read_csv(out / "blinds" / "west.csv")
    assert (south["desk_row"] == np.where(south["hour"] <= 12, "dim", "dark")).all()
    # the glare rule: the west shade closes in the hours the view looking west (the only
    # direction that sees the west window) has blinds-open DGP above 0.40, and only then
    glare = pd.read_csv(out / "glare" / "desk.csv")
    west_view = glare[glare["direction"] == "west"].reset_index(drop=True)
    assert (west["desk_row"] == np.where(west_view["dgp_open"] > 0.40, "closed", "open")).all()
    assert 5 < (west["desk_row"] == "closed").sum() < len(west) - 5
    import h5py
    with h5py.File(out / "grids" / "desk_row.h5", "r") as f:
        e, state = f["hourly_illuminance"][()], f["blinds_state"][()]
        assert json.loads(f.attrs["state_names"])[0] == ["open", "dim", "dark"]
    assert state[0].tolist() == np.where(south["hour"] <= 12, 1, 2).tolist()
    # LEED's sDA takes LM-83's blinds (shaded only when the sun rule says so), the grid's the
    # schedule's and the glare rule's (shaded every hour): more daylight autonomy for LEED
    leed = pd.read_csv(out / "compliance.csv")["sda_300_50"].iloc[0]
    operated = pd.read_csv(out / "summary.csv")["sda_300_50"].iloc[0]
    assert leed > operated, (leed, operated)
    # the dim hours (11-12) get more light than the dark ones (13-14) at the same points
    h = south["hour"].to_numpy()
    assert np.median(e[:, (h == 11) | (h == 12)]) > np.median(e[:, (h == 13) | (h == 14)])
    states = json.loads((out / "honeybee" / "grid_states.json").read_text())
    assert states["desk_row"]["south"] == ["0_south", "1_south", "2_south"]
    assert (out / "honeybee" / "south" / "2_south" / "total" / "desk_row.npy").is_file()
    # the view: one shade field per (group, state), the glare of each hour's states
    # (5 combinations of 3 single states: the single states alone, the hours with both
    # groups shaded superposed)
    assert sorted(p.name for p in (out / "work" / "lightfields" / "desk").glob("shade_*")) == \
        ["shade_south.1", "shade_south.2", "shade_west.1"]
    assert sorted(p.name for p in (out / "benchmarks").glob("sample_view*")) == \
        ["sample_view_desk.tsv"] + [f"sample_view_desk_shade_{f}.tsv"
                                    for f in ("south.1", "south.2", "west.1")]
    assert (out / "work" / "lightfields" / "desk" / "shade_west.1" / "suns_0of1.h5").is_file()
    assert "4 view lightfield(s) x 1 sun job(s) (each with its sky in the same job)" in proc.stderr
    assert (glare["blinds"] == "operated").all()
    assert (glare["state_south"] == np.where(glare["hour"] <= 12, "dim", "dark")).all()
    assert (west_view["state_west"] == west["desk_row"]).all()
    window = glare[glare["direction"] == "window"]
    lit = window["ev_open"] > 1000
    assert lit.sum() > 20
    assert (window["ev"][lit] < 0.5 * window["ev_open"][lit]).all()
    assert window["dgp"].mean() < window["dgp_open"].mean() - 0.1
    # looking west: the closed hours lose their glare
    shut = west_view["state_west"] == "closed"
    assert (west_view["dgp"][shut] < west_view["dgp_open"][shut]).all()
    summary = pd.read_csv(out / "glare_summary.csv")
    assert summary["blinds"].tolist() == ["operated", "operated"]
    assert (summary["max_dgp"] < summary["max_dgp_blinds_open"]).all()
    # the lightfield grid's point is the view's: looking south (its third direction) it reads
    # the view's operated glare within the two lightfields' sampling noise
    with h5py.File(out / "glare_grids" / "desk_glare.h5", "r") as f:
        assert f.attrs["blinds"] == "operated"
        south = f["dgp"][0, 2]
    assert abs(np.nanmean(south) - window["dgp"].mean()) < 0.03
    grid_summary = pd.read_csv(out / "glare_grid_summary.csv").iloc[0]
    assert grid_summary["blinds"] == "operated" and "sga_40_blinds_open" in grid_summary
    # a schedule naming a state the group does not have stops before any job
    (folder / "south.csv").write_text("state\n" + "\n".join(rows[:5] + ["closed"] + rows[6:]) + "\n")
    bad = run(folder, "-n", configfile=path)
    assert bad.returncode != 0 and ("south.csv:7: 'closed' is not a state of window group 'south'"
                                    in bad.stdout + bad.stderr)
