"""Job start-up: a job imports only what it needs (each workflow job is a new process; pandas,
scipy.stats, matplotlib, jsonschema and scipy.spatial cost about 0.2, 0.5, 0.4, 0.05 and 0.15 s
to import). ``benchmarks/bench_startup.py`` measures the start-up per rule."""

import subprocess
import sys

import pytest

HEAVY = ("pandas", "scipy.stats", "matplotlib", "jsonschema", "scipy.spatial")


@pytest.mark.parametrize("modules, allowed", [
    # a sampling job: the CLI, the steps, the engine and the samplers
    ("rtvcore.cli, rtvcore.settings.jobs, rtvcore.steps.sampling, rtvcore.steps.grids, rtvcore.engine.embree, rtvcore.sampling.samplers", ()),
    # a glare job also imports the glare metrics, which build trees and hulls
    ("rtvcore.steps.glare_grids, rtvcore.steps.view_glare, rtvcore.metrics.annual_glare", ("scipy.spatial",)),
])
def test_a_job_imports_no_heavy_module_before_it_needs_it(modules, allowed):
    code = (f"import sys; import {modules}; "
            f"print(' '.join(m for m in {HEAVY!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert sorted(out.stdout.split()) == sorted(allowed)
