# The validated study config (defaults filled in) as the one input every step reads.
import json

from rtvcore.h5store import write_text_atomic


rule study_config:
    output:
        f"{OUT}/study.json",
    params:
        text=json.dumps(STUDY_CONFIG, indent=2, sort_keys=True),
    run:
        write_text_atomic(output[0], params.text)
