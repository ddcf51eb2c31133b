"""Benchmark results as data: each validation benchmark records its table as JSON in
``docs/results/<name>.json`` (with the command, the machine, the date and the commit), and
``docs/validation.md`` is written from those files (:func:`write_validation`), never by hand.

A result holds one or more tables, each a title, column names and rows of values; numbers
stay numbers in the JSON and are formatted only in the markdown.
"""

from __future__ import annotations

import datetime as dt
import json
import os
import platform
import shlex
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "docs" / "results"
VALIDATION = REPO / "docs" / "validation.md"


def machine() -> dict:
    """What the numbers were measured on: CPU model, cores, memory, OS, Python."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = None
    try:
        kb = next(int(ln.split()[1]) for ln in Path("/proc/meminfo").read_text().splitlines()
                  if ln.startswith("MemTotal"))
        mem = round(kb / 2**20, 1)
    except (OSError, StopIteration):
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "memory_gib": mem,
            "os": f"{platform.system()} {platform.release()}", "python": platform.python_version()}


def commit() -> str:
    """The checkout's commit, ``+changes`` when its tracked files (but the recorded results)
    differ from it."""
    def git(*args):
        return subprocess.run(["git", "-C", str(REPO), *args], capture_output=True,
                              text=True).stdout.strip()
    head = git("rev-parse", "--short", "HEAD") or "unknown"
    # what recording writes (the results and the page made of them) is not a change of the code
    changed = git("status", "--porcelain", "--untracked-files=no", "--", ".",
                  ":(exclude)docs/results", ":(exclude)docs/validation.md")
    return head + ("+changes" if changed else "")


def record_arguments(parser) -> None:
    """A benchmark's ``--record NAME`` and ``--notes TEXT`` options (an argparse parser)."""
    parser.add_argument("--record", help="record the tables as docs/results/<name>.json (and "
                                         "rewrite docs/validation.md)")
    parser.add_argument("--notes", default="", help="with --record: what the run is (markdown)")


def table(title: str, columns: list[str], rows: list[list]) -> dict:
    """One table of a result."""
    return {"title": title, "columns": list(columns), "rows": [list(r) for r in rows]}


def record(name: str, title: str, tables: list[dict], notes: str = "",
           command: str | None = None) -> Path:
    """Write ``docs/results/<name>.json`` and rewrite ``docs/validation.md``.

    Parameters
    ----------
    name : file name of the result (the benchmark's, e.g. ``facades``)
    title : the section's heading in docs/validation.md
    tables : :func:`table` entries
    notes : markdown printed under the heading (what is compared, against what)
    command : the command that reproduces it (default: this process's, without ``--notes``)
    """
    RESULTS.mkdir(parents=True, exist_ok=True)
    doc = {"name": name, "title": title, "notes": notes,
           "command": command or _command(sys.argv),
           "date": dt.date.today().isoformat(), "commit": commit(), "machine": machine(),
           "tables": tables}
    path = RESULTS / f"{name}.json"
    path.write_text(json.dumps(doc, indent=1, default=_plain) + "\n")
    write_validation()
    return path


def _command(argv: list[str]) -> str:
    out, skip = ["python"], False
    for a in argv:
        if skip or a == "--notes":
            skip = not skip
            continue
        out.append(_rel(a))
    return shlex.join(out)


def _rel(arg: str) -> str:
    p = Path(arg)
    return str(p.resolve().relative_to(REPO)) if p.is_absolute() and p.resolve().is_relative_to(REPO) \
        else arg


def _plain(x):
    if hasattr(x, "item"):          # numpy scalars
        return x.item()
    raise TypeError(f"not JSON: {type(x).__name__}")


def _cell(v) -> str:
    """A value as the tables print it: floats to 4 significant digits."""
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def markdown(doc: dict) -> str:
    """A result's section of docs/validation.md."""
    m = doc["machine"]
    lines = [f"## {doc['title']}", ""]
    if doc.get("notes"):
        lines += [doc["notes"], ""]
    for t in doc["tables"]:
        if t.get("title"):
            lines += [f"**{t['title']}**", ""]
        lines.append("| " + " | ".join(t["columns"]) + " |")
        lines.append("|" + "|".join("---" for _ in t["columns"]) + "|")
        lines += ["| " + " | ".join(_cell(v) for v in r) + " |" for r in t["rows"]]
        lines.append("")
    lines += [f"`{doc['command']}`; {doc['date']}, commit {doc['commit']}, {m['cpu']} "
              f"({m['cores']} cores, {m['memory_gib']} GiB), Python {m['python']}.", ""]
    return "\n".join(lines)


def write_validation(results: Path = RESULTS, out: Path = VALIDATION) -> str:
    """Rewrite docs/validation.md from every ``docs/results/*.json``, sorted by title."""
    docs = sorted((json.loads(p.read_text()) for p in results.glob("*.json")),
                  key=lambda d: d["title"])
    text = ("# Validation: ours against Radiance and other references\n\n"
            "Written by `benchmarks/results.py` from `docs/results/*.json`, which the benchmarks "
            "record (`python benchmarks/run.py <benchmark> [options]`); do not edit by hand. "
            "Each section names the command, the date, the commit and the machine of its "
            "numbers. Older measurements not yet recorded this way are in "
            "[measurements.md](measurements.md).\n\n"
            + "\n".join(markdown(d) for d in docs))
    out.write_text(text)
    return text


if __name__ == "__main__":
    print(write_validation())
