# rtvcore annual daylight workflow. Run: snakemake --workflow-profile profiles/local
# A second study: snakemake --workflow-profile profiles/local --configfile other.yaml
import os
import sys

import yaml
from snakemake.utils import validate

from rtvcore.config import ConfigError, check_files, validate_config

# the rules call `rtv` from the environment snakemake runs in
os.environ["PATH"] = os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", "")
# one BLAS thread per job: snakemake runs jobs in parallel
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

if not workflow.configfiles:
    # no --configfile given: the embedded default study, with any --config overrides on top
    with open("config/config.yaml") as _f:
        _default = yaml.safe_load(_f)
    _default.update(config)
    config.clear()
    config.update(_default)

try:
    STUDY_CONFIG = validate_config(config)
    check_files(STUDY_CONFIG)
except ConfigError as _exc:
    raise WorkflowError(f"invalid study config: {_exc}")
validate(config, "workflow/schemas/config.schema.yaml")

STUDY = STUDY_CONFIG["study"]
OUT = f"results/{STUDY}"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/scene.smk"
include: "workflow/rules/sky.smk"
include: "workflow/rules/grid.smk"
include: "workflow/rules/views.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/handoff.smk"
include: "workflow/rules/tradeoff.smk"


wildcard_constraints:
    grid=r"[A-Za-z0-9_][A-Za-z0-9_.-]*",
    view=r"[A-Za-z0-9_][A-Za-z0-9_.-]*",
    chunk=r"\d+",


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
        f"{OUT}/report/compliance.html",
        f"{OUT}/report/images",
        expand(f"{OUT}/images/{{view}}.done",
               view=sorted({i["view"] for i in STUDY_CONFIG["outputs"]["images"]})),
    default_target: True
