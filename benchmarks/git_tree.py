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


# modules that moved when rtvcore's flat modules became pipeline subpackages
# (scene/, sky/, geometry/, sampling/, metrics/, outputs/) and when the config layer became
# rtvcore/settings/: their names in older trees, newest first
FLAT_NAMES = {"rtvcore.metrics.grid": ["rtvcore.grid"], "rtvcore.metrics.annual_glare": ["rtvcore.annual_glare"],
              "rtvcore.sampling.lightfield": ["rtvcore.lightfield"], "rtvcore.sampling.samplers": ["rtvcore.sampling"],
              "rtvcore.scene.model": ["rtvcore.scene"], "rtvcore.sky.annual": ["rtvcore.sky"],
              "rtvcore.settings.jobs": ["rtvcore.settings", "rtvcore.presets"],
              "rtvcore.settings.presets": ["rtvcore.presets"]}


def rtv_module(name: str):
    """The module ``name`` of the rtvcore on sys.path, also in trees before the subpackages."""
    import importlib
    import importlib.util

    import rtvcore

    # the editable install of the main checkout would supply a module an older tree lacks
    # (e.g. rtvcore.settings.jobs): take only the tree's own
    root = Path(rtvcore.__file__).resolve().parent
    try:
        spec = importlib.util.find_spec(name)
    except ModuleNotFoundError:
        spec = None
    if spec is not None and spec.origin and Path(spec.origin).resolve().is_relative_to(root):
        return importlib.import_module(name)
    for old in FLAT_NAMES[name]:
        try:
            return importlib.import_module(old)
        except ModuleNotFoundError:
            continue
    raise ModuleNotFoundError(f"{name} (or {', '.join(FLAT_NAMES[name])}) in {root}")
