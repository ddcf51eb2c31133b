# The validated study config: whole (study.json, provenance for the report and the trade-off
# study) and one slice per step (config/<step>.json: that step's settings class serialised,
# rtvcore/settings/jobs.py). A slice's params change only when its settings change, so only
# that slice is rewritten and only its consumers rerun.
# Written by the shell (a here-document, no length limit; under a temporary name, then renamed):
# a local run: job is a subprocess that reads the Snakefile again, about 3 s each.
import json

from rtvcore.settings.jobs import job_text

WRITE_TEXT = "cat > {output:q}.tmp << 'RTV_CONFIG_TEXT'\n{params.text}\nRTV_CONFIG_TEXT\nmv {output:q}.tmp {output:q}"


rule study_config:
    output:
        f"{OUT}/study.json",
    params:
        text=json.dumps(STUDY_CONFIG, indent=2, sort_keys=True),
    shell:
        WRITE_TEXT


rule step_config:
    output:
        f"{CFG}/{{step}}.json",
    params:
        text=lambda wc: job_text(SETTINGS, wc.step),
    shell:
        WRITE_TEXT


rule item_config:
    output:
        f"{CFG}/{{item_step}}/{{item}}.json",
    params:
        text=lambda wc: job_text(SETTINGS, wc.item_step, wc.item),
    shell:
        WRITE_TEXT
