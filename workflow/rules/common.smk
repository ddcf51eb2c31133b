# Names and helpers the rules share.
from rtvcore.settings.jobs import ITEM_STEPS, JOBS
from rtvcore.settings.study import study_settings

# the study's typed settings, built once from the validated config
SETTINGS = study_settings(STUDY_CONFIG)
CFG = f"{OUT}/config"
# the radiance engine reads the scene's Radiance files in every job that renders
RADIANCE_FILES = list(SETTINGS.scene.files) if SETTINGS.engine == "radiance" else []
# the window groups' shade schedules (rule: schedule): inputs of the steps that apply the rules
SHADE_SCHEDULES = [s.schedule for s in SETTINGS.shading if s.rule == "schedule"]
# the glare rule's states (window groups of rule glare, from every view's shade fields): an input
# of the same steps
GLARE_STATES = ([f"{OUT}/work/glare_states.h5"] if any(s.rule == "glare" for s in SETTINGS.shading)
                else [])
GLARE_STATES_ARG = f"--glare-states {GLARE_STATES[0]}" if GLARE_STATES else ""


wildcard_constraints:
    step="|".join(s for s in JOBS if s not in ITEM_STEPS),
    item_step="|".join(ITEM_STEPS),
    item=r"[A-Za-z0-9_][A-Za-z0-9_.-]*",


# jobs the run keeps busy at once (chunks.sun_jobs: auto splits a point's suns only to fill
# them): local runs, the cores; cluster runs, the profile's jobs. Fixed by the process that
# plans the run and inherited by every job it starts (a job reads this Snakefile again with
# its own cores, and must plan the same files).
if "RTV_PLAN_WORKERS" not in os.environ:
    try:
        _workers = workflow.cores if workflow.local_exec else workflow.nodes
    except WorkflowError:   # a dry run without --cores
        _workers = None
    os.environ["RTV_PLAN_WORKERS"] = str(int(_workers or os.cpu_count() or 1))
WORKERS = int(os.environ["RTV_PLAN_WORKERS"])
