# Names and helpers the rules share.
from rtvcore.step_config import ITEM_STEPS, STEP_KEYS

CFG = f"{OUT}/config"
# the radiance engine reads the scene's Radiance files in every job that renders
RADIANCE_FILES = STUDY_CONFIG["scene"]["files"] if STUDY_CONFIG["engine"] == "radiance" else []


wildcard_constraints:
    step="|".join(s for s in STEP_KEYS if s not in ITEM_STEPS),
    item_step="|".join(ITEM_STEPS),
    item=r"[A-Za-z0-9_][A-Za-z0-9_.-]*",


def view_lightfields(wc):
    """A view's sky lightfield and its sun lightfields (chunks.sun_jobs files)."""
    return ([f"{OUT}/work/lightfields/{wc.view}/sky.h5"]
            + [f"{OUT}/work/lightfields/{wc.view}/suns_{k}.h5"
               for k in range(STUDY_CONFIG["chunks"]["sun_jobs"])])
