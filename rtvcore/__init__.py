"""rtvcore: adaptive lightfield sampling for climate-based daylight modelling.

The package implements the raytraverse method (Wasilewski et al., SimAUD 2021)
as a small library used by the ``rtv`` command and the Snakemake workflow.
Coordinates are +X east, +Y north, +Z up; lengths in metres, luminance in
cd/m2, illuminance in lux.
"""

__version__ = "0.1.0"
