"""Radiance references: what our numbers are checked against (never used by the workflow's steps).

- :mod:`~rtvcore.validation.radiance_reference`: rpict fisheyes with evalglare, ``rtrace -I``
  illuminance, Radiance's own skies (the trade-off study's reference);
- :mod:`~rtvcore.validation.picture_check`: a rendered fisheye against rpict of the same view and hour.
"""
