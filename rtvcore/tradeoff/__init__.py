"""The speed/accuracy trade of the lightfield method, measured against reference simulations.

The study behind ``snakemake tradeoff``.  For a set of test hours
(:mod:`.hours`) and every view point and view direction of a study it runs:

- ``adaptive``: the lightfield method at one accuracy setting (:mod:`.settings`);
- ``dense``: the same engine, bounces and sky subdivision on a uniform grid of
  every direction of the sampler's finest default level (the difference to
  ``adaptive`` is the sampling alone, as in the paper);
- ``low`` and ``ill``: the paper's comparison methods, uniform sampling at the
  adaptive method's mean density and illuminance-based DGPs;
- ``radiance``: rpict fisheye images evaluated by evalglare and rtrace -I
  illuminance (:mod:`.radiance_reference`);

and for the grid the sensor coefficients at each setting against many more
sensor samples and against Radiance (:mod:`.grid_reference`).  :mod:`.report`
turns the rows into the error tables and the Pareto plot.
"""
