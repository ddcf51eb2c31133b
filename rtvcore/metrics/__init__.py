"""Metrics: glare indices and sources, annual glare, LM-83 grids and rating-system rules.

- :mod:`~rtvcore.metrics.glare_indices`: DGP, DGPs, UGR and the source threshold (the one home);
- :mod:`~rtvcore.metrics.glare`: glare sources of a fisheye (as evalglare groups them);
- :mod:`~rtvcore.metrics.annual_glare`: annual glare of views from their lightfields;
- :mod:`~rtvcore.metrics.grid`: hourly grid illuminance with the blinds rule; DA, UDI, sDA, ASE;
- :mod:`~rtvcore.metrics.compliance`: LEED, EN 17037 and glare-autonomy rules.
"""
