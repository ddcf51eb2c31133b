"""`pip install .` gives a working package: the wheel, installed into a fresh venv, runs
`rtv sky` and the workflow's small study, importing rtvcore from that venv (not from the
checkout)."""

import os
import re
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

from conftest import EPW_TMY3, REPO


def _tracked_tree(dest: Path) -> Path:
    """The repository's files as a fresh clone has them (tracked and new, not ignored)."""
    out = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=REPO,
                         capture_output=True, check=True).stdout.decode()
    for rel in filter(None, out.split("\0")):
        src = REPO / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel, follow_symlinks=False)
    return dest


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv, source tree, wheel): the wheel built from a clean copy, installed (no deps) into a
    new venv that sees the test environment's dependencies but not its rtvcore."""
    root = tmp_path_factory.mktemp("pkg")
    src = _tracked_tree(root / "src")
    wheels = root / "wheels"
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", str(src), "--no-deps", "-q",
                            "-w", str(wheels)], capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, build.stdout[-2000:] + build.stderr[-2000:]
    wheel = next(wheels.glob("rtvcore-*.whl"))
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    py = venv / "bin" / "python"
    inst = subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "--no-deps",
                           "-q", str(wheel)], capture_output=True, text=True, timeout=300)
    assert inst.returncode == 0, inst.stdout[-2000:] + inst.stderr[-2000:]
    # dependencies from the test environment's site-packages, appended after the venv's own
    # (a plain path entry: the editable rtvcore there is activated by a .pth it does not run)
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True).stdout.strip()
    Path(site, "test_env_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    return venv, src, wheel


def _env():
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    return env


def test_wheel_holds_every_subpackage_and_data_file(installed):
    _, _, wheel = installed
    names = set(zipfile.ZipFile(wheel).namelist())
    expected = {p.relative_to(REPO).as_posix() for p in (REPO / "rtvcore").rglob("*")
                if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc"}
    assert expected <= names, sorted(expected - names)
    assert "rtvcore/engine/embree.py" in names and "rtvcore/tradeoff/steps.py" in names
    assert "rtvcore/settings/schemas/config.schema.yaml" in names


def test_installed_package_runs_rtv_sky_and_a_workflow_step(installed, tmp_path):
    venv, src, _ = installed
    py = venv / "bin" / "python"
    where = subprocess.run([str(py), "-c", "import rtvcore, rtvcore.engine, rtvcore.tradeoff.steps, "
                            "rtvcore.settings.config as c; print(rtvcore.__file__); print(c.load_schema()['title'])"],
                           capture_output=True, text=True, env=_env(), cwd=tmp_path, timeout=120)
    assert where.returncode == 0, where.stderr[-2000:]
    path, title = where.stdout.split("\n")[:2]
    assert Path(path).resolve().is_relative_to(venv.resolve()), path
    assert title == "rtvcore study configuration"
    sky = subprocess.run([str(venv / "bin" / "rtv"), "sky", str(EPW_TMY3), "--mf", "1", "-o",
                          str(tmp_path / "sky.h5")], capture_output=True, text=True, env=_env(),
                         cwd=tmp_path, timeout=300)
    assert sky.returncode == 0, sky.stderr[-2000:]
    assert "representative suns" in sky.stdout and (tmp_path / "sky.h5").is_file()
    # a workflow step from the installed package (the .test study's points), with the Snakefile
    # of the clean copy: its jobs call the venv's rtv
    wf = _snakemake(venv, src, tmp_path, "results/test/points.h5")
    assert wf.returncode == 0, wf.stderr[-3000:]
    assert (tmp_path / "results" / "test" / "points.h5").is_file()
    assert (venv / "bin" / "rtv").read_text().startswith(f"#!{py}")
    # and the embedded default study plans from it
    plan = _snakemake(venv, src, tmp_path, "-n", "--quiet", "rules", configfile=None)
    assert plan.returncode == 0, plan.stderr[-3000:]
    assert re.search(r"\bsample_view\b", plan.stdout + plan.stderr)


def _snakemake(venv, src, folder, *args, configfile=".test/config.yaml"):
    for name in ("config", ".test"):
        if not (folder / name).exists():
            (folder / name).symlink_to(src / name)
    cf = ["--configfile", str(src / configfile)] if configfile else []
    return subprocess.run([str(venv / "bin" / "python"), "-m", "snakemake", "-s", str(src / "Snakefile"),
                           "-d", str(folder), "--cores", "2", *args, *cf],
                          capture_output=True, text=True, env=_env(), cwd=folder, timeout=900)


@pytest.mark.slow
def test_installed_package_runs_a_whole_study(installed, tmp_path):
    """The .test study end to end from the wheel's venv (about a minute)."""
    venv, src, _ = installed
    wf = _snakemake(venv, src, tmp_path)
    assert wf.returncode == 0, wf.stderr[-3000:]
    for name in ("points.h5", "summary.csv", "glare/desk.csv", "study.h5"):
        assert (tmp_path / "results" / "test" / name).is_file(), name
    assert "grid desk_row (11 points): sDA300/50%" in wf.stderr
