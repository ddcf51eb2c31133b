"""Job start-up per rule: what a workflow job pays beyond its work, ours against a reference.

Runs a small study once (the default office's illuminance grid and ``--views`` view points, one
direction each, the window groups open all year, no pictures) with the tree under test, reads
every job's shell command from a dry run (``snakemake -n -p --forceall``) and, for one job of
each rule that runs ``rtv``, with each tree (the checkout and ``--reference``, a git revision):

- *job*: the command as a new process (what the workflow runs), wall time, median of ``--runs``;
- *work*: the same command run a second time inside one process (``rtvcore.cli.main``), so
  imports are paid and every read, engine and BVH is built again: the job's own work;
- *start-up*: job - work (interpreter, imports, config; the reads and the BVH build count as
  work, as the issue's "scene and sky reads, BVH build" are paid by a warm call too).

Outputs go to a scratch folder, so the study's files are left as the run wrote them.

    .venv/bin/python benchmarks/bench_startup.py --reference HEAD --runs 3
"""

from __future__ import annotations

import argparse
import os
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


from bench_workflow import REPO, SNAKEMAKE, run_study, study_config
from git_tree import extract

#: in-process timing of a command: imports first (paid once), then the command twice
WARM = """
import sys, time, io, contextlib
import rtvcore.cli as cli
argv = sys.argv[1:]
with contextlib.redirect_stdout(io.StringIO()):
    cli.main(argv)
    t = time.perf_counter()
    cli.main(argv)
print(time.perf_counter() - t)
"""


def rtv_commands(folder: Path, cfg_path: Path) -> dict[str, list[str]]:
    """The first ``rtv`` shell command of each rule in a forced dry run: rule -> argv."""
    out = subprocess.run(SNAKEMAKE + ["-s", str(REPO / "Snakefile"), "-d", str(folder), "-n", "-p",
                                      "--forceall", "--cores", "2", "--configfile", str(cfg_path)],
                         capture_output=True, text=True, cwd=folder, check=True).stdout
    rule, found = None, {}
    for line in out.splitlines():
        if line.startswith(("rule ", "localrule ")):
            rule = line.split()[1].rstrip(":")
        elif line.startswith("Shell command: rtv ") and rule not in found:
            argv = shlex.split(line.split(":", 1)[1])
            found[rule] = argv[1:argv.index(">")] if ">" in argv else argv[1:]
    return found


def scratch_output(argv: list[str], scratch: Path, rule: str) -> list[str]:
    """``argv`` with its ``-o`` / ``--output`` path moved into ``scratch``."""
    argv = list(argv)
    for flag in ("-o", "--output"):
        if flag in argv:
            i = argv.index(flag) + 1
            argv[i] = str(scratch / f"{rule}_{Path(argv[i]).name}")
    return argv


#: writes a step's config slice with a tree's own slice code (the slices' format is the tree's)
OWN_SLICE = """
import sys
from rtvcore.config import load_config
from rtvcore.step_config import write_step_config
write_step_config(load_config(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4] or None)
"""


def tree_argv(argv: list[str], tree: Path, folder: Path, out: Path) -> list[str]:
    """``argv`` with its config slice written again by ``tree``'s own code into ``out``
    (a revision from before ``rtvcore/settings/`` reads only its own slice format)."""
    slices = [k for k, a in enumerate(argv) if a.endswith(".json") and "config" in Path(a).parts]
    if not slices or not (tree / "rtvcore" / "step_config.py").is_file():
        return argv
    i = slices[0]              # after --config, or rtv points' positional config
    path = Path(argv[i])
    parts = path.parts[path.parts.index("config") + 1:]
    step, item = (parts[0][:-5], "") if len(parts) == 1 else (parts[0], parts[1][:-5])
    new = out / path.name if not item else out / step / f"{item}.json"
    new.parent.mkdir(parents=True, exist_ok=True)
    subprocess.run([sys.executable, "-c", OWN_SLICE, str(folder / "study.yaml"), step, str(new),
                    item], cwd=folder, env={**os.environ, "PYTHONPATH": str(tree)}, check=True)
    return argv[:i] + [str(new)] + argv[i + 1:]


def timed(tree: Path, argv: list[str], folder: Path, runs: int) -> tuple[float, float]:
    """(job, work) wall times [s], medians of ``runs``, of ``argv`` with ``tree`` on the path."""
    env = {**os.environ, "PYTHONPATH": str(tree), "OPENBLAS_NUM_THREADS": "1"}
    job, work = [], []
    for _ in range(runs):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "rtvcore.cli"] + argv, cwd=folder, env=env,
                       check=True, capture_output=True)
        job.append(time.perf_counter() - t)
        out = subprocess.run([sys.executable, "-c", WARM] + argv, cwd=folder, env=env,
                             check=True, capture_output=True, text=True).stdout
        work.append(float(out.split()[-1]))
    return statistics.median(job), statistics.median(work)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reference", default="HEAD", help="git revision to compare with")
    ap.add_argument("--views", type=int, default=1)
    ap.add_argument("--runs", type=int, default=3, help="runs per command (medians)")
    ap.add_argument("--rules", nargs="*", help="only these rules")
    ap.add_argument("--keep", help="keep the study and the reference tree here")
    args = ap.parse_args()
    root = Path(args.keep or tempfile.mkdtemp(prefix="bench_startup_"))
    folder, scratch = root / "study", root / "scratch"
    scratch.mkdir(parents=True, exist_ok=True)
    if not (folder / "results").is_dir():
        cfg = study_config(args.views, "auto", states=0)
        cfg["study"] = "bench_startup"
        run_study(cfg, folder, cores=2, extra=("--notemp",))   # keep the sun files
    ref = root / "reference"
    if not ref.is_dir():
        extract(args.reference, ref)
    commands = rtv_commands(folder, folder / "study.yaml")
    rules = [r for r in commands if not args.rules or r in args.rules]
    rev = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", args.reference],
                         capture_output=True, text=True).stdout.strip()
    print(f"# job start-up per rule, {args.views} view point(s), medians of {args.runs}; "
          f"reference {args.reference} ({rev})")
    print("| rule | ref job s | ref work s | ref start-up s | job s | work s | start-up s | "
          "start-up ratio |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for rule in rules:
        argv = scratch_output(commands[rule], scratch, rule)
        rj, rw = timed(ref, tree_argv(argv, ref, folder, root / "reference_slices"), folder,
                       args.runs)
        oj, ow = timed(REPO, argv, folder, args.runs)
        print(f"| {rule} | {rj:.2f} | {rw:.2f} | {rj - rw:.2f} | {oj:.2f} | {ow:.2f} | "
              f"{oj - ow:.2f} | {(oj - ow) / max(rj - rw, 1e-9):.2f} |", flush=True)
    print(f"study folder: {folder}")


if __name__ == "__main__":
    main()
