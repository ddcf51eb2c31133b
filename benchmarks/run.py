"""Run one benchmark by name, or list them: the one entry point of ``benchmarks/``.

Usage::

    python benchmarks/run.py --list
    python benchmarks/run.py facades --cases glass_facade --hours 8   # bench_facades.py
    python benchmarks/run.py --validation                              # rewrite docs/validation.md

Each benchmark runs as its own process (its own options; OPENBLAS_NUM_THREADS=1 unless set) with
the installed ``rtvcore``; the ones that compare against a reference record their tables in
``docs/results/<name>.json`` and rewrite ``docs/validation.md`` (:mod:`results`).
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def benchmarks() -> dict[str, tuple[Path, str]]:
    """Name (``bench_<name>.py`` without the prefix, or a ``check_*`` script's name) ->
    (path, the first line of its docstring)."""
    out = {}
    for p in sorted(HERE.glob("*.py")):
        if not p.stem.startswith(("bench_", "check_")):
            continue
        doc = ast.get_docstring(ast.parse(p.read_text())) or ""
        out[p.stem.removeprefix("bench_")] = (p, doc.strip().splitlines()[0] if doc else "")
    return out


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    known = benchmarks()
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0
    if argv[0] == "--list":
        width = max(map(len, known))
        for name, (_, line) in known.items():
            print(f"{name:<{width}}  {line}")
        return 0
    if argv[0] == "--validation":
        from results import write_validation
        write_validation()
        print("docs/validation.md rewritten")
        return 0
    name = argv[0]
    if name not in known:
        print(f"no benchmark '{name}'; known: {', '.join(known)}", file=sys.stderr)
        return 2
    env = {**os.environ, "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS", "1")}
    return subprocess.run([sys.executable, str(known[name][0]), *argv[1:]], env=env).returncode


if __name__ == "__main__":
    sys.exit(main())
