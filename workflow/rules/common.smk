# The validated study config: whole (study.json, provenance for the report and the trade-off
# study) and one slice per step (config/<step>.json: only the keys that step reads, defined in
# rtvcore/step_config.py). A slice's params change only when one of its keys changes, so only
# that slice is rewritten and only its consumers rerun.
import json

from rtvcore.h5store import write_text_atomic
from rtvcore.step_config import ITEM_STEPS, STEP_KEYS, step_config_text

CFG = f"{OUT}/config"
# the radiance engine reads the scene's Radiance files in every job that renders
RADIANCE_FILES = STUDY_CONFIG["scene"]["files"] if STUDY_CONFIG["engine"] == "radiance" else []


wildcard_constraints:
    step="|".join(s for s in STEP_KEYS if s not in ITEM_STEPS),
    item_step="|".join(ITEM_STEPS),
    item=r"[A-Za-z0-9_][A-Za-z0-9_.-]*",


rule study_config:
    output:
        f"{OUT}/study.json",
    params:
        text=json.dumps(STUDY_CONFIG, indent=2, sort_keys=True),
    run:
        write_text_atomic(output[0], params.text)


rule step_config:
    output:
        f"{CFG}/{{step}}.json",
    params:
        text=lambda wc: step_config_text(STUDY_CONFIG, wc.step),
    run:
        write_text_atomic(output[0], params.text)


rule item_config:
    output:
        f"{CFG}/{{item_step}}/{{item}}.json",
    params:
        text=lambda wc: step_config_text(STUDY_CONFIG, wc.item_step, wc.item),
    run:
        write_text_atomic(output[0], params.text)
