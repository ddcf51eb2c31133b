"""The embedded default study, loaded once for the benchmark scripts."""

from __future__ import annotations

import os
import sys
from functools import cached_property
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from rtvcore.settings.config import load_config  # noqa: E402
from rtvcore.scene.points import make_grids, make_views  # noqa: E402
from rtvcore.settings.study import study_settings
from rtvcore.scene.model import compile_scene  # noqa: E402
from rtvcore.steps.inputs import study_sky  # noqa: E402


class DefaultStudy:
    """Config, scene, sky, views and grid of ``config/config.yaml`` (paths relative to the repo)."""

    def __init__(self, mf: int | None = None):
        os.chdir(REPO)
        self.cfg = load_config("config/config.yaml")
        if mf is not None:
            self.cfg["sky"]["mf"] = mf

    @cached_property
    def scene(self):
        return compile_scene(self.cfg["scene"]["files"])

    @cached_property
    def sky(self):
        return study_sky(study_settings(self.cfg))

    @cached_property
    def views(self):
        return make_views(study_settings(self.cfg).views)

    @cached_property
    def grid(self):
        return make_grids(study_settings(self.cfg).grids)[0]
