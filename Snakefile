# rtvcore annual daylight workflow. Run: .venv/bin/snakemake --workflow-profile profiles/local
# A second study: .venv/bin/snakemake --workflow-profile profiles/local --configfile other.yaml
# Single keys: --config "sky={'mf': 2}" "accuracy={'preset': 'quick'}" study=office_quick
import os
import sys

import yaml
from snakemake.utils import min_version, validate

from rtvcore.settings.config import (ConfigError, check_files, coerce_overrides, deep_merge,
                            override_paths, validate_config)
from rtvcore.errors import InputError

min_version("8.0")

# the rules call `rtv` from the environment snakemake runs in
os.environ["PATH"] = os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", "")
# one BLAS thread per job: snakemake runs jobs in parallel
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

# --config key=value overrides: snakemake reads nested values as strings ({'mf': '2'});
# give them the schema's types, then merge them recursively (lists replace lists)
_overrides = coerce_overrides(dict(workflow.config_settings.config or {}))
if not workflow.configfiles:
    # no --configfile given: the embedded default study, with the overrides on top
    with open(os.path.join(workflow.basedir, "config", "config.yaml")) as _f:
        _base = yaml.safe_load(_f)
else:
    # --configfile: snakemake merged the files and the (string-typed) overrides already
    _base = dict(config)
_merged = deep_merge(_base, _overrides)
config.clear()
config.update(_merged)
if _overrides:
    print("config overrides: " + ", ".join(f"{k} = {v!r}" for k, v in override_paths(_overrides)),
          file=sys.stderr)

try:
    STUDY_CONFIG = validate_config(config)
    check_files(STUDY_CONFIG)
except (ConfigError, InputError) as _exc:
    raise WorkflowError(f"invalid study config: {_exc}")
validate(config, "workflow/schemas/config.schema.yaml")

STUDY = STUDY_CONFIG["study"]
OUT = f"results/{STUDY}"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/config.smk"
include: "workflow/rules/scene.smk"
include: "workflow/rules/sky.smk"
include: "workflow/rules/grid.smk"
include: "workflow/rules/views.smk"
include: "workflow/rules/glare_grids.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/handoff.smk"
include: "workflow/rules/tradeoff.smk"


wildcard_constraints:
    grid=r"[A-Za-z0-9_][A-Za-z0-9_.-]*",
    view=r"[A-Za-z0-9_][A-Za-z0-9_.-]*",
    chunk=r"\d+",


# small bookkeeping rules run on the host that runs snakemake, never as cluster jobs
localrules:
    all,
    study_config,
    step_config,
    item_config,
    plan,
    glare_grid_summary,
    report_tables,
    report_images,
    study_page,


rule all:
    input:
        f"{OUT}/scene.h5",
        f"{OUT}/points.h5",
        f"{OUT}/sky.h5",
        f"{OUT}/plots/plan.png",
        f"{OUT}/summary.csv",
        f"{OUT}/glare_summary.csv",
        f"{OUT}/study.h5",
        f"{OUT}/compliance.csv",
        f"{OUT}/honeybee",
        f"{OUT}/report/compliance.html",
        f"{OUT}/report/images",
        f"{OUT}/report/index.html",
        [f"{OUT}/glare_grid_summary.csv"] if GLARE_GRIDS else [],
        [f"{OUT}/sunlight_exposure.csv"] if SETTINGS.outputs.sunlight is not None else [],
        expand(f"{OUT}/images/{{view}}.done",
               view=sorted({i["view"] for i in STUDY_CONFIG["outputs"]["images"]})),
    default_target: True


onsuccess:
    # what the run found and where it is (only once the study's report exists)
    from rtvcore.outputs.report import run_summary_text

    if os.path.exists(f"{OUT}/summary.csv"):
        print(run_summary_text(OUT), file=sys.stderr)
    print(WORK_SPLIT, file=sys.stderr)
