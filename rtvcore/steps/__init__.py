"""The steps of a study, one module per job family: each takes its job's settings
(:mod:`rtvcore.settings.jobs`) and paths, reads its inputs, computes, and writes one output
atomically, so a killed job leaves nothing a rerun would trust.  The ``rtv`` commands
(:mod:`rtvcore.cli`) call these; the workflow's rules call the commands.

- :mod:`~rtvcore.steps.inputs`: what the steps share (the step's engine, a view's lightfields);
- :mod:`~rtvcore.steps.grids`: an illuminance grid's chunks and its LM-83 report;
- :mod:`~rtvcore.steps.sampling`: the sky and sun lightfields of view points and lightfield grids;
- :mod:`~rtvcore.steps.view_glare`: a view's annual glare with the shades operated, the glare
  rule's inputs and states;
- :mod:`~rtvcore.steps.glare_grids`: a lightfield grid's annual glare and its report;
- :mod:`~rtvcore.steps.images`: the pictures of a view.
"""
