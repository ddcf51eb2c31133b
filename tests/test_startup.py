"""Job start-up: a sampling or glare job imports only what it needs (each workflow job is a
new process; pandas, scipy.stats and matplotlib cost about 0.5 s, 1 s and 0.4 s to import)."""

import subprocess
import sys

HEAVY = ("pandas", "scipy.stats", "matplotlib")


def test_the_sampling_and_glare_steps_import_no_pandas_scipy_stats_or_matplotlib():
    code = ("import sys; import rtvcore.cli, rtvcore.study, rtvcore.glare_grid, "
            "rtvcore.engine.embree, rtvcore.metrics.annual_glare, rtvcore.sampling.samplers; "
            f"print(' '.join(m for m in {HEAVY!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == []
