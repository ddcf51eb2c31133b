"""Geometry every stage shares: local frames, square-sphere mappings, view projections.

- :mod:`~rtvcore.geometry.frames`: orthonormal frames around an axis;
- :mod:`~rtvcore.geometry.mapping`: the unit square to the sphere, disc and cone (and back);
- :mod:`~rtvcore.geometry.view_geometry`: view types, fisheye directions and pixels, solid angles.
"""
