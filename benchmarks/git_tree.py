"""A git revision of this repository unpacked into a folder (the benchmarks' reference code)."""

from __future__ import annotations

import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def extract(revision: str, dest: Path) -> Path:
    """``git archive`` of ``revision`` unpacked into ``dest`` (created); returns ``dest``."""
    dest.mkdir(parents=True, exist_ok=True)
    arc = subprocess.run(["git", "-C", str(REPO), "archive", revision], check=True,
                         capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=arc, check=True)
    return dest
